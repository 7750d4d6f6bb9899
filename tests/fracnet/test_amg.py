"""The all-CSR smoothed-aggregation hierarchy."""

import pytest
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
    """The hierarchy, with its prolongator formed from A's arrays, is the one that
    pyamg's own parts (symmetric strength, standard aggregation, fit_candidates,
    Jacobi-smoothed P by sparse products) build: same P and coarse operators to
    rounding."""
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



def test_single_precision_cycle_preconditions_as_well_as_double():
    """The V-cycle smoothed in float32 (coarsest LU in float64) is only a
    preconditioner: CG, in float64, reaches the same solution (to its tolerance) in
    about as many iterations, and the preconditioner returns float64."""
    from fracnet.amg import balance_cg, v_cycle

    A, b = reduced_system(voronoi_joints(1.0, 1.0, blocks=4000, seed=2))
    A = sp.csr_matrix(A)
    ml = laplacian_sa_solver(A, max_coarse=100)
    assert len(ml.levels) >= 3
    to_boundary = np.asarray(A.sum(axis=1)).ravel()
    to_boundary[np.abs(to_boundary) < 1e-12 * A.diagonal()] = 0.0
    x_ref = spla.spsolve(sp.csc_matrix(A), b)
    runs = {}
    for single in (False, True):
        cycle = v_cycle(ml, 2, single=single)
        assert cycle(b).dtype == np.float64
        runs[single] = balance_cg(A, b, cycle, to_boundary, rtol=1e-10, balance_tol=1e-10)
    for x, _ in runs.values():
        np.testing.assert_allclose(x, x_ref, rtol=0, atol=1e-8 * np.abs(x_ref).max())
    assert abs(runs[True][1] - runs[False][1]) <= 1


def test_product_without_counting_pass_equals_scipys():
    """``fracnet.amg._matmul`` (scipy's product kernel on an upper-bound allocation,
    without its counting pass) gives scipy's ``A @ B`` entry for entry and in the same
    order, bit for bit: on random sparse matrices with empty rows and columns,
    rectangular, with cancelling entries, and on the Galerkin products ``A P`` and
    ``R (A P)`` of every level of a hierarchy, which give its coarse operators."""
    from fracnet.amg import _matmul

    rng = np.random.default_rng(4)
    for m, k, n, density in [(300, 200, 150, 0.03), (50, 400, 7, 0.1), (1, 30, 30, 0.5), (40, 40, 40, 0.0)]:
        A = sp.random(m, k, density=density, random_state=rng, format="csr")
        B = sp.random(k, n, density=density, random_state=rng, format="csr")
        B.data = np.round(B.data * 4) - 2.0  # integers of both signs: exact cancellations
        ref, new = A @ B, _matmul(A, B)
        assert new.shape == ref.shape and new.format == "csr"
        # Arrays of their own, shrunk to the entries (not views of the upper-bound
        # allocation, which scipy would copy out at the next sum_duplicates).
        for array in (new.indices, new.data):
            assert array.base is None or array.base.size == array.size == new.indptr[-1]
        np.testing.assert_array_equal(new.indptr, ref.indptr)
        np.testing.assert_array_equal(new.indices, ref.indices)
        np.testing.assert_array_equal(new.data, ref.data)
    A, _ = reduced_system(voronoi_joints(1.0, 1.0, blocks=3000, seed=1))
    ml = laplacian_sa_solver(sp.csr_matrix(A), max_coarse=100)
    assert len(ml.levels) >= 3
    for level, coarse in zip(ml.levels[:-1], ml.levels[1:]):
        # As the setup forms them: R (A P), the right operand _matmul's own output.
        AP = _matmul(level.A, level.P)
        assert AP.nnz < np.diff(level.P.indptr)[level.A.indices].sum()  # the bound is not tight
        for new, ref in ((AP, level.A @ level.P), (_matmul(level.R, AP), level.R @ AP)):
            np.testing.assert_array_equal(new.indptr, ref.indptr)
            np.testing.assert_array_equal(new.indices, ref.indices)
            np.testing.assert_array_equal(new.data, ref.data)
        RAP = _matmul(level.R, AP)
        RAP.sum_duplicates()  # the coarse operator is this product, in canonical form
        for name in ("indptr", "indices", "data"):
            np.testing.assert_array_equal(getattr(RAP, name), getattr(coarse.A, name))


def test_diagonal_first_is_the_same_matrix_with_the_diagonal_leading_each_row():
    """``diagonal_first`` only moves entries within rows: the same matrix (entry for
    entry), each row's first entry its diagonal; cast to float32 where asked; and a
    matrix with a row lacking its diagonal comes back in its own order."""
    from fracnet.amg import diagonal_first

    A, _ = reduced_system(voronoi_joints(1.0, 1.0, blocks=2000, seed=5))
    A = sp.csr_matrix(A)
    A.sum_duplicates()
    n = A.shape[0]
    # Not trivially diagonal-first already: the diagonal sits elsewhere in most rows.
    assert np.mean(A.indices[A.indptr[:-1]] != np.arange(n)) > 0.5
    for dtype in (np.float64, np.float32):
        D = diagonal_first(A, dtype)
        assert D.dtype == dtype
        np.testing.assert_array_equal(D.indices[D.indptr[:-1]], np.arange(n))
        np.testing.assert_array_equal(D.data[D.indptr[:-1]], A.diagonal().astype(dtype))
        assert abs(D.astype(np.float64) - A.astype(dtype).astype(np.float64)).max() == 0.0
    # A row without a diagonal entry: returned as it is, values cast.
    M = sp.csr_matrix(np.array([[2.0, -1.0, 0.0], [-1.0, 0.0, -1.0], [0.0, -1.0, 2.0]]))
    M.eliminate_zeros()
    D = diagonal_first(M)
    np.testing.assert_array_equal(D.indices, M.indices)
    np.testing.assert_array_equal(D.data, M.data)


def test_lean_cycle_is_pyamgs_v_cycle():
    """``v_cycle`` (the levels' operators laid out diagonal first, no residual checks)
    in double precision with one sweep is the V-cycle of pyamg's own solver with the
    same smoothers (forward Gauss-Seidel down, backward up, LU at the bottom): the
    same preconditioned vector to rounding, on every level count."""
    from fracnet.amg import v_cycle

    A, b = reduced_system(voronoi_joints(1.0, 1.0, blocks=4000, seed=6))
    A = sp.csr_matrix(A)
    ml = laplacian_sa_solver(A, max_coarse=100)
    assert len(ml.levels) >= 3
    ours = v_cycle(ml, 1, single=False)(b)
    theirs = ml.aspreconditioner(cycle="V")(b)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12 * np.abs(theirs).max())


def test_diagonal_first_returns_a_non_canonical_matrix_in_its_own_order():
    """``diagonal_first`` needs canonical CSR (sorted rows, no duplicates): a matrix
    with an unsorted row, or with a duplicate entry, comes back entry for entry as
    given (values cast), never half rearranged; the input is not changed."""
    from fracnet.amg import diagonal_first

    # Row 1 unsorted (2, 1, 0), its diagonal in the middle; every row has a diagonal.
    unsorted = sp.csr_matrix((np.array([2.0, -1.0, -1.0, 3.0, -1.0, -1.0, 2.0]),
                              np.array([0, 1, 2, 1, 0, 1, 2]), np.array([0, 2, 5, 7])), shape=(3, 3))
    # Row 0 holds its diagonal twice (2 + 1): sorted, but with a duplicate.
    duplicated = sp.csr_matrix((np.array([2.0, 1.0, -1.0, -1.0, 2.0]),
                                np.array([0, 0, 1, 0, 1]), np.array([0, 3, 5])), shape=(2, 2))
    for M in (unsorted, duplicated):
        assert not M.has_canonical_format
        before = [getattr(M, name).copy() for name in ("indptr", "indices", "data")]
        D = diagonal_first(M, np.float32)
        assert D.dtype == np.float32
        np.testing.assert_array_equal(D.indptr, before[0])
        np.testing.assert_array_equal(D.indices, before[1])
        np.testing.assert_array_equal(D.data, before[2].astype(np.float32))
        for name, array in zip(("indptr", "indices", "data"), before):
            np.testing.assert_array_equal(getattr(M, name), array)


@pytest.mark.parametrize("weight", [2.0 / 3.0, 0.0])
def test_prolongator_from_shifted_diagonal_equals_t_minus_a_t(weight):
    """``smoothed_prolongator`` given the diagonal's positions forms ``P`` in one pass
    from ``A``'s entries: the same matrix as ``T - w D^-1 A T`` (its path without them)
    to rounding, with the same pattern, also for ``w = 0`` (plain aggregation, ``P =
    T``, which a ``1 / w`` in the pass would turn into NaN); ``diagonal_positions``
    finds each row's diagonal entry, and none for a matrix that is not canonical or
    lacks a diagonal entry."""
    from pyamg.aggregation import standard_aggregation
    from pyamg.strength import symmetric_strength_of_connection
    from fracnet.amg import diagonal_positions, smoothed_prolongator

    A, _ = reduced_system(voronoi_joints(1.0, 1.0, blocks=3000, seed=7))
    A = sp.csr_matrix(A)
    A.sum_duplicates()
    n = A.shape[0]
    diagonal = diagonal_positions(A)
    np.testing.assert_array_equal(A.indices[diagonal], np.arange(n))
    np.testing.assert_array_equal(A.data[diagonal], A.diagonal())
    AggOp = standard_aggregation(symmetric_strength_of_connection(A, 0.05))[0].tocsr()
    # Each node's aggregate, -1 for a node in none (an empty row of AggOp).
    aggregate = np.full(n, -1, dtype=np.int32)
    has = np.diff(AggOp.indptr) > 0
    aggregate[has] = AggOp.indices
    B = np.random.default_rng(1).uniform(0.5, 2.0, n)  # not only the constant
    shifted, norm = smoothed_prolongator(A, aggregate, AggOp.shape[1], B, weight, diagonal)
    plain, norm_plain = smoothed_prolongator(A, aggregate, AggOp.shape[1], B, weight)
    np.testing.assert_array_equal(norm, norm_plain)
    assert np.isfinite(shifted.data).all()
    if weight > 0:  # (w = 0: the plain path keeps A's pattern as explicit zeros)
        assert shifted.nnz == plain.nnz
    assert abs(shifted - plain).max() <= 1e-14 * abs(plain).max()
    # Not canonical (a duplicate entry), or a row without its diagonal: no positions.
    duplicated = sp.csr_matrix((np.array([1.0, 1.0, 2.0]), np.array([0, 0, 1]), np.array([0, 2, 3])), shape=(2, 2))
    no_diagonal = sp.csr_matrix(np.array([[0.0, -1.0], [-1.0, 2.0]]))
    assert diagonal_positions(duplicated) is None and diagonal_positions(no_diagonal) is None
