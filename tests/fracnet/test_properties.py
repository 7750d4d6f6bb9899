"""Property tests of the solver: invariants that hold for every network."""

import numpy as np
from dataclasses import replace

from hypothesis import given, settings, strategies as st

from fracnet import FractureSet, random_dfn, solve
from fracnet.solve import BALANCE_TOLERANCE

SETTINGS = settings(max_examples=15, deadline=None)


def dfn(seed, spread):
    sets = [
        FractureSet(intensity=40, length=0.15, orientation=20, kappa=2, aperture=1e-4, aperture_std=spread * 1e-4),
        FractureSet(intensity=40, length=0.15, orientation=110, kappa=2, aperture=1e-4, aperture_std=spread * 1e-4),
    ]
    return random_dfn(sets, (0, 1, 0, 1), seed=seed)


@SETTINGS
@given(seed=st.integers(0, 10_000), spread=st.floats(0.0, 1.0))
def test_mass_balance(seed, spread):
    net = dfn(seed, spread)
    r = solve(net, {"left": 1e5, "right": 0.0})
    assert r.balance <= BALANCE_TOLERANCE and r.local_balance <= BALANCE_TOLERANCE
    # What enters on the left leaves on the right; the sealed sides carry nothing.
    assert abs(r.boundary_inflow["left"] + r.boundary_inflow["right"]) <= 1e-8 * r.boundary_inflow["left"]


@SETTINGS
@given(seed=st.integers(0, 10_000))
def test_symmetry_reversing_the_gradient(seed):
    # Linearity and reciprocity: swapping the boundary pressures reverses every flux.
    net = dfn(seed, 0.5)
    forward = solve(net, {"left": 1e5, "right": 0.0})
    backward = solve(net, {"left": 0.0, "right": 1e5})
    np.testing.assert_allclose(backward.flux, -forward.flux, atol=1e-9 * np.abs(forward.flux).max())


@SETTINGS
@given(seed=st.integers(0, 10_000), edge=st.integers(0, 10**6), factor=st.floats(1.01, 10.0))
def test_opening_a_fracture_never_lowers_the_flow(seed, edge, factor):
    # Rayleigh monotonicity: raising one conductance cannot reduce the total flow.
    net = dfn(seed, 0.5)
    q0 = solve(net, {"left": 1e5, "right": 0.0}).boundary_inflow["left"]
    a = net.aperture.copy()
    a[edge % net.n_edges] *= factor
    q1 = solve(net.with_aperture(a), {"left": 1e5, "right": 0.0}).boundary_inflow["left"]
    assert q1 >= q0 * (1 - 1e-10)


@SETTINGS
@given(seed=st.integers(0, 10_000), angle=st.floats(0, 2 * np.pi), shift=st.floats(-5, 5))
def test_invariance_under_rotation(seed, angle, shift):
    # Rotating and translating the geometry (node sets travel with their nodes)
    # changes no flow.
    net = dfn(seed, 0.5)
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])

    moved = replace(net, nodes=net.nodes @ rot.T + shift, length=None, domain=None)
    a = solve(net, {"left": 1e5, "right": 0.0})
    b = solve(moved, {"left": 1e5, "right": 0.0})
    # To the solve's accuracy, its mass balance 1e-8: round-off in the recomputed lengths
    # reaches the flow at ~1e-9 (hypothesis found 2.8e-9 for seed 3680 shifted by 2 m).
    np.testing.assert_allclose(b.boundary_inflow["left"], a.boundary_inflow["left"], rtol=1e-8)
