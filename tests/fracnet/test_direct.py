"""The direct factorisation backends (fracnet/direct.py)."""

import sys

import numpy as np
import pytest
import scipy.sparse as sp

import fracnet as fn
from fracnet.direct import available_backends, default_backend, factorize

#: The backends installed here (CHOLMOD is optional; SuperLU always is).
INSTALLED = available_backends()
from fracnet.solve import BALANCE_TOLERANCE, solve


def chain_matrix(conductance):
    """Reduced matrix of resistors in series between two pressure nodes: free nodes
    1..n between fixed nodes 0 and n+1, edge k joining nodes k and k+1."""
    c = np.asarray(conductance, dtype=float)
    main = c[:-1] + c[1:]
    return sp.diags([main, -c[1:-1], -c[1:-1]], [0, 1, -1], format="csr")


@pytest.mark.parametrize("backend", INSTALLED)
def test_resistors_in_series(backend):
    """p_0 = 1, p_{n+1} = 0: the flow q = 1 / sum(1/c) is the same through every
    resistor, so p_k = 1 - q sum_{j<k} 1/c_j.  Conductances over 4 decades, as in a
    DFN with lognormal apertures (cubic law); a backward-stable solve errs by about
    machine epsilon times that contrast, 2e-12."""
    rng = np.random.default_rng(0)
    c = 10.0 ** rng.uniform(-2, 2, 41)
    A = chain_matrix(c)
    b = np.zeros(A.shape[0])
    b[0] = c[0] * 1.0  # the conductance to the node at p = 1 moves to the right side
    q = 1.0 / np.sum(1.0 / c)
    expected = 1.0 - q * np.cumsum(1.0 / c)[:-1]
    x = factorize(A, backend).solve(b)
    assert np.allclose(x, expected, rtol=0, atol=1e-11)


def test_backends_agree_on_a_dfn_system():
    """Every installed factorisation solves the same reduced DFN system to round-off."""
    sets = [fn.FractureSet(intensity=80, length=0.1)]
    net = fn.random_dfn(sets, (0, 1, 0, 1), seed=3)
    x = {}
    A, b, _ = reduced_system(net)
    assert A.shape[0] > 100
    for backend in INSTALLED:
        x[backend] = factorize(A, backend).solve(b)
        assert factorize(A, backend).backend == backend
        assert np.linalg.norm(A @ x[backend] - b) <= 1e-10 * np.linalg.norm(b)
    for backend in INSTALLED:
        assert np.allclose(x[backend], x["superlu"], rtol=0, atol=1e-9)


def test_solve_with_either_backend_gives_the_same_flow(monkeypatch):
    """fracnet.solve gives the same flow with every installed backend (it falls back
    on qdldl where CHOLMOD is missing, on SuperLU where qdldl is too)."""
    import fracnet.direct as direct

    net = fn.voronoi_joints(1.0, 1.0, blocks=200, seed=4)
    flows = {}
    for backend in INSTALLED:
        monkeypatch.setattr(direct, "default_backend", lambda n=None, backend=backend: backend)
        r = solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
        flows[backend] = r.boundary_inflow["left"]
    for backend in INSTALLED:
        assert flows[backend] == pytest.approx(flows["superlu"], rel=1e-10)


def test_default_backend_is_the_first_installed(monkeypatch):
    monkeypatch.setitem(sys.modules, "sksparse.cholmod", None)  # makes the import fail
    assert default_backend() == "qdldl"
    monkeypatch.setitem(sys.modules, "qdldl", None)
    assert default_backend() == "superlu"
    with pytest.raises(ValueError, match="not installed"):
        factorize(chain_matrix(np.ones(5)), "cholmod")


def test_small_systems_default_to_qdldl_even_with_cholmod(monkeypatch):
    import fracnet.direct as direct

    monkeypatch.setattr(direct, "available_backends", lambda: ("cholmod", "qdldl", "superlu"))
    assert default_backend(direct.CHOLMOD_MIN_UNKNOWNS - 1) == "qdldl"
    assert default_backend(direct.CHOLMOD_MIN_UNKNOWNS) == "cholmod"
    assert default_backend() == "cholmod"


def test_cholmod_falls_back_on_a_lost_pivot(monkeypatch):
    """Where CHOLMOD reports a non-positive pivot, qdldl factorises instead: the answer
    is still the series-resistor one.  (A stand-in for scikit-sparse that always
    reports one, so the fallback is tested whether or not scikit-sparse is installed.)"""
    import types

    class CholmodNotPositiveDefiniteError(Exception):
        pass

    def cholesky(*args, **kwargs):
        raise CholmodNotPositiveDefiniteError("not positive definite")

    fake = types.ModuleType("sksparse.cholmod")
    fake.cholesky, fake.CholmodNotPositiveDefiniteError = cholesky, CholmodNotPositiveDefiniteError
    monkeypatch.setitem(sys.modules, "sksparse", types.ModuleType("sksparse"))
    monkeypatch.setitem(sys.modules, "sksparse.cholmod", fake)
    c = np.array([1.0, 3.0, 0.5, 2.0])
    A = chain_matrix(c)
    b = np.zeros(A.shape[0])
    b[0] = c[0]
    q = 1.0 / np.sum(1.0 / c)
    factor = factorize(A, "cholmod")
    assert factor.backend in ("qdldl", "superlu")  # says which factorised
    x = factor.solve(b)
    assert np.allclose(x, 1.0 - q * np.cumsum(1.0 / c)[:-1], rtol=0, atol=1e-14)


def test_bad_input():
    A = chain_matrix(np.ones(5))
    with pytest.raises(ValueError, match="backend"):
        factorize(A, "pardiso")
    with pytest.raises(ValueError, match="square"):
        factorize(sp.csr_matrix(np.ones((2, 3))))


def test_empty_system():
    """Every unknown eliminated before the factorisation: a 0 x 0 system."""
    assert factorize(sp.csr_matrix((0, 0))).solve(np.zeros(0)).shape == (0,)


# ---------------------------------------------------------------- the multifrontal backend

from fracnet import gallery  # noqa: E402
from fracnet.multifrontal import MultifrontalCholesky, NotPositiveDefiniteError  # noqa: E402
from fracnet.ordering import nested_dissection  # noqa: E402


def reduced_system(net):
    """``(A, b, xy)``: the reduced flow system of ``net`` (left at 1, right at 0) as
    ``fracnet.solve`` assembles it, and its unknowns' coordinates."""
    solve_module = sys.modules["fracnet.solve"]
    fixed, value, source = solve_module._boundary_arrays(net, {"left": 1.0, "right": 0.0}, None)
    _, active = solve_module._system_nodes(net, fixed)
    c = fn.laws.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, active)
    A, b, free = solve_module._without_isolated(net, fixed, value, source, A, b, free)
    return A, b, net.nodes[free]


def upper_edges(A):
    """The edges ``(i, j)``, ``i < j``, of the graph of ``A``."""
    return np.column_stack(sp.triu(A, 1).nonzero())


def laplacian(n, edges, weights):
    """The graph Laplacian (CSR) of ``n`` nodes joined by ``edges`` of conductances
    ``weights``, no fixed node: singular, its null space the constant pressures."""
    W = sp.coo_matrix((weights, (edges[:, 0], edges[:, 1])), shape=(n, n))
    W = (W + W.T).tocsr()
    return (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()


def unit_lattice_laplacian(n):
    """The Laplacian of an ``n x n`` lattice, unit conductances, and the nodes'
    coordinates."""
    net = gallery.lattice(n, n)
    return laplacian(net.n_nodes, net.edges, np.ones(net.n_edges)), net.nodes


def split_diagonal(L, fraction):
    """``L`` in CSR with each diagonal entry ``d`` stored twice, ``(1 - fraction) d``
    then ``fraction d`` (duplicates, as an assembly that adds per edge leaves them)."""
    n = L.shape[0]
    C = L.tocoo()
    off = C.row != C.col
    d = L.diagonal()
    rows = np.r_[C.row[off], np.arange(n), np.arange(n)]
    cols = np.r_[C.col[off], np.arange(n), np.arange(n)]
    values = np.r_[C.data[off], d * (1 - fraction), d * fraction]
    order = np.argsort(rows, kind="stable")
    indptr = np.r_[0, np.cumsum(np.bincount(rows, minlength=n))]
    return sp.csr_matrix((values[order], cols[order], indptr), shape=(n, n))


def lognormal_lattice(n, spread, seed):
    """``n x n`` lattice with apertures ``1e-4 exp(spread N(0, 1))`` m (issue 8's case)."""
    net = gallery.lattice(n, n)
    rng = np.random.default_rng(seed)
    return net.with_aperture(1e-4 * np.exp(spread * rng.standard_normal(net.n_edges)))


def superlu_cholesky_factor(B):
    """The Cholesky factor of the symmetric positive definite ``B`` from SuperLU's LU in
    ``B``'s own order without pivoting: ``B = L_u U`` with ``U = D L_u^T``, so
    ``L = L_u D^1/2``."""
    import scipy.sparse.linalg as spla

    lu = spla.splu(sp.csc_matrix(B), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                   options=dict(SymmetricMode=True))
    assert np.array_equal(lu.perm_r, np.arange(B.shape[0]))  # no pivoting happened
    return (lu.L @ sp.diags(np.sqrt(lu.U.diagonal()))).tocsc()


def check_multifrontal(A, b, xy, factor_tolerance):
    """The multifrontal factor ``L`` of ``B = P A P^T``: ``L L^T = B`` to 1e-14
    relative (Frobenius norm; 45 eps, measured 1e-16), the same ``L`` as SuperLU's in
    the same order to ``factor_tolerance``, and the solve's backward error
    |A x - b| / (|A| |x| + |b|) at round-off (1e-14, measured 4e-18).  The pressures
    are checked through the backward error, not against SuperLU's: on conductances
    over 10 decades two backward-stable solves differ by the condition number times
    eps (SuperLU's own COLAMD and MMD orderings by 1e-6 on the s = 2 lattice), and the
    factors themselves by up to 5e-11 there."""
    factor = MultifrontalCholesky(A, nested_dissection(xy, upper_edges(A)))
    B = A.tocsr()[factor.perm][:, factor.perm]
    L = factor.factor()
    assert sp.linalg.norm(L @ L.T - B) <= 1e-14 * sp.linalg.norm(B)
    L_superlu = superlu_cholesky_factor(B)
    assert sp.linalg.norm(L - L_superlu) <= factor_tolerance * sp.linalg.norm(L_superlu)
    x = factor.solve(b)
    backward = np.linalg.norm(A @ x - b) / (sp.linalg.norm(A) * np.linalg.norm(x) + np.linalg.norm(b))
    assert backward <= 1e-14
    return factor


def test_multifrontal_matches_superlu_on_a_lognormal_lattice():
    """60 x 60 lattice, apertures lognormal with s = 2 (cubic-law conductances over
    ~20 decades).  Fronts of every size occur (the largest, about 100 wide, goes
    through LAPACK; the leaves through the compiled loops), so both paths are checked.
    The factor agrees with SuperLU's to 5.1e-11 here (1e-9 asserted: rounding in
    different BLAS kernels, chosen per CPU, moves it), 1.7e-15 on the DFN below."""
    A, b, xy = reduced_system(lognormal_lattice(60, 2.0, 1))
    factor = check_multifrontal(A, b, xy, factor_tolerance=1e-9)
    assert factor.largest_front >= 60  # the LAPACK path ran


def test_multifrontal_matches_superlu_on_a_small_dfn():
    sets = [fn.FractureSet(intensity=80, length=0.1)]
    net = fn.random_dfn(sets, (0, 1, 0, 1), seed=3)
    A, b, xy = reduced_system(net)
    assert A.shape[0] > 100
    check_multifrontal(A, b, xy, factor_tolerance=1e-10)


def test_multifrontal_solve_reaches_the_balance(monkeypatch):
    """fracnet.solve with the multifrontal backend on the s = 2 lattice: the mass
    balance reached, the same boundary flow as SuperLU's."""
    import fracnet.direct as direct

    net = lognormal_lattice(60, 2.0, 1)
    solve_module = sys.modules["fracnet.solve"]
    factors = []

    def spy(*args, **kwargs):
        factors.append(factorize(*args, **kwargs))
        return factors[-1]

    monkeypatch.setattr(solve_module, "factorize", spy)
    flows = {}
    for backend in ("multifrontal", "superlu"):
        monkeypatch.setattr(direct, "geometric_backend", lambda *args, backend=backend: backend)
        r = solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
        assert r.converged and r.balance <= BALANCE_TOLERANCE
        # The backend asked for is the one that ran (read after the solve: a fallback
        # at the first solve would show here), so a silent fallback cannot pass.
        assert factors[-1].backend == backend
        flows[backend] = r.boundary_inflow["left"]
    assert flows["multifrontal"] == pytest.approx(flows["superlu"], rel=1e-10)


def test_multifrontal_shares_the_callers_arrays_and_leaves_them_as_they_were():
    """The factorisation reads the caller's float64 values in place (no copy, which
    pages in 23 MB afresh on the dense DFN) and writes none of
    the matrix's arrays: after factorising and solving, ``A``'s arrays hold what they
    held; with int64 indices (converted to the kernels' int32) likewise, and the same
    solution to the bit.  A kernel
    that wrote into the shared values (its permuted copy of ``A`` taken in place, say)
    fails it."""
    A, b, xy = reduced_system(lognormal_lattice(30, 1.0, 2))
    assert A.data.dtype == np.float64 and A.has_canonical_format
    before = [a.copy() for a in (A.data, A.indices, A.indptr)]
    perm = nested_dissection(xy, upper_edges(A))
    factor = MultifrontalCholesky(A, perm)
    x = factor.solve(b)
    for array, copy in zip((A.data, A.indices, A.indptr), before):
        np.testing.assert_array_equal(array, copy)
    # Indices int64: the same factorisation, and still not written.
    A64 = A.copy()
    A64.indptr, A64.indices = A64.indptr.astype(np.int64), A64.indices.astype(np.int64)
    before = [a.copy() for a in (A64.indices, A64.indptr)]
    np.testing.assert_array_equal(MultifrontalCholesky(A64, perm).solve(b), x)
    for array, copy in zip((A64.indices, A64.indptr), before):
        np.testing.assert_array_equal(array, copy)


def test_kernel_arrays_are_shared_only_where_writable_and_contiguous():
    """The kernels' cached forms take writable, contiguous arrays: such an array is passed
    as it is (no copy), a read-only or strided one or one of another type is copied, so
    that numba loads its cached form instead of compiling another (4 CPU s)."""
    from fracnet.multifrontal import _kernel_array

    a = np.arange(10.0)
    assert _kernel_array(a, np.float64) is a
    frozen = a.copy()
    frozen.flags.writeable = False
    for given in (frozen, a[::2], np.arange(10, dtype=np.int32)):
        out = _kernel_array(given, np.float64)
        assert out.flags.writeable and out.flags.c_contiguous and out.dtype == np.float64
        assert not np.shares_memory(out, given)
        np.testing.assert_array_equal(out, given)


def test_kernel_indices_are_scipys_int32_arrays_themselves():
    """The compiled kernels take a CSR matrix's index arrays as int32 where the matrix
    has fewer than 2**31 rows and entries: scipy's int32 arrays are passed as they are
    (no copy: the dense DFN's 2.4e6 indices were converted to int64 twice per solve),
    int64 ones converted to int32 with the same values, read-only or strided ones
    copied (writable and contiguous, as the cached forms are compiled for); int64 kept
    from 2**31 rows or entries on, where int32 would overflow.  And a solve from an
    int64 matrix gives the int32 one's permutation and factor to the bit (both reach
    the kernels as int32: this checks that the conversion loses nothing on the way)."""
    from fracnet.numba_start import kernel_indices
    from fracnet.ordering import matrix_nested_dissection

    A, b, xy = reduced_system(lognormal_lattice(30, 1.0, 2))
    assert A.indices.dtype == A.indptr.dtype == np.int32
    indptr, indices = kernel_indices(A.shape[0], A.indptr, A.indices)
    assert indptr is A.indptr and indices is A.indices
    wide = [a.astype(np.int64) for a in (A.indptr, A.indices)]
    frozen = A.indices.copy()
    frozen.flags.writeable = False
    for given in (wide, [A.indptr, frozen], [A.indptr[::1], np.repeat(A.indices, 2)[::2]]):
        out = kernel_indices(A.shape[0], *given)
        for o, g in zip(out, given):
            assert o.dtype == np.int32 and o.flags.writeable and o.flags.c_contiguous
            np.testing.assert_array_equal(o, g)
        assert not np.shares_memory(out[1], given[1])
    # The bound: the last entry's position and the row count decide (no real matrix
    # this large is built: the arrays only carry the numbers).
    assert all(a.dtype == np.int32 for a in kernel_indices(4, np.array([0, 1, 2, 3, 2**31 - 1]), np.arange(4)))
    assert all(a.dtype == np.int64 for a in kernel_indices(4, np.array([0, 1, 2, 3, 2**31]), np.arange(4)))
    assert all(a.dtype == np.int64 for a in kernel_indices(2**31, np.array([0, 1, 2, 3, 4]), np.arange(4)))
    A64 = A.copy()
    A64.indptr, A64.indices = wide
    perm = matrix_nested_dissection(xy, A)
    np.testing.assert_array_equal(matrix_nested_dissection(xy, A64), perm)
    L32, L64 = MultifrontalCholesky(A, perm), MultifrontalCholesky(A64, perm)
    np.testing.assert_array_equal(L32._Lx, L64._Lx)
    np.testing.assert_array_equal(L32.solve(b), L64.solve(b))


def test_multifrontal_rejects_singular_and_indefinite_matrices():
    """A graph Laplacian with no fixed node is singular (constant pressures are in
    its null space); one with a negative conductance, indefinite.  Both are refused by
    name, not factorised into nonsense."""
    L, xy = unit_lattice_laplacian(12)
    perm = nested_dissection(xy, upper_edges(L))
    with pytest.raises(NotPositiveDefiniteError, match="singular or not positive definite"):
        MultifrontalCholesky(L, perm)
    indefinite = (L + sp.eye(L.shape[0]) * 1e-3 - 10.0 * sp.eye(L.shape[0], format="csr")).tocsr()
    with pytest.raises(NotPositiveDefiniteError, match="unknown"):
        MultifrontalCholesky(indefinite, perm)
    with pytest.raises(ValueError, match="permutation"):
        MultifrontalCholesky(L, perm[:-1])
    with pytest.raises(ValueError, match="square"):
        MultifrontalCholesky(L[:-1], perm)


def test_multifrontal_pivot_floor_ignores_duplicate_diagonal_entries():
    """The singular lattice Laplacian with its diagonal split in two duplicates (the
    same matrix: the halves sum to it exactly here) is refused as the plain one is.
    Before the duplicates were summed, the floor was taken from the last duplicate,
    1e-6 of the diagonal, and the singular matrix went through."""
    L, xy = unit_lattice_laplacian(12)
    split = split_diagonal(L, 1e-6)
    assert not split.has_canonical_format and sp.linalg.norm(split - L) == 0.0
    data_before = split.data.copy()
    with pytest.raises(NotPositiveDefiniteError, match="singular or not positive definite"):
        MultifrontalCholesky(split, nested_dissection(xy, upper_edges(L)))
    assert np.array_equal(split.data, data_before)  # the caller's matrix is left alone


def lognormal_singular_laplacian(n, seed):
    """The Laplacian of a random connected graph of ``n`` nodes (a random tree plus
    ``2 n`` random edges), lognormal weights ``exp(N(0, 1))``, no fixed node."""
    rng = np.random.default_rng(seed)
    tree = np.column_stack([np.arange(1, n), [rng.integers(0, i) for i in range(1, n)]])
    extra = np.array([rng.choice(n, 2, replace=False) for _ in range(2 * n)])
    e = np.vstack([tree, extra])
    return laplacian(n, e, np.exp(rng.standard_normal(len(e))))


def test_multifrontal_backend_refuses_singular_lognormal_laplacians():
    """Singular Laplacians with lognormal weights, 40 seeds: the relative pivot test
    lets some through (rounding leaves their last pivot a little above 1e-14 of its
    diagonal: 13 of these 40 in the reverse Cuthill-McKee order, asserted at least
    one, so that the residual check is what is tested), and their solve would be
    |x| ~ 1e15.  factorize's factor refuses every one at the first solve (its relative
    residual O(1), against RESIDUAL_TOLERANCE = 1e-6), pivot test passed or not (where
    a pivot was lost, qdldl factorises: it refuses the matrix itself, or its solve is
    as wrong and refused as well); so does one with
    its diagonal split in duplicates (their sums differ from the plain diagonal by
    rounding, so the pivot test alone may pass it)."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    b = np.random.default_rng(0).standard_normal(200)
    through_pivot_test = 0
    for seed in range(40):
        L = lognormal_singular_laplacian(200, seed)
        try:
            MultifrontalCholesky(L, reverse_cuthill_mckee(L, symmetric_mode=True))
            through_pivot_test += 1
        except NotPositiveDefiniteError:
            pass
        for A in (L, split_diagonal(L, 1e-7)) if seed == 0 else (L,):
            try:
                factor = factorize(A, "multifrontal")
            except RuntimeError as error:  # qdldl, where a pivot was lost, refuses it itself
                assert "not quasi-definite" in str(error)
                continue
            with pytest.raises(NotPositiveDefiniteError, match="singular"):
                factor.solve(b)
    assert through_pivot_test >= 1


def test_multifrontal_backend_falls_back_where_its_first_solve_misses(monkeypatch):
    """A multifrontal factor whose first solve misses the residual (its solve
    perturbed by 1e-3 here, as a pivot kept from rounding would spoil it) is replaced
    by qdldl's (or SuperLU's), which solves the system, and ``.backend`` says so."""
    import fracnet.multifrontal as multifrontal

    A, b, xy = reduced_system(gallery.lattice(12, 12))
    good = MultifrontalCholesky.solve
    monkeypatch.setattr(multifrontal.MultifrontalCholesky, "solve", lambda self, b: 1.001 * good(self, b))
    factor = factorize(A, "multifrontal", coordinates=xy)
    assert factor.backend == "multifrontal"
    x = factor.solve(b)
    assert factor.backend in ("qdldl", "superlu")
    assert np.linalg.norm(A @ x - b) <= 1e-12 * np.linalg.norm(b)


def test_multifrontal_factor_of_the_empty_matrix():
    factor = MultifrontalCholesky(sp.csr_matrix((0, 0)), np.arange(0))
    assert factor.factor().shape == (0, 0) and factor.solve(np.zeros(0)).shape == (0,)


def test_multifrontal_backend_falls_back_on_a_lost_pivot():
    """factorize(..., "multifrontal") on an indefinite matrix: qdldl (or SuperLU)
    factorises instead and says so (as CHOLMOD's path does)."""
    A = sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]]))
    factor = factorize(A, "multifrontal", coordinates=np.array([[0.0, 0.0], [1.0, 0.0]]))
    assert factor.backend in ("qdldl", "superlu")
    assert np.allclose(A @ factor.solve(np.array([1.0, 0.0])), [1.0, 0.0])


def test_auto_uses_multifrontal_on_a_large_regular_graph_and_works_without_numba(monkeypatch):
    """On a regular graph with coordinates, from MULTIFRONTAL_MIN_UNKNOWNS on, the
    default is the multifrontal backend; with numba hidden, SuperLU as before."""
    import fracnet.direct as direct

    A, b, xy = reduced_system(gallery.lattice(30, 30))
    monkeypatch.setattr(direct, "MULTIFRONTAL_MIN_UNKNOWNS", 100)
    monkeypatch.setattr(direct, "SUPERLU_GEOMETRIC_MIN_UNKNOWNS", 100)
    monkeypatch.setitem(sys.modules, "sksparse.cholmod", None)
    factor = factorize(A, coordinates=xy)
    assert (factor.backend, factor.ordering) == ("multifrontal", "geometric")
    x = factor.solve(b)
    monkeypatch.setitem(sys.modules, "numba", None)
    factor = factorize(A, coordinates=xy)
    assert (factor.backend, factor.ordering) == ("superlu", "geometric")
    assert np.allclose(factor.solve(b), x, rtol=0, atol=1e-12)


def test_auto_falls_back_to_superlu_where_numba_cannot_cache():
    """numba installed but without a cache locator (here by the environment variable
    NUMBA_CACHE_LOCATOR_CLASSES naming none that applies to an installed file):
    importing fracnet.multifrontal raises RuntimeError.  "auto" then takes SuperLU in
    the geometric ordering, as without numba, instead of failing (in a fresh process:
    the module must not be imported already)."""
    import os
    import subprocess
    from pathlib import Path

    script = """
import sys
import numpy as np, scipy.sparse as sp
try:
    import fracnet.multifrontal
    raise SystemExit("fracnet.multifrontal imported: the condition is not reproduced")
except RuntimeError:
    pass
import fracnet.direct as direct
sys.modules["sksparse.cholmod"] = None
n = 30
T = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
A = (sp.kron(sp.eye(n), T) + sp.kron(T, sp.eye(n)) + 1e-3 * sp.eye(n * n)).tocsr()
xy = np.array([(i, j) for i in range(n) for j in range(n)], float)
direct.MULTIFRONTAL_MIN_UNKNOWNS = direct.SUPERLU_GEOMETRIC_MIN_UNKNOWNS = 100
factor = direct.factorize(A, coordinates=xy)
b = np.ones(n * n)
assert np.linalg.norm(A @ factor.solve(b) - b) < 1e-10 * np.linalg.norm(b)
print(factor.backend, factor.ordering)
"""
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, NUMBA_CACHE_LOCATOR_CLASSES="IPythonCacheLocator,ZipCacheLocator",
               PYTHONPATH=os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]))
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                         cwd=root, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["superlu", "geometric"]


def test_multifrontal_factorises_on_one_blas_thread_and_puts_the_threads_back(monkeypatch):
    """The factorisation's many small BLAS calls run on one thread (OpenBLAS's spinning
    threads made the dense DFN's solve 2.5x slower on 2 cores), whatever the caller had,
    and the caller's thread count is back afterwards."""
    import threadpoolctl

    import fracnet.multifrontal as mf

    def blas_threads():
        return [lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"]

    seen = []
    compiled = mf._cholesky

    def watched(*args):
        seen.append(blas_threads())
        return compiled(*args)

    monkeypatch.setattr(mf, "_cholesky", watched)
    A, _, _ = reduced_system(lognormal_lattice(20, 1.0, 0))
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        before = blas_threads()
        MultifrontalCholesky(A, np.arange(A.shape[0]))
        after = blas_threads()
    assert seen and all(n == 1 for n in seen[0]), seen
    assert after == before and max(before) == 2


def test_multifrontal_factor_is_the_same_bits_whatever_the_callers_blas_threads():
    """With the factorisation on one BLAS thread (``one_blas_thread``) the factor does
    not depend on how many threads the caller's BLAS has: entry for entry the same
    with 1 and with 2.  (Without the limit, OpenBLAS's threaded ``dsyrk``/``dtrsm`` sum
    in another order: 48 of this 60 x 60 lattice's 121,610 stored entries differed in
    their last bits with 2 threads, 8,839 of 398,212 on a 100 x 100 one; so this test
    fails where ``one_blas_thread`` is made a no-op.)"""
    import threadpoolctl

    A, _, xy = reduced_system(lognormal_lattice(60, 1.0, 0))
    perm = nested_dissection(xy, upper_edges(A))
    factors = {}
    for threads in (1, 2):
        with threadpoolctl.threadpool_limits(limits=threads, user_api="blas"):
            assert max(lib["num_threads"] for lib in threadpoolctl.threadpool_info()
                       if lib["user_api"] == "blas") == threads
            factors[threads] = MultifrontalCholesky(A, perm)
    import fracnet.multifrontal as mf

    assert factors[1].largest_front ** 2 > mf.BLAS_MIN_WORK  # some fronts go to BLAS
    np.testing.assert_array_equal(factors[2].perm, factors[1].perm)
    assert factors[2]._Lx.shape == factors[1]._Lx.shape
    differing = np.count_nonzero(factors[2]._Lx != factors[1]._Lx)
    assert differing == 0, f"{differing} of {factors[1]._Lx.size} entries differ with 2 BLAS threads"


def test_qdldl_in_morton_order_solves_the_same_system(monkeypatch):
    """Given the unknowns' coordinates, the qdldl backend renumbers the system in their
    Morton order before AMD (``fracnet.direct._QDLDL``) and maps the solution back: on
    a DFN system the solution is that of the system as numbered and of SuperLU to
    round-off (the system's own conditioning: both are direct solves of it), the
    renumbering is a permutation that puts neighbours in the plane closer in the
    numbering than the DFN's own numbering (trace by trace) does, and below
    ``QDLDL_SPATIAL_MIN_UNKNOWNS`` it is skipped."""
    import fracnet.direct as direct

    net = fn.random_dfn([fn.FractureSet(intensity=150, length=0.1)], (0, 1, 0, 1), seed=4)
    A, b, xy = reduced_system(net)
    assert A.shape[0] > 2000
    monkeypatch.setattr(direct, "QDLDL_SPATIAL_MIN_UNKNOWNS", 1000)
    spatial = factorize(A, "qdldl", coordinates=xy)
    perm = spatial._perm
    assert perm is not None and np.array_equal(np.sort(perm), np.arange(A.shape[0]))
    x = spatial.solve(b)
    x_numbered = factorize(A, "qdldl").solve(b)
    x_superlu = factorize(A, "superlu").solve(b)
    assert np.linalg.norm(A @ x - b) <= 1e-10 * np.linalg.norm(b)
    assert np.abs(x - x_numbered).max() <= 1e-10 * np.abs(x).max()
    assert np.abs(x - x_superlu).max() <= 1e-10 * np.abs(x).max()
    # Locality: the median distance in the numbering between the two ends of an edge.
    edges = upper_edges(A)
    position = np.empty_like(perm)
    position[perm] = np.arange(len(perm))
    before = np.median(np.abs(edges[:, 0] - edges[:, 1]))
    after = np.median(np.abs(position[edges[:, 0]] - position[edges[:, 1]]))
    assert after < 0.5 * before
    monkeypatch.setattr(direct, "QDLDL_SPATIAL_MIN_UNKNOWNS", A.shape[0] + 1)
    assert factorize(A, "qdldl", coordinates=xy)._perm is None


def test_lower_triangle_of_unsorted_rows_without_duplicates():
    """A symmetric permutation of a canonical matrix (rows unsorted, no duplicates)
    gives, with ``no_duplicates``, the dense lower triangle of the permuted matrix,
    each row sorted, no entry twice."""
    from fracnet.direct import _lower_triangle, _symmetric_permutation

    M = sp.random(200, 200, density=0.03, random_state=3, format="csr")
    M = (M + M.T + sp.eye(200)).tocsr()
    M.sum_duplicates()
    perm = np.random.default_rng(1).permutation(200)
    P = _symmetric_permutation(M, perm)
    P = sp.csr_matrix((P.data, P.indices, P.indptr), shape=P.shape)
    assert not P.has_sorted_indices
    got = _lower_triangle(P, no_duplicates=True)
    expected = sp.csr_matrix(np.tril(M.toarray()[perm][:, perm]))
    assert got.has_canonical_format and got.nnz == expected.nnz
    np.testing.assert_array_equal(got.indptr, expected.indptr)
    np.testing.assert_array_equal(got.indices, expected.indices)
    np.testing.assert_array_equal(got.data, expected.data)


def _postordered(A, perm):
    """``A`` permuted by ``perm`` refined by the post-order of its elimination tree, as
    ``fracnet.multifrontal._cholesky`` does first: ``(n, indptr, indices, data, parent)``."""
    import fracnet.multifrontal as mf

    from fracnet.numba_start import kernel_indices

    n = A.shape[0]
    indptr, indices = kernel_indices(n, A.indptr, A.indices)  # as _cholesky takes them (int32 here)
    parent = mf._permuted_etree(n, indptr, indices, perm)
    post = mf._postorder(parent)
    perm, parent = perm[post], mf._relabelled_tree(parent, post)
    bptr, bind, bdata = mf._permute(n, indptr, indices, A.data.astype(float), perm)
    return n, bptr, bind, bdata, parent


@pytest.mark.parametrize("seed", range(6))
def test_multifrontal_column_counts_are_those_of_the_factor(seed):
    """The column counts of ``L`` (Gilbert-Ng-Peyton) against the entries of the
    Cholesky factor itself (dense, of a matrix with random weights, so that no entry
    cancels to zero) and against the row-subtree walk they replaced, on random sparse
    matrices with several components (a forest), in a random order."""
    import fracnet.multifrontal as mf

    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 120))
    M = sp.random(n, n, density=float(rng.uniform(0.01, 0.08)), random_state=seed)
    M.data = rng.uniform(0.1, 1.0, M.nnz)
    A = (M + M.T + sp.eye(n) * (2.0 * n)).tocsr()
    n, bptr, bind, bdata, parent = _postordered(A, rng.permutation(n).astype(np.int64))
    count = mf._column_counts(n, bptr, bind, parent)
    B = sp.csr_matrix((bdata, bind, bptr), shape=(n, n)).toarray()
    L = np.linalg.cholesky(B)
    np.testing.assert_array_equal(count, (np.abs(np.tril(L, -1)) > 0).sum(axis=0))
    walk = np.zeros(n, dtype=np.int64)  # each row's subtree, walked up the tree
    mark = np.full(n, -1)
    for i in range(n):
        mark[i] = i
        for j in bind[bptr[i]:bptr[i + 1]]:
            while j < i and mark[j] != i:
                mark[j] = i
                walk[j] += 1
                j = parent[j]
    np.testing.assert_array_equal(count, walk)
