"""A rough fracture sheared as parallel DEM slices, and the flow through its aperture
map (dem.lab.slices).  Fast-mode specimens (about 380 discs) and a fifth of a
millimetre of shear: the plumbing and the laws, not paper 3's figures
(benchmarks/shear_slices.py runs those)."""

import dataclasses

import numpy as np
import pytest

from dem.lab.rough_shear import common_datum, release_specimen, rough_joint_specimen
from dem.lab.slices import SLICES_VERSION, SliceShear, aperture_maps, shear_slices, slice_jobs, slice_run
from dem.profiles import profile_z2, rough_surface
from fracnet.aperture_map import map_permeability

SIGMA_N = 5e6
QUICK = dict(fast=True, records=3)


@pytest.fixture(scope="module")
def two(tmp_path_factory):
    record = tmp_path_factory.mktemp("slices") / "two.jsonl"
    return shear_slices(SIGMA_N, 0.2e-3, slices=2, record=record, **QUICK), record


def test_one_slice_is_todays_chain():
    # N = 1: the map is one row, the chain of fracture_permeability on the same
    # apertures, to the solves' rounding (1e-9: the heights here are taken about the
    # trace's mean line, the chain's about the specimen's floor).
    one = shear_slices(SIGMA_N, 0.2e-3, slices=1, **QUICK)
    np.testing.assert_allclose(one.permeability, one.chain_permeability[0], rtol=1e-8)
    assert one.z.tolist() == [pytest.approx(0.019)]
    assert one.cross_flow.tolist() == [0.0, 0.0, 0.0]


def test_the_slices_follow_the_surface_and_share_the_records(two):
    result, _ = two
    surface = rough_surface(0.070, 0.038, 14.62, seed=0)
    z, traces = surface.slices(2)
    np.testing.assert_allclose(result.z, z)
    for run, (x, y) in zip(result.runs, traces):
        # The specimen took the slice's trace (its linear trend out): same Z2.
        assert run["slice_z2"] == pytest.approx(profile_z2(x, y - np.polyval(np.polyfit(x, y, 1), x)), rel=1e-9)
        # The records fall every so many steps of each specimen's time step (whole
        # servo intervals), and the step differs between packings by a percent or so:
        # the same shear displacements within 3 %.
        np.testing.assert_allclose(run["history"]["displacement"], result.runs[0]["history"]["displacement"],
                                   rtol=0.03)
    assert result.runs[0]["slice_z2"] != result.runs[1]["slice_z2"]
    assert len(result.maps) == 3 and result.maps[0]["aperture"].shape[0] == 2
    assert np.all(result.balance < 1e-8)


def test_the_map_conducts_at_least_its_slices_side_by_side(two):
    # Rayleigh: the edges across can only add conductance, so the map's a_h^3 is at
    # least the mean of the slices' chains' a_h^3 (within 2 %: the map takes the
    # slices' apertures on bins common to both, from the nearest bin, whose length
    # differs by a few percent from each slice's own).
    result, _ = two
    chains = np.array([run["history"]["hydraulic_aperture"] for run in result.runs]) ** 3
    assert np.all(result.hydraulic_aperture**3 >= 0.98 * chains.mean(axis=0))
    assert np.all(result.core_permeability() == pytest.approx(result.hydraulic_aperture**3 / (12 * 0.038)))


def _fake_run(x, aperture, z):
    """A slice's result with one record, as slice_run returns it (for the map only)."""
    x = np.asarray(x, dtype=float)
    return dict(z=z, apertures=dict(x=[x.tolist()], aperture=[list(aperture)], y=[np.zeros_like(x).tolist()]))


def test_the_map_closes_the_bins_its_slices_close():
    # Two slices whose bins differ in spacing by 2.5 % (as two packings' do) and in
    # count by one, every third bin closed (aperture 0) and the rest 50 um open.  A
    # closed bin read off its centre must stay closed: the map's closed share in each
    # row equals the slice's own within one bin of the row (a slice of 42 bins on a
    # grid of 41 loses one).  A linear interpolant fails this (it opens the closed bins
    # it reads a few percent off their centres).
    rows = []
    for count, h in ((41, 1.73e-3), (42, 1.69e-3)):
        x = 0.86e-3 + h * np.arange(count)
        aperture = np.where(np.arange(count) % 3 == 0, 0.0, 50e-6)
        rows.append(_fake_run(x, aperture, z=0.01 * len(rows)))
    (m,) = aperture_maps(rows)
    for row, run in zip(m["aperture"], rows):
        own = np.asarray(run["apertures"]["aperture"][0])
        assert abs(np.sum(row <= 1e-6) - np.sum(own <= 1e-6)) <= 1
        assert abs(np.mean(row <= 1e-6) - np.mean(own <= 1e-6)) <= 1 / len(row)
        assert set(row) <= set(own)  # every value is one a bin of the slice had


def test_the_maps_closed_share_is_the_slices(two):
    result, _ = two
    for r, m in enumerate(result.maps):
        for row, run in zip(m["aperture"], result.runs):
            own = np.asarray(run["apertures"]["aperture"][r])
            assert abs(np.sum(row <= 1e-6) - np.sum(own <= 1e-6)) <= 1


def test_a_series_resumes_from_its_record(two):
    result, record = two
    again = shear_slices(SIGMA_N, 0.2e-3, slices=2, record=record, **QUICK)
    assert [r["seconds"] for r in again.runs] == [r["seconds"] for r in result.runs]  # read back, not re-run
    np.testing.assert_array_equal(again.permeability, result.permeability)
    # One slice of a series is that slice's chain.
    one = SliceShear.from_runs(result.runs[:1])
    np.testing.assert_allclose(one.permeability, result.chain_permeability[0], rtol=1e-8)


def test_every_other_slice_of_a_series_is_a_series():
    # Slices 0 and 2 of 4 stand for strips W / 2 wide: the map's rows W / 2 apart at
    # the centres of the two halves (W / 4, 3 W / 4), the lattice W wide in all, and
    # the chains those of the two slices.
    four = shear_slices(SIGMA_N, 0.2e-3, slices=4, fast=True, records=2)
    half = SliceShear.from_runs(four.runs[::2])
    width = 0.038
    for m, k in zip(half.maps, half.permeability):
        np.testing.assert_allclose(m["z"], [width / 8, 5 * width / 8], rtol=1e-12)
        flow = map_permeability(m["x"], m["z"], m["aperture"], y=m["y"])
        assert flow.width == pytest.approx(width, rel=1e-12)
        assert flow.permeability == k
    np.testing.assert_array_equal(half.chain_permeability, four.chain_permeability[::2])
    assert half.seconds == pytest.approx(four.runs[0]["seconds"] + four.runs[2]["seconds"])


def test_workers_give_the_same_series(two):
    # The slices are independent runs seeded by their index: on two workers the series
    # is the one run one after another, bit for bit.
    result, _ = two
    parallel = shear_slices(SIGMA_N, 0.2e-3, slices=2, workers=2, **QUICK)
    np.testing.assert_array_equal(parallel.permeability, result.permeability)
    for a, b in zip(parallel.runs, result.runs):
        assert a["apertures"] == b["apertures"] and a["history"] == b["history"]


def test_bad_input():
    with pytest.raises(ValueError, match="slices"):
        slice_jobs(SIGMA_N, 1e-3, slices=0)
    with pytest.raises(ValueError, match="slice_index"):
        slice_run(SIGMA_N, 1e-3, slice_index=4, slices=4, fast=True)
    with pytest.raises(ValueError, match="version"):
        slice_run(SIGMA_N, 1e-3, slice_index=0, slices=1, fast=True, version=SLICES_VERSION + 1)
    with pytest.raises(ValueError, match="normal_stress"):
        shear_slices(-1.0, 1e-3, slices=2, fast=True)
    with pytest.raises(ValueError, match="at least one"):
        SliceShear.from_runs([])


def test_command_line(capsys, tmp_path):
    import json

    from dem.cli import main

    assert main(["shear", "--jrc", "14.62", "--slices", "2", "--normal-stress", "5e6", "--displacement", "2e-4",
                 "--fast", "--records", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["slices"] == 2 and len(out["slice_z2"]) == 2
    assert out["permeability_max"] >= out["permeability_initial"] > 0 and out["mass_balance"] < 1e-8
    assert out["core_permeability_initial"] < out["permeability_initial"]
    trace = tmp_path / "trace.txt"
    trace.write_text("0 0\n0.07 0\n")
    assert main(["shear", "--profile", str(trace), "--slices", "2", "--normal-stress", "5e6",
                 "--displacement", "1e-3"]) == 2
    assert main(["shear", "--slices", "0", "--normal-stress", "5e6", "--displacement", "1e-3", "--fast"]) == 2
    assert capsys.readouterr().err.count("dem shear: error:") == 2


# ------------------------------------------------- one upper block over the slices
@pytest.fixture(scope="module")
def coupled_two():
    return shear_slices(SIGMA_N, 0.2e-3, slices=2, coupled=True, **QUICK)


def test_one_coupled_slice_is_the_independent_slice():
    # N = 1: one upper block over one slice is that slice's own grip and servo (the
    # same specimen, the same steps), so every record is the same number.
    alone = shear_slices(SIGMA_N, 0.2e-3, slices=1, **QUICK)
    held = shear_slices(SIGMA_N, 0.2e-3, slices=1, coupled=True, **QUICK)
    assert held.coupled and not alone.coupled
    for a, b in zip(alone.runs, held.runs):
        assert a["history"] == b["history"] and a["apertures"] == b["apertures"]
    np.testing.assert_array_equal(held.permeability, alone.permeability)
    assert held.datum_shifts.tolist() == [0.0]


def test_one_upper_block_gives_every_slice_one_displacement(coupled_two):
    # One rigid block: the same shear displacement (the same steps of the same time
    # step) and the same rise (the grips move with one velocity) at every record, to
    # round-off (positions of a few cm summed over a few thousand steps: 1e-12 m).
    result = coupled_two
    np.testing.assert_allclose(result.dilation[0], result.dilation[1], rtol=0, atol=1e-12)
    assert np.ptp(result.dilation[:, -1]) < 1e-12 < abs(result.dilation[0, -1])  # and it did move


def test_one_upper_block_holds_the_mean_normal_stress(coupled_two):
    # The servo holds the slices' total normal force, not each slice's: after the
    # normal load the mean is within 1.5 % of the target (the load stage stops once
    # the total force has stayed within 1 % for ten updates, and one more interval of
    # motion follows before the record), and during shear within 5 % (the servo's
    # lag behind the dilation, measured on one fast slice 0.66 % rms and a few % at
    # most: see rough_shear._NormalServo).  The slices themselves differ: one rides on
    # its asperities and bears more, so at some record their stresses are 5 % apart
    # or more (independent slices each hold sigma_n).
    result = coupled_two
    mean = result.mean_normal_stress()
    assert abs(mean[0] / SIGMA_N - 1) < 0.015
    assert np.all(np.abs(mean / SIGMA_N - 1) < 0.05)
    spread = np.ptp(result.normal_stress, axis=0) / SIGMA_N
    assert spread.max() > 0.05


def test_the_mean_normal_stress_weights_by_length_only_if_every_slice_has_one():
    # Total force over total area: 1 and 3 MPa on lengths 0.03 and 0.01 m hold 1.5 MPa;
    # a record without its length (from before they were kept) makes the weights
    # equal for all (2 MPa), not 1 m against the other's 0.03 m (about 3 MPa).
    stress = [[1e6], [3e6]]
    runs = [dict(length=0.03), dict(length=0.01)]
    empty = {field.name: None for field in dataclasses.fields(SliceShear)}
    weighed = SliceShear(**{**empty, "normal_stress": np.array(stress), "runs": runs})
    assert weighed.mean_normal_stress() == pytest.approx([1.5e6])
    runs[1].pop("length")
    assert weighed.mean_normal_stress() == pytest.approx([2e6])


def test_the_common_datum_sets_the_specimens_back_from_one_first_contact():
    # Two fast specimens before their release: the block rests on the higher datum.
    # The specimen that holds it is untouched (shift 0); the other's joints are
    # assigned afresh at the same positions with their gaps raised by its shift, so
    # each joint's closure is lower by the shift (to round-off on a closure of um)
    # and its force what that closure gives.  Released specimens are refused (their
    # joints carry what the release built).
    specs = [rough_joint_specimen(jrc=14.62, fast=True, seed=seed, release=False) for seed in (0, 1)]
    own = [spec.subgrid.datum for spec in specs]
    assert own[0] != own[1]
    before = [spec.sim.joints() for spec in specs]
    gaps = [spec.initial_gaps.copy() for spec in specs]
    datum = common_datum(specs)
    assert datum == max(own) and [spec.subgrid.datum for spec in specs] == [datum, datum]
    high, low = int(np.argmax(own)), int(np.argmin(own))
    shift = datum - own[low]
    assert shift > 0
    after = [spec.sim.joints() for spec in specs]
    for key, value in before[high].items():
        np.testing.assert_array_equal(after[high][key], value)
    np.testing.assert_array_equal(specs[high].initial_gaps, gaps[high])
    np.testing.assert_array_equal(after[low]["pairs"], before[low]["pairs"])
    np.testing.assert_allclose(specs[low].initial_gaps, gaps[low] + shift, rtol=0, atol=1e-15)
    np.testing.assert_allclose(after[low]["closure"], before[low]["closure"] - shift, rtol=0, atol=1e-15)
    assert np.count_nonzero(after[low]["normal_force"]) < np.count_nonzero(before[low]["normal_force"])
    np.testing.assert_array_equal(after[low]["normal_force"] > 0, after[low]["closure"] > 0)
    for spec in specs:
        release_specimen(spec)
    with pytest.raises(ValueError, match="released"):
        common_datum(specs)


def test_the_coupled_map_conducts_at_least_its_slices_side_by_side(coupled_two):
    # As for independent slices (Rayleigh: the edges across only add conductance).
    result = coupled_two
    chains = np.array([run["history"]["hydraulic_aperture"] for run in result.runs]) ** 3
    assert np.all(result.hydraulic_aperture**3 >= 0.98 * chains.mean(axis=0))
    assert np.all(result.balance < 1e-8)


def test_coupled_bad_input():
    from dem.lab.rough_shear import UpperGrip
    from dem.lab.slices import coupled_run

    with pytest.raises(ValueError, match="coupled"):
        shear_slices(SIGMA_N, 1e-3, slices=2, coupled="yes", fast=True)
    with pytest.raises(ValueError, match="datum"):
        shear_slices(SIGMA_N, 1e-3, slices=2, datum="own", fast=True)
    with pytest.raises(ValueError, match="datum"):
        coupled_run(SIGMA_N, 1e-3, slices=2, fast=True, datum="highest")
    with pytest.raises(ValueError, match="slices"):
        coupled_run(SIGMA_N, 1e-3, slices=0, fast=True)
    with pytest.raises(ValueError, match="normal_stress"):
        shear_slices(-1.0, 1e-3, slices=2, coupled=True, fast=True)
    with pytest.raises(ValueError, match="at least one"):
        UpperGrip([])
    with pytest.raises(ValueError, match="RoughJointSpecimen"):
        UpperGrip([object()])


def test_coupled_command_line_needs_slices(capsys):
    from dem.cli import main

    assert main(["shear", "--coupled", "--normal-stress", "5e6", "--displacement", "1e-3", "--fast"]) == 2
    assert "--slices" in capsys.readouterr().err
