"""Fine discs along the fracture (rough_joint_specimen(..., band=...)) and density scaling.

The banded specimens here are small (20 x 24 mm, about 260 discs, band discs of 0.3 mm
against coarse ones of about 0.95 mm) so the tests take seconds; the paper-size band is
``benchmarks/shear_band.py``'s.
"""

import json
import warnings

import numpy as np
import pytest

from dem.contact import LinearContact
from dem.genesis import graded_layers, mass_scaled_density, rectangular_sample
from dem.lab.rough_shear import direct_shear_test, fracture_forces, rough_joint_specimen, subgrid_faces
from dem.materials import GRANITE
from dem.shear_theory import barton_peak_shear
from dem.simulation import Simulation, critical_time_step

FINE = 0.3e-3  # m, the band discs' r_min in these tests
BAND = 1.5e-3  # m beyond the trace's amplitude (discs wander up to ~1 mm while packed)
SIZE = dict(length=0.02, height=0.024, n=80, jrc=10.0, seed=2)


@pytest.fixture(scope="module")
def banded():
    # The trace is sampled at 0.5 mm (Z2's spacing): it has no wavelength below 1 mm,
    # so none below the band discs' 0.8 mm diameter is left for mismatched faces.
    with pytest.warns(UserWarning, match="faces are mated"):
        return rough_joint_specimen(GRANITE, band=BAND, band_r_min=FINE, **SIZE)


def test_faces_are_mated_when_the_trace_has_nothing_below_the_discs(banded):
    """Asked for mismatched faces (the default), a band of discs finer than the trace's
    shortest wavelength gets none: the specimen says "mated" (and warns, above); the
    coarse specimen of the same trace (discs of ~2.4 mm diameter) keeps its sub-grid
    roughness, and says "mismatched"."""
    assert banded.faces == "mated"
    assert not np.any(banded.subgrid.lower) and not np.any(banded.subgrid.upper)
    assert not np.any(banded.initial_gaps)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        coarse = rough_joint_specimen(GRANITE, release=False, **SIZE)
    assert coarse.faces == "mismatched" and np.std(coarse.subgrid.lower) > 1e-6
    # The filter itself: a 0.5 mm trace has roughness below 2 mm, none below 0.9 mm.
    px, py = banded.profile
    assert np.std(subgrid_faces((px, py), cutoff=2e-3).lower) > 1e-6
    assert not np.any(subgrid_faces((px, py), cutoff=0.9e-3).lower)


def test_graded_layers_step_by_at_most_the_grade():
    layers = graded_layers(0.038, (0.015, 0.023), 0.12e-3, 0.63e-3, 1.66)
    r = np.array([layer[2] for layer in layers])
    # They tile the height, in order, the band in the middle at the fine size.
    assert layers[0][0] == 0.0 and layers[-1][1] == 0.038
    assert all(a[1] == b[0] for a, b in zip(layers[:-1], layers[1:]))
    assert (0.015, 0.023, 0.12e-3) in layers
    # Equal steps of at most 2x from 0.12 to 0.63 mm: three (5.25^(1/3) = 1.74).
    steps = r[1:] / r[:-1]
    assert np.all(np.maximum(steps, 1 / steps) <= 2.0 + 1e-12)
    assert np.max(steps) == pytest.approx(5.25 ** (1 / 3), rel=1e-3)
    with pytest.raises(ValueError, match="beyond the height"):
        graded_layers(0.009, (0.0035, 0.0055), 0.12e-3, 0.63e-3, 1.66)
    with pytest.raises(ValueError, match="fine_r_min < coarse_r_min"):
        graded_layers(0.038, (0.015, 0.023), 0.7e-3, 0.63e-3, 1.66)


def test_banded_specimen_has_fine_discs_on_the_fracture(banded):
    spec, sim = banded, banded.sim
    x, r = sim.x, sim.radius
    ratio = spec.material.radius_ratio
    coarse = spec.material.r_min
    amplitude = np.max(np.abs(spec.profile[1]))
    # Band discs are finer: within the band every disc is of the band's size, 0.3-0.5
    # mm, less 1 mm along its edges: the centres are held in their layers while the
    # discs grow, not while the stress is installed, when a coarse disc sinks into the
    # frictionless fine discs as into a liquid (here by up to 0.3 mm; 0.9 mm with n=60).
    inside = np.abs(x[:, 1] - spec.trace_height) < amplitude + BAND - 1e-3
    assert inside.sum() > 30
    assert np.all(r[inside] <= FINE * ratio * (1 + 1e-9)) and np.all(r[inside] >= FINE * (1 - 1e-9))
    # and the coarse discs are the specimen's own (about 0.9 mm), away from the band.
    assert r.max() > 2.5 * FINE * ratio and coarse > 2.5 * FINE
    assert FINE <= spec.face_radius < FINE * ratio
    # Every disc is on one side of the trace, its block's (as made: the stress release
    # moves the discs by microns, and a centre on the trace may cross it by as much).
    above = spec.reference_x[:, 1] - spec.trace_y(spec.reference_x[:, 0])
    assert np.all(above[spec.upper] > -5e-6) and np.all(above[~spec.upper] < 5e-6)
    assert np.mean(np.abs(above) < 5e-6) < 0.01
    # The faces are the band's: both discs of every joint are fine.
    joints = sim.joints()
    pairs = joints["pairs"]
    assert len(pairs) == spec.joints > 10
    assert np.all(r[pairs] <= FINE * ratio * (1 + 1e-9))
    # Joints on pairs across the trace, bonds inside a block only.
    assert np.all(spec.upper[pairs[:, 0]] != spec.upper[pairs[:, 1]])
    bonds = sim.bond_pairs[sim.intact]
    assert np.all(spec.upper[bonds[:, 0]] == spec.upper[bonds[:, 1]])
    # Bonded: every disc holds at least one bond (a loose grain would roll as a bearing).
    assert np.all(np.bincount(bonds.ravel(), minlength=len(r)) >= 1)
    # Graded: no bonded pair differs in radius by more than two neighbouring layers'
    # ranges (a step of at most 2x in r_min, times the ratio 1.66 within a layer), up
    # to a disc that moved into the next layer while the packing grew (a third step).
    step = np.maximum(r[bonds[:, 0]], r[bonds[:, 1]]) / np.minimum(r[bonds[:, 0]], r[bonds[:, 1]])
    assert step.max() <= 2.0 * ratio**2
    assert np.mean(step > 2.0 * ratio) < 0.01


def test_density_scaling_gives_the_fine_discs_the_coarse_critical_step(banded):
    sim, spec = banded.sim, banded
    coarse = spec.material.r_min
    # Every disc at least as heavy as a disc of the coarse r_min.
    smallest = GRANITE.density * np.pi * coarse**2 * sim.thickness
    assert sim.mass.min() == pytest.approx(smallest, rel=1e-12)
    bond = spec.material.bond()
    expected = critical_time_step(np.array([smallest]), np.array([coarse]), spec.material.contact(), bond=bond)
    # The joints (k_n A with A = 2 R t, ~1e8 N/m) are far softer than bond and contact
    # (~6e10 N/m): the step is the bonded coarse disc's.
    assert sim.critical_dt == pytest.approx(expected, rel=1e-9)
    with pytest.warns(UserWarning, match="faces are mated"):
        unscaled = rough_joint_specimen(GRANITE, band=BAND, band_r_min=FINE, mass_scaling=False, release=False,
                                        **SIZE)
    # Without scaling the finest disc sets a step smaller by r_fine / r_coarse.
    finest = unscaled.sim.radius.min()
    assert FINE <= finest < 1.02 * FINE
    assert unscaled.sim.critical_dt == pytest.approx(expected * finest / coarse, rel=1e-9)


def _bonded_block(scaled: bool):
    """A bonded block of fine and coarse discs (two layers), its bottom row held and
    its top row pushed down by a strain of 1e-4, then left to settle (local damping
    0.7): the reaction on the top row, N, and the simulation."""
    layers = [(0.0, 0.005, 0.5e-3), (0.005, 0.01, 0.2e-3)]
    packing = LinearContact(GRANITE.packing_modulus, GRANITE.packing_modulus, friction=0.0, damping_ratio=0.3)
    sample = rectangular_sample(0.01, 0.01, 0.2e-3, ratio=1.66, porosity=0.15, seed=3, steps_per_stage=300,
                                layers=layers, confining_stress=1e6, contact=packing, density=GRANITE.density)
    x, r = sample.position, sample.radius
    density = mass_scaled_density(r, GRANITE.density, 0.5e-3) if scaled else GRANITE.density
    material = GRANITE
    sim = Simulation(x, r, material.contact(), density=density, bond=material.bond(), local_damping=0.7,
                     overlap_tolerance=np.inf)
    sim.bond_contacts(gap=1e-6 * r.min())
    top = x[:, 1] + r > x[:, 1].max() + r.max() - 2 * r.max()
    bottom = x[:, 1] - r < 2 * r.max()
    sim.fixed = top | bottom
    # Pushed at about 0.05 m/s (bonds are incremental: they feel the motion, not a
    # jump of positions), the same displacement for either step.
    shortening = 1e-4 * sample.height
    steps = int(np.ceil(shortening / (0.05 * sim.dt)))
    sim.v[top, 1] = -shortening / (steps * sim.dt)
    sim.run(steps)
    sim.v[top] = 0.0
    previous = None
    for _ in range(100):
        sim.run(1000)
        pairs, forces, _, _ = sim.pair_forces()  # force on j from i
        on_top = forces[~top[pairs[:, 0]] & top[pairs[:, 1]], 1].sum() - forces[top[pairs[:, 0]] & ~top[pairs[:, 1]], 1].sum()
        if previous is not None and abs(on_top - previous) < 1e-5 * abs(on_top):
            break
        previous = on_top
    assert sim.n_cracks == 0  # elastic: 1e-4 strain is 3.7 MPa, against bonds of 138 MPa
    return on_top, sim


def test_density_scaling_leaves_the_static_stiffness_as_it_was():
    """A static state does not depend on the masses: the block's reaction to the same
    compression, settled, is the same with the fine discs 6.25 times heavier (within
    0.1 %: the settling stops when the reaction moves by under 1e-5 per 1000 steps),
    and its critical step is the coarse discs' (about 2.5 times the unscaled one)."""
    scaled, sim_scaled = _bonded_block(True)
    plain, sim_plain = _bonded_block(False)
    assert plain > 0  # compressed: the block pushes the top row up
    assert scaled == pytest.approx(plain, rel=1e-3)
    assert sim_scaled.critical_dt / sim_plain.critical_dt == pytest.approx(0.5e-3 / sim_plain.radius.min(), rel=1e-9)
    # The scaled block took fewer steps to settle: its slowest mode is no slower in
    # time, and its step is 2.5 times longer.
    assert sim_scaled.steps <= sim_plain.steps


def test_band_bad_input():
    with pytest.raises(ValueError, match="band must be a positive"):
        rough_joint_specimen(GRANITE, band=-1e-3, band_r_min=FINE, **SIZE)
    with pytest.raises(ValueError, match="band_r_min"):
        rough_joint_specimen(GRANITE, band=BAND, band_r_min=2e-3, **SIZE)
    with pytest.raises(ValueError, match="into the grips"):
        rough_joint_specimen(GRANITE, band=4e-3, band_r_min=FINE, **SIZE)
    with pytest.raises(ValueError, match="one value or one per disc"):
        Simulation(np.zeros((2, 2)) + [[0, 0], [1, 0]], np.ones(2) * 0.1, GRANITE.contact(), density=np.ones(3))


def test_banded_specimen_holds_its_normal_stress_and_balances_its_forces(banded):
    """Normal load and 0.2 mm of shear at 5 MPa on a fresh banded specimen (mass-scaled
    band, mated faces): the servo holds sigma_n (its samples' mean within 1 %, their rms
    deviation under 3 %: measured 0.1 % / 1.2 %), the upper block is in balance after the
    normal load (the grip's force on it equals the lower block's through the fracture
    within 2 %: measured 0.7 %), and the fracture resists more than its joints'
    friction (tau > 0.6 sigma_n: asperities on a JRC 10 trace) but not more than
    Barton's peak allows (5.3 MPa, +30 %: measured 4.9 MPa)."""
    with pytest.warns(UserWarning, match="faces are mated"):
        spec = rough_joint_specimen(GRANITE, band=BAND, band_r_min=FINE, **SIZE)  # the packing is cached
    sigma = 5e6
    balance = []

    def on_record(s, u):
        pairs, forces, _, _ = s.sim.pair_forces()  # force on j from i
        grip, block = s.upper_grip, s.upper & ~s.upper_grip
        on_grip = forces[block[pairs[:, 0]] & grip[pairs[:, 1]]].sum(axis=0) \
            - forces[grip[pairs[:, 0]] & block[pairs[:, 1]]].sum(axis=0)
        balance.append((fracture_forces(s), on_grip))

    result = direct_shear_test(spec, sigma, 0.2e-3, records=5, on_record=on_record)
    sampled = np.asarray(result.sampled_normal_stress)
    assert len(sampled) > 100
    assert abs(sampled.mean() / sigma - 1) < 0.01
    assert np.sqrt(np.mean((sampled / sigma - 1) ** 2)) < 0.03
    across, on_grip = balance[0]  # after the normal load, before shear: static
    assert across[1] > 0  # the lower block pushes the upper one up
    assert np.all(np.abs(across - on_grip) < 0.02 * across[1])
    barton = barton_peak_shear(sigma, spec.jrc, GRANITE.lab["ucs"], np.degrees(np.arctan(0.6)))
    assert 0.6 * sigma < result.shear_stress[-1] < 1.3 * barton


def test_scaling_and_layers_bad_input():
    with pytest.raises(ValueError, match="reference_radius"):
        mass_scaled_density([1e-3], 2650.0, 0.0)
    with pytest.raises(ValueError, match="density must be positive"):
        mass_scaled_density([1e-3], -1.0, 1e-3)
    with pytest.raises(ValueError, match="positive, finite radii"):
        mass_scaled_density([1e-3, 0.0], 2650.0, 1e-3)
    for layers, match in (([], "non-empty"), ([(0.0, 0.01)], "non-empty"),
                          ([(0.0, 0.004, 1e-4), (0.005, 0.01, 2e-4)], "tile"),  # a gap between them
                          ([(0.0, 0.005, 1e-4), (0.005, 0.009, 2e-4)], "tile"),  # short of the height
                          ([(0.0, 0.005, 0.0), (0.005, 0.01, 2e-4)], "tile")):  # r_min = 0
        with pytest.raises(ValueError, match=match):
            rectangular_sample(0.01, 0.01, 1e-4, layers=layers)


def test_a_checkpoint_refuses_other_masses(tmp_path):
    """A mass-scaled run resumed into an unscaled simulation would go on with the wrong
    masses at the same step: refused; a checkpoint older than the masses entry is not
    checked."""
    x = np.array([[0.0, 0.0], [1.1e-3, 0.0]])
    r = np.array([0.2e-3, 0.5e-3])

    def make(density):
        return Simulation(x, r, GRANITE.contact(), density=density, dt=1e-8)

    scaled = make(mass_scaled_density(r, GRANITE.density, 0.5e-3))
    scaled.run(10)
    scaled.save(tmp_path / "scaled.npz")
    make(mass_scaled_density(r, GRANITE.density, 0.5e-3)).resume(tmp_path / "scaled.npz")  # same masses
    with pytest.raises(ValueError, match="other disc masses"):
        make(GRANITE.density).resume(tmp_path / "scaled.npz")
    with np.load(tmp_path / "scaled.npz") as data:
        old = {name: data[name] for name in data.files if name != "mass"}
    np.savez(tmp_path / "old.npz", **old)
    assert make(GRANITE.density).resume(tmp_path / "old.npz").steps == 10


# ------------------------------------------- the band as an option (shear_run, sweep, CLI)
# Paper 3's box at 150 coarse discs (r_min 1.63 mm) with a band of 0.8 mm discs 0.5 mm
# beyond the trace's amplitude: 248 discs, a packing of about 3 s and 0.1 mm of shear in
# about 1 s of CPU (the paper-size band is benchmarks/shear_band.py's).
BAND_RUN = dict(normal_stress=5e6, displacement=1e-4, jrc=10.0, n=150, seed=2, records=2)
BAND_OPTION = dict(band=0.5e-3, band_r_min=0.8e-3)


def test_shear_run_builds_the_band_it_is_given():
    from dem.lab.rough_shear import shear_run

    plain = shear_run(**BAND_RUN)
    banded = shear_run(**BAND_RUN, **BAND_OPTION)
    # The result says what the specimen is: the band, its fine discs, the faces' discs.
    assert plain["band"] is None and plain["fine_discs"] == 0
    assert banded["band"] == BAND_OPTION["band"] and banded["face_r_min"] == BAND_OPTION["band_r_min"]
    assert banded["discs"] > plain["discs"] + 50  # finer discs fill the band
    assert 0 < banded["fine_discs"] < banded["discs"]
    ratio = GRANITE.radius_ratio
    assert BAND_OPTION["band_r_min"] <= banded["face_radius"] < BAND_OPTION["band_r_min"] * ratio
    assert plain["face_radius"] > banded["face_radius"] * 1.2  # the coarse faces' discs
    assert plain["trace_spacing"] == pytest.approx(0.5e-3, rel=1e-9)
    # profile_dx reaches the specimen: a trace sampled every 1.5 mm, fitted to 70 mm.
    sparse = shear_run(**BAND_RUN, profile_dx=1.5e-3)
    assert sparse["trace_spacing"] == pytest.approx(0.070 / 47, rel=1e-9)
    assert sparse["jrc"] == pytest.approx(10.0, abs=0.05)  # the JRC asked for, whatever the spacing
    # The same specimen as rough_joint_specimen's: its finest discs are of band_r_min
    # (within 1 %: the radii are drawn in [r_min, ratio r_min]), and so are most of the
    # discs on the trace.  (Not all: with a band this thin beside coarse discs of
    # 1.6-2.7 mm, discs of the graded layer, 1.14-1.89 mm, reach the trace while packed.)
    spec = rough_joint_specimen(GRANITE, jrc=10.0, n=150, seed=2, release=False, **BAND_OPTION)
    r = spec.sim.radius
    assert len(r) == banded["discs"] and np.sum(r < spec.material.r_min) == banded["fine_discs"]
    fine = BAND_OPTION["band_r_min"]
    assert fine * (1 - 1e-9) <= r.min() < 1.01 * fine and spec.material.r_min > 2 * fine
    faces = r[np.unique(spec.across_pairs)]  # the discs of the joints on the trace
    assert len(faces) > 20 and np.all(faces >= fine * (1 - 1e-9))
    assert np.mean(faces <= fine * ratio * (1 + 1e-9)) > 0.5


def test_a_sweep_keeps_banded_and_unbanded_runs_apart(tmp_path):
    """The band joins the run's parameters: a record holding the unbanded run hands it
    back to a job without a band (band=None too: the key of the runs recorded before
    the option), and runs the banded job, whose figures are its own."""
    from dem.lab.rough_shear import shear_sweep

    record = tmp_path / "band.jsonl"
    first = shear_sweep([BAND_RUN], workers=1, record=record)
    plain = first.results[0]
    unbanded = dict(BAND_RUN, band=None, band_r_min=None, profile_dx=None)  # every option at its default
    both = shear_sweep([unbanded, dict(BAND_RUN, **BAND_OPTION)], workers=1, record=record)
    assert both.resumed == 1
    again_plain, banded = both.results
    assert again_plain == plain
    assert banded["band"] == BAND_OPTION["band"] and banded["discs"] > plain["discs"]
    assert not {"band", "band_r_min", "profile_dx"} & set(both.runs[0].params)
    assert both.runs[1].params["band"] == BAND_OPTION["band"]
    # Everything recorded now: in either order, each job gets its own run back.
    last = shear_sweep([dict(BAND_RUN, **BAND_OPTION), BAND_RUN], workers=1, record=record)
    assert last.resumed == 2 and last.results == [banded, plain]

    # A record made before the options: the plain run's line without the specimen's
    # figures (its key is the same: band None is left out of the parameters).
    facts = ("band", "fine_discs", "face_r_min", "face_radius", "trace_spacing")
    lines = record.read_text().splitlines()[:2]  # the plain run's, then the banded run's
    entry = json.loads(lines[0])
    assert entry["result"] == plain
    entry["result"] = {k: v for k, v in plain.items() if k not in facts}
    old = tmp_path / "old.jsonl"
    old.write_text(json.dumps(entry) + "\n" + lines[1] + "\n")
    resumed = shear_sweep([BAND_RUN, dict(BAND_RUN, **BAND_OPTION)], workers=1, record=old)
    assert resumed.resumed == 2 and resumed.results[1] == banded  # a new result as it was
    # What the parameters tell is filled in, to the value the run gives now; the mean
    # radius of the packed face discs is not known without the packing.
    old_plain = resumed.results[0]
    assert old_plain == {k: v for k, v in plain.items() if k != "face_radius"}
    assert old_plain["band"] is None and old_plain["fine_discs"] == 0
    assert old_plain["trace_spacing"] == pytest.approx(0.5e-3, rel=1e-9)


def test_command_line_band(capsys):
    from dem.cli import main

    args = ["shear", "--jrc", "10", "--discs", "150", "--seed", "2", "--normal-stress", "5e6",
            "--displacement", "1e-4", "--records", "2", "--band", "0.5e-3", "--band-r-min", "0.8e-3", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["band"] == 0.5e-3 and out["face_r_min"] == 0.8e-3 and out["discs"] > 200
    assert out["faces"] == "mismatched"  # 2.4 mm face discs above a 0.5 mm trace
    # A trace sampled every 1.5 mm (--profile-dx) has no roughness below the band's
    # discs (about 2.3 mm across): the specimen says its faces are mated, and warns.
    with pytest.warns(UserWarning, match="faces are mated"):
        assert main(args + ["--profile-dx", "1.5e-3"]) == 0
    coarse = json.loads(capsys.readouterr().out)
    assert coarse["faces"] == "mated"
    assert coarse["trace_spacing"] == pytest.approx(0.070 / 47, rel=1e-9)  # 1.5 mm fitted to 70 mm
    assert coarse["jrc"] == pytest.approx(10.0, abs=0.05)  # the JRC asked for, whatever the spacing


def test_command_line_band_bad_input(tmp_path, capsys):
    from dem.cli import main

    base = ["shear", "--jrc", "10", "--discs", "150", "--normal-stress", "5e6", "--displacement", "1e-4"]
    trace = tmp_path / "trace.txt"
    trace.write_text("0 0\n0.035 1e-4\n0.07 0\n")
    bad = [["--band", "0"], ["--band", "-1e-3"], ["--band", "nan"],
           ["--band", "3e-3"],  # into the grips (8 mm thick)
           ["--band", "15e-3"],  # wider than the blocks
           ["--band", "0.5e-3", "--band-r-min", "2e-3"],  # coarser than the coarse discs (1.63 mm)
           ["--band", "0.5e-3", "--band-r-min", "0"],
           ["--band-r-min", "0.8e-3"],  # no band
           ["--profile-dx", "0"], ["--profile-dx", "-1e-4"], ["--profile-dx", "1.0"],  # longer than the trace
           ["--band", "0.5e-3", "--slices", "2"], ["--profile-dx", "1e-4", "--slices", "2"],
           ["--band", "0.5e-3", "--slices", "2", "--coupled"]]
    for extra in bad:
        assert main(base + extra) == 2, extra
    assert main(["shear", "--profile", str(trace), "--profile-dx", "1e-4", "--normal-stress", "5e6",
                 "--displacement", "1e-4"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == len(bad) + 1 and all(line.startswith("dem shear: error:") for line in err), err
    words = ["band", "band", "band", "grips", "beyond the height", "band_r_min", "band_r_min", "--band too",
             "profile_dx", "profile_dx", "profile_dx", "--slices", "--slices", "--slices", "--profile-dx"]
    for line, word in zip(err, words):
        assert word in line, line


def test_the_default_band_r_min_must_be_finer_than_the_coarse_discs():
    """Without band_r_min the band's discs are the preset's own r_min, finer than the
    coarse discs only while those are scaled up from it: limestone's 0.639 mm is not
    finer than its 0.631 mm at 1000 discs, granite's 0.12 mm not finer than its
    0.119 mm at 28,000.  The error says so, and what to give (raised before the packing)."""
    from dem.materials import LIMESTONE

    for material, n in ((LIMESTONE, None), (GRANITE, 28_000)):
        with pytest.raises(ValueError, match=r"the preset's r_min .* is not finer than the coarse discs' r_min .* "
                                             rf"at n={n or 1000}; give band_r_min \(--band-r-min\)"):
            rough_joint_specimen(material, jrc=10.0, n=n, band=2e-3)
