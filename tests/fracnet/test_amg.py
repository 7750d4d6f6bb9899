"""The all-CSR smoothed-aggregation hierarchy."""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fracnet import gallery, voronoi_joints
from fracnet.amg import laplacian_sa_solver
from fracnet.laws import cubic_law_conductance
from fracnet.solve import assemble, _boundary_arrays


def reduced_system(net):
    fixed, value, source = _boundary_arrays(net, {"left": 1.0, "right": 0.0}, None)
    c = cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    A, b, _ = assemble(net, fixed, value, source, c, np.ones(net.n_nodes, dtype=bool))
    s = A.diagonal().mean()
    return A / s, b / s


def test_hierarchy_is_csr_and_galerkin():
    A, b = reduced_system(voronoi_joints(1.0, 1.0, blocks=4000, seed=0))
    ml = laplacian_sa_solver(A, max_coarse=200)
    assert len(ml.levels) >= 3
    for fine, coarse in zip(ml.levels[:-1], ml.levels[1:]):
        assert fine.A.format == "csr" and fine.P.format == "csr"
        # Galerkin: A_c = R A P, and constants stay in the range of P (rows of P sum to
        # the tentative prolongator's, so a constant is interpolated exactly in the interior).
        diff = coarse.A - fine.R @ fine.A @ fine.P
        assert abs(diff).max() <= 1e-12 * abs(coarse.A).max()
        assert (coarse.A - coarse.A.T).nnz == 0 or abs(coarse.A - coarse.A.T).max() < 1e-12 * abs(coarse.A).max()


def test_solves_like_a_direct_solver():
    A, b = reduced_system(gallery.lattice(50, 40))
    x_ref = spla.spsolve(sp.csc_matrix(A), b)
    residuals = []
    x = laplacian_sa_solver(A, max_coarse=100).solve(b, tol=1e-12, accel="cg", residuals=residuals)
    np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-9)
    # A uniform lattice is the easy case: converging to 1e-12 takes few iterations.
    assert len(residuals) - 1 < 30


def test_hierarchy_equals_pyamgs_parts():
    """The numba strength / prolongator kernels build the hierarchy that pyamg's own
    parts (symmetric strength, standard aggregation, fit_candidates, Jacobi-smoothed
    P) build: same aggregates, P and coarse operators to rounding."""
    from pyamg.aggregation import fit_candidates, standard_aggregation
    from pyamg.strength import symmetric_strength_of_connection

    A, _ = reduced_system(voronoi_joints(1.0, 1.0, blocks=4000, seed=3))
    ml = laplacian_sa_solver(A, theta=0.05, max_coarse=100)
    assert len(ml.levels) >= 3
    B = np.ones((A.shape[0], 1))
    for fine, coarse in zip(ml.levels[:-1], ml.levels[1:]):
        # From our own fine matrix, so that rounding does not carry over levels.
        A_l = fine.A
        aggregates = standard_aggregation(symmetric_strength_of_connection(A_l, 0.05))[0]
        T, B_c = fit_candidates(sp.csr_matrix(aggregates), fine.B)
        T = sp.csr_matrix(T)
        P = T - sp.diags(0.5 * (4.0 / 3.0) / A_l.diagonal()) @ (A_l @ T)
        assert fine.P.shape == P.shape
        assert abs(fine.P - P).max() <= 1e-13 * abs(P).max()
        np.testing.assert_allclose(coarse.B, B_c, rtol=1e-13)
        RAP = P.T @ A_l @ P
        assert abs(coarse.A - RAP).max() <= 1e-12 * abs(RAP).max()
        assert coarse.A.has_sorted_indices


def test_laplacian_csr_adds_parallel_edges_and_sorts_rows():
    """Two edges joining the same nodes are parallel conductances: one entry, their
    sum; every row comes out sorted, the same matrix as scipy's COO assembly."""
    from fracnet.laplacian_kernels import laplacian_csr

    rng = np.random.default_rng(0)
    n, m = 50, 300
    j0 = rng.integers(0, n, m).astype(np.int32)
    j1 = (j0 + rng.integers(1, n, m).astype(np.int32)) % n  # no self-loops
    j1 = j1.astype(np.int32)
    c = rng.random(m) + 0.1
    diag = np.bincount(j0, c, minlength=n) + np.bincount(j1, c, minlength=n)
    indptr, indices, data = laplacian_csr(n, j0, j1, c, diag)
    A = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    ref = sp.coo_matrix(
        (np.concatenate([-c, -c, diag]),
         (np.concatenate([j0, j1, np.arange(n)]), np.concatenate([j1, j0, np.arange(n)]))),
        shape=(n, n),
    ).tocsr()
    assert len(indices) == ref.nnz < 2 * m + n  # duplicates were merged
    assert all(np.all(np.diff(indices[indptr[i]:indptr[i + 1]]) > 0) for i in range(n))
    assert abs(A - ref).max() <= 1e-15 * abs(ref).max()
    np.testing.assert_allclose(np.asarray(A.sum(axis=1)).ravel(), 0.0, atol=1e-12)
