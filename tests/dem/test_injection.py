"""The injection test (dem.lab.injection): its command line, breakdown detection,
fracture geometry and the regression of the orthogonal design."""

import json
import os

import numpy as np
import pytest

from dem.cli import main
from dem.lab.injection import (BREAKDOWN_DROP, BreakdownWatch, bond_strength_scale, coal_injection_material,
                                 fracture_geometry, propagation_peak)
from dem.papers import TABLE4, regression


def test_fast_injection_command(tmp_path, capsys):
    """--fast runs paper 2's base case on ~300 discs: the well breaks down, cracks run
    along s1 (x), the domains obey Euler's count and the fluid ledger closes."""
    save = tmp_path / "run.npz"
    assert main(["injection", "--fast", "--s1", "9.36e6", "--s2", "7.2e6", "--pore-pressure", "4e6",
                 "--rate", "8.676", "--time", "400", "--save", str(save), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("breakdown_pressure", "fracture_half_length", "fracture_angle", "n_cracks", "n_tensile", "n_shear",
                "n_discs", "n_contacts", "n_components", "n_domains", "n_boundary_domains", "n_pipes",
                "fluid_mass_error", "simulated_time", "seconds", "propagation_pressure", "propagation_time",
                "outline_time", "window_end", "propagation_time_scale"):
        assert key in out, key
    assert out["window_end"] in ("outline", "drained", None) and out["propagation_time_scale"] is None
    assert out["broke_down"]
    assert out["n_domains"] == out["n_contacts"] - out["n_discs"] + out["n_components"]
    assert out["fluid_mass_error"] < 1e-6
    # Breakdown above the initial pore pressure and below the far larger paper values.
    assert 4e6 < out["breakdown_pressure"] < 40e6
    assert out["n_cracks"] == out["n_tensile"] + out["n_shear"] > 0
    assert abs(out["fracture_angle"]) < 45
    assert abs(out["simulated_time"] - 400) < 1
    with np.load(save) as network:
        assert set(network.files) == {"nodes", "edges", "aperture", "volume", "pressure"}
        assert len(network["volume"]) == out["n_domains"]
    assert all((tmp_path / f"run_{what}.vtu").exists() for what in ("discs", "cracks", "pipes"))


@pytest.mark.parametrize("args, message", [
    (["--rate", "-1"], "--rate"),
    (["--s1", "-1e6"], "s1"),
    (["--pore-pressure", "-5"], "pore_pressure"),
    (["--time", "0"], "injection_time"),
    (["--size", "-50"], "size"),
    (["--propagation-time-scale", "200"], "propagation_time_scale"),
    (["--well-radius", "-1"], "well_radius"),
    (["--well-radius", "20"], "well_radius"),
    (["--stop-after-breakdown", "-1"], "stop_after_breakdown"),
])
def test_injection_bad_input(args, message, capsys):
    base = {"--s1": "9e6", "--s2": "7e6", "--pore-pressure": "4e6", "--rate": "8.676", "--time": "400"}
    for k in range(0, len(args), 2):
        base[args[k]] = args[k + 1]
    argv = ["injection", "--fast"] + [x for kv in base.items() for x in kv]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def _breakdown(pressure, cracks_near):
    """Index of the breakdown peak in a pressure history, or None: the watch fed the
    history one entry at a time (``cracks_near`` the cracks at the well at each)."""
    watch = BreakdownWatch()
    for k, (p, near) in enumerate(zip(np.asarray(pressure, dtype=float), np.asarray(cracks_near))):
        watch.see(float(k), p, near > 0)
    return watch.peak_index if watch.broke_down else None


def test_breakdown_is_the_peak_before_a_drop_once_cracks_are_at_the_well():
    p = np.array([1.0, 2.0, 3.0, 2.9, 3.5, 3.6, 2.0, 2.1])
    # The drop 3.0 -> 2.9 comes before any crack at the well: not breakdown; cracks at
    # record 4, the pressure still rises to 3.6, then drops.
    assert _breakdown(p, np.array([0, 0, 0, 0, 1, 1, 3, 3])) == 5
    # Cracks from the start: the first drop after them, from the running maximum.
    assert _breakdown(p, np.ones(8)) == 2
    # No cracks at the well at all, or no drop after them: no breakdown.
    assert _breakdown(p, np.zeros(8)) is None
    assert _breakdown(np.arange(5.0), np.ones(5)) is None
    # A drop smaller than BREAKDOWN_DROP does not count.
    small = np.array([1.0, 2.0, 2.0 * (1 - BREAKDOWN_DROP / 2)])
    assert _breakdown(small, np.array([0, 1, 1])) is None


def test_breakdown_pressure_does_not_depend_on_the_records():
    """The breakdown pressure is watched every coupling step, so the same run asked for 5 or
    for 200 records gives the same Pb at the same time, to the bit (read from the
    records, it was 12.09 and 14.18 MPa), and no record before it is higher; the
    records themselves are the same flow steps' values.  BreakdownWatch on a history is
    _breakdown's rule."""
    from dem.lab.injection import FAST_DISCS, BreakdownWatch, injection_test

    coarse, fine = (injection_test("coal", n=FAST_DISCS, records=r) for r in (5, 200))
    assert coarse.broke_down and fine.broke_down
    assert coarse.breakdown_pressure == fine.breakdown_pressure
    assert coarse.breakdown_time == fine.breakdown_time
    # The propagation pressure too is watched every coupling step: the same in both, after
    # breakdown, and at least what the records show of the curve in its window.
    assert (coarse.propagation_pressure, coarse.propagation_time) == (fine.propagation_pressure, fine.propagation_time)
    for run in (coarse, fine):
        before = run.time <= run.breakdown_time
        assert run.well_pressure[before].max() <= run.breakdown_pressure
        from_records = propagation_peak(run.time, run.well_pressure, run.breakdown_time, run.breakdown_pressure,
                                        run.outline_time)[0]
        assert np.isnan(from_records) or from_records <= run.propagation_pressure
    # On the fine records (2 s apart) the watch's value is the records' highest in its
    # window to within the sawtooth: the largest change from one record to the next there.
    window = (fine.time > fine.breakdown_time) & (fine.time <= np.nan_to_num(fine.outline_time, nan=np.inf) + np.diff(fine.time).max())
    sawtooth = np.abs(np.diff(fine.well_pressure[window])).max()
    from_records = propagation_peak(fine.time, fine.well_pressure, fine.breakdown_time, fine.breakdown_pressure,
                                    fine.outline_time)[0]
    assert fine.propagation_pressure - from_records <= sawtooth
    # A coarse record falls on a fine one's flow step: the same value.
    common = np.isin(fine.time, coarse.time)
    np.testing.assert_array_equal(fine.well_pressure[common], coarse.well_pressure[np.isin(coarse.time, fine.time)])
    watch = BreakdownWatch()
    for t, p in enumerate([1.0, 2.0, 3.0, 2.9, 3.5, 3.6, 2.0]):
        watch.see(t, p, t >= 4)
    assert watch.broke_down and (watch.peak_pressure, watch.peak_time, watch.peak_index) == (3.6, 5, 5)


def test_propagation_pressure_is_the_second_peak_of_a_curve():
    """A synthetic curve: the rise to breakdown at 10 MPa (t 10 s), a 3 % drop as the first
    crack's pore joins the well, a climb to the second peak, 12.5 MPa at t 16 s, while the
    fracture grows, a fall, and once the fracture reaches the outline (t 30 s) a later
    swing up to 13 MPa that drives no fracture.  Breakdown stays the first peak; the
    propagation pressure is the second, from the watch fed the curve point by point and
    from propagation_peak on the same curve read as records; with the window left open
    to the end the later swing would be taken (so the outline matters); a curve that only
    falls after breakdown gives its first pressure after the drop."""
    t = np.arange(0.0, 40.01, 0.5)
    rise = 4.0 + 0.6 * t                                        # to 10 MPa at 10 s
    second = 9.7 + 2.8 * np.exp(-((t - 16.0) / 3.0) ** 2)        # 12.5 MPa at 16 s
    later = 6.0 + 7.0 * np.exp(-((t - 36.0) / 1.5) ** 2)         # 13 MPa at 36 s, after the outline
    p = np.where(t <= 10.0, rise, np.where(t < 30.0, second, later)) * 1e6
    p[t == 10.5] = 9.7e6                                         # the drop at breakdown
    breakdown, propagation = _watch_curve(t, p, cracked_from=8.0, outline_from=30.0)
    assert (breakdown.peak_pressure, breakdown.peak_time) == (10e6, 10.0)
    assert (propagation.pressure, propagation.time, propagation.outline_time) == (12.5e6, 16.0, 30.0)
    assert propagation.window_end == "outline"
    assert propagation_peak(t, p, 10.0, 10e6, 30.0) == (12.5e6, 16.0)
    assert propagation_peak(t, p, 10.0, 10e6) == (pytest.approx(13e6), 36.0)          # no outline: the later swing
    assert propagation_peak(t, p, 10.0, 10e6, float("nan")) == propagation_peak(t, p, 10.0, 10e6)
    falling = np.where(t <= 10.0, rise, 9.0 - 0.1 * (t - 10.0)) * 1e6
    assert propagation_peak(t, falling, 10.0, 10e6, 30.0) == (pytest.approx(8.95e6), 10.5)
    assert np.isnan(propagation_peak(t, p, float("nan"), float("nan"))[0])            # never broke down
    with pytest.raises(ValueError, match="1-D of one length"):
        propagation_peak(t, p[:-1], 10.0, 10e6)


def _watch_curve(t, p, cracked_from, outline_from=np.inf, pore_pressure=4e6):
    """Feed a pressure curve (Pa at s) to the two watches as injection_test does: cracks
    at the well from ``cracked_from`` s, the fracture at the outline from ``outline_from``."""
    from dem.lab.injection import PropagationWatch

    breakdown, propagation = BreakdownWatch(), PropagationWatch()
    for time, pressure in zip(t, p):
        if not breakdown.broke_down:
            breakdown.see(time, pressure, time >= cracked_from)
            if not breakdown.broke_down:
                continue
            propagation.start()
        propagation.follow(time, pressure, breakdown.peak_pressure, pore_pressure, lambda: time >= outline_from)
    return breakdown, propagation


def test_propagation_window_starts_at_the_drop_on_records_as_in_the_watch():
    """Between the peak and the drop (a fall smaller than BREAKDOWN_DROP) the watch is
    not open yet: on 5, 10, 9.95, 9.85 MPa both give 9.85 (the first below 0.99 Pb)."""
    t, p = np.arange(4.0), np.array([5.0, 10.0, 9.95, 9.85]) * 1e6
    breakdown, propagation = _watch_curve(t, p, cracked_from=0.0)
    assert (breakdown.peak_pressure, breakdown.peak_time) == (10e6, 1.0)
    assert (propagation.pressure, propagation.time) == (9.85e6, 3.0)
    assert propagation_peak(t, p, 1.0, 10e6) == (9.85e6, 3.0)
    # No sample below the drop yet: nothing to read.
    assert np.isnan(propagation_peak(t[:3], p[:3], 1.0, 10e6)[0])
    # Records that missed the drop (the watch saw it between them): a record above Pb
    # can only come after it, and opens the window; 9.95 still does not count.
    skipped = np.array([5.0, 10.0, 9.95, 11.0, 10.5]) * 1e6
    assert propagation_peak(np.arange(5.0), skipped, 1.0, 10e6) == (11e6, 3.0)
    assert propagation_peak(np.arange(3.0), skipped[[0, 1, 2]], 1.0, 10e6)[0] != 9.95e6


def test_propagation_window_closes_when_the_well_drains():
    """The DRAINED rule: after breakdown at 10 MPa (P0 4 MPa) the well falls to P0; the
    window closes at the first pressure at or below P0 + 0.1 (Pb - P0) = 4.6 MPa, with
    window_end "drained", and a later swing (9.5 MPa) is not taken."""
    from dem.lab.injection import drained_level

    assert drained_level(10e6, 4e6) == pytest.approx(4.6e6)
    t = np.arange(8.0)
    p = np.array([5.0, 10.0, 8.0, 9.0, 6.0, 4.55, 9.5, 4.0]) * 1e6
    _, propagation = _watch_curve(t, p, cracked_from=0.0)
    assert (propagation.pressure, propagation.time) == (9e6, 3.0)
    assert (propagation.outline_time, propagation.window_end) == (5.0, "drained")
    assert not propagation.watching
    # 4.65 MPa is above the level: the window stays open, takes the swing and closes at 4.0.
    p[5] = 4.65e6
    _, later = _watch_curve(t, p, cracked_from=0.0)
    assert (later.pressure, later.outline_time, later.window_end) == (9.5e6, 7.0, "drained")


def test_reached_outline():
    """A crack of the cluster within ``distance`` of any of the four walls has reached the
    outline; one farther in, or a crack near a wall but not in the cluster, has not."""
    from dem.lab.injection import reached_outline

    walls = np.array([[0.0, 5.0], [10.0, 5.0], [5.0, 0.0], [5.0, 8.0]])  # left, right, bottom, top
    xy = np.array([[5.0, 4.0], [9.2, 4.0], [5.0, 7.5], [0.5, 4.0]])
    assert not reached_outline(xy[:1], [True], walls, 1.0)
    assert reached_outline(xy[:2], [True, True], walls, 1.0)          # 0.8 m from the right wall
    assert not reached_outline(xy[:2], [True, True], walls, 0.5)
    assert reached_outline(xy[[0, 2]], [True, True], walls, 0.5)      # 0.5 m from the top
    assert not reached_outline(xy[[0, 3]], [True, False], walls, 1.0)  # near the left wall, not in the cluster
    assert not reached_outline(np.zeros((0, 2)), np.zeros(0, bool), walls, 1.0)


def test_every_broken_bond_gets_a_flow_step_before_the_next_undrained_step(monkeypatch):
    """A broken bond changes the pore network, and only a flow step rebuilds it: with
    ``flow_on_crack`` (injection_test's setting) no undrained step runs on a network
    older than the last crack, so the fluid reaches a crack within ``couple_every``
    steps, not up to ``flow_every`` (at 0.40 s flow steps on paper 2's base model the
    first crack's pressure drop fell inside one step and Pb was read 2.3 MPa later).
    The watch is shown the well pressure after every coupling step, undrained or flow."""
    from dem.fluid.coupling import PoreFluid
    from dem.lab.injection import injection_test

    stale, relaxed, seen = [], [], []
    relax, see = PoreFluid.relax, BreakdownWatch.see

    def watched_relax(self, dt):
        if self.well is not None and self.well.rate:
            relaxed.append(self.sim.n_cracks)
            stale.append(self.sim.n_cracks != self._cracks_at_flow)
        relax(self, dt)

    def counted_see(self, time, pressure, cracks_at_well):
        seen.append(time)
        return see(self, time, pressure, cracks_at_well)

    monkeypatch.setattr(PoreFluid, "relax", watched_relax)
    monkeypatch.setattr(BreakdownWatch, "see", counted_see)
    run = injection_test("coal", n=600, injection_time=60.0, records=20, keep=True)
    assert run.broke_down and run.n_cracks > 0
    assert relaxed[-1] > relaxed[0]  # bonds broke during the undrained steps watched
    assert not any(stale)
    # Nine undrained steps to a flow step (couple_every 5, flow_every 50): up to
    # breakdown the watch saw those too, not only the flow steps' pressures.
    seen = np.array(seen)
    assert np.sum(seen <= run.breakdown_time) > 5 * run.breakdown_time / (50 * run.fluid.sim.dt * run.time_scale)
    assert run.fluid_mass_error < 1e-6


def test_field_clock_is_piecewise_linear():
    """The field time of a run whose time scale changes: (t - t0) S on the first piece, to
    the bit, then each piece from where the last left off."""
    from dem.lab.injection import FieldClock

    clock = FieldClock(2.0, 100.0)
    t = np.array([2.0, 2.5, 3.0])
    np.testing.assert_array_equal(clock(t), (t - 2.0) * 100.0)
    clock.change(3.0, 33.0)          # field time 100 s from here on at S 33
    clock.change(4.0, 100.0)         # 133 s
    assert clock(3.5) == pytest.approx(100.0 + 0.5 * 33.0)
    assert clock(5.0) == pytest.approx(133.0 + 100.0)
    np.testing.assert_allclose(clock(np.array([2.5, 3.5, 5.0])), [50.0, 116.5, 233.0])


def test_a_slower_time_scale_while_the_fracture_grows():
    """``propagation_time_scale``: S' while the fracture grows (from breakdown until the
    watch closes), S before and after.  The records in that window are
    S / S' times closer in field time (the same steps per record), the run still ends at
    the injection time, the ledger closes, and breakdown and propagation come in order.
    A propagation time scale above S, or not positive, is refused."""
    from dem.lab.injection import FAST_DISCS, injection_test

    run = injection_test("coal", n=FAST_DISCS, injection_time=150.0, records=40, time_scale=100.0,
                         propagation_time_scale=25.0)
    assert run.broke_down and run.window_end is not None
    spacing = np.diff(run.time)
    # S before breakdown and again once the window has closed: the same record spacing.
    before = spacing[run.time[1:] <= run.breakdown_time]
    after = spacing[run.time[:-1] >= run.outline_time][:-1]  # the last record stops at the injection time
    assert len(before) and len(after)
    np.testing.assert_allclose(after, before[0], rtol=1e-9)
    inner = spacing[:-1]  # the last record stops at the injection time
    assert inner.max() / inner.min() == pytest.approx(4.0, rel=0.02)
    assert abs(run.time[-1] - 150.0) < spacing.max()
    assert np.all(spacing > 0) and run.fluid_mass_error < 1e-6
    for bad in (200.0, 0.0, -1.0):
        with pytest.raises(ValueError, match="propagation_time_scale"):
            injection_test("coal", n=80, injection_time=1.0, propagation_time_scale=bad)


#: The stopped-run test's point well (FAST_DISCS, base loads): it breaks down within
#: this time (s), records this many.
STOP_TEST_TIME, STOP_TEST_RECORDS = 60.0, 40


def test_a_run_stopped_after_breakdown_is_the_whole_run_up_to_the_stop(tmp_path):
    """``stop_after_breakdown``: the loop ends that long (field s) after the breakdown
    drop and nothing before it changes.  A point well stopped 2 s after its drop has the
    breakdown pressure and time of the run that goes on, to the bit, and its records
    are that run's up to the stop (the last one is the stop's); the stop comes after
    the drop, before the injection time.  It fails if the stop, or its check, changes
    a step.  A run cut short past the drop resumes to the same stop; a negative or
    infinite stop is refused."""
    from dem.lab.injection import FAST_DISCS, injection_test

    args = dict(n=FAST_DISCS, well_radius=0.0, injection_time=STOP_TEST_TIME, records=STOP_TEST_RECORDS)
    whole = injection_test("coal", **args)
    stopped = injection_test("coal", **args, stop_after_breakdown=2.0)
    assert whole.broke_down and stopped.broke_down and stopped.stop_after_breakdown == 2.0
    assert (stopped.breakdown_pressure, stopped.breakdown_time) == (whole.breakdown_pressure, whole.breakdown_time)
    k = len(stopped.time) - 1
    assert 2 <= k < len(whole.time) - 1
    for name in ("time", "well_pressure", "injected", "cracks"):
        np.testing.assert_array_equal(getattr(stopped, name)[:k], getattr(whole, name)[:k])
    # The stop is counted from the drop (after the peak, the same in both runs), and it
    # comes at the first flow step from drop + 2 s on: within one record's interval,
    # of which a flow step is a part.
    drop = stopped.breakdown_drop_time
    assert drop == whole.breakdown_drop_time and drop > stopped.breakdown_time
    assert 0.0 <= stopped.time[-1] - (drop + 2.0) <= np.diff(whole.time).max()
    assert stopped.time[-1] < whole.time[-1]
    assert stopped.fluid_mass_error < 1e-6
    # Cut short after the drop, before the stop, and resumed from its checkpoint: the
    # stopped run's records to the bit; resumed once more from the checkpoint written at
    # the stop, nothing is run again.
    path = tmp_path / "stopped.pickle"

    class Cut(Exception):
        pass

    def cut_after_the_drop(state):
        if state["time"] > drop + 0.5:
            raise Cut

    with pytest.raises(Cut):
        injection_test("coal", **args, stop_after_breakdown=2.0, checkpoint=path, checkpoint_every=1,
                       monitor=cut_after_the_drop)
    for _ in range(2):
        resumed = injection_test("coal", **args, stop_after_breakdown=2.0, checkpoint=path, checkpoint_every=1)
        assert resumed.seconds["specimen"] == 0.0
        for name in ("time", "well_pressure", "injected", "cracks"):
            np.testing.assert_array_equal(getattr(resumed, name), getattr(stopped, name))
        assert (resumed.breakdown_pressure, resumed.breakdown_drop_time) == (stopped.breakdown_pressure, drop)
    for bad in (-1.0, np.inf, np.nan):
        with pytest.raises(ValueError, match="stop_after_breakdown"):
            injection_test("coal", n=80, injection_time=1.0, stop_after_breakdown=bad)


def test_fracture_geometry_of_a_straight_crack():
    """Cracks every 0.5 m along a line at 30 degrees through the well, from -4 to +6 m:
    half-length (4 + 6) / 2, angle 30; stray cracks far away are not in the cluster."""
    s = np.arange(-4.0, 6.01, 0.5)
    direction = np.array([np.cos(np.radians(30)), np.sin(np.radians(30))])
    cracks = np.vstack([10.0 + s[:, None] * direction, [[40.0, 40.0], [41.0, 40.0]]])
    half, angle = fracture_geometry(cracks, (10.0, 10.0), link=0.75, start_radius=1.0)
    assert half == pytest.approx(5.0, rel=1e-9)
    assert angle == pytest.approx(30.0, abs=1e-9)
    assert fracture_geometry(np.zeros((0, 2)), (0, 0), 1.0, 1.0)[0] == 0.0


def test_cracks_whose_bonds_share_a_disc_are_one_fracture():
    """Broken bonds 2 m apart along x, beyond the 1 m link, are one fracture when each
    shares a disc with the next (a fracture winding between discs); without the pairs
    only the crack at the well counts.  The fracture has one wing, 10 m: half-length 5 m."""
    cracks = np.column_stack([np.arange(0.0, 10.1, 2.0), np.zeros(6)])
    pairs = np.column_stack([np.arange(6), np.arange(1, 7)])  # bond k joins discs k, k + 1
    assert fracture_geometry(cracks, (0.0, 0.0), link=1.0, start_radius=0.5)[0] == 0.0
    half, angle = fracture_geometry(cracks, (0.0, 0.0), link=1.0, start_radius=0.5, crack_pairs=pairs)
    assert half == pytest.approx(5.0) and angle == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="crack_pairs"):
        fracture_geometry(cracks, (0.0, 0.0), 1.0, 0.5, crack_pairs=pairs[:3])


def test_the_half_length_of_a_growing_fracture_never_falls():
    """A fracture grows one wing first, along x from the well to 10 m, then the other
    wing from -0.5 m to -4 m: the half-length is half the tip-to-tip length, 5 m with one
    wing (its other tip at the well), and it grows by half of each new crack's reach as
    the second wing comes (until procedure 7 a missing wing was left out of the mean: 10
    m with one wing, then (10 + 0.5) / 2 = 5.25 m when the second wing's first crack came,
    the jump seen on the field model).  Replayed crack by crack as injection_test
    replays its records, it never falls."""
    first = np.column_stack([np.arange(0.5, 10.01, 0.5), np.zeros(20)])
    second = np.column_stack([-np.arange(0.5, 4.01, 0.5), np.zeros(8)])
    cracks = np.vstack([first, second])
    halves = [fracture_geometry(cracks[:k], (0.0, 0.0), link=0.75, start_radius=1.0)[0]
              for k in range(1, len(cracks) + 1)]
    assert halves[0] == pytest.approx(0.25)             # one crack 0.5 m out: one wing of 0.5 m
    assert halves[19] == pytest.approx(5.0)             # one wing of 10 m
    assert halves[20] == pytest.approx(5.25)            # and the other's first crack, 0.5 m
    assert halves[-1] == pytest.approx(7.0)             # (10 + 4) / 2
    assert np.all(np.diff(halves) >= 0)


def test_hubbert_willis_data_give_its_coefficients():
    """The regression of Eq. 10's form recovers a = 1, c = 3 from Hubbert-Willis values
    on Table 4's design, and the paper's own fit approximately from its own Pb."""
    st, s2 = np.array([r[3] for r in TABLE4]), np.array([r[2] for r in TABLE4])
    s1, p0 = np.array([r[1] * r[2] for r in TABLE4]), np.array([r[4] for r in TABLE4])
    a, c, r = regression(st, s1, s2, p0, st - s1 + 3 * s2 - p0)
    assert (a, c, r) == pytest.approx((1.0, 3.0, 1.0), abs=1e-9)
    a, c, r = regression(st, s1, s2, p0, np.array([row[5] for row in TABLE4]))
    assert a == pytest.approx(6.985, rel=0.15) and c == pytest.approx(5.713, rel=0.1) and r > 0.9


def test_tensile_strength_scales_the_bonds():
    base = coal_injection_material(50.0)
    stronger = coal_injection_material(50.0, tensile_strength=2.74e6)
    assert stronger.tensile_strength / base.tensile_strength == pytest.approx(2.0, rel=1e-2)
    assert stronger.cohesion / base.cohesion == pytest.approx(bond_strength_scale(2.74e6))
    with pytest.raises(ValueError, match="tensile_strength"):
        bond_strength_scale(-1.0)
    assert coal_injection_material(50.0).r_min == pytest.approx(0.42)


def test_rectangular_sample():
    """``size=(width, height)`` lays out a rectangle at the paper's radii (the disc count
    grows with the area: 4.5x the 50 m square's on the field's 150 m x 75 m); one side is
    a square, as before; bad sizes name the argument."""
    from dem.lab.injection import PAPER_R_MIN, _drilled_specimen, sample_size

    square, field = coal_injection_material(50.0), coal_injection_material((150.0, 75.0))
    assert square.uniaxial_size == (50.0, 50.0) and field.uniaxial_size == (150.0, 75.0)
    assert square.r_min == field.r_min == PAPER_R_MIN
    assert field.uniaxial_discs / square.uniaxial_discs == pytest.approx(4.5, rel=0.01)
    # About n discs on the rectangle: the radii scale, the shape stays.
    small = coal_injection_material((20.0, 10.0), n=150)
    assert small.uniaxial_size == (20.0, 10.0) and small.uniaxial_discs == pytest.approx(150, rel=0.05)
    sim, centre, well_radius = _drilled_specimen(small, 0, None)
    width = sim.wall_point[1, 0] - sim.wall_point[0, 0]
    height = sim.wall_point[3, 1] - sim.wall_point[2, 1]
    assert width / height == pytest.approx(2.0, rel=0.05)
    assert centre == pytest.approx((width / 2, height / 2), rel=0.05)
    # The hole: no disc centre within the well radius of the centre.
    assert np.hypot(*(sim.x - np.asarray(centre)).T).min() > well_radius
    for bad in ((150.0, -75.0), (150.0, 75.0, 1.0), 0.0, (np.nan, 75.0), "50"):
        with pytest.raises(ValueError, match="size must be"):
            sample_size(bad)


def test_a_point_well_injects_into_the_pore_at_the_centre(capsys):
    """``--well-radius 0``: no disc is taken out (the drilled default takes the hole's
    discs out), the well breaks down with cracks at it, the domains keep Euler's count
    and the ledger closes; the JSON says which well ran.  With ``--stop-after-breakdown
    2`` the run ends 2 s after the drop, with the same breakdown pressure."""
    from dem.lab.injection import FAST_DISCS, _drilled_specimen

    material = coal_injection_material(50.0, FAST_DISCS)
    point, centre, radius = _drilled_specimen(material, 0, 0.0)
    drilled, _, hole = _drilled_specimen(material, 0, None)
    assert radius == 0.0 and len(point.radius) > len(drilled.radius)
    assert np.hypot(*(point.x - np.asarray(centre)).T).min() < hole  # discs where the hole would be
    assert main(["injection", "--fast", "--s1", "9.36e6", "--s2", "7.2e6", "--pore-pressure", "4e6",
                 "--rate", "8.676", "--time", "60", "--well-radius", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["well_radius"] == 0.0 and out["n_discs"] == len(point.radius)
    assert out["broke_down"] and out["n_cracks"] > 0 and 4e6 < out["breakdown_pressure"]
    assert out["n_domains"] == out["n_contacts"] - out["n_discs"] + out["n_components"]
    assert out["fluid_mass_error"] < 1e-6
    assert out["stop_after_breakdown"] is None and out["simulated_time"] >= 60.0  # ran its whole time
    assert main(["injection", "--fast", "--s1", "9.36e6", "--s2", "7.2e6", "--pore-pressure", "4e6",
                 "--rate", "8.676", "--time", "60", "--well-radius", "0", "--stop-after-breakdown", "2",
                 "--json"]) == 0
    stopped = json.loads(capsys.readouterr().out)
    assert stopped["stop_after_breakdown"] == 2.0 and stopped["breakdown_pressure"] == out["breakdown_pressure"]
    assert out["breakdown_drop_time"] + 2.0 <= stopped["simulated_time"] < out["simulated_time"]


def test_injection_command_passes_the_propagation_time_scale(capsys):
    """--propagation-time-scale reaches injection_test: the JSON names it, and the run
    (S' 25 from breakdown) ends at the injection time with the ledger closed."""
    assert main(["injection", "--fast", "--s1", "9.36e6", "--s2", "7.2e6", "--pore-pressure", "4e6",
                 "--rate", "8.676", "--time", "30", "--propagation-time-scale", "25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["propagation_time_scale"] == 25.0 and out["time_scale"] == 100.0
    assert out["simulated_time"] == pytest.approx(30.0, abs=2.0) and out["fluid_mass_error"] < 1e-6


@pytest.mark.parametrize("size, message", [(["150", "75", "1"], "--size"), (["150", "0"], "size")])
def test_injection_bad_rectangle(size, message, capsys):
    argv = ["injection", "--fast", "--s1", "9e6", "--s2", "7e6", "--pore-pressure", "4e6", "--rate", "8.676",
            "--time", "400", "--size", *size]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_fast_injection_on_a_rectangle(capsys):
    """--size W H: the fast model on a 2:1 rectangle runs, keeps Euler's count and the
    ledger, and its well (at the centre) breaks down.  (400 s: with intact bonds kept
    shut in tension the well's pressure rises until ~220 s, to ~19 MPa; it stalled at
    ~14 MPa and broke down at ~150 s while their stretch leaked.)"""
    assert main(["injection", "--fast", "--size", "100", "50", "--s1", "13.88e6", "--s2", "9.25e6",
                 "--pore-pressure", "6.64e6", "--tensile-strength", "2e6", "--rate", "10.48", "--time", "400",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["broke_down"] and 6.64e6 < out["breakdown_pressure"] < 45e6
    assert out["n_domains"] == out["n_contacts"] - out["n_discs"] + out["n_components"]
    assert out["fluid_mass_error"] < 1e-6
    assert 250 < out["n_discs"] < 350


def test_an_interrupted_injection_resumes_from_its_checkpoint(tmp_path):
    """A run stopped at its third record (checkpoints every two records: the last one
    written at the first) and started again with the same arguments continues from
    the checkpoint (no specimen made, no stresses installed) and ends with the pressure
    and crack histories of a run never stopped, to the last bit; a checkpoint of other
    arguments is refused."""
    from dem.lab.injection import injection_test

    args = dict(n=80, injection_time=40.0, records=4, s1=9.36e6, s2=7.2e6, pore_pressure=4e6)
    whole = injection_test(**args)
    path = tmp_path / "run.pickle"

    class Stop(Exception):
        pass

    def stop_after_third(state):
        if state["time"] > 0.7 * args["injection_time"]:
            raise Stop

    with pytest.raises(Stop):
        injection_test(**args, checkpoint=path, checkpoint_every=2, monitor=stop_after_third)
    assert path.exists()
    resumed = injection_test(**args, checkpoint=path, checkpoint_every=2)
    assert resumed.seconds["specimen"] == 0.0 and resumed.seconds["install"] == 0.0
    np.testing.assert_array_equal(resumed.time, whole.time)
    np.testing.assert_array_equal(resumed.well_pressure, whole.well_pressure)
    np.testing.assert_array_equal(resumed.cracks, whole.cracks)
    np.testing.assert_array_equal(resumed.half_length, whole.half_length)
    # The half-length history, one per record, ends at the run's half-length.
    assert len(whole.half_length) == len(whole.time) and whole.half_length[-1] == whole.fracture_half_length
    assert resumed.fluid_mass_error == whole.fluid_mass_error
    with pytest.raises(ValueError, match="other arguments"):
        injection_test(**dict(args, s2=7.3e6), checkpoint=path)


def test_the_in_situ_stresses_reach_the_rock():
    """The box walls stand for the far field, so they hold the sample by normal forces
    alone.  Statics of the whole sample then fixes what its contacts carry:
    ``sum over contacts of l (x) f = sum over walls of x (x) f_wall + sum of x (x) f_fluid``
    (branch vectors ``l``, disc centres ``x``).  Checked to 1 % at the end of the stress
    installation, with the walls' normal forces ``k_n overlap`` alone.  With the coal's
    friction on the walls (procedure 3) their shear held the sample like a silo's: the
    identity missed by 16 % here (300 discs), and on 1000 discs the contacts carried 0.73
    of s - P0 on both axes (0.86-0.88 frictionless: the rest is the centres' arm to the
    walls and the fluid's push on the outer discs)."""
    from dem.lab.injection import FAST_DISCS, injection_test

    seen = {}

    def monitor(state):
        if seen:
            return
        sim = state["fluid"].sim
        pairs, forces, _, _ = sim.pair_forces()
        contacts = -np.einsum("ka,kb->ab", forces, sim.x[pairs[:, 1]] - sim.x[pairs[:, 0]])
        centred = sim.x - sim.x.mean(axis=0)
        walls = np.zeros_like(sim.x)
        for w in range(4):
            overlap = np.maximum(sim.radius - (sim.x - sim.wall_point[w]) @ sim.wall_normal[w], 0.0)
            walls += (sim.wall_law.normal_stiffness * overlap)[:, None] * sim.wall_normal[w]
        outside = np.einsum("ka,kb->ab", centred, walls + sim.external)
        seen.update(contacts=np.diag(contacts), outside=np.diag(outside), wall_shear=np.abs(sim.wall_shear).max(),
                    servo=[s.stress(sim) / s.target_stress for s in state["servos"]])

    injection_test("coal", n=FAST_DISCS, injection_time=1.0, records=2, monitor=monitor)
    assert seen["wall_shear"] == 0.0
    assert np.all(np.abs(np.array(seen["servo"]) - 1) <= 0.05)  # installed
    assert np.allclose(seen["contacts"], seen["outside"], rtol=0.01, atol=0)


def _checkpoint_keys(monkeypatch) -> dict:
    """The keys ``injection_test`` reads its checkpoints under, by file name: a spy on
    ``dem.lab.injection._load_checkpoint`` for the rest of the test."""
    from dem.lab import injection

    keys = {}
    load = injection._load_checkpoint

    def spy(path, key):
        keys[path.name] = key
        return load(path, key)

    monkeypatch.setattr(injection, "_load_checkpoint", spy)
    return keys


def test_the_fluid_lag_reaches_the_pore_fluid_and_the_checkpoint_key(tmp_path, monkeypatch):
    """``injection_test(fluid_lag=True)`` hands the option to its PoreFluid, and its
    checkpoint is written under a key of its own: a lag-off checkpoint is refused by a
    run with the lag.  With the lag off the key is the one without the option (the lag
    adds one element at its end, off adds none): checkpoints written before the option
    still resume."""
    from dem.lab import injection

    keys = _checkpoint_keys(monkeypatch)
    args = dict(n=80, injection_time=1.0, records=2, keep=True)
    runs = {lag: injection.injection_test(**args, fluid_lag=lag, checkpoint=tmp_path / f"lag_{lag}.pickle")
            for lag in (False, True)}
    assert runs[True].fluid.fluid_lag is True and runs[False].fluid.fluid_lag is False
    assert (tmp_path / "lag_False.pickle").exists()
    off, on = keys["lag_False.pickle"], keys["lag_True.pickle"]
    assert on != off and on == off[:-1] + ", True)"
    with pytest.raises(ValueError, match="other arguments"):
        injection.injection_test(**args, fluid_lag=True, checkpoint=tmp_path / "lag_False.pickle")


def test_the_opening_factor_keys_its_checkpoint_apart(tmp_path, monkeypatch):
    """A pipe law with ``opening_factor`` below 1 writes its checkpoint under a key of
    its own, and the default law's key does not name the option (its repr leaves the
    field out), so checkpoints written before the option still resume."""
    from dataclasses import replace

    from dem.lab import injection

    keys = _checkpoint_keys(monkeypatch)
    args = dict(n=80, injection_time=1.0, records=2)
    slow = replace(injection.COAL_PIPES, opening_factor=0.5)
    injection.injection_test(**args, checkpoint=tmp_path / "default.pickle")
    injection.injection_test(**args, pipes=slow, checkpoint=tmp_path / "slow.pickle")
    default, other = keys["default.pickle"], keys["slow.pickle"]
    assert "opening_factor" not in default
    assert other == default[:-1] + ", ('opening_factor', 0.5))"
    with pytest.raises(ValueError, match="other arguments"):
        injection.injection_test(**args, pipes=slow, checkpoint=tmp_path / "default.pickle")


def test_the_design_names_a_well_seed_and_time_only_when_given(monkeypatch):
    """``orthogonal_design(well_radius=, seed=, time=)`` puts each option in every run's
    parameters only when given, so the records of runs made before the options (the
    drilled hole, seed 0, 400 s) keep their keys and resume."""
    from types import SimpleNamespace

    from dem import papers
    from dem.lab import injection

    seen = []
    monkeypatch.setattr(injection, "injection_sweep",
                        lambda jobs, **kw: seen.append(jobs) or SimpleNamespace(results=[{}] * len(jobs)))
    papers.orthogonal_design(fast=True)
    papers.orthogonal_design(fast=True, well_radius=0.0, seed=3, time=60.0)
    plain, point = seen
    assert len(plain) == len(point) == len(papers.FAST_RUNS)
    assert not any({"well_radius", "seed", "time"} & set(job) for job in plain)
    assert all(job["well_radius"] == 0.0 and job["seed"] == 3 and job["time"] == 60.0 for job in point)
    assert [{k: v for k, v in job.items() if k not in ("well_radius", "seed", "time")} for job in point] == plain


def _lattice_pore_fluid(lattice, centre_in_s, well_radius_in_s=0.0, remove_in_s=None, well=True):
    """A :class:`PoreFluid` on 8 x 8 touching equal discs (r 1 mm, spacing s = 2 r) of a
    square or hexagonal lattice, fixed, with a well at ``centre_in_s`` (in units of s;
    the hexagonal lattice's y in units of its row height s sqrt 3 / 2) of radius
    ``well_radius_in_s`` s; the disc at ``remove_in_s`` (square lattice) taken out."""
    from dem.contact import LinearContact
    from dem.fluid.coupling import PoreFluid, Well
    from dem.fluid.verification import VERIFICATION_PIPES
    from dem.gallery import hexagonal_packing, square_packing
    from dem.simulation import Simulation

    r = 1e-3
    x, radius, s = (square_packing if lattice == "square" else hexagonal_packing)(8, 8, radius=r)
    row = s if lattice == "square" else s * np.sqrt(3) / 2
    if remove_in_s is not None:
        keep = np.hypot(x[:, 0] - remove_in_s[0] * s, x[:, 1] - remove_in_s[1] * s) > 0.1 * s
        x, radius = x[keep], radius[keep]
    sim = Simulation(x, radius * (1 + 1e-6), LinearContact(1e6, 1e6), fixed=np.ones(len(radius), bool),
                     overlap_tolerance=np.inf)
    centre = (centre_in_s[0] * s, centre_in_s[1] * row)
    return PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=0.0,
                     well=Well(centre, well_radius_in_s * s, rate=0.0) if well else None)


@pytest.mark.parametrize("lattice, centre, remove, triangles, discs, area_per_r2", [
    ("square", (3.5, 3.5), None, 2, 4, 4 - np.pi),           # a square cell: two triangles
    # The downward triangle between rows 3 and 4 (row 3 is the offset row): its centroid.
    ("hexagonal", (3.5, 3 + 2 / 3), None, 1, 3, np.sqrt(3) - np.pi / 2),  # a three-disc pore
    # The disc at (4 s, 4 s) taken out: its four cells are one pore of 8 discs, 6
    # triangles, 4 s^2 less four quarter and four half discs, (16 - 3 pi) r^2 ...
    ("square", (3.5, 3.5), (4, 4), 6, 8, 16 - 3 * np.pi),
    # ... while a cell away from the hole is still one cell.
    ("square", (2.5, 2.5), (4, 4), 2, 4, 4 - np.pi),
])
def test_well_pore_of_a_point_well_on_a_lattice(lattice, centre, remove, triangles, discs, area_per_r2):
    """:func:`well_pore` of a point well in one pore of touching equal discs (r 1 mm):
    the pore's triangles, the discs round it and its area, the polygon less the disc
    sectors ((4 - pi) r^2 for a square cell, (sqrt 3 - pi / 2) r^2 for a three-disc
    pore, (16 - 3 pi) r^2 for the four cells round a missing disc).  A well read from
    another pore than the one holding its centre (the pore beside a missing disc
    against a plain cell), or a count of the triangles' corners with repeats, would
    fail it."""
    from dem.lab.injection import well_pore

    pore = well_pore(_lattice_pore_fluid(lattice, centre, remove_in_s=remove))
    assert (pore["triangles"], pore["discs"]) == (triangles, discs)
    np.testing.assert_allclose(pore["area"], area_per_r2 * 1e-6, rtol=1e-4)


def test_well_pore_of_a_well_of_finite_radius():
    """A well of radius 1.2 s at a square cell's centre merges every triangle whose
    centroid lies within 1.2 s (14 here, round 14 discs) into one domain; each right
    triangle of the lattice holds 2 r^2 less its sectors (pi / 2) r^2, so the area is
    14 (4 - pi) / 2 r^2 whichever diagonals the triangulation took.  A well_pore that
    read one pore instead of the merged domain would fail it."""
    from dem.lab.injection import well_pore

    pore = well_pore(_lattice_pore_fluid("square", (3.5, 3.5), well_radius_in_s=1.2))
    assert (pore["triangles"], pore["discs"]) == (14, 14)
    np.testing.assert_allclose(pore["area"], 14 * (4 - np.pi) / 2 * 1e-6, rtol=1e-4)


def test_well_pore_of_a_well_open_to_the_far_field_and_of_no_well():
    """Zeros for a well whose face has joined the unbounded face round the sample (no
    domain of its own: the last domain's volume would be read otherwise); one clear
    error for a pore fluid with no well."""
    from dem.lab.injection import well_pore

    fluid = _lattice_pore_fluid("square", (3.5, 3.5))
    fluid.pores.extra["well"] = -1  # as after a fracture from the well reached the outline
    assert fluid.well_open
    assert well_pore(fluid) == dict(triangles=0, discs=0, area=0.0)
    with pytest.raises(ValueError, match="well_pore needs a PoreFluid with a well"):
        well_pore(_lattice_pore_fluid("square", (3.5, 3.5), well=False))


def _field_seeds_script():
    """``benchmarks/injection_field_seeds.py`` as a module (benchmarks is no package)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "injection_field_seeds.py"
    spec = importlib.util.spec_from_file_location("injection_field_seeds", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _seed_record(script, seed, n_discs, pb, args):
    """A record as ``run_one`` writes it (the fields the report reads)."""
    return dict(script.run_key("base", seed, 0.0, args), breakdown_pressure=pb, hubbert_willis=9.61e6,
                broke_down=True, n_discs=n_discs, pore=dict(triangles=2, discs=4, area=0.1),
                fracture_half_length=5.0, fracture_angle=1.0, n_cracks=10, cpu_seconds=1.0, breakdown_time=2.0,
                simulated_time=60.0)


def test_field_seeds_counts_a_run_once_and_keeps_its_checkpoint_till_recorded(tmp_path, monkeypatch, capsys):
    """``injection_field_seeds.py``: a run recorded twice (two processes on one seed)
    counts once in the report, the header gives the records' disc counts min-max, the
    checkpoint's name holds the time scale and the record count, and the checkpoint
    outlives a failure to write the record (a kill there would lose the run) but not the
    written record."""
    import argparse
    import builtins

    script = _field_seeds_script()
    record_path, out = tmp_path / "base.jsonl", str(tmp_path / "out")
    args = argparse.Namespace(time=60.0, records=200, time_scale=100.0, checkpoint_dir=out)
    with open(record_path, "w") as f:
        for seed, n_discs, pb in ((0, 2104, 20e6), (0, 2104, 30e6), (1, 2140, 40e6)):
            f.write(json.dumps(_seed_record(script, seed, n_discs, pb, args)) + "\n")
    common = ["--case", "base", "--well-radius", "0", "--record", str(record_path), "--checkpoint-dir", out]
    script.main(common + ["--seeds", "0", "1", "--report-only"])
    text = capsys.readouterr().out
    assert "2104-2140 discs" in text
    assert "n 2, Pb mean 30.00 MPa" in text  # seed 0's first record (20) and seed 1's (40)

    def run_one(case, seed, radius, run_args):
        path = script.checkpoint_path(case, seed, radius, run_args)
        assert path.endswith("_s50_r100.pickle")
        with open(path, "w") as f:
            f.write("state")
        return _seed_record(script, seed, 2120, 25e6, run_args)

    monkeypatch.setattr(script, "run_one", run_one)
    plain_open = builtins.open

    def no_append(path, mode="r", *a, **kw):
        if "a" in mode:
            raise OSError("killed before the record was written")
        return plain_open(path, mode, *a, **kw)

    checkpoint = script.checkpoint_path("base", 2, 0.0, argparse.Namespace(
        time=60.0, records=100, time_scale=50.0, checkpoint_dir=out))
    more = common + ["--seeds", "2", "--time-scale", "50", "--records", "100"]
    monkeypatch.setattr(builtins, "open", no_append)
    with pytest.raises(OSError):
        script.main(more)
    monkeypatch.setattr(builtins, "open", plain_open)
    assert os.path.exists(checkpoint)
    script.main(more)
    assert not os.path.exists(checkpoint)
    assert [r["seed"] for r in script.load_records(record_path)] == [0, 0, 1, 2]


def test_point_well_ensemble_says_how_many_runs_broke_down(tmp_path, monkeypatch, capsys):
    """``injection_point_well.py``'s seeds' mean averages a run that did not break down
    (its peak pressure, a lower bound) with the rest: it must say how many did (one of
    50 here did not)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "injection_point_well.py"
    spec = importlib.util.spec_from_file_location("injection_point_well", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    rng = np.random.default_rng(0)

    def orthogonal_design(seed, **kw):
        pb = np.array([row[5] for row in TABLE4]) * (1 + 0.1 * rng.standard_normal(len(TABLE4)))
        results = [dict(breakdown_pressure=p * 1e6, broke_down=not (seed == 3 and k == 7)) for k, p in enumerate(pb)]
        return TABLE4, results, None

    monkeypatch.setattr(script, "orthogonal_design", orthogonal_design)
    script.main(["--seeds", "0", "3", "--no-pores", "--record", str(tmp_path / "point.jsonl")])
    assert "seeds 0 3: 49/50 runs broke down; the other 1 hold their peak pressure" in capsys.readouterr().out


def test_ensemble_statistics_of_four_values():
    """n, mean, sd (n - 1), s.e. = sd / sqrt(n), median, the mean's error against a
    reference with its s.e., and the count within 20 %: figures worked by hand."""
    from dem.papers import ensemble_statistics

    s = ensemble_statistics([1.0, 2.0, 3.0, 4.0], reference=2.0)
    assert (s["n"], s["mean"], s["median"], s["min"], s["max"]) == (4, 2.5, 2.5, 1.0, 4.0)
    assert s["sd"] == pytest.approx(np.sqrt(5 / 3)) and s["se"] == pytest.approx(np.sqrt(5 / 3) / 2)
    assert s["error"] == pytest.approx(0.25) and s["error_se"] == pytest.approx(np.sqrt(5 / 3) / 4)
    assert s["within"] == 1  # only 2.0 lies within 0.4 of 2.0
    assert "error" not in ensemble_statistics([1.0, 2.0])
    with pytest.raises(ValueError, match="at least one"):
        ensemble_statistics([])


@pytest.mark.parametrize("fast", [False, True])
def test_paper2_field_reports_the_point_well_ensemble(monkeypatch, fast):
    """``paper2_field``: the point wells run as one sweep of POINT_WELL's seeds (full:
    20 at the paper's radii, fast: 3 on FIELD_FAST_DISCS), each a point well stopped
    2 s after breakdown; the row is their mean against the field's 45.10, checked
    within 20 % in full mode only, its note the s.e.; the drilled hole's row stays,
    unchecked.  On stub results: a mean 10 % low passes in full mode, 30 % low fails."""
    from types import SimpleNamespace

    from dem import papers
    from dem.lab import injection

    sweeps = []

    def stub_sweep(jobs, **kw):
        sweeps.append(jobs)
        results = []
        for job in jobs:
            pb = 21.3e6 if "well_radius" not in job else offset + 4e6 * (job["seed"] % 2 - 0.5)  # Pa
            results.append(dict(breakdown_pressure=pb, broke_down=True, fluid_mass_error=1e-13, n_discs=9550,
                                propagation_pressure=20e6, fracture_half_length=40.0, fracture_angle=2.0,
                                n_cracks=10, n_tensile=10, time_scale=100.0))
        return SimpleNamespace(results=results, engine="serial", workers=1)

    monkeypatch.setattr(injection, "injection_sweep", stub_sweep)
    for offset, passes in ((0.9 * 45.10e6, True), (0.7 * 45.10e6, False)):
        sweeps.clear()
        table = papers.paper2_field(fast=fast)
        drilled, points = sweeps
        assert len(drilled) == 1 and "well_radius" not in drilled[0]
        assert [job["seed"] for job in points] == list(range(3 if fast else 20))
        assert all(job["well_radius"] == 0.0 and job["stop_after_breakdown"] == 2.0 for job in points)
        assert all(job["n"] == (papers.FIELD_FAST_DISCS if fast else None) for job in points)
        rows = {row.quantity.split(":")[0]: row for row in table.rows}
        mean = rows["breakdown pressure, point well"]
        pb = [offset / 1e6 + 4 * (k % 2 - 0.5) for k in range(len(points))]  # MPa, seeds alternate -+2
        assert mean.this_code == pytest.approx(sum(pb) / len(pb), rel=1e-12)
        assert mean.paper == 45.10 and mean.passed is (None if fast else passes)
        assert f"s.e. {np.std(pb, ddof=1) / np.sqrt(len(pb)):.2f}" in mean.note
        assert rows["breakdown pressure, drilled hole (MPa)"].this_code == pytest.approx(21.3)
        assert rows["breakdown pressure, drilled hole (MPa)"].passed is None
        assert rows["point wells that broke down"].passed
