"""Direct shear of a rough fracture between two bonded blocks (dem.lab.rough_shear, paper 3).

Small specimens (about 400 discs, the fast mode's, 1 mm of shear): the figures below are the physics of
the model at a coarse scale, not paper 3's numbers (benchmarks and the tutorial run
those).  The specimens have the default faces, mismatched below the discs (on a planar
trace the same as mated ones).
"""

import json

import numpy as np
import pytest

from dem.cli import main
from dem.lab.rough_shear import (contact_areas, direct_shear_test, fracture_permeability, joint_apertures,
                                 rough_joint_specimen, update_joint_set)

SIGMA_N, MU = 2e6, 0.6
DISCS = 400  # the fast mode's count (at 250 a joint or two carry half the load and roll)


@pytest.fixture(scope="module")
def planar():
    spec = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1)
    return direct_shear_test(spec, SIGMA_N, 1e-3, records=11)


@pytest.fixture(scope="module")
def rough():
    spec = rough_joint_specimen(jrc=12.0, n=DISCS, seed=1)
    return direct_shear_test(spec, SIGMA_N, 1e-3, records=11)


def test_specimen_has_two_blocks_on_the_trace():
    spec = rough_joint_specimen(jrc=12.0, n=DISCS, seed=1)
    joints = spec.sim.joints()
    i, j = joints["pairs"].T
    # Every joint joins the two blocks, and every bond stays inside one.
    assert spec.joints > 0 and np.all(spec.upper[i] != spec.upper[j])
    bonds = spec.sim.bond_pairs
    assert np.all(spec.upper[bonds[:, 0]] == spec.upper[bonds[:, 1]])
    # The joints' normals are the trace's: they point up and lean by the local slope
    # (a rough trace of JRC 12 has slopes of tens of degrees somewhere).
    n = joints["normal"] * np.sign(joints["normal"][:, 1:2])
    assert np.all(n[:, 1] > 0) and np.max(np.abs(n[:, 0])) > 0.2
    assert spec.jrc == pytest.approx(12.0, abs=1e-9)
    # Nothing to add or remove before shear.
    assert update_joint_set(spec) == (0, 0)


def test_planar_joint_slides_at_sigma_mu(planar):
    # Planar joint, psi 0: every joint slides at mu F_n once the peak is reached, so
    # tau = mu sigma where sigma is the normal stress on the fracture at that record
    # (2 %: contacts across the fracture that have not yet become joints carry the
    # default law for up to one servo interval); the servo holds sigma_n within 4 %
    # at the records, so against the target mu sigma_n the tolerance is 5 %.
    slid = planar.displacement > 0.2 * planar.displacement[-1]
    np.testing.assert_allclose(planar.shear_stress[slid] / planar.normal_stress[slid], MU, rtol=0.02)
    np.testing.assert_allclose(planar.normal_stress[1:], SIGMA_N, rtol=0.04)
    assert planar.peak_shear_stress == pytest.approx(MU * SIGMA_N, rel=0.05)
    assert planar.residual_shear_stress == pytest.approx(MU * SIGMA_N, rel=0.05)
    assert abs(planar.dilation).max() < 1e-5  # no asperities to ride over: < 10 um


def test_rough_joint_is_stronger_and_dilates(planar, rough):
    assert rough.peak_shear_stress > 1.3 * planar.peak_shear_stress
    # Riding up the asperities: the upper block rises, and its rise grows with shear.
    assert rough.dilation[-1] > 1e-5 and rough.dilation[-1] > rough.dilation[len(rough.dilation) // 2] > 0
    # The faces part: less of the trace in contact after shear than before.
    assert rough.relative_contact[-1] < rough.relative_contact[0]


def test_permeability_is_positive_and_the_trace_solve_balances(rough):
    assert np.all(rough.permeability > 0) and np.all(rough.hydraulic_aperture > 0)
    assert np.all(np.abs(rough.balance) < 1e-8)
    # The permeability is the cubic law's of the hydraulic aperture.
    np.testing.assert_allclose(rough.permeability, rough.hydraulic_aperture**2 / 12, rtol=1e-12)
    # A core of the specimen's height D reports a_h^3 / (12 D): D / a_h times less.
    height = rough.specimen.height
    np.testing.assert_allclose(rough.core_permeability(), rough.hydraulic_aperture**3 / (12 * height), rtol=1e-12)
    np.testing.assert_allclose(rough.permeability / rough.core_permeability(), height / rough.hydraulic_aperture,
                               rtol=1e-12)
    summary = rough.summary()
    assert summary["core_permeability_initial"] == pytest.approx(rough.core_permeability()[0], rel=1e-12)
    assert summary["core_permeability_max"] == pytest.approx(rough.core_permeability().max(), rel=1e-12)


def test_contact_area_definitions():
    spec = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1)
    effective, relative = contact_areas(spec)
    # The projection on x of sections counts overlaps once: never more than their sum
    # nor the length; on a planar trace projections are the sections themselves.
    assert 0 < relative <= min(effective, 1.0)
    flow = fracture_permeability(spec, zero_stress_aperture=50e-6)
    flow_closed = fracture_permeability(spec, zero_stress_aperture=0.0)
    assert flow.permeability > flow_closed.permeability > 0


def test_the_aperture_is_measured_where_the_faces_overlap():
    # Move the upper block 6 mm along +x, rigidly: the lower face's first 6 mm has no
    # upper face above it.  The gap its discs see to the nearest upper discs, millimetres
    # away along x, is the specimen's open end, not an aperture of the fracture: the bins
    # must cover [u, L] only (they covered [0, L] before, and the uncovered end counted
    # as a wide-open stretch of the fracture).
    spec = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1)
    u = 6e-3
    spec.sim.x[spec.upper] += [u, 0.0]
    assert spec.shear_offset() == pytest.approx(u, rel=1e-9)
    x, aperture = joint_apertures(spec)
    width = x[1] - x[0]
    assert x[0] - width / 2 == pytest.approx(u, rel=1e-9)
    assert x[-1] + width / 2 == pytest.approx(spec.length, rel=1e-9)
    flow = fracture_permeability(spec)
    assert flow.length == pytest.approx(x[-1] - x[0], rel=1e-12)
    # Moved back, the bins span the whole length again.
    spec.sim.x[spec.upper] -= [u, 0.0]
    x0, _ = joint_apertures(spec)
    assert x0[0] - (x0[1] - x0[0]) / 2 == pytest.approx(0.0, abs=1e-12)


def test_bad_input(tmp_path):
    with pytest.raises(ValueError, match="jrc"):
        rough_joint_specimen(jrc=21.0, n=DISCS)
    with pytest.raises(ValueError, match="jrc"):
        rough_joint_specimen(jrc=-1.0, n=DISCS)
    spec = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1)
    with pytest.raises(ValueError, match="normal_stress"):
        direct_shear_test(spec, -1e6, 1e-3)
    with pytest.raises(ValueError, match="speed"):
        direct_shear_test(spec, 1e6, 1e-3, speed=-0.1)
    with pytest.raises(ValueError, match="displacement"):
        direct_shear_test(spec, 1e6, 0.0)
    one = tmp_path / "one.txt"
    one.write_text("0.0 0.0\n")
    with pytest.raises(ValueError, match="at least 2"):
        from dem.profiles import read_profile

        read_profile(one)
    with pytest.raises(ValueError, match="at least 2"):
        rough_joint_specimen(profile=(np.array([0.0]), np.array([0.0])), n=DISCS)


def test_command_line(tmp_path, capsys):
    from dem.profiles import rough_profile, write_profile

    x, y = rough_profile(0.07, 8.0, seed=3)
    path = tmp_path / "trace.txt"
    write_profile(path, x, y)
    assert main(["shear", "--profile", str(path), "--normal-stress", "2e6", "--displacement", "2e-4",
                 "--discs", "200", "--records", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"z2", "jrc", "peak_shear_stress", "residual_shear_stress", "peak_displacement",
                        "max_dilation", "contact_area_initial", "contact_area_final", "permeability_initial",
                        "permeability_peak", "permeability_final", "n_cracks", "n_tensile", "n_shear", "seconds"}
    assert out["jrc"] == pytest.approx(8.0, abs=0.05) and out["peak_shear_stress"] > 0
    assert out["n_cracks"] == out["n_tensile"] + out["n_shear"]
    # Bad input: one line on stderr, exit 2.
    one = tmp_path / "one.txt"
    one.write_text("0.0 0.0\n")
    assert main(["shear", "--profile", str(one), "--normal-stress", "2e6", "--displacement", "1e-3"]) == 2
    assert main(["shear", "--jrc", "25", "--normal-stress", "2e6", "--displacement", "1e-3"]) == 2
    assert main(["shear", "--jrc", "5", "--normal-stress", "-2e6", "--displacement", "1e-3", "--discs", "200"]) == 2
    assert main(["shear", "--jrc", "5", "--normal-stress", "2e6", "--displacement", "1e-3", "--discs", "200",
                 "--speed", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("dem shear: error:") == 4


def test_planar_joint_with_dilation_rises_at_tan_psi():
    # psi = 10 degrees on a planar trace: the upper block rises at tan(psi) per unit of
    # slip while the servo holds sigma_n, also with the joints that form during shear
    # (they start with the slip their neighbours have seen, update_joint_set; without
    # it a new contact starts below the dilation of its neighbours and the rate was
    # 0.95 tan(psi)).  On one packing of 400 discs the fracture has only 25-35 joints,
    # and as they renew the closure of those carrying the load wanders (block rise =
    # tan(psi) s - Delta U_n): measured 0.974 and 1.024 tan(psi) on seeds 1 and 2 over
    # the second half on the servo-packed specimens, mean 0.999; on the packings with
    # their stress installed (dem.genesis.install_stress) and loose discs left out, mean
    # 1.021.  Each within 5 %, their mean within 3 % (without the inherited slip the
    # rate was 0.95 tan(psi), so the test still tells).
    tan_psi = np.tan(np.radians(10.0))
    rates = []
    for seed in (1, 2):
        spec = rough_joint_specimen(jrc=0.0, n=DISCS, seed=seed, joint=dict(dilation_angle=10.0))
        r = direct_shear_test(spec, SIGMA_N, 1e-3, records=11)
        half = r.displacement >= 0.5 * r.displacement[-1]
        rates.append(np.polyfit(r.displacement[half], r.dilation[half], 1)[0])
        assert rates[-1] == pytest.approx(tan_psi, rel=0.05)
        assert np.all(r.joint_closure[1:] > 0)  # the joints carrying the load are closed
        # Both seeds slide at mu sigma_n: the discs that rolled between the faces on seed
        # 2 (tau / sigma fell to 0.4) were loose grains, now left out of the blocks.
        assert r.residual_shear_stress == pytest.approx(MU * SIGMA_N, rel=0.05)
    assert np.mean(rates) == pytest.approx(tan_psi, rel=0.03)


def test_a_joint_formed_during_shear_starts_with_its_planes_history():
    # Two discs across a planar psi-10 joint: the upper one slides along it at a fixed
    # height, so the joint slips and dilates (its closure and load grow by tan(psi) per
    # unit of slip).  A joint assigned afresh at that moment with the slip so far
    # (slip=, what update_joint_set gives a new contact) has the same closure, load and
    # slip; without it, the closure of the bare overlap, tan(psi) s short.
    from dem.contact import LinearContact
    from dem.simulation import Simulation

    r, kn, ks, mu, psi = 1e-3, 280e9, 120e9, 0.6, 10.0
    x = np.array([[0.0, 0.0], [0.0, 2 * r - 2e-6]])  # 2 um overlap along the normal
    sim = Simulation(x, np.array([r, r]), LinearContact(1e9, 1e9), density=2600.0)
    sim.fixed[:] = True
    sim.smooth_joints([[0, 1]], [0.0, 1.0], kn, ks, friction=mu, dilation_angle=psi)
    sim.v[1] = [0.01, 0.0]  # 1 cm/s along the joint
    sim.run(2000)
    slid = sim.joints()
    s = slid["slip"][0]
    tan_psi = np.tan(np.radians(psi))
    assert s > 0 and slid["closure"][0] == pytest.approx(2e-6 + tan_psi * s, rel=1e-6)
    closure, force = slid["closure"][0], slid["normal_force"][0]
    # The fresh joint reads its overlap from the geometry: the line of centres now leans
    # by dx / 2r, which shortens the overlap along the normal by dx^2 / 4r (1e-8 m
    # here, 0.4 % of the closure).
    d = sim.x[1] - sim.x[0]
    dist = np.hypot(*d)
    bare = (2 * r - dist) * d[1] / dist
    sim.smooth_joints([[0, 1]], [0.0, 1.0], kn, ks, friction=mu, dilation_angle=psi, slip=s)
    fresh = sim.joints()
    assert fresh["closure"][0] == pytest.approx(bare + tan_psi * s, rel=1e-12)
    assert fresh["closure"][0] == pytest.approx(closure, rel=0.01)
    assert fresh["normal_force"][0] == pytest.approx(force, rel=0.01)
    assert fresh["slip"][0] == s
    sim.smooth_joints([[0, 1]], [0.0, 1.0], kn, ks, friction=mu, dilation_angle=psi)
    assert sim.joints()["closure"][0] == pytest.approx(bare, rel=1e-12)  # tan(psi) s (a fifth) short
    with pytest.raises(ValueError, match="slip"):
        sim.smooth_joints([[0, 1]], [0.0, 1.0], kn, ks, slip=-1e-6)


# ----------------------------------------------------------------- the series as a sweep
SERIES = [dict(normal_stress=s, displacement=2e-4, jrc=10.0, n=150, seed=2, records=3) for s in (2e6, 8e6)]


def test_shear_series_is_the_same_serial_and_on_two_workers(tmp_path):
    from dem.lab.rough_shear import PROCEDURE_VERSION, shear_run, shear_sweep

    serial = shear_sweep(SERIES, workers=1, record=tmp_path / "series.jsonl")
    cluster = shear_sweep(list(reversed(SERIES)), workers=2)
    assert serial.engine == "serial" and cluster.engine == "dask.distributed"

    def physics(result):  # everything but the CPU time
        return {k: v for k, v in result.items() if k != "seconds"}

    assert [physics(r) for r in serial.results] == [physics(r) for r in reversed(cluster.results)]
    # The sweep's run is the direct call, and the parameters carry the procedure version.
    assert physics(shear_run(**SERIES[0])) == physics(serial.results[0])
    assert all(run.params["procedure"] == PROCEDURE_VERSION for run in serial.runs)
    low, high = serial.results
    assert high["peak_shear_stress"] > low["peak_shear_stress"] > 0
    assert len(low["history"]["displacement"]) == 3 and low["mass_balance"] <= 1e-8
    # The summary's crack counts are the last records of the histories.
    assert low["n_tensile"] == low["history"]["n_tensile"][-1] and isinstance(low["n_shear"], int)
    # Run again with the record: nothing is run, the same figures come back.
    again = shear_sweep(SERIES, workers=1, record=tmp_path / "series.jsonl")
    assert again.resumed == 2 and again.results == serial.results


def test_shear_sweep_bad_input():
    from dem.lab.rough_shear import shear_run, shear_sweep

    with pytest.raises(ValueError, match="normal_stress"):
        shear_sweep([dict(displacement=1e-3)], workers=1)
    with pytest.raises(ValueError, match=r"jobs\[0\]"):
        shear_sweep([(2e6, 1e-3)], workers=1)
    with pytest.raises(ValueError, match="procedure"):
        shear_run(2e6, 1e-3, procedure=0)
    with pytest.raises(RuntimeError, match="normal_stress"):  # a failed run is named after the others
        shear_sweep([dict(normal_stress=-1.0, displacement=1e-3)], workers=1)


def test_series_trends_on_the_summary():
    from dem.papers import _rising

    assert _rising([1.0, 2.0, 3.0]) == 1.0 and _rising([1.0, 1.0, 3.0]) == 0.5 and _rising([3.0, 2.0]) == 0.0
    from dem.papers import _not_falling

    assert _not_falling([1.0, 1.0, 3.0]) == 1.0 and _not_falling([1.0, 2.0, 1.5]) == 0.5


# ------------------------------------------------------- faces mismatched below the discs
def test_a_joint_given_a_gap_carries_load_only_once_closed_by_it():
    # Two discs across a horizontal joint, overlapping by 2 um, the joint opened by a
    # 5 um gap: no force; pressed 4 um further it is closed by 1 um and carries
    # k_n A (1 um), A = 2 r t.
    from dem.contact import LinearContact
    from dem.simulation import Simulation

    r, kn, ks = 1e-3, 280e9, 120e9
    sim = Simulation(np.array([[0.0, 0.0], [0.0, 2 * r - 2e-6]]), np.array([r, r]), LinearContact(1e9, 1e9),
                     density=2600.0)
    sim.fixed[:] = True
    sim.smooth_joints([[0, 1]], [0.0, 1.0], kn, ks, gap=5e-6)
    j = sim.joints()
    assert j["closure"][0] == pytest.approx(-3e-6, rel=1e-9) and not j["active"][0] and j["normal_force"][0] == 0
    speed = 1e-3
    sim.v[1] = [0.0, -speed]
    steps = int(round(4e-6 / (speed * sim.dt)))
    sim.run(steps)
    closed = steps * speed * sim.dt - 3e-6
    j = sim.joints()
    # (the closure read before or after the last step's motion: one step's travel)
    assert j["active"][0] and j["closure"][0] == pytest.approx(closed, abs=1.01 * speed * sim.dt)
    assert j["normal_force"][0] == pytest.approx(kn * 2 * r * sim.thickness * j["closure"][0], rel=1e-9)
    with pytest.raises(ValueError, match="gap"):
        sim.smooth_joints([[0, 1]], [0.0, 1.0], kn, ks, gap=-1e-6)


def test_subgrid_faces_keep_the_short_wavelengths_and_mismatch_them():
    from dem.lab.rough_shear import subgrid_faces

    # A trace of two sinusoids, 20 mm (longer than the 3 mm cutoff: the faces share it)
    # and 1.75 mm (shorter: each face has its own), amplitudes 200 and 30 um.
    # Sampled every 0.125 mm: 14 samples a short wave, a polyline within 2.5 % of it.
    x = np.linspace(0.0, 0.07, 561)
    short = 0.07 / 40
    y = 200e-6 * np.sin(2 * np.pi * x / 0.0175) + 30e-6 * np.sin(2 * np.pi * x / short)
    faces = subgrid_faces((x, y), cutoff=3e-3, seed=4)
    # Only the short wave is left, exact at the trace's samples.
    lower_at_samples = np.interp(x[:-1], faces.x, faces.lower)
    np.testing.assert_allclose(lower_at_samples, 30e-6 * np.sin(2 * np.pi * x[:-1] / short), atol=1e-12)
    # The upper face is the same wave shifted: over a whole wavelength the two faces
    # reach into each other by 2 a |sin(pi shift / lambda)| (sampled on the grid: 3 %).
    reach = faces.interpenetration(np.array([0.035]), short / 2)
    assert reach[0] == pytest.approx(2 * 30e-6 * abs(np.sin(np.pi * faces.shift / short)), rel=0.03)
    # A shift of the upper face by a whole wavelength changes nothing.
    assert faces.interpenetration(np.array([0.035]), short / 2, offset=short)[0] == pytest.approx(reach[0], rel=1e-6)
    with pytest.raises(ValueError, match="cutoff"):
        subgrid_faces((x, y), cutoff=0.0)


def _loaded(sigma, faces, seed=1):
    from dem.lab.rough_shear import normal_load

    spec = rough_joint_specimen(jrc=12.0, n=DISCS, seed=seed, faces=faces)
    normal_load(spec, sigma)
    return spec


def test_mismatched_faces_touch_more_as_the_normal_stress_rises():
    from dem.lab.rough_shear import fracture_forces

    mated = rough_joint_specimen(jrc=12.0, n=DISCS, seed=1, faces="mated")
    zero = rough_joint_specimen(jrc=12.0, n=DISCS, seed=1)  # faces="mismatched", the default
    # Same discs, same joints; before any load only the joint whose sub-grid faces
    # reach furthest into each other touches (and pairs that touch to round-off).
    assert len(zero.sim.joints()["pairs"]) == len(mated.sim.joints()["pairs"])
    assert zero.sim.joints()["active"].sum() <= 3
    low, high = _loaded(2e6, "mismatched"), _loaded(10e6, "mismatched")
    area = {name: contact_areas(s)[1] for name, s in (("mated", mated), ("low", low), ("high", high))}
    # Contact grows with the normal stress, from well below the mated faces' (measured
    # on this specimen: 29 % and 77 % against the mated 85 %).
    assert area["low"] < 0.6 * area["mated"] and area["high"] > 1.5 * area["low"]
    for spec, sigma in ((low, 2e6), (high, 10e6)):
        # The normal load is carried by the smooth joints alone, each at k_n A U_n:
        # every pair across that touches has joined the joint set (a pair left on the
        # default law, 30 times stiffer, carried 85 % of it before that rule).
        j = spec.sim.joints()
        active = j["active"]
        np.testing.assert_allclose(j["normal_force"][active],
                                   280e9 * j["area"][active] * j["closure"][active], rtol=1e-6)
        on_joints = np.sum(j["normal_force"][active] * np.abs(j["normal"][active, 1]))
        assert fracture_forces(spec)[1] == pytest.approx(sigma * spec.length * spec.sim.thickness, rel=0.02)
        assert on_joints == pytest.approx(fracture_forces(spec)[1], rel=0.05)


def test_planar_mismatched_faces_are_mated():
    # A planar trace has no roughness below the discs: no gaps, the mated specimen.
    flat = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1, faces="mismatched")
    mated = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1, faces="mated")
    np.testing.assert_allclose(flat.sim.joints()["closure"], mated.sim.joints()["closure"], atol=1e-12)
    assert flat.faces == mated.faces == "mated"  # what the specimen is, not what was asked
    with pytest.raises(ValueError, match="faces"):
        rough_joint_specimen(jrc=5.0, n=DISCS, faces="matched")


# ------------------------------------------------------------- quasi-static loading
def test_the_servo_holds_the_normal_stress_while_the_block_rides_up(rough):
    # The servo's samples (every 50 steps) over 1 mm of shear at 0.2 m/s: a servo that
    # trails the dilation lets the normal stress rise while the block rides up, and the
    # shear stress with it, by more at a higher speed (the former gains, alpha 0.3 and
    # an integral of 10 T, left 8.6 % rms here and 16 % at one record; now 0.5 %).
    error = rough.sampled_normal_stress / SIGMA_N - 1
    assert len(error) > 100 * (len(rough.displacement) - 1)  # hundreds of samples per record
    assert np.sqrt(np.mean(error**2)) < 0.02
    np.testing.assert_allclose(rough.normal_stress[1:], SIGMA_N, rtol=0.02)
    # The residual is the samples' mean over the last 20 % of the displacement.
    last = rough.sampled_displacement >= 0.8 * rough.displacement[-1]
    assert rough.residual_shear_stress == pytest.approx(rough.sampled_shear_stress[last].mean(), rel=1e-12)
    # The fracture's own closure under the normal load is recorded: 2 MPa closes
    # joints of k_n 280 GPa/m by at least sigma_n / k_n.
    assert rough.summary()["normal_closure"] == rough.normal_closure > SIGMA_N / 280e9


def test_fracture_closure_is_the_joints_own_gap_change():
    # Mated faces (every first joint touches from the start, no gap) under 10 MPa: the
    # mean approach of the discs across the trace is the joints' mean closure change
    # (their springs: U_n is the overlap along the same normal; 3 % for the discs'
    # rotation, which moves the contact points but not the centres), and the grip moves
    # further by the blocks' own shortening, sigma (1 - nu^2) h / E over the free
    # height h of both blocks (25 %: the grips hold the blocks' ends too).
    from dem.lab.rough_shear import fracture_closure, normal_load

    sigma = 10e6
    spec = rough_joint_specimen(jrc=12.0, n=DISCS, seed=1, faces="mated")
    before = spec.sim.joints()["closure"].copy()
    y0 = spec.sim.x[spec.upper_grip, 1].mean()
    normal_load(spec, sigma)
    closure = fracture_closure(spec)
    j = spec.sim.joints()
    assert np.array_equal(j["pairs"][: len(before)], spec.across_pairs)  # the first joints, in order
    half = 0.5 * j["area"][: len(before)]
    springs = np.sum(half * (j["closure"][: len(before)] - before)) / half.sum()
    assert closure > 0 and closure == pytest.approx(springs, rel=0.03)
    grip = y0 - spec.sim.x[spec.upper_grip, 1].mean()
    lab = spec.material.lab
    free = spec.height - 2 * max(3 * spec.material.r_min * spec.material.radius_ratio, spec.height / 6)
    assert grip - closure == pytest.approx(sigma * (1 - lab["nu"] ** 2) * free / lab["E"], rel=0.25)


def _min_gap(sim, disc, others):
    """Smallest surface gap (m) between ``disc`` and the discs ``others``, by brute force."""
    d = np.hypot(*(sim.x[others] - sim.x[disc]).T)
    return float(np.min(d - sim.radius[others] - sim.radius[disc]))


def _bisect(function, lo, hi, iterations=60):
    """Root of an increasing ``function`` between ``lo`` and ``hi``."""
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if function(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def test_a_fragment_in_the_aperture_fills_it():
    # A synthetic opening with a grain in it.  Planar fracture; one disc of the upper
    # block, four radii above the trace, loses its bonds (a fragment, in no block's
    # body); the upper block is lifted rigidly by `lift`, and the fragment is laid on
    # the lower face at mid-length.  The aperture between the faces is then partly
    # solid: the flow passes over the grain and under it, two passages side by side,
    # so the section at the grain is (a_below^3 + a_above^3)^(1/3).  Under it the grain
    # touches the other block's face, which leaves a_0 as between the faces; over it
    # the opening to its own block is the gap itself (a crack's faces fit: a_0 only
    # across the fracture).  Before, the grain counted as part of the upper face and
    # closed the bin it touched (aperture a_0, 10 um, for any opening above it).
    from dem.lab.rough_shear import aperture_bins, fragments

    spec = rough_joint_specimen(jrc=0.0, n=DISCS, seed=1)
    sim = spec.sim
    assert not fragments(spec).any()
    r_max = spec.material.r_min * spec.material.radius_ratio
    index = np.arange(len(sim.x))
    target = np.array([spec.length / 2, spec.trace_height + 4 * r_max])
    f = int(np.argmin(np.where(spec.upper & ~sim.fixed, np.hypot(*(sim.x - target).T), np.inf)))
    home = sim.x[f].copy()
    original = sim.x.copy()
    sim.intact[(sim.bond_pairs == f).any(axis=1)] = False
    assert np.array_equal(np.flatnonzero(fragments(spec)), [f])
    upper_face, lower_face = np.flatnonzero(spec.upper & (index != f)), np.flatnonzero(~spec.upper)
    a0 = 10e-6

    def lay(lift):
        """Lift the upper face by `lift` and lay the fragment on the lower face."""
        sim.x[:] = original
        sim.x[upper_face, 1] += lift
        sim.x[f] = [spec.length / 2, 0.0]
        sim.x[f, 1] = _bisect(lambda y: (sim.x.__setitem__((f, 1), y), _min_gap(sim, f, lower_face))[1],
                              spec.trace_height - r_max, spec.trace_height + 4 * r_max)
        return _min_gap(sim, f, upper_face)  # the opening above the grain

    def section(a0):
        x, aperture = joint_apertures(spec, a0)
        start, stop = max(spec.shear_offset(), 0.0), spec.length
        return aperture[aperture_bins(spec, sim.x[f:f + 1, 0], start, stop)[1][0]], aperture

    # 1. Open above the grain by about 0.4 mm: the bin keeps the passage over it.
    above = lay(2 * sim.radius[f] + 0.4e-3)
    assert 0.2e-3 < above < 0.6e-3
    at_grain, aperture = section(a0)
    assert at_grain == pytest.approx(np.cbrt(a0**3 + above**3), rel=1e-9)
    assert at_grain < 0.5 * np.median(aperture)  # the grain narrows the opening there

    # 2. Wedged: the upper face lowered onto the grain.  With a_0 = 0 the section at
    # the grain is closed, and the chain's permeability falls by orders of magnitude
    # against the same opening with the grain back in its hole in the upper block.
    lift = _bisect(lambda h: lay(h), sim.radius[f], 2 * sim.radius[f] + 0.4e-3)
    assert abs(lay(lift)) < 1e-12
    at_grain, _ = section(0.0)
    assert at_grain < 1e-9
    wedged = fracture_permeability(spec, zero_stress_aperture=0.0).permeability
    sim.x[f] = home + [0.0, lift]
    free = fracture_permeability(spec, zero_stress_aperture=0.0).permeability
    assert wedged < 1e-3 * free

    # 3. A fragment inside its block narrows nothing: the apertures are those of the
    # same opening with the disc still bonded.
    inside = joint_apertures(spec, a0)[1]
    sim.intact[(sim.bond_pairs == f).any(axis=1)] = True
    assert not fragments(spec).any()
    np.testing.assert_allclose(inside, joint_apertures(spec, a0)[1], rtol=1e-12)

    # 4. A disc of the upper face that breaks off where it is, still nested in its block
    # and pressed on the lower face: no passage between it and the block it broke from
    # (they touch, and the gaps between a block's discs are its pores, not the
    # fracture's aperture), and the one under it is the one between the faces there,
    # a_0 + gap (a_0 across the fracture).
    from dem.lab.rough_shear import fragment_passages

    sim.x[:] = original
    faces = np.flatnonzero(spec.upper & ~sim.fixed & (np.abs(sim.x[:, 0] - spec.length / 2) < 10 * r_max))
    below = np.array([_min_gap(sim, k, lower_face) for k in faces])
    s = int(faces[np.argmin(np.abs(below + 0.5 * a0))])  # pressed on the lower face, by about a_0 / 2
    assert -a0 < _min_gap(sim, s, lower_face) < 0
    sim.intact[(sim.bond_pairs == s).any(axis=1)] = False
    assert np.array_equal(np.flatnonzero(fragments(spec)), [s])
    frag, under, over = fragment_passages(spec, a0)
    assert np.array_equal(frag, [s])
    assert over[0] < 1e-8  # touching its own block: the bond gaps, 1e-6 r_min, at most
    assert under[0] == pytest.approx(a0 + _min_gap(sim, s, lower_face), rel=1e-9)
