"""Generators: Voronoi joints, random DFN sets, segment splitting, persistent fractures."""

import numpy as np
import pytest

from fracnet import (FractureSet, Fluid, add_persistent_fracture, random_dfn, remove_dead_ends,
                     segments_to_network, solve, voronoi_joints)
from fracnet.generators import random_dfn_segments
from fracnet.segments import segment_intersections


def brute_force_crossings(p0, p1):
    count = 0
    for i in range(len(p0)):
        for j in range(i + 1, len(p0)):
            r, s, qp = p1[i] - p0[i], p1[j] - p0[j], p0[j] - p0[i]
            d = r[0] * s[1] - r[1] * s[0]
            if d == 0:
                continue
            t = (qp[0] * s[1] - qp[1] * s[0]) / d
            u = (qp[0] * r[1] - qp[1] * r[0]) / d
            count += (0 <= t <= 1) and (0 <= u <= 1)
    return count


def test_grid_search_finds_every_crossing():
    rng = np.random.default_rng(5)
    centre = rng.random((300, 2))
    # Lengths spread over two decades, so long segments cross many grid cells.
    half = (rng.random(300) ** 3 * 0.6 + 0.005)[:, None] * np.column_stack(
        [np.cos(a := rng.random(300) * np.pi), np.sin(a)])
    p0, p1 = centre - half, centre + half
    i, j, t, u, point = segment_intersections(p0, p1)
    assert len(i) == brute_force_crossings(p0, p1)
    np.testing.assert_allclose(point, p0[j] + u[:, None] * (p1[j] - p0[j]), atol=1e-12)


def test_two_crossing_segments_by_hand():
    net = segments_to_network([[0, 0.5], [0.5, 0]], [[1, 0.5], [0.5, 1]], 1e-4, domain=(0, 1, 0, 1))
    assert net.n_nodes == 5 and net.n_edges == 4
    centre = np.flatnonzero(np.all(np.isclose(net.nodes, 0.5), axis=1))
    assert len(centre) == 1 and net.degree()[centre[0]] == 4
    assert {k: len(v) for k, v in net.node_sets.items()} == dict(left=1, right=1, bottom=1, top=1)


def test_near_duplicate_nodes_merge_and_dead_ends_go():
    # A T-junction whose stem ends 1e-12 m short of the bar, plus a dead-end spur.
    p0 = [[0, 0.5], [0.5, 0.0], [0.7, 0.5]]
    p1 = [[1, 0.5], [0.5, 0.5 - 1e-12], [0.7, 0.8]]
    net = segments_to_network(p0, p1, 1e-4, domain=(0, 1, 0, 1))
    assert net.n_nodes == 6  # bar ends, stem foot, junction, spur foot, spur tip
    backbone = remove_dead_ends(net, keep_sets=("left", "right"))
    assert backbone.n_edges == 3 and backbone.n_nodes == 4
    q = solve(net, {"left": 1.0, "right": 0.0}).boundary_inflow["left"]
    assert solve(backbone, {"left": 1.0, "right": 0.0}).boundary_inflow["left"] == pytest.approx(q, rel=1e-12)


def test_voronoi_is_seeded_and_closed():
    a = voronoi_joints(0.1, 0.1, blocks=200, seed=3)
    b = voronoi_joints(0.1, 0.1, blocks=200, seed=3)
    c = voronoi_joints(0.1, 0.1, blocks=200, seed=4)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    assert a.n_nodes != c.n_nodes or not np.array_equal(a.nodes, c.nodes)
    assert np.all((a.nodes >= 0) & (a.nodes <= 0.1))
    # Euler for a tessellation of N cells in a box: interior vertices have degree 3,
    # side vertices degree 1; joints E = (3 V_in + V_side) / 2 (some rounding merges
    # make degree 4, so count degrees instead).
    deg = a.degree()
    sides = np.unique(np.concatenate(list(a.node_sets.values())))
    assert np.all(deg[sides] == 1)
    assert set(np.unique(np.delete(deg, sides))) <= {3, 4}
    # Faces: E - V + 1 = blocks bounded inside, counting the walls (Euler, V - E + F = 1).
    n_side = len(sides)
    walls_e, walls_v = n_side + 4, 4  # the box sides cut into pieces, and its corners
    faces = (a.n_edges + walls_e) - (a.n_nodes + walls_v) + 1
    assert faces == 200


def test_voronoi_block_size_and_errors():
    net = voronoi_joints(0.1, 0.05, block_size=0.01, seed=0)
    assert net.bounds == (0.0, 0.1, 0.0, 0.05)
    with pytest.raises(ValueError, match="exactly one"):
        voronoi_joints(0.1, 0.1, blocks=10, block_size=0.01)
    with pytest.raises(ValueError, match="width and height"):
        voronoi_joints(-0.1, 0.1, blocks=10)


def test_voronoi_is_isotropic():
    qh, qv = [], []
    for seed in range(4):
        net = voronoi_joints(0.1, 0.1, blocks=1000, seed=seed)
        qh.append(solve(net, {"left": 1.0, "right": 0.0}).boundary_inflow["left"])
        qv.append(solve(net, {"bottom": 1.0, "top": 0.0}).boundary_inflow["bottom"])
    # Realisations scatter by ~2 %; the mean ratio is isotropic to well within 5 %.
    assert np.mean(qh) / np.mean(qv) == pytest.approx(1.0, abs=0.05)


def test_dfn_intensity_orientation_and_lengths():
    fset = FractureSet(intensity=30, length=0.02, length_distribution="powerlaw", length_max=0.5,
                       exponent=2.5, orientation=40, kappa=20, aperture=1e-4, aperture_std=2e-5)
    p0, p1, data = random_dfn_segments([fset], (0, 2, 0, 1), seed=7)
    lengths = np.hypot(*(p1 - p0).T)
    # The clipped trace length per area matches P21 to within the last fracture added.
    assert lengths.sum() / 2.0 == pytest.approx(30, abs=0.5 / 2.0)
    assert lengths.max() <= 0.5 + 1e-12
    angle = np.arctan2(*(p1 - p0)[:, ::-1].T) % np.pi
    mean_axial = 0.5 * np.angle(np.mean(np.exp(2j * angle)))
    assert np.degrees(mean_axial) == pytest.approx(40, abs=2)
    # The lognormal apertures have the requested mean and spread.
    assert data["aperture"].mean() == pytest.approx(1e-4, rel=0.05)
    assert data["aperture"].std() == pytest.approx(2e-5, rel=0.15)


def test_powerlaw_lengths_follow_the_law():
    fset = FractureSet(intensity=1, length=0.01, length_distribution="powerlaw", length_max=1.0, exponent=3.0)
    lengths = fset.sample_lengths(np.random.default_rng(1), 200_000)
    # For n(l) ~ l^-3 on [0.01, 1], P(l > 0.02) = (0.02^-2 - 1) / (0.01^-2 - 1).
    assert np.mean(lengths > 0.02) == pytest.approx((0.02**-2 - 1) / (0.01**-2 - 1), rel=0.02)


def test_dfn_same_seed_same_network_and_bad_input():
    sets = [FractureSet(intensity=20, length=0.2)]
    a, b = random_dfn(sets, (0, 1, 0, 1), seed=11), random_dfn(sets, (0, 1, 0, 1), seed=11)
    np.testing.assert_array_equal(a.edges, b.edges)
    with pytest.raises(ValueError, match="length_max"):
        FractureSet(intensity=1, length=0.1, length_distribution="powerlaw")
    with pytest.raises(ValueError, match="length_distribution"):
        FractureSet(intensity=1, length=0.1, length_distribution="gamma")


def test_persistent_fracture_dominates_flow():
    # Paper 1: the joints of intact coal carry only ~1-2 % of a fractured sample's flow.
    joints = voronoi_joints(0.05, 0.05, block_size=0.002, aperture=2e-5, seed=2)
    cut = add_persistent_fracture(joints, (0, 0.025), (0.05, 0.025), aperture=2e-4)
    fluid = Fluid(viscosity=1.1e-5)
    q_joints = solve(joints, {"left": 2e5, "right": 0.0}, fluid=fluid).boundary_inflow["left"]
    q_cut = solve(cut, {"left": 2e5, "right": 0.0}, fluid=fluid).boundary_inflow["left"]
    single = 2e-4**3 / (12 * 1.1e-5 * 0.05) * 2e5
    assert q_cut == pytest.approx(q_joints + single, rel=0.02)
    assert 0.005 < q_joints / q_cut < 0.05
    assert cut.set_id.max() == 1 and (cut.set_id == 1).sum() > 20  # split at every joint
