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
    solve_module = sys.modules["fracnet.solve"]
    fixed, value, source = solve_module._boundary_arrays(net, {"left": 1.0, "right": 0.0}, None)
    _, active = solve_module._system_nodes(net, fixed)
    c = fn.laws.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, active)
    A, b, _ = solve_module._without_isolated(net, fixed, value, source, A, b, free)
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
    factor = MultifrontalCholesky(A, nested_dissection(xy, np.column_stack(sp.triu(A, 1).nonzero())))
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
    flows = {}
    for backend in ("multifrontal", "superlu"):
        monkeypatch.setattr(direct, "geometric_backend", lambda *args, backend=backend: backend)
        r = solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
        assert r.converged and r.balance <= BALANCE_TOLERANCE
        flows[backend] = r.boundary_inflow["left"]
    assert flows["multifrontal"] == pytest.approx(flows["superlu"], rel=1e-10)


def test_multifrontal_rejects_singular_and_indefinite_matrices():
    """A graph Laplacian with no fixed node is singular (constant pressures are in
    its null space); one with a negative conductance, indefinite.  Both are refused by
    name, not factorised into nonsense."""
    net = gallery.lattice(12, 12)
    e = net.edges
    L = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(net.n_nodes,) * 2)
    L = (L + L.T).tocsr()
    L = (sp.diags(np.asarray(L.sum(axis=1)).ravel()) - L).tocsr()
    perm = nested_dissection(net.nodes, e)
    with pytest.raises(NotPositiveDefiniteError, match="singular or not positive definite"):
        MultifrontalCholesky(L, perm)
    indefinite = (L + sp.eye(net.n_nodes) * 1e-3 - 10.0 * sp.eye(net.n_nodes, format="csr")).tocsr()
    with pytest.raises(NotPositiveDefiniteError, match="unknown"):
        MultifrontalCholesky(indefinite, perm)
    with pytest.raises(ValueError, match="permutation"):
        MultifrontalCholesky(L, perm[:-1])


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
