"""Steady solver against hand-solvable networks and the cubic law."""

import numpy as np
import pytest

from fracnet import Fluid, Network, cubic_law_conductance, solve
from fracnet import gallery
from fracnet.solve import BALANCE_TOLERANCE


def test_cubic_law_exact():
    a, L, dp, mu, w = 3e-4, 0.7, 2e5, 1.1e-5, 0.5
    net = gallery.single_fracture(length=L, aperture=a, segments=7, width=w)
    r = solve(net, {"left": dp, "right": 0.0}, fluid=Fluid(viscosity=mu))
    assert r.boundary_inflow["left"] == pytest.approx(w * a**3 * dp / (12 * mu * L), rel=1e-12)
    assert r.boundary_inflow["right"] == pytest.approx(-r.boundary_inflow["left"], rel=1e-12)
    np.testing.assert_allclose(r.pressure, dp * (1 - net.nodes[:, 0] / L), atol=1e-9 * dp)


def test_star_junction_by_hand():
    # Centre node 0 joined to three boundary nodes: p0 = sum(C_i p_i) / sum(C_i).
    nodes = [[0, 0], [1, 0], [0, 2], [-0.5, 0]]
    apertures = np.array([1e-4, 2e-4, 1.5e-4])
    net = Network(nodes=nodes, edges=[[0, 1], [0, 2], [0, 3]], aperture=apertures)
    lengths = np.array([1.0, 2.0, 0.5])
    c = apertures**3 / (12e-3 * lengths)
    p = np.array([3e5, 1e5, 0.0])
    r = solve(net, [([1], p[0]), ([2], p[1]), ([3], p[2])])
    p0 = (c * p).sum() / c.sum()
    assert r.pressure[0] == pytest.approx(p0, rel=1e-12)
    np.testing.assert_allclose(r.flux, c * (p0 - p), rtol=1e-10)


def test_injection_rate_into_a_well():
    # A well at the centre of a line, both ends at 0: half the rate goes each way.
    net = gallery.single_fracture(length=2.0, aperture=1e-4, segments=2)
    r = solve(net, {"left": 0.0, "right": 0.0}, rate=[([1], 1e-6)])
    c = (1e-4) ** 3 / (12e-3 * 1.0)
    assert r.pressure[1] == pytest.approx(1e-6 / (2 * c), rel=1e-12)
    assert r.boundary_inflow["left"] == pytest.approx(-0.5e-6, rel=1e-12)


def test_isolated_nodes_are_reported_not_solved():
    # A fracture from left to right plus a detached pair of nodes.
    net = Network(
        nodes=[[0, 0], [1, 0], [0.3, 0.5], [0.6, 0.5]],
        edges=[[0, 1], [2, 3]],
        aperture=1e-4,
        node_sets={"left": [0], "right": [1]},
    )
    r = solve(net, {"left": 1.0, "right": 0.0})
    assert r.n_isolated == 2 and r.n_isolated_edges == 1
    assert r.isolated.tolist() == [False, False, True, True]
    assert np.isnan(r.pressure[2:]).all() and np.isfinite(r.pressure[:2]).all()
    assert r.flux[1] == 0.0


def test_rate_on_isolated_node_is_an_error():
    net = Network(nodes=[[0, 0], [1, 0], [3, 0], [4, 0]], edges=[[0, 1], [2, 3]], aperture=1e-4)
    with pytest.raises(ValueError, match="no path to any pressure boundary"):
        solve(net, [([0], 1.0)], rate=[([2], 1e-6)])


def test_no_path_between_boundaries():
    net = Network(
        nodes=[[0, 0], [0.4, 0], [0.6, 0], [1, 0]], edges=[[0, 1], [2, 3]], aperture=1e-4,
        node_sets={"left": [0], "right": [3]},
    )
    with pytest.raises(ValueError, match="no path between pressure boundaries"):
        solve(net, {"left": 1.0, "right": 0.0})


def test_flow_through_an_edge_joining_the_boundaries_directly():
    """Edge 0-3 joins the left and right nodes directly; the free nodes 1 and 2 hang
    from the left node only (a dead end with no path to the right).  Flow occurs
    (no NoFlowError), all of it through edge 0-3: Q = C dp."""
    net = Network(
        nodes=[[0, 0], [0.4, 0.1], [0.6, 0.1], [1, 0]], edges=[[0, 1], [1, 2], [2, 0], [0, 3]],
        aperture=1e-4, node_sets={"left": [0], "right": [3]},
    )
    r = solve(net, {"left": 1.0, "right": 0.0})
    c = cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    assert r.flux[3] == pytest.approx(c[3] * 1.0, rel=1e-12)
    assert np.allclose(r.flux[:3], 0.0, atol=1e-12 * r.flux[3])
    assert r.boundary_inflow["left"] == pytest.approx(c[3], rel=1e-12)


def test_bad_boundary_input():
    net = gallery.single_fracture()
    with pytest.raises(ValueError, match="node set 'inlet'"):
        solve(net, {"inlet": 1.0, "right": 0.0})
    with pytest.raises(ValueError, match="two different pressures"):
        solve(net, [([0], 1.0), ([0], 2.0)])
    with pytest.raises(ValueError, match="solver"):
        solve(net, {"left": 1.0, "right": 0.0}, solver="cholesky")
    with pytest.raises(ValueError, match="finite"):
        solve(net, {"left": np.nan, "right": 0.0})


@pytest.mark.parametrize("solver", ["direct", "amg"])
def test_solvers_agree_and_balance(solver):
    net = gallery.lattice(40, 30, aperture=1e-4)
    rng = np.random.default_rng(3)
    net = net.with_aperture(rng.lognormal(np.log(1e-4), 0.8, net.n_edges))
    ref = solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
    r = solve(net, {"left": 1e5, "right": 0.0}, solver=solver)
    assert r.solver == solver
    assert r.balance <= BALANCE_TOLERANCE and r.local_balance <= BALANCE_TOLERANCE
    np.testing.assert_allclose(r.pressure, ref.pressure, rtol=1e-7, atol=1e-7 * 1e5)
    assert r.boundary_inflow["left"] == pytest.approx(ref.boundary_inflow["left"], rel=1e-8)


def test_lattice_flow_is_exact():
    # Uniform lattice between left and right: each of ny rows carries C dP / (nx - 1).
    nx, ny = 25, 17
    net = gallery.lattice(nx, ny, spacing=0.01, aperture=1e-4)
    r = solve(net, {"left": 1e5, "right": 0.0}, solver="amg")
    c = (1e-4) ** 3 / (12e-3 * 0.01)
    assert r.boundary_inflow["left"] == pytest.approx(ny * c * 1e5 / (nx - 1), rel=1e-8)
    assert "FlowResult" in str(r)


def test_chain_fraction_counts_nodes_with_two_neighbours():
    from fracnet.solve import chain_fraction

    path = gallery.series_fractures([1.0] * 5, [1e-4] * 5)  # 6 nodes in a row
    everything = np.ones(path.n_nodes, dtype=bool)
    interior = np.arange(1, path.n_nodes - 1)
    assert chain_fraction(path, everything, interior) == 1.0
    grid = gallery.lattice(6, 6)
    inner = np.flatnonzero((grid.nodes[:, 0] > 0) & (grid.nodes[:, 0] < grid.nodes[:, 0].max()))
    # Away from the left and right sides a lattice node has 4 neighbours (3 on the
    # top and bottom rows): no chains.
    assert chain_fraction(grid, np.ones(grid.n_nodes, dtype=bool), inner) == 0.0


def test_auto_takes_direct_on_a_sparse_dfn_and_amg_on_voronoi(monkeypatch):
    """The choice of solver="auto" above the size threshold (lowered here so that
    small networks stand for large ones): a sparse DFN is chain-rich, Voronoi is not."""
    import sys

    import fracnet as fn

    solve_module = sys.modules["fracnet.solve"]
    monkeypatch.setattr(solve_module, "AUTO_DIRECT_MAX", 50)
    rng = np.random.default_rng(2)
    n = 1500
    length = np.sqrt(4.0 * np.pi / (2.0 * n))  # each trace crosses ~4 others
    centre, angle = rng.random((n, 2)), rng.random(n) * np.pi
    half = 0.5 * length * np.column_stack([np.cos(angle), np.sin(angle)])
    a, b = np.clip(centre - half, 0, 1), np.clip(centre + half, 0, 1)
    dfn = fn.segments_to_network(a, b, 1e-4, domain=(0, 1, 0, 1))
    # 3000 blocks: few enough boundary nodes of degree 2 (chain fraction 0.017).
    voronoi = fn.voronoi_joints(1.0, 1.0, blocks=3000, seed=1)
    chosen = {}
    for name, net in (("dfn", dfn), ("voronoi", voronoi)):
        result = solve(net, {"left": 1.0, "right": 0.0})
        assert result.n_unknowns > 50
        assert result.balance <= BALANCE_TOLERANCE
        chosen[name] = result.solver
    assert chosen == {"dfn": "direct", "voronoi": "amg"}


def test_auto_takes_direct_below_the_size_threshold_and_amg_above_on_voronoi(monkeypatch):
    """Below ``AUTO_DIRECT_MAX`` "auto" factorises whatever the network; above it a
    Voronoi network (no chains) goes to AMG.  Both meet the mass balance."""
    import sys

    import fracnet as fn

    solve_module = sys.modules["fracnet.solve"]
    voronoi = fn.voronoi_joints(1.0, 1.0, blocks=3000, seed=1)  # chain fraction 0.017
    chosen = []
    for threshold in (10_000, 50):
        monkeypatch.setattr(solve_module, "AUTO_DIRECT_MAX", threshold)
        result = solve(voronoi, {"left": 1.0, "right": 0.0})
        assert 50 < result.n_unknowns < 10_000
        assert result.balance <= BALANCE_TOLERANCE
        chosen.append(result.solver)
    assert chosen == ["direct", "amg"]


def test_auto_with_cholmod_factorises_crossing_networks_not_voronoi(monkeypatch):
    """Where CHOLMOD is the direct backend, "auto" factorises networks whose nodes
    have 3.5 or more neighbours on average (a lattice: 4, like a DFN's crossings) up
    to ``AUTO_CHOLMOD_DIRECT_MAX``; a Voronoi network (3 neighbours) stays with AMG,
    and without CHOLMOD both do (thresholds lowered so that small networks stand for
    large ones; the choice alone is tested, so scikit-sparse need not be installed)."""
    import sys

    import fracnet as fn
    import fracnet.direct as direct

    solve_module = sys.modules["fracnet.solve"]
    monkeypatch.setattr(solve_module, "AUTO_DIRECT_MAX", 50)
    networks = {"lattice": gallery.lattice(30, 30), "voronoi": fn.voronoi_joints(1.0, 1.0, blocks=3000, seed=1)}
    chosen = {}
    for backend in ("cholmod", "qdldl"):
        monkeypatch.setattr(direct, "default_backend", lambda n=None, backend=backend: backend)
        for name, net in networks.items():
            fixed = np.zeros(net.n_nodes, dtype=bool)
            fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
            _, in_system = solve_module._system_nodes(net, fixed)
            free = np.flatnonzero(in_system & ~fixed)
            assert 50 < len(free) < solve_module.AUTO_CHOLMOD_DIRECT_MAX
            chosen[backend, name] = solve_module._auto_choice(net, in_system, free)
    assert chosen == {("cholmod", "lattice"): "direct", ("cholmod", "voronoi"): "amg",
                      ("qdldl", "lattice"): "amg", ("qdldl", "voronoi"): "amg"}


def test_auto_without_cholmod_factorises_regular_crossing_networks(monkeypatch):
    """Without CHOLMOD, "auto" factorises a regular graph of 3.5 or more neighbours per
    node (a lattice; the multifrontal backend, or SuperLU without numba, in the
    geometric ordering) from ``MULTIFRONTAL_MIN_UNKNOWNS`` (``SUPERLU_GEOMETRIC_MIN_UNKNOWNS``)
    unknowns on; an irregular DFN of as many
    neighbours (qdldl with AMD) and a Voronoi network (3 neighbours) stay with AMG.
    Thresholds lowered so that small networks stand for large ones; the lattice's
    direct solve meets the balance and agrees with AMG's."""
    import sys

    import fracnet as fn
    import fracnet.direct as direct

    solve_module = sys.modules["fracnet.solve"]
    monkeypatch.setattr(solve_module, "AUTO_DIRECT_MAX", 50)
    monkeypatch.setattr(direct, "SUPERLU_GEOMETRIC_MIN_UNKNOWNS", 50)
    monkeypatch.setattr(direct, "MULTIFRONTAL_MIN_UNKNOWNS", 50)
    monkeypatch.setattr(direct, "default_backend", lambda n=None: "qdldl")
    # Traces of 0.2 crossing ~15 others each: 3.7 neighbours per node on average
    # (crossings have 4), few chains (0.025), but with its tips and T-junctions only
    # 77 % of the nodes have the most common degree: irregular.
    dfn = fn.random_dfn([fn.FractureSet(intensity=120, length=0.2)], (0, 1, 0, 1), seed=4)
    networks = {"lattice": gallery.lattice(30, 30), "voronoi": fn.voronoi_joints(1.0, 1.0, blocks=3000, seed=1),
                "dfn": dfn}
    chosen = {}
    for name, net in networks.items():
        fixed = np.zeros(net.n_nodes, dtype=bool)
        fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
        _, in_system, degree = solve_module._system_nodes(net, fixed, with_degree=True)
        free = np.flatnonzero(in_system & ~fixed)
        assert 50 < len(free) < solve_module.AUTO_CHOLMOD_DIRECT_MAX
        if name == "dfn":
            assert np.mean(degree[free]) >= solve_module.AUTO_CHOLMOD_MIN_DEGREE
            assert solve_module.chain_fraction(net, in_system, free) < solve_module.AUTO_CHAIN_FRACTION
        chosen[name] = solve_module._auto_choice(net, in_system, free)
    assert chosen == {"lattice": "direct", "voronoi": "amg", "dfn": "amg"}
    lattice = networks["lattice"]
    lattice = lattice.with_aperture(1e-4 * np.exp(np.random.default_rng(0).standard_normal(lattice.n_edges)))
    auto = solve(lattice, {"left": 1.0, "right": 0.0})
    amg = solve(lattice, {"left": 1.0, "right": 0.0}, solver="amg")
    assert auto.solver == "direct" and auto.converged
    assert np.allclose(auto.pressure, amg.pressure, rtol=0, atol=1e-6)


def test_cubic_law_conductance_is_the_cube_law_to_rounding():
    """``C = w a^3 / (12 mu L)`` (computed as ``a * a * a``, not ``a**3``, for speed)
    agrees with the formula evaluated in extended precision to 8 u (u = 2^-53, the unit
    roundoff; the double-precision evaluation rounds six times), for apertures over
    eight decades and array widths and lengths."""
    rng = np.random.default_rng(5)
    a = 10.0 ** rng.uniform(-8, 0, 1000)
    length = rng.uniform(1e-3, 1.0, 1000)
    width = rng.uniform(0.5, 2.0, 1000)
    c = cubic_law_conductance(a, length, 1.3e-3, width)
    x = np.longdouble
    exact = width.astype(x) * a.astype(x) ** 3 / (x(12) * x(1.3e-3) * length.astype(x))
    np.testing.assert_array_less(np.abs((c - exact) / exact).astype(float), 8 * 2.0**-53)
