"""Where the seconds of one steady solve go, phase by phase, as a user runs it.

Run:  python benchmarks/fracnet_profile.py FILE.npz [FILE.npz ...] [--repeat 2] [--solver auto]
      [--no-cholmod] [--numba-first]

Each repeat runs ``python -m fracnet solve FILE --json`` in a fresh process, on one
thread, under ``cProfile`` timed with the process's CPU clock (``time.process_time``:
the work done, whatever else loads the machine), and prints the CPU seconds of each
phase: Python start and imports, reading the file, the boundary node sets, dead-end
peeling, assembly, the components test, ordering, the AMG setup level by level (from
:func:`fracnet.amg.laplacian_sa_solver`'s own clock), CG, the mass balance and the
output.  The phases are the cumulative times of the functions that do them, so they
add up to the total up to the small glue between them ("other").  The wall seconds
of the whole process are printed beside it, the peak memory (resident, GB), and the
load.  Then the split of
``fracnet.solve()`` itself (what the CLI's ``seconds.total`` times): its CPU seconds,
the solver's CORE (the direct backend's analysis, factorisation and back-solve, or the
AMG setup and CG, the V-cycles of CG shown apart) and the REST, everything else that
``solve()`` does around it (conditions, dead ends, assembly, components, ordering,
fluxes and balance).

``--numba-first`` (for the networks that the multifrontal backend factorises, see
``fracnet.direct.MULTIFRONTAL_MIN_UNKNOWNS``) times numba's start, its import and the
first call of the cached compiled code, before the profiler starts and adds it to the
factorisation: that start is ~5e5 small Python calls, which cProfile makes several
times slower than they are (dense 1e6-edge DFN, plain install: "factorise" 3.7-4.0 s
without the flag at load 6.7, 2.0-2.2 s with it at load 5, 0.86-1.04 s of that
numba's start).  On those networks the solve now meets numba first in its assembly
(``fracnet.solve._compiled_assembly``): the start is still counted in "factorise",
the assembly keeps the load of its own kernel from the cache (0.01-0.02 s outside
the profiler).

The child runs ``fracnet.cli.main()`` with its arguments in ``sys.argv``, as the program
does, so that the solve reuses freed memory as ``python -m fracnet solve`` does
(``fracnet.memory.reuse_freed_memory``); until Dec 2026 it passed them as a list,
which leaves ``malloc`` alone.

Used with the files that ``benchmarks/fracnet_speed.py --keep DIR`` keeps, e.g.
``python benchmarks/fracnet_profile.py /tmp/fspeed_nets/constant_dense_1e6.npz``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

#: phase -> the functions (``file:name`` suffixes of cProfile's keys) whose cumulative
#: CPU time it is.  Nested ones (a phase inside another) are subtracted from the outer.
PHASES = {
    "read file": ["io.py:load_network"],
    "boundary sets": ["network.py:boundary_sets"],
    "conditions": ["solve.py:_boundary_arrays", "laws.py:cubic_law_conductance"],
    "dead ends": ["solve.py:_system_nodes"],
    "assembly": ["solve.py:assemble"],
    "components": ["solve.py:_without_isolated", "solve.py:_boundary_edges"],
    "auto choice": ["solve.py:_auto_choice"],
    "reduce": ["solve.py:_reduce_series"],
    "ordering": ["solve.py:_local_order"],
    "guess": ["solve.py:_plane_guess", "solve.py:_boundary_conductance"],
    "amg setup": ["amg.py:laplacian_sa_solver"],
    "cg": ["amg.py:balance_cg"],
    "direct": ["solve.py:_direct"],
    "  eliminate": ["solve.py:_eliminate_sparse_nodes"],
    "  order (geom.)": ["ordering.py:nested_dissection", "ordering.py:matrix_nested_dissection",
                        "direct.py:_upper_edges", "direct.py:_symmetric_permutation"],
    "  factorise": ["direct.py:factorize"],
    "  back-solve": ["direct.py:solve"],
    "fill dead ends": ["solve.py:_fill_dead_ends"],
    "fluxes+balance": ["solve.py:_fluxes", "solve.py:_global_balance"],
    "refinement": ["solve.py:_refine"],
}

CHILD = r"""
import cProfile, json, pstats, sys, time
cpu0, wall0 = time.process_time(), time.perf_counter()
if sys.argv[3] == "no-cholmod":  # as on a plain install
    sys.modules["sksparse"] = sys.modules["sksparse.cholmod"] = None
sys.argv[0] = "fracnet"  # as the console script runs: fracnet defers numpy's unused modules
from fracnet import cli
import fracnet.amg as amg
levels = []
_sa = amg.laplacian_sa_solver
def recorded(*args, **kwargs):
    ml = _sa(*args, **kwargs)
    levels.append([(l.A.shape[0], l.A.nnz, l.setup_cpu_seconds) for l in ml.levels])
    return ml
amg.laplacian_sa_solver = recorded
sys.modules["fracnet.solve"].laplacian_sa_solver = recorded
# The V-cycles' own CPU seconds (CG's preconditioner), to split CG into its cycles and
# the rest (mat-vecs, vector updates, the balance test).
cycle_cpu = [0.0]
_v_cycle = amg.v_cycle
def timed_v_cycle(*args, **kwargs):
    cycle = _v_cycle(*args, **kwargs)
    def timed(r):
        t = time.process_time()
        z = cycle(r)
        cycle_cpu[0] += time.process_time() - t
        return z
    return timed
sys.modules["fracnet.solve"].v_cycle = timed_v_cycle
# The CPU seconds of fracnet.solve() itself (what seconds.total times, in wall seconds).
solve_cpu = [0.0]
_solve = cli.solve
def timed_solve(*args, **kwargs):
    t = time.process_time()
    result = _solve(*args, **kwargs)
    solve_cpu[0] += time.process_time() - t
    return result
cli.solve = timed_solve
cpu_import = time.process_time() - cpu0
# numba's start (its import and the first call of cached compiled code, ~0.8 CPU s,
# spent in ~5e5 small Python calls), timed here before the profiler starts, which
# would triple it; counted in the factorisation below.
numba_start = 0.0
if sys.argv[4] == "numba-first":
    t = time.process_time()
    import numpy as np, scipy.sparse as sp
    from fracnet.multifrontal import MultifrontalCholesky
    MultifrontalCholesky(sp.eye(4, format="csr"), np.arange(4)).solve(np.ones(4))
    numba_start = time.process_time() - t
profile = cProfile.Profile(time.process_time)
import io, contextlib
out = io.StringIO()
profile.enable()
# main() with its arguments in sys.argv, as the program runs it: the solve then keeps
# freed memory for reuse (fracnet.memory.reuse_freed_memory) as `python -m fracnet solve`
# does (cli.main(list) leaves malloc alone; the figures before Dec 2026 were taken so).
sys.argv[1:] = ["solve", sys.argv[1], "--json", "--solver", sys.argv[2]]
with contextlib.redirect_stdout(out):
    cli.main()
profile.disable()
stats = pstats.Stats(profile).stats
cum = {}
for (path, line, name), (cc, nc, tt, ct, callers) in stats.items():
    key = f"{path.rsplit('/', 1)[-1]}:{name}"
    cum[key] = cum.get(key, 0.0) + ct
print(json.dumps(dict(cpu_import=cpu_import, cpu_main=time.process_time() - cpu0 - cpu_import,
                      wall=time.perf_counter() - wall0, cum=cum, levels=levels, cycles=cycle_cpu[0],
                      solve_cpu=solve_cpu[0] + numba_start, numba_start=numba_start,
                      result=json.loads(out.getvalue()))))
"""


def profile_once(path, solver, cholmod=True, numba_first=False):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", CHILD, path, solver, "cholmod" if cholmod else "no-cholmod",
                          "numba-first" if numba_first else "-"], capture_output=True, text=True, env=env)
    if out.returncode:
        raise RuntimeError(out.stderr)
    data = json.loads(out.stdout.strip().splitlines()[-1])
    data["process_wall"] = time.perf_counter() - t
    return data


#: outer phase -> the phases inside it (printed indented), subtracted from it so that
#: the phases add up; "factorise" holds CHOLMOD's (or qdldl's) analysis and
#: factorisation, the geometric ordering taken out.
NESTED = {"direct": ["  eliminate", "  factorise", "  back-solve"], "  factorise": ["  order (geom.)"]}


def phase_seconds(cum):
    """CPU seconds per phase from cProfile's cumulative times."""
    seconds = {}
    for phase, functions in PHASES.items():
        seconds[phase] = sum(cum.get(f, 0.0) for f in functions)
    for outer, inner in NESTED.items():
        seconds[outer] -= sum(seconds[p] for p in inner)
    # load_network validates the network once; boundary_sets validates it again.
    seconds["output"] = cum.get("commandline.py:run_command", 0.0) - cum.get("cli.py:compute", 0.0)
    return seconds


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("files", nargs="+")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--no-cholmod", action="store_true", help="hide scikit-sparse (a plain install)")
    parser.add_argument("--numba-first", action="store_true",
                        help="time numba's start (import, first call) outside the profiler, which "
                             "triples it, and count it in the factorisation: for the networks that "
                             "the multifrontal backend factorises")
    args = parser.parse_args()
    for path in args.files:
        runs = [profile_once(path, args.solver, not args.no_cholmod, args.numba_first) for _ in range(args.repeat)]
        load = os.getloadavg()[0]
        result = runs[0]["result"]
        print(f"\n{os.path.basename(path)}: {result['n_nodes']} nodes, {result['n_edges']} edges, "
              f"{result['solver']} {result['iterations']} it{'' if not args.no_cholmod else ', without CHOLMOD'}, balance {result['balance']:.1e}; "
              f"load {load:.1f}; CPU seconds per phase, {args.repeat} fresh processes")
        table = [phase_seconds(r["cum"]) for r in runs]
        for r, t in zip(runs, table):
            t["  factorise"] += r["numba_start"]  # timed outside the profiler, before the solve
            t["    of it numba start"] = r["numba_start"]
            t["start+imports"] = r["cpu_import"]
            main_cpu = r["cpu_main"]
            t["other"] = main_cpu - sum(v for k, v in t.items() if k not in ("start+imports", "    of it numba start"))
            t["TOTAL cpu"] = r["cpu_import"] + main_cpu
            t["solve() wall"] = r["result"]["seconds"]["total"]
            t["process wall"] = r["process_wall"]
            t["peak memory GB"] = r["result"]["peak_memory_mb"] / 1024.0
        for r, t in zip(runs, table):
            # The solver's core, and everything else that fracnet.solve() does around it.
            core = t["amg setup"] + t["cg"] + t["  factorise"] + t["  back-solve"]
            t["solve() cpu"] = r["solve_cpu"]
            t["  CORE (solver)"] = core
            t["    of it V-cycles"] = r["cycles"]
            t["  REST"] = r["solve_cpu"] - core
        for phase in table[0]:
            values = [t[phase] for t in table]
            if max(values) < 0.0005:
                continue
            per_node = min(values) / result["n_nodes"] * 1e6
            unit = "" if "memory" in phase else f"   {per_node:6.2f} us/node"
            print(f"  {phase:16s} " + " ".join(f"{v:7.3f}" for v in values) + unit)
        for level, (n, nnz, cpu) in enumerate(runs[0]["levels"][0] if runs[0]["levels"] else []):
            print(f"    amg level {level}: {n:9d} unknowns {nnz:10d} nonzeros {nnz / n:5.1f}/row, "
                  f"setup {cpu:.3f} s")


if __name__ == "__main__":
    main()
