"""What the multifrontal backend's check of its first solve costs (issue 8).

Run:  python benchmarks/multifrontal_residual_check.py [--n 300] [--spread 1] [--repeat 5]

``fracnet.direct.factorize(A, "multifrontal")`` checks the relative residual
``|A x - b| / |b|`` of its first solve against ``RESIDUAL_TOLERANCE`` (one product
``A x``, two norms).  On an ``n x n`` lattice with lognormal conductances
``exp(spread N(0, 1))`` and one side held (a diagonal shift there), this times, in CPU
seconds of one thread (``time.process_time``; set ``NUMBA_NUM_THREADS=1
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1``), a fresh factorisation, its first solve
with the check and a second, unchecked solve, ``--repeat`` times round, and prints the
ranges and the load.  Figures for the report; nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import scipy.sparse as sp

from fracnet.direct import factorize


def lattice_system(n: int, spread: float, seed: int = 0):
    """``(A, b, xy)``: the Laplacian of an ``n x n`` lattice with lognormal conductances,
    its first column of nodes tied to a zero pressure by a unit conductance each (so
    that ``A`` is positive definite), a random right-hand side, and the coordinates."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    index = i * n + j
    edges = np.r_[np.c_[index[:-1].ravel(), index[1:].ravel()], np.c_[index[:, :-1].ravel(), index[:, 1:].ravel()]]
    w = np.exp(spread * rng.standard_normal(len(edges)))
    W = sp.coo_matrix((w, (edges[:, 0], edges[:, 1])), shape=(n * n,) * 2)
    W = (W + W.T).tocsr()
    held = (j.ravel() == 0).astype(float)
    A = (sp.diags(np.asarray(W.sum(axis=1)).ravel() + held) - W).tocsr()
    return A, rng.standard_normal(n * n), np.c_[i.ravel(), j.ravel()].astype(float)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--spread", type=float, default=1.0)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    A, b, xy = lattice_system(args.n, args.spread)
    factorize(A, "multifrontal", coordinates=xy).solve(b)  # numba's first-call cost, not timed
    times = {"factorisation": [], "first solve, checked": [], "second solve": [], "check (A x, norms)": []}
    for _ in range(args.repeat):
        t0 = time.process_time()
        factor = factorize(A, "multifrontal", coordinates=xy)
        t1 = time.process_time()
        x = factor.solve(b)
        t2 = time.process_time()
        factor.solve(b)
        t3 = time.process_time()
        np.linalg.norm(A @ x - b) / np.linalg.norm(b)
        t4 = time.process_time()
        assert factor.backend == "multifrontal"
        for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            times[key].append(dt)
    print(f"lattice {args.n} x {args.n} ({A.shape[0]} unknowns), spread {args.spread}, "
          f"load {os.getloadavg()[0]:.1f}, CPU s over {args.repeat} runs:")
    for key, values in times.items():
        print(f"  {key:22s} {min(values):.4f} - {max(values):.4f}")


if __name__ == "__main__":
    main()
