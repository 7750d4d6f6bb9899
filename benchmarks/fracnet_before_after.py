"""``python -m fracnet solve`` on two source trees, interleaved in one run.

Run:  python benchmarks/fracnet_before_after.py BEFORE_TREE AFTER_TREE FILE.npz [FILE.npz ...]
      [--repeats 4] [--solver auto] [--no-cholmod] [--after-multifrontal-from N]

Each tree is a checkout of this repository (e.g. ``git archive main | tar -x -C
/tmp/main``).  Every measurement is ``python -m fracnet solve FILE --json`` in a fresh
process, one thread, with ``PYTHONPATH`` set to the tree, alternating before / after so
that both see the same machine load.  Reported per file and tree, as ranges over the
repeats: the CLI's ``seconds.total`` (the wall seconds of ``fracnet.solve``, what
README's us/node divides) and the CPU seconds of that same call (``time.process_time``
in the child: the work done, whatever else loads the machine), the CPU seconds of the
whole process (user + system, from the OS) and its wall seconds; then the range and
median of the ratio after / before of the solve's CPU seconds over neighbouring
pairs, and the 1-minute load average.  ``--no-cholmod`` hides scikit-sparse
from both (a plain install's path).  The child calls ``fracnet.cli.main()`` with its
arguments in ``sys.argv``, as the program does, so that the solve keeps freed memory for
reuse (``fracnet.memory.reuse_freed_memory``) as ``python -m fracnet solve`` does; before
Dec 2026 (dense8h) it passed them as a list, which leaves ``malloc`` as it is, and the
figures of earlier sessions were taken so.

``--after-multifrontal-from N`` changes the after tree's choice of backend: where
``fracnet.direct.geometric_backend`` is given qdldl or SuperLU, the unknowns'
coordinates, at least ``N`` unknowns, and numba is installed, it answers
``"multifrontal"``, regular graph or not (in the geometric ordering: the multifrontal
in qdldl's place on the irregular DFNs too).  This is what the two lines
``if backend in ("qdldl", "superlu") and coordinates is not None and n >= 100_000 and
_imports("numba"): return "multifrontal"`` added after ``n = A.shape[0]`` in that
function did for ``fracnet.direct``'s figures ("in qdldl's place from 1e5 unknowns":
``BEFORE AFTER`` the same tree, ``--no-cholmod --after-multifrontal-from 100000``).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

#: Run in the child: the CLI, with ``fracnet.solve`` wrapped to time its CPU seconds
#: (printed on stderr), and scikit-sparse made unimportable where asked (as on a plain
#: install).
CHILD = r"""
import sys, time
sys.argv[0] = "fracnet"  # as the console script runs: fracnet defers numpy's unused modules
if sys.argv[1] == "no-cholmod":
    sys.modules["sksparse"] = sys.modules["sksparse.cholmod"] = None
multifrontal_from = int(sys.argv.pop(2))
if multifrontal_from:
    from fracnet import direct
    _choose = direct.geometric_backend
    def geometric_backend(backend, A, coordinates=None, regular=None):
        if (backend in ("qdldl", "superlu") and coordinates is not None and A.shape[0] >= multifrontal_from
                and direct._imports("numba")):
            return "multifrontal"
        return _choose(backend, A, coordinates, regular)
    direct.geometric_backend = geometric_backend  # fracnet.solve calls it as direct's attribute
from fracnet import cli
_solve = cli.solve
def timed(*args, **kwargs):
    t = time.process_time()
    result = _solve(*args, **kwargs)
    print(f"SOLVE_CPU {time.process_time() - t}", file=sys.stderr)
    return result
cli.solve = timed
# As the program runs it: main() reads its arguments from sys.argv, which makes it keep
# freed memory for reuse (fracnet.memory.reuse_freed_memory), as `python -m fracnet solve`
# and the `fracnet` program do; cli.main(list) from Python leaves malloc alone.
sys.argv[1:] = sys.argv[2:]
sys.exit(cli.main())
"""


def run(tree, path, solver, cholmod=True, multifrontal_from=0):
    """``(seconds.total, solve() CPU s, process CPU s, process wall s, result)`` of one
    CLI solve (``multifrontal_from``: see ``--after-multifrontal-from``; 0: as the tree
    chooses)."""
    env = dict(os.environ, PYTHONPATH=tree, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MKL_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    command = [sys.executable, "-c", CHILD, "cholmod" if cholmod else "no-cholmod", str(multifrontal_from),
               "solve", path, "--json", "--solver", solver]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    # cwd=tree: "python -c" puts the working directory first on sys.path.
    out = subprocess.run(command, capture_output=True, text=True, env=env, cwd=tree, check=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    solve_cpu = float(next(line for line in out.stderr.splitlines() if line.startswith("SOLVE_CPU")).split()[1])
    result = json.loads(out.stdout)
    return result["seconds"]["total"], solve_cpu, cpu, wall, result


def span(values, digits=2):
    return f"{min(values):.{digits}f}-{max(values):.{digits}f}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("files", nargs="+")
    parser.add_argument("--repeats", type=int, default=4)
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--no-cholmod", action="store_true", help="hide scikit-sparse (a plain install)")
    parser.add_argument("--after-multifrontal-from", type=int, default=0, metavar="N",
                        help="the after runs take the multifrontal backend in the geometric ordering in "
                             "qdldl's and SuperLU's place from N unknowns on, regular graph or not")
    args = parser.parse_args()
    trees = {"before": os.path.abspath(args.before), "after": os.path.abspath(args.after)}
    for path in args.files:
        path = os.path.abspath(path)
        runs = {name: [] for name in trees}
        for _ in range(args.repeats):
            for name, tree in trees.items():
                runs[name].append(run(tree, path, args.solver, cholmod=not args.no_cholmod,
                                      multifrontal_from=args.after_multifrontal_from if name == "after" else 0))
        n_nodes = runs["after"][0][4]["n_nodes"]
        print(f"\n{os.path.basename(path)} ({n_nodes} nodes), {args.repeats} interleaved pairs, "
              f"load {os.getloadavg()[0]:.1f}{', without CHOLMOD' if args.no_cholmod else ''}")
        for name in trees:
            total = [r[0] for r in runs[name]]
            solve_cpu = [r[1] for r in runs[name]]
            cpu = [r[2] for r in runs[name]]
            wall = [r[3] for r in runs[name]]
            result = runs[name][0][4]
            print(f"  {name:6s} {result['solver']:6s} {result['iterations']:3d} it  solve() wall {span(total)} s "
                  f"({min(total) / n_nodes * 1e6:.2f} us/node best), CPU {span(solve_cpu)} s "
                  f"({min(solve_cpu) / n_nodes * 1e6:.2f} us/node best);  process CPU {span(cpu)} s, "
                  f"wall {span(wall)} s;  balance {result['balance']:.1e}")
        ratios = [a[1] / b[1] for a, b in zip(runs["after"], runs["before"])]
        print(f"  solve() CPU after / before: {span(ratios, 3)}, median {statistics.median(ratios):.3f}")


if __name__ == "__main__":
    main()
