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
