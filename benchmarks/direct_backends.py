"""Sparse direct backends on the systems ``fracnet.solve`` factorises, interleaved.

Run:  python benchmarks/direct_backends.py FILE.npz [FILE.npz ...] [--repeat 2]
      [--backends production qdldl superlu cholespy superlu32] [--first-call] [--ordering]

For each network file (those that ``benchmarks/fracnet_speed.py --keep DIR`` keeps)
this takes the system that ``fracnet.solve(..., solver="direct")`` hands to its
factorisation (after the dead ends, the components test and the star-mesh elimination,
i.e. what the direct backend really sees, with the coordinates of its unknowns), scales
it by its mean diagonal, and times on it, one after the other and ``--repeat`` times
round, the CPU seconds (``time.process_time``, one thread) of the factorisation and of
one back-solve of each backend:

* ``production``: what ``fracnet.direct.factorize`` picks here (its backend and
  ordering printed);
* ``qdldl``: LDL^T with AMD (the plain install's default);
* ``superlu``: SuperLU, in the geometric nested-dissection ordering where the graph is
  regular (``fracnet.direct.is_regular``), else with COLAMD;
* ``cholespy`` (where ``pip install cholespy`` put it): CHOLMOD from the ``cholespy``
  wheel, which factorises with its own nested-dissection ordering (METIS) in
  simplicial mode;
* ``superlu32``: SuperLU as above in single precision, refined in double precision
  until the residual is below ``REFINED`` of the right-hand side (the count printed;
  the double-precision solves leave 1e-11 on these systems);
* ``multifrontal``: :class:`fracnet.multifrontal.MultifrontalCholesky` (numba and
  LAPACK) in the geometric nested-dissection ordering, on every graph, regular or not
  (its ordering's seconds included, and printed apart with the factor's size).

``--first-call`` also prints what the multifrontal code costs a user before its first
factorisation, in fresh processes: importing numba and loading the compiled code from
numba's cache, and compiling it with an empty cache (CPU s).

``--ordering`` also times, on each system, the geometric ordering alone, interleaved
``--repeat`` times (CPU s, the edges' listing ``fracnet.direct._upper_edges`` apart):
:func:`fracnet.ordering.nested_dissection` in numpy (what CHOLMOD and SuperLU are given)
and compiled (``compiled=True``, what the multifrontal backend runs; its first call,
which loads the kernel from numba's cache or compiles it, not counted).

The residual ``|A x - b| / |b|`` of each is printed beside it, and the load.  Figures
are for the report; nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402
import scipy.sparse.linalg as spla  # noqa: E402

import fracnet as fn  # noqa: E402
from fracnet import direct  # noqa: E402
from fracnet.io import load_network  # noqa: E402

solve_module = sys.modules["fracnet.solve"]


#: Relative residual to which ``superlu32`` refines.
REFINED = 1e-10


class _Captured(Exception):
    """Raised by the hook once the system is recorded: the solve stops there."""


def factorised_system(path):
    """``(A, coordinates)``: the system ``fracnet.solve`` would factorise for ``path``
    (left side at 1, right side at 0), scaled by its mean diagonal."""
    seen = {}

    def record(A, backend=None, coordinates=None, regular=None):
        seen["A"], seen["xy"] = sp.csr_matrix(A), coordinates
        raise _Captured

    original = solve_module._factorise
    solve_module._factorise = record
    try:
        fn.solve(load_network(path).boundary_sets(tol=1e-9), pressure={"left": 1.0, "right": 0.0},
                 solver="direct")
    except _Captured:
        pass
    finally:
        solve_module._factorise = original
    A = seen["A"]
    return (A / A.diagonal().mean()).tocsr(), seen["xy"]


def _cpu(function):
    t = time.process_time()
    out = function()
    return out, time.process_time() - t


def _superlu32(A, xy, b):
    """SuperLU in single precision (geometric ordering where regular), refined in
    double: ``(solve, refinements)`` where ``solve`` returns x."""
    perm, B = direct._geometric_permutation(A, xy)
    if perm is None:
        perm, B = np.arange(A.shape[0]), sp.csc_matrix(A)
        lu = spla.splu(B.astype(np.float32), permc_spec="COLAMD")
    else:
        B.sort_indices()
        lu = spla.splu(B.astype(np.float32), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                       options=dict(SymmetricMode=True))

    def solve():
        bp = b[perm]
        x = lu.solve(bp.astype(np.float32)).astype(float)
        for refinements in range(20):
            r = bp - B @ x
            if np.linalg.norm(r) <= REFINED * np.linalg.norm(bp):
                break
            x += lu.solve(r.astype(np.float32)).astype(float)
        out = np.empty_like(x)
        out[perm] = x
        return out, refinements

    return solve


def _factor(name, A, xy, b):
    """``(solve() -> (x, note), note)`` of backend ``name`` on ``A``."""
    if name == "production":
        f = direct.factorize(A, coordinates=xy)
        return (lambda: (f.solve(b), "")), f"{f.backend}, {f.ordering}"
    if name == "qdldl":
        f = direct.factorize(A, "qdldl")
        return (lambda: (f.solve(b), "")), "amd"
    if name == "superlu":
        f = direct.factorize(A, "superlu", coordinates=xy)
        return (lambda: (f.solve(b), "")), f.ordering
    if name == "cholespy":
        import cholespy

        C = sp.csc_matrix(A)
        s = cholespy.CholeskySolverD(C.shape[0], C.indptr.astype(np.int32), C.indices.astype(np.int32),
                                     C.data, cholespy.MatrixType.CSC)

        def solve():
            x = np.zeros_like(b)
            s.solve(b, x)
            return x, ""

        return solve, "its own ordering"
    if name == "multifrontal":
        from fracnet.multifrontal import MultifrontalCholesky
        from fracnet.ordering import nested_dissection

        t = time.process_time()
        perm = nested_dissection(xy, direct._upper_edges(A))
        ordering = time.process_time() - t
        f = MultifrontalCholesky(A, perm)
        return (lambda: (f.solve(b), "")), (f"geometric {ordering:.2f} s, L {f.nnz / 1e6:.1f}e6, "
                                            f"{f.supernodes} supernodes, largest front {f.largest_front}")
    if name == "superlu32":
        solve = _superlu32(A, xy, b)
        return (lambda: (lambda x, k: (x, f"{k} refinements"))(*solve())), "single precision"
    raise ValueError(f"unknown backend {name!r}")


FIRST_CALL = r"""
import time
t0 = time.process_time()
import numpy as np, scipy.sparse as sp
t1 = time.process_time()
from fracnet.multifrontal import MultifrontalCholesky
t2 = time.process_time()
A = sp.diags([np.full(50, 2.0), -np.ones(49), -np.ones(49)], [0, 1, -1], format="csr")
f = MultifrontalCholesky(A, np.arange(50))
f.solve(np.ones(50))
t3 = time.process_time()
print(f"import numba and the module {t2 - t1:.2f} s, first factorisation and solve {t3 - t2:.2f} s")
"""


def first_call(cache_dir=None):
    """One fresh process's CPU seconds to import the multifrontal code and run it once
    (``cache_dir``: an empty numba cache, so that it compiles)."""
    import subprocess

    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], capture_output=True, text=True, env=env,
                         check=True)
    return out.stdout.strip()


def time_ordering(A, xy, repeat):
    """Print the CPU seconds of listing the edges and of the numpy and the compiled
    nested dissection of ``A``'s graph, interleaved ``repeat`` times (ranges)."""
    from fracnet.ordering import nested_dissection

    edges = direct._upper_edges(A)
    numpy_perm = nested_dissection(xy, edges)
    assert np.array_equal(nested_dissection(xy, edges, compiled=True), numpy_perm)  # and warms it
    seconds = {"edges listed": [], "numpy": [], "compiled": []}
    for _ in range(repeat):
        seconds["edges listed"].append(_cpu(lambda: direct._upper_edges(A))[1])
        seconds["numpy"].append(_cpu(lambda: nested_dissection(xy, edges))[1])
        seconds["compiled"].append(_cpu(lambda: nested_dissection(xy, edges, compiled=True))[1])
    print("  geometric ordering, CPU s: " + ", ".join(
        f"{name} {min(t):.3f}-{max(t):.3f}" for name, t in seconds.items()) + f" ({repeat} runs)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--backends", nargs="+",
                        default=["production", "qdldl", "superlu", "multifrontal", "cholespy", "superlu32"])
    parser.add_argument("--first-call", action="store_true",
                        help="also time the multifrontal code's import and compilation")
    parser.add_argument("--ordering", action="store_true",
                        help="also time the geometric ordering alone, numpy and compiled")
    args = parser.parse_args(argv)
    if args.first_call:
        import tempfile

        first_call()  # fills the cache where it was empty
        print(f"multifrontal, numba cache warm: {first_call()}")
        with tempfile.TemporaryDirectory() as empty:
            print(f"multifrontal, numba cache empty: {first_call(empty)}")
    try:
        import cholespy  # noqa: F401
    except ImportError:
        args.backends = [b for b in args.backends if b != "cholespy"]
    for path in args.files:
        A, xy = factorised_system(path)
        b = np.random.default_rng(0).standard_normal(A.shape[0])
        print(f"\n{os.path.basename(path)}: {A.shape[0]} unknowns, regular {direct.is_regular(A)}, "
              f"load {os.getloadavg()[0]:.1f}")
        if args.ordering:
            time_ordering(A, xy, args.repeat)
        print(f"  {'backend':<11} {'factor s':>8} {'solve s':>8} {'residual':>9}  notes")
        for _ in range(args.repeat):
            for name in args.backends:
                (solve, note), t_factor = _cpu(lambda: _factor(name, A, xy, b))
                (x, more), t_solve = _cpu(solve)
                residual = np.linalg.norm(A @ x - b) / np.linalg.norm(b)
                print(f"  {name:<11} {t_factor:8.2f} {t_solve:8.2f} {residual:9.1e}  {note} {more}", flush=True)
        print(f"  load at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
