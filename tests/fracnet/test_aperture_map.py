"""Flow through an aperture map (fracnet.aperture_map): the cubic law, the chain it
reduces to with one row, and flow round closed spots."""

import numpy as np
import pytest

from fracnet.aperture_map import map_network, map_permeability
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE, core_permeability, trace_permeability

X = np.linspace(0.0, 0.07, 36)  # 35 bins of 2 mm along 70 mm
Z = (np.arange(8) + 0.5) * 0.038 / 8  # 8 slices across 38 mm


def test_uniform_aperture_is_the_cubic_law():
    a = 23e-6
    k = map_permeability(X, Z, np.full((len(Z), len(X)), a))
    assert k.hydraulic_aperture == pytest.approx(a, rel=1e-12)
    assert k.permeability == pytest.approx(a**2 / 12, rel=1e-12)
    assert k.width == pytest.approx(0.038, rel=1e-12)
    assert k.core_permeability(0.038) == pytest.approx(a**3 / (12 * 0.038), rel=1e-12)
    assert k.cross_flow < 1e-9  # nothing crosses between identical rows
    assert k.balance < 1e-12


def test_one_row_is_the_trace_chain():
    # N = 1 is today's fracture_permeability: the same pipes (linear gap, cubic law
    # integrated, the residual aperture under closed points), the same a_h to rounding.
    rng = np.random.default_rng(3)
    a = np.maximum(rng.normal(5e-6, 6e-6, len(X)), 0.0)  # a third of the points closed
    y = 1e-3 * np.sin(X * 300)
    chain = trace_permeability(X, a, y=y, width=1.0)
    lattice = map_permeability(X, [0.019], a[None, :], y=y[None, :], width=1.0)
    assert lattice.hydraulic_aperture == pytest.approx(chain.hydraulic_aperture, rel=1e-12)
    np.testing.assert_allclose(map_network(X, [0.019], a[None, :], y=y[None, :], width=1.0).aperture,
                               chain.network.aperture, rtol=1e-15)


def test_a_closed_row_carries_nothing_and_the_others_carry_the_flow():
    # Seven rows open at a, one closed (at the residual aperture 1 um): the chain of the
    # closed row is at the floor, but the map's transmissivity is close to 7/8 of the
    # open one's (the closed row's own a_res^3 and a little flow into it from its
    # neighbours near the ends aside).
    a = 20e-6
    field = np.full((len(Z), len(X)), a)
    field[3] = 0.0
    k = map_permeability(X, Z, field)
    assert k.transmissivity / (a**3 / 12) == pytest.approx(7 / 8, abs=2e-3)  # measured 0.875016
    assert k.residual_fraction == pytest.approx(1 / 8)
    # "Closed" is at or below a_res (one rule, fracnet.trace.closed_share): a row at
    # exactly a_res counts, as the lattice carries it at the floor.
    field[3] = DEFAULT_RESIDUAL_APERTURE
    assert map_permeability(X, Z, field).residual_fraction == pytest.approx(1 / 8)


def test_closed_spots_no_longer_throttle_the_map():
    # Every row closed at one point, each at another place along x: each row alone is a
    # chain throttled by its closed point (a_h 6.1 um against 20 um open: the gap is
    # below a_res = 1 um over 1/20 of the two segments beside it, which alone has the
    # resistance of 0.1 segment / a_res^3 = 0.1 * 8000 segments at 20 um), but the map
    # goes round the spots: its a_h is within 10 % of the open 20 um (measured 19.0; a
    # spot costs its row the flow over about two bins, taken up by the neighbours).
    a = 20e-6
    field = np.full((len(Z), len(X)), a)
    spots = [3, 7, 11, 15, 19, 23, 27, 31]
    field[np.arange(len(Z)), spots] = 0.0
    rows = [trace_permeability(X, row).hydraulic_aperture for row in field]
    k = map_permeability(X, Z, field)
    assert max(rows) < 0.35 * a
    assert k.hydraulic_aperture > 0.9 * a
    assert k.cross_flow > 0.01  # the flow that goes round
    # Closed across the whole width at one x, nothing goes round: the map is a chain of
    # that column at the floor, the residual aperture decides.
    field[:, 17] = 0.0
    assert map_permeability(X, Z, field).hydraulic_aperture < 0.35 * a


def test_core_permeability_is_the_traces():
    k = map_permeability(X, Z, np.full((len(Z), len(X)), 7e-6))
    assert k.core_permeability(0.038) == pytest.approx(core_permeability(7e-6, 0.038), rel=1e-12)


@pytest.mark.parametrize("args, match", [
    (dict(aperture=np.full((8, 35), 1e-5)), "shape"),
    (dict(aperture=np.full((8, 36), -1e-5)), ">= 0"),
    (dict(z=Z[::-1]), "z must increase"),
    (dict(x=X[::-1]), "x must increase"),
    (dict(z=np.r_[Z[:-1], 0.05]), "evenly"),
    (dict(z=[0.019], aperture=np.full((1, 36), 1e-5)), "width"),
    (dict(width=0.05), "differs"),
    (dict(residual_aperture=0.0), "residual_aperture"),
    (dict(dp=-1.0), "dp"),
])
def test_bad_input(args, match):
    kwargs = dict(x=X, z=Z, aperture=np.full((8, 36), 1e-5)) | args
    with pytest.raises(ValueError, match=match):
        map_permeability(**kwargs)


def test_the_map_conducts_at_least_its_rows_side_by_side():
    # Without the edges along z the map is its rows in parallel, transmissivity the
    # rows' mean; adding edges never lowers a network's conductance (Rayleigh's
    # monotonicity law), so the map's a_h^3 is at least the mean of the rows' chains'
    # and, on a field with closed spots, above it.
    rng = np.random.default_rng(7)
    field = np.maximum(rng.normal(3e-6, 8e-6, (len(Z), len(X))), 0.0)  # about 40 % closed
    rows = np.array([trace_permeability(X, row).transmissivity for row in field])
    k = map_permeability(X, Z, field)
    assert k.transmissivity >= rows.mean() * (1 - 1e-12)
    assert k.transmissivity > 1.5 * rows.mean()
    assert k.balance < 1e-10


@pytest.mark.parametrize("rule", ["linear", "harmonic", "geometric"])
def test_every_conductance_rule_is_exact_on_a_uniform_map_and_ordered(rule):
    a = 9e-6
    assert map_permeability(X, Z, np.full((8, 36), a), conductance=rule).hydraulic_aperture == \
        pytest.approx(a, rel=1e-12)
    # On a rough map the rules are ordered as on one edge: harmonic <= linear <= geometric
    # (the linear gap's a_e^3 = 2 a0^2 a1^2 / (a0 + a1) lies between the two means).
    rng = np.random.default_rng(11)
    field = np.maximum(rng.normal(4e-6, 8e-6, (8, 36)), 0.0)
    k = {r: map_permeability(X, Z, field, conductance=r).permeability for r in ("harmonic", "linear", "geometric")}
    assert k["harmonic"] <= k["linear"] <= k["geometric"]
    with pytest.raises(ValueError, match="conductance"):
        map_permeability(X, Z, field, conductance="arithmetic")
