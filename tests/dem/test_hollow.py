"""Paper 4's hollow cylinder under external fluid pressure (dem.lab.hollow): stresses
linear in the pressure and beside Lamé before cracking, radial Darcy flow with the
network's own permeability, a schedule that never fails the sample, bad input.

One annulus at the default resolution (DEFAULT_DISCS asked: 1698 bonded discs, a wall
~13 discs thick; fast stage length, ~25 s) is run through two small pressures, 1 and 2
MPa, far below the first crack (14.5 MPa measured at that resolution, seed 0).
"""

import json

import numpy as np
import pytest

from dem.cli import main
from dem.lab.hollow import (DEFAULT_DISCS, RISE_STEP, SETTLE_HOOP, SETTLE_MAX_STEPS, _annulus, annulus_material,
                            hollow_cylinder_test, hollow_summary, hoop_force, lame_onset_pressure, paper_schedule,
                            radial_darcy_rate)
from dem.materials import LIMESTONE
from fem_check.lame import lame_stresses

PRESSURES = (1e6, 2e6)

#: The hoop stress at mid-wall may differ from Lamé's by this fraction (see below).
HOOP_TOLERANCE = 0.3


@pytest.fixture(scope="module")
def small_pressures():
    return hollow_cylinder_test("limestone", n=DEFAULT_DISCS, fast=True, schedule=[(p, 10.0) for p in PRESSURES],
                                measure_ucs=False, keep=True)


def _samples(result, pressure):
    rows = [s for s in result.stress_samples if s["pressure"] == pressure]
    return np.array([[s["r"], s["sigma_r"], s["sigma_theta"]] for s in rows])


def test_no_cracks_and_no_failure_at_small_pressures(small_pressures):
    """A schedule that never fails the sample is reported as such."""
    r = small_pressures
    assert r.n_cracks == 0 and np.isnan(r.first_crack_pressure) and r.crack_position.shape == (0, 2)
    assert not r.failed and np.isnan(r.failure_pressure)
    assert "before failure" in r.failure_reason
    summary = json.loads(json.dumps(hollow_summary(r)))  # what --json prints
    assert summary["jacketed"] is False
    for key in ("inner_radius", "outer_radius", "failure_pressure", "first_crack_pressure", "first_crack_radius",
                "ucs", "n_cracks", "n_tensile", "n_shear", "stress_samples", "flow_rate_network", "flow_rate_darcy",
                "seconds"):
        assert key in summary, key
    assert set(summary["stress_samples"][0]) == {"pressure", "r", "sigma_r", "sigma_theta"}
    assert summary["failure_pressure"] is None and summary["failed"] is False
    assert summary["ucs"] is None  # not measured here
    # The ring that carries the load (effective_radii), at rest and at the last stage,
    # inside the nominal wall: the failure is compared with UCS ln(r_out/r_in) on it.
    for key in ("loaded_ring", "loaded_ring_at_rest"):
        r_in, r_out = summary[key]
        assert 10.65e-3 < r_in < r_out < 18.9e-3, (key, r_in, r_out)
    assert np.allclose(summary["loaded_ring"], r.effective_radii)
    assert np.allclose(summary["loaded_ring_at_rest"], summary["loaded_ring"], rtol=0.01)  # no crack: same ring
    assert np.allclose(r.pressure[-2:], PRESSURES) and np.allclose(r.pressure[:-2], [4e5, 8e5])


def test_stress_linear_in_pressure(small_pressures):
    """Before cracking the bonded annulus is linear elastic (linear contacts and bonds,
    no slip at these loads), and the pore pressure of steady flow scales with P (the
    pipes close by < 2 % over 1 MPa: F0 1e5 N against contact forces of ~5e3 N), so
    every stress doubles from 1 to 2 MPa.  Tolerance 5 %: the apertures' closure and the
    ring-down left at the end of a stage (measured ratios 1.95-2.00)."""
    one, two = _samples(small_pressures, PRESSURES[0]), _samples(small_pressures, PRESSURES[1])
    ratio = two[:, 1:] / one[:, 1:]
    assert np.all(np.abs(ratio - 2.0) < 0.05 * 2.0), ratio


def test_stresses_at_the_middle_radius_beside_lame(small_pressures):
    """Total stress (contact stress minus the pore pressure) at the middle of the wall
    beside Lamé's thick-walled cylinder (P outside, 0 in the cavity).

    Radial stress within 20 %: the poroelastic solution with steady radial flow differs
    from Lamé by 7 % there (the pore pressure acts like a steady temperature field), and
    16 circles round the radius scatter by ~10 % on their mean (measured 0.86-0.93 of
    Lamé on 260-610 discs, 0.86-0.95 on 1700 discs, seeds 0-2).  The hoop stress is the granular wall's, not the
    continuum's: the loosely bonded discs at the ragged inner surface carry little hoop
    load (the band next to the cavity measures ~1.0 of Lamé's peak there, 1.2 x below
    the middle's ratio), so the rows behind carry more.  The excess falls with the
    wall's thickness in discs (benchmarks/hollow_resolution.py, 2 MPa): 1.5-2.1 x Lamé
    on ~190-280 discs (walls 5-6 thick), 1.3-1.5 on 260-610, 1.21-1.23 on 1160-1700
    (walls 11-13 thick), and at this default resolution 1.22, 1.20 (seeds 0, 1, the
    released annulus settled before its reference state).  Checked within
    HOOP_TOLERANCE, 30 %: the measured excess and twice the seeds' spread for another
    packing; the force it adds up to across the wall is checked tightly below.

    The theory for the wall that is there: Lamé on the ring the fluid loads, from the
    cavity polygon through the inner discs' centres to the outer boundary domains
    (``effective_radii``, 11.5 and 17.7 mm here; benchmarks/hollow_wall_profile.py: the
    discs centred within a diameter of either surface carry 10-15 % of Lamé's hoop
    stress).  Against it the issue's 15 %, radial and hoop: measured hoop 0.97-0.99,
    radial 0.88-0.99 (seeds 0-2, 0.4-2 MPa, fast stage length)."""
    r = small_pressures
    ring_in, ring_out = r.effective_radii
    assert r.inner_radius < ring_in < ring_out < r.outer_radius
    for pressure in PRESSURES:
        rows = _samples(r, pressure)
        middle = rows[1]
        lame_r, lame_t, _ = lame_stresses(middle[0], r.inner_radius, r.outer_radius, 0.0, pressure)
        assert abs(middle[1] / lame_r - 1) < 0.2, (middle[1], lame_r)
        assert abs(middle[2] / lame_t - 1) < HOOP_TOLERANCE, (middle[2], lame_t)
        ring_r, ring_t, _ = lame_stresses(middle[0], ring_in, ring_out, 0.0, pressure)
        assert abs(middle[1] / ring_r - 1) < 0.15, (middle[1], ring_r)
        assert abs(middle[2] / ring_t - 1) < 0.15, (middle[2], ring_t)
        # Compressive everywhere, hoop the larger, radial growing outwards to -P.
        assert np.all(rows[:, 1:] < 0) and np.all(rows[:, 2] < rows[:, 1])
        assert np.all(np.diff(rows[:, 1]) < 0) and rows[-1, 1] > -pressure


def test_default_resolution(small_pressures):
    """Without ``n`` a full run uses DEFAULT_DISCS (the same radii and discs as the
    fixture's, which asks for it), with ``fast`` the material's own radii; the default
    annulus has a wall about 13 mean diameters thick.  The rise to the first stage ended
    each of its steps once the discs were at rest (RISE_QUIET), well before the step's
    full hold, and cracked nothing."""
    r = small_pressures
    wall = (r.outer_radius - r.inner_radius) / (2 * r.sim.radius.mean())
    assert r.n_discs >= 1650 and 12 < wall < 14, (r.n_discs, wall)
    full_hold = 9000  # FAST_STAGE_STEPS per 10 s
    assert 0 < r.mechanical_steps["rise"] < 0.7 * 2 * full_hold, r.mechanical_steps
    default = hollow_cylinder_test("limestone", schedule=[(0.4e6, 0.5)], measure_ucs=False, keep=True)
    assert default.n_discs == r.n_discs and np.allclose(default.sim.radius, r.sim.radius)
    assert annulus_material(LIMESTONE, 0) is LIMESTONE and annulus_material(LIMESTONE, None) is LIMESTONE
    fine = annulus_material(LIMESTONE, DEFAULT_DISCS)
    area = np.pi * (18.9e-3**2 - 10.65e-3**2)
    assert fine.discs_in(area) == pytest.approx(DEFAULT_DISCS, rel=1e-9)


def test_hoop_force_across_the_wall_is_equilibrium(small_pressures):
    """The hoop stress is redistributed across the granular wall (above), but the hoop
    force across a radial cut is fixed by equilibrium of a half annulus: the contacts'
    and bonds' force is ``t (-P r_o + integral of p dr)`` (the effective stress; ``p``
    the network's own pore pressures), at every pressure, the rise's 0.4 and 0.8 MPa
    included.

    Held stages (1, 2 MPa) within 1 %: the binning of the pore pressure (measured
    1.0009, 1.0007; 1.0014 at 0.4 MPa held its full time).  Rise steps (0.4, 0.8 MPa)
    within 2 %: they end once the discs are at rest and the balance is within
    RISE_BALANCE, 1 % (measured 0.991, 0.994).  Before the released annulus was settled
    (``_settle``) the reference state still breathed, its mean hoop force +378 N at zero
    load, and 0.4 MPa came out 1.057-1.067 x, 2 MPa 1.014 x."""
    r = small_pressures
    ratio = r.hoop_force / r.hoop_force_equilibrium
    assert np.all(r.hoop_force < 0)
    assert np.allclose(r.pressure, [0.4e6, 0.8e6, *PRESSURES])
    assert np.all(np.abs(ratio[:2] - 1) < 0.02), ratio
    assert np.all(np.abs(ratio[2:] - 1) < 0.01), ratio


def test_released_annulus_is_at_rest():
    """Unloaded and at rest, the annulus is a free body: the hoop force across a
    diameter (two opposite cuts) is zero, so the mean over the cuts is, whatever stress
    the bonding locked in.  The released annulus (the material's radii, ~190 discs) is
    settled to within ``SETTLE_HOOP`` of the first rise step's ``t P r_o`` (15 N) and
    stays there 2000 steps later (at rest, not passing zero mid-breath; measured
    -0.08 and 0.01 N)."""
    sim, _, steps = _annulus(annulus_material(LIMESTONE, 0), 10.65e-3, 18.9e-3, 0)
    tolerance = SETTLE_HOOP * RISE_STEP * 18.9e-3 * sim.thickness
    assert 0 < steps < SETTLE_MAX_STEPS
    assert abs(np.mean(hoop_force(sim))) <= tolerance
    sim.run(2000)
    assert abs(np.mean(hoop_force(sim))) <= tolerance


def test_flow_into_the_cavity_is_radial_darcy(small_pressures):
    """The flow into the cavity beside ``Q = 2 pi k t dP / (mu ln(r_o / r_i))`` with the
    network's own radial permeability (measured apart, by linear pressures on the same
    pipes) and the radii where the network holds its pressures (cavity polygon, outer
    boundary domains).  Within the issue's 10 %: k_rr from two linear-pressure tests is
    an estimate (the local weighting of the exact mean-velocity sum); measured
    0.969-0.979 on this annulus (seeds 0-2, 0.4-2 MPa), 0.83-1.06 on 190-260 discs (a
    ring ~7 domains across)."""
    r = small_pressures
    assert np.all(r.flow_rate > 0)
    assert np.all(np.abs(r.flow_rate / r.darcy_rate - 1) < 0.1), (r.flow_rate, r.darcy_rate)
    # The permeability is the limestone's order (assumed pipes: ~1e-14 m^2).
    assert np.all((1e-15 < r.permeability) & (r.permeability < 1e-13))


def test_jacketed_annulus_has_no_flow_through_its_wall():
    """Jacketed (``jacketed=True``): the outside's pressure pushes on the outline and
    none of it enters the wall, whose pores drain to the cavity and to the jacket's
    inside, both at 0.  The material's radii (~190 discs; ~3 s), 1 and 2 MPa.  The pore
    pressure in the measurement circles stays below 1e-6 of P (drained, the same
    annulus has 0.45-1.0 P there), the flow into the cavity below 1e-6 of the drained
    annulus's, and equilibrium holds with the load on the outline: within 2 % (measured
    1.012; the pore pressure's binning, as the drained one's 1.025-1.029 on these radii)."""
    schedule = [(p, 10.0) for p in PRESSURES]
    jacketed = hollow_cylinder_test("limestone", fast=True, schedule=schedule, measure_ucs=False, jacketed=True)
    drained = hollow_cylinder_test("limestone", fast=True, schedule=schedule, measure_ucs=False)
    assert jacketed.jacketed and not drained.jacketed
    assert np.allclose(jacketed.pressure, drained.pressure)
    for result, low, high in ((jacketed, -1e-6, 1e-6), (drained, 0.3, 1.01)):
        pore = np.array([s["pore_pressure"] / s["pressure"] for s in result.stress_samples])
        assert np.all((low <= pore) & (pore <= high)), pore
    assert np.all(np.abs(jacketed.flow_rate) < 1e-6 * drained.flow_rate)
    ratio = jacketed.hoop_force / jacketed.hoop_force_equilibrium
    assert np.all(np.abs(ratio - 1) < 0.02), ratio
    # The load sits on the outline, outside the drained annulus's outer boundary domains.
    assert drained.effective_radii[1] < jacketed.effective_radii[1] < 18.9e-3
    s_j, s_d = _samples(jacketed, PRESSURES[-1]), _samples(drained, PRESSURES[-1])
    assert np.all(s_j[:, 2] < 0) and np.all(s_d[:, 2] < 0)  # both squeezed round the ring


def test_formulas():
    assert lame_onset_pressure(46e6, 10.65e-3, 18.9e-3) == pytest.approx(46e6 * (1 - (10.65 / 18.9) ** 2) / 2)
    q = radial_darcy_rate(1e-14, 1e6, 0.01, 0.02, viscosity=1e-3)
    assert q == pytest.approx(2 * np.pi * 1e-14 * 1e6 / (1e-3 * np.log(2)))
    stages = paper_schedule(max_pressure=12e6)
    assert stages[0] == (8e6, 25.0) and stages[1] == (9.2e6, 10.0) and stages[-1][0] <= 12e6


@pytest.mark.parametrize("kwargs, message", [
    (dict(inner_radius=0.02, outer_radius=0.01), "inner_radius"),
    (dict(inner_radius=0.01, outer_radius=0.01), "inner_radius"),
    (dict(schedule=[(8e6, 25.0), (-1e6, 10.0)]), "non-negative"),
    (dict(schedule=[(8e6, 0.0)]), "durations"),
    (dict(schedule=[]), "at least one"),
    (dict(material="sandstone"), "unknown material preset"),
    (dict(n=10), "at least 50"),
])
def test_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        hollow_cylinder_test(**kwargs)


def test_command_bad_preset(capsys):
    assert main(["hollow-cylinder", "--preset", "sandstone", "--json"]) == 2
    assert "sandstone" in capsys.readouterr().err
    # --jacketed is an option of the command (argparse would exit on an unknown one).
    assert main(["hollow-cylinder", "--preset", "sandstone", "--jacketed", "--json"]) == 2
    assert "sandstone" in capsys.readouterr().err


def test_command_prints_the_json(capsys, monkeypatch):
    """``python -m dem hollow-cylinder --json`` end to end: the options reach the test
    and its JSON carries the issue's keys.  The test itself is shortened (one 0.4 MPa
    stage of 0.5 s, no UCS test) by wrapping it; everything else is the command's."""
    import dem.lab.hollow as hollow

    real, asked = hollow.hollow_cylinder_test, {}

    def short(material, **kwargs):
        asked.update(kwargs, material=material)
        return real(material, **dict(kwargs, schedule=[(0.4e6, 0.5)], measure_ucs=False))

    monkeypatch.setattr(hollow, "hollow_cylinder_test", short)
    assert main(["hollow-cylinder", "--preset", "limestone", "--fast", "--seed", "3", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert asked == dict(material="limestone", n=None, fast=True, seed=3, jacketed=False)
    for key in ("inner_radius", "outer_radius", "failure_pressure", "first_crack_pressure", "first_crack_radius",
                "ucs", "n_cracks", "n_tensile", "n_shear", "stress_samples", "flow_rate_network", "flow_rate_darcy",
                "seconds", "loaded_ring", "loaded_ring_at_rest"):
        assert key in summary, key
    assert summary["inner_radius"] == 10.65e-3 and summary["outer_radius"] == 18.9e-3
    assert summary["failed"] is False and summary["failure_pressure"] is None
    assert [s["pressure"] for s in summary["stress_samples"]] == [0.4e6] * 3  # three radii, one stage
    assert summary["flow_rate_network"] > 0 and summary["flow_rate_darcy"] > 0


def test_command_bad_disc_count(capsys):
    assert main(["hollow-cylinder", "--discs", "10", "--json"]) == 2
    assert "at least 50" in capsys.readouterr().err
