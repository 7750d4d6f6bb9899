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
