"""Gauss-Seidel sweeps on the AMG levels, rows sorted against diagonal first.

Run:  python benchmarks/amg_layout.py FILE.npz [--repeats 4] [--sweeps 10]

Assembles the system that ``fracnet.solve`` hands to AMG (``--solver amg``), builds
its hierarchy (:func:`fracnet.amg.laplacian_sa_solver`), and times pyamg's forward
Gauss-Seidel kernel on every level's float32 operator, as the V-cycle runs it, in two
layouts of the same matrix: column indices sorted in each row (the canonical CSR the
setup produces), and the diagonal entry first in each row
(:func:`fracnet.amg.diagonal_first`, what :func:`fracnet.amg.v_cycle` uses).  Printed:
milliseconds of CPU per sweep (``time.process_time``, one thread), the range over
``--repeats`` interleaved repeats of ``--sweeps`` sweeps each, the cost of the layout
change itself, and the CPU seconds of building the V-cycle's operators
(:func:`fracnet.amg.v_cycle`) against float32 copies alone.  The kernel tests every
entry for ``j == i``; sorted, the diagonal falls at a varying place in the row and that
branch is mispredicted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from pyamg import amg_core  # noqa: E402

import fracnet  # noqa: E402,F401  (loads fracnet.solve)
from fracnet.amg import _single, diagonal_first, laplacian_sa_solver, v_cycle  # noqa: E402
from fracnet.io import load_network  # noqa: E402

solve_module = sys.modules["fracnet.solve"]


def amg_system(path):
    """The scaled matrix that ``fracnet.solve(..., solver="amg")`` gives the AMG setup."""
    captured = {}
    setup = solve_module.laplacian_sa_solver

    def capture(A, **settings):
        captured["A"] = A.copy()
        return setup(A, **settings)

    solve_module.laplacian_sa_solver = capture
    try:
        net = load_network(path).boundary_sets(tol=1e-9)
        solve_module.solve(net, {"left": 1e5, "right": 0.0}, solver="amg")
    finally:
        solve_module.laplacian_sa_solver = setup
    return captured["A"]


def ms_per_sweep(M, sweeps):
    b = np.ones(M.shape[0], dtype=M.dtype)
    x = np.zeros_like(b)
    t = time.process_time()
    for _ in range(sweeps):
        amg_core.gauss_seidel(M.indptr, M.indices, M.data, x, b, 0, len(x), 1)
    return (time.process_time() - t) / sweeps * 1e3


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("file")
    parser.add_argument("--repeats", type=int, default=4)
    parser.add_argument("--sweeps", type=int, default=10)
    args = parser.parse_args()
    ml = laplacian_sa_solver(amg_system(args.file), **solve_module.AMG_SETTINGS)
    print(f"{os.path.basename(args.file)}: {len(ml.levels)} levels; CPU ms per forward sweep, "
          f"{args.repeats} interleaved repeats of {args.sweeps}")
    for level, lvl in enumerate(ml.levels[:-1]):
        t = time.process_time()
        first = diagonal_first(lvl.A, np.float32)
        layout_s = time.process_time() - t
        sorted_ = _single(lvl.A)
        times = {"sorted": [], "diagonal first": []}
        for _ in range(args.repeats):
            times["sorted"].append(ms_per_sweep(sorted_, args.sweeps))
            times["diagonal first"].append(ms_per_sweep(first, args.sweeps))
        n, nnz = lvl.A.shape[0], lvl.A.nnz
        print(f"  level {level}: {n:8d} rows {nnz / n:5.1f}/row  "
              + "  ".join(f"{k} {min(v):7.2f}-{max(v):7.2f}" for k, v in times.items())
              + f"  (layout {layout_s * 1e3:.0f} ms once)")
    # What v_cycle builds once per solve: every level but the coarsest, A diagonal
    # first and P, R as float32 copies, against float32 copies of all three that share
    # their index arrays (the layout before diagonal_first).
    costs = {"v_cycle (A diagonal first)": [], "float32 copies only": []}
    for _ in range(args.repeats):
        t = time.process_time()
        v_cycle(ml, 1, single=True)
        costs["v_cycle (A diagonal first)"].append(time.process_time() - t)
        t = time.process_time()
        [(_single(lvl.A), _single(lvl.P), _single(lvl.R)) for lvl in ml.levels[:-1]]
        costs["float32 copies only"].append(time.process_time() - t)
    print("  operators of the V-cycle, CPU s: "
          + "  ".join(f"{k} {min(v):.3f}-{max(v):.3f}" for k, v in costs.items()))
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
