"""Smoothed-aggregation AMG for graph Laplacians, assembled from pyamg's parts.

``pyamg.smoothed_aggregation_solver`` is general (block systems, several near-null
vectors), and pays for it on a scalar graph Laplacian: its coarse operators come out as
BSR matrices with 1 x 1 blocks, whose Gauss-Seidel and de-duplication run 2-3 times
slower than on CSR, and its Jacobi prolongation smoother estimates a spectral radius by
power iteration.  For a graph Laplacian both are unnecessary:

* Gershgorin bounds the spectrum of ``D^-1 A`` by 2 (the diagonal is the sum of the
  off-diagonal magnitudes, or more at Dirichlet-reduced rows), so the smoother weight
  ``omega / rho`` needs no eigenvalue estimate;
* everything stays CSR.

The hierarchy is the textbook one (Vanek, Mandel, Brezina 1996): strength of
connection, standard aggregation, tentative prolongator from the constant vector,
one Jacobi smoothing step, Galerkin coarse operator ``R A P``.  pyamg's
``MultilevelSolver`` runs the cycles and its CG.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["laplacian_sa_solver"]


def laplacian_sa_solver(
    A: sp.csr_matrix,
    theta: float = 0.05,
    omega: float = 4.0 / 3.0,
    max_coarse: int = 3000,
    max_levels: int = 12,
):
    """A pyamg ``MultilevelSolver`` for a symmetric M-matrix ``A`` (a graph Laplacian).

    Parameters
    ----------
    A : csr_matrix
        Symmetric positive definite, non-positive off-diagonals.
    theta : float
        Symmetric strength threshold: ``|a_ij| >= theta sqrt(a_ii a_jj)`` is strong.
    omega : float
        Jacobi prolongation-smoother weight, divided by the Gershgorin bound 2.
    max_coarse : int
        Stop coarsening at this many unknowns; the coarsest level is factorised (LU).
    """
    from pyamg.aggregation import fit_candidates, standard_aggregation
    from pyamg.multilevel import MultilevelSolver
    from pyamg.relaxation.smoothing import change_smoothers
    from pyamg.strength import symmetric_strength_of_connection

    A = sp.csr_matrix(A)
    A.sort_indices()
    levels = []
    B = np.ones((A.shape[0], 1))
    while True:
        level = MultilevelSolver.Level()
        level.A, level.B = A, B
        levels.append(level)
        n = A.shape[0]
        if n <= max_coarse or len(levels) >= max_levels:
            break
        strength = symmetric_strength_of_connection(A, theta)
        aggregates = standard_aggregation(strength)[0]
        if aggregates.shape[1] == 0 or aggregates.shape[1] > 0.9 * n:
            break  # coarsening stalled
        tentative, B = fit_candidates(sp.csr_matrix(aggregates), B)
        tentative = sp.csr_matrix(tentative)
        d_inv = 1.0 / A.diagonal()
        # P = (I - omega/rho D^-1 A) T, rho <= 2 by Gershgorin.
        P = tentative - sp.diags(0.5 * omega * d_inv) @ (A @ tentative)
        P = sp.csr_matrix(P)
        R = sp.csr_matrix(P.T)
        level.P, level.R = P, R
        A = sp.csr_matrix(R @ (A @ P))
        A.sort_indices()
    ml = MultilevelSolver(levels, coarse_solver="splu")
    change_smoothers(
        ml,
        ("gauss_seidel", {"sweep": "forward"}),
        ("gauss_seidel", {"sweep": "backward"}),
    )
    return ml
