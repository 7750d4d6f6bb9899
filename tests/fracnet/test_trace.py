"""Flow along a fracture trace (a chain of cubic-law pipes) against the analytic
series law ``a_h^3 = L / sum(L_i / a_i^3)`` and its special cases."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fracnet import Fluid
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE, core_permeability, trace_network, trace_permeability


def check_balance(result):
    flow = result.flow
    assert flow.converged and flow.balance <= 1e-8
    assert flow.boundary_inflow["inlet"] == pytest.approx(-flow.boundary_inflow["outlet"], rel=1e-8)


@pytest.mark.parametrize("a", [1e-6, 3.7e-5, 2e-4])
@pytest.mark.parametrize("per", ["point", "segment"])
def test_constant_aperture_is_its_own_hydraulic_aperture(a, per):
    x = np.sort(np.random.default_rng(1).uniform(0, 0.07, 60))  # uneven spacing
    n = len(x) if per == "point" else len(x) - 1
    r = trace_permeability(x, np.full(n, a), residual_aperture=1e-7)
    assert r.hydraulic_aperture == pytest.approx(a, rel=1e-12)
    assert r.transmissivity == pytest.approx(a**3 / 12, rel=1e-12)
    assert r.permeability == pytest.approx(a**2 / 12, rel=1e-12)
    assert r.length == pytest.approx(x[-1] - x[0])
    # The sample of height D around it passes the same flow: k_s w D = k a_h w.
    assert r.sample_permeability(0.038) * 0.038 == pytest.approx(r.permeability * a, rel=1e-12)
    check_balance(r)


def test_two_pieces_in_series_give_the_length_weighted_harmonic_mean_of_a_cubed():
    l1, a1, l2, a2 = 0.03, 1e-4, 0.04, 3e-5
    x = np.r_[np.linspace(0, l1, 31), np.linspace(l1, l1 + l2, 41)[1:]]
    segment = np.where(0.5 * (x[1:] + x[:-1]) < l1, a1, a2)
    r = trace_permeability(x, segment)
    expected = ((l1 + l2) / (l1 / a1**3 + l2 / a2**3)) ** (1 / 3)
    assert r.hydraulic_aperture == pytest.approx(expected, rel=1e-12)
    # The narrow piece decides: a_h lies within 20 % of a2, far below the mean aperture.
    assert r.hydraulic_aperture == pytest.approx(a2, rel=0.2)
    assert r.hydraulic_aperture < 0.7 * (l1 * a1 + l2 * a2) / (l1 + l2)
    check_balance(r)


def test_linear_aperture_along_a_segment_is_integrated_exactly():
    # a(s) from a0 to a1 over L: int ds / a^3 = L (a0 + a1) / (2 a0^2 a1^2).
    a0, a1, length = 2e-5, 1e-4, 0.01
    exact = (2 * a0**2 * a1**2 / (a0 + a1)) ** (1 / 3)
    r = trace_permeability([0.0, length], [a0, a1])
    assert r.hydraulic_aperture == pytest.approx(exact, rel=1e-12)
    # ... which fine pieces of midpoint aperture approach (second order in the spacing).
    x = np.linspace(0.0, length, 2001)
    mid = a0 + (a1 - a0) * 0.5 * (x[1:] + x[:-1]) / length
    assert trace_permeability(x, mid).hydraulic_aperture == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize("a0, a1", [(0.0, 5e-5), (5e-5, 0.0), (1e-6, 4e-6), (2e-6, 3e-6)])
def test_a_segment_closing_below_the_residual_aperture(a0, a1):
    # The gap, linear from a0 to a1, is raised to a_res where below it.  Fine pieces of
    # midpoint aperture max(a, a_res) converge to the exact integral, at second order
    # in the spacing (measured: 3e-6 with 2000 pieces, 3e-8 with 20000).
    a_res, length = 2.5e-6, 1e-3
    exact = trace_permeability([0.0, length], [a0, a1], residual_aperture=a_res).hydraulic_aperture
    x = np.linspace(0.0, length, 20001)
    mid = np.maximum(a0 + (a1 - a0) * 0.5 * (x[1:] + x[:-1]) / length, a_res)
    assert trace_permeability(x, mid, residual_aperture=a_res).hydraulic_aperture == pytest.approx(exact, rel=1e-6)
    assert a_res <= exact <= max(a0, a1, a_res)


def test_closed_parts_take_the_residual_aperture():
    x = np.linspace(0.0, 0.07, 71)
    closed = trace_permeability(x, np.zeros(71))
    assert closed.hydraulic_aperture == pytest.approx(DEFAULT_RESIDUAL_APERTURE, rel=1e-12)
    assert closed.residual_fraction == 1.0
    # A closed fifth in series with an open rest: the residual aperture dominates.
    a, a_res = 1e-4, 2e-6
    segment = np.where(np.arange(70) < 14, 0.0, a)
    r = trace_permeability(x, segment, residual_aperture=a_res)
    expected = (0.07 / (0.014 / a_res**3 + 0.056 / a**3)) ** (1 / 3)
    assert r.hydraulic_aperture == pytest.approx(expected, rel=1e-12)
    assert r.residual_fraction == pytest.approx(0.2)
    assert np.all(r.network.aperture >= a_res)
    check_balance(r)


def test_result_does_not_depend_on_pressure_fluid_or_direction():
    x = np.linspace(0.0, 0.07, 141)
    a = 1e-5 * (2 + np.sin(x * 300)) ** 2
    r = trace_permeability(x, a)
    other = trace_permeability(x, a, dp=3e6, fluid=Fluid(viscosity=0.05))
    reverse = trace_permeability(x[-1] - x[::-1], a[::-1])
    assert other.hydraulic_aperture == pytest.approx(r.hydraulic_aperture, rel=1e-12)
    assert reverse.hydraulic_aperture == pytest.approx(r.hydraulic_aperture, rel=1e-12)
    assert other.flow_rate == pytest.approx(r.flow_rate * 30 / 50, rel=1e-12)


def test_an_inclined_trace_conducts_over_its_arc_length():
    # A straight trace at angle t: each pipe is longer by 1 / cos t than its x extent,
    # and a_h (defined over the x extent) has a_h^3 = a^3 cos t.
    x = np.linspace(0.0, 0.07, 36)
    angle = np.radians(25.0)
    r = trace_permeability(x, np.full(36, 5e-5), y=np.tan(angle) * x)
    assert r.hydraulic_aperture**3 == pytest.approx((5e-5) ** 3 * np.cos(angle), rel=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(0.0, 2e-4), min_size=2, max_size=30), st.integers(0, 29), st.floats(1e-6, 1e-4))
def test_opening_any_segment_never_lowers_the_flow(apertures, where, extra):
    a = np.array(apertures)
    x = np.linspace(0.0, 0.01, len(a) + 1)
    before = trace_permeability(x, a)
    a[where % len(a)] += extra
    after = trace_permeability(x, a)
    # Up to the solve's accuracy (its mass balance, 1e-8): opening a wide segment in
    # series with closed ones raises the flow by ~1e-9 of itself, below round-off at a
    # conductance contrast of 1e7 (hypothesis found [2e-4, 0, 0] + 1e-6: -2.5e-9).
    assert after.transmissivity >= before.transmissivity * (1 - 1e-8)
    check_balance(after)


def test_network_layout():
    net = trace_network([0.0, 1e-3, 3e-3], [1e-4, 0.0, 2e-4], residual_aperture=1e-6)
    np.testing.assert_array_equal(net.edges, [[0, 1], [1, 2]])
    np.testing.assert_allclose(net.length, [1e-3, 2e-3])
    assert net.node_sets["inlet"].tolist() == [0] and net.node_sets["outlet"].tolist() == [2]
    np.testing.assert_allclose(net.residual_aperture, 1e-6)


@pytest.mark.parametrize("args, kwargs, name", [
    (([0.0, 1.0, 0.5], [1e-4] * 3), {}, "increase strictly"),
    (([0.0, 1.0], [1e-4, -1e-6]), {}, "aperture"),
    (([0.0, 1.0], [1e-4, np.nan]), {}, "aperture"),
    (([0.0, 1.0], [1e-4] * 3), {}, "one value per point"),
    (([0.0], [1e-4]), {}, "at least 2"),
    (([0.0, 1.0], [1e-4, 1e-4]), dict(residual_aperture=0.0), "residual_aperture"),
    (([0.0, 1.0], [1e-4, 1e-4]), dict(dp=-1.0), "dp"),
    (([0.0, 1.0], [1e-4, 1e-4]), dict(y=[0.0]), "y"),
    (([0.0, 1.0], [1e-4, 1e-4]), dict(width=0.0), "width"),
])
def test_bad_input(args, kwargs, name):
    with pytest.raises(ValueError, match=name):
        trace_permeability(*args, **kwargs)


def test_bad_sample_height():
    with pytest.raises(ValueError, match="height"):
        trace_permeability([0.0, 1.0], [1e-4, 1e-4]).sample_permeability(-0.038)


@pytest.mark.parametrize("a", [3.6e-6, 2e-5, 7.7e-5])
def test_uniform_aperture_gives_the_core_permeability_a_cubed_over_12_d(a):
    # Darcy over the core's section w D passes what the fracture carries: k w D = w a^3 / 12.
    d = 0.038
    x = np.linspace(0.0, 0.07, 141)
    r = trace_permeability(x, np.full(len(x), a))
    assert core_permeability(r.hydraulic_aperture, d) == pytest.approx(a**3 / (12 * d), rel=1e-12)
    assert core_permeability(r.hydraulic_aperture, d) == pytest.approx(r.sample_permeability(d), rel=1e-12)
    # The fracture's own a^2 / 12 is D / a times the core's.
    assert r.permeability / core_permeability(a, d) == pytest.approx(d / a, rel=1e-12)


def test_core_permeability_of_paper3_range():
    # Paper 3's 1e-12 .. 1e-16 m^2 on a 38 mm core are hydraulic apertures of about 77 .. 3.6 um.
    a = np.array([76.97e-6, 3.573e-6])
    assert core_permeability(a, 0.038) == pytest.approx([1e-12, 1e-16], rel=1e-3)


@pytest.mark.parametrize("a_h, d, name", [(1e-5, 0.0, "core_width"), (1e-5, -0.038, "core_width"),
                                           (-1e-6, 0.038, "hydraulic_aperture"),
                                           (np.nan, 0.038, "hydraulic_aperture")])
def test_core_permeability_bad_input(a_h, d, name):
    with pytest.raises(ValueError, match=name):
        core_permeability(a_h, d)
