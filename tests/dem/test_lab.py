"""Material presets, bonded specimens and the Brazilian and biaxial tests."""

import json

import numpy as np
import pytest

from dem.cli import main
from dem.lab import run_lab_test
from dem.lab.procedures import biaxial_compression
from dem.materials import COAL, PRESETS, preset
from dem.lab.specimens import rectangular_specimen


def test_presets_carry_the_papers_parameters():
    assert set(PRESETS) == {"coal", "granite", "limestone", "granite-paper", "limestone-paper"}
    # The papers' own parameters stay available beside the calibrated presets.
    limestone, granite = preset("limestone-paper"), preset("granite-paper")
    assert limestone.contact_modulus == 30e9 and limestone.bond_modulus == 20e9 and limestone.tensile_strength == 30e6
    assert granite.contact_modulus == 17.4e9 and granite.tensile_strength == 56e6 and granite.cohesion == 56e6
    for name in ("granite", "limestone"):
        calibrated, paper = preset(name), preset(name + "-paper")
        assert "calibrate" in calibrated.source and calibrated.lab == paper.lab and calibrated.model == paper.model
        # Calibrated: the micro-parameters, not the discs, the sample or the platens.
        assert (calibrated.r_min, calibrated.uniaxial_size, calibrated.platen_speed) == \
            (paper.r_min, paper.uniaxial_size, paper.platen_speed)
    coal = preset("coal")
    # Paper 2, Table 2, and the ~3311 discs of its 0.05 x 0.1 m sample (ours: the same
    # count within the porosity difference, 0.15 of the box).
    assert coal.contact().normal_stiffness == 2.4e9 and coal.bond().tensile_strength == 7e6
    assert 2800 < coal.uniaxial_discs < 3400
    small = coal.scaled(n=500, rate=3)
    assert small.uniaxial_discs == pytest.approx(500, rel=0.01)
    assert small.platen_speed == pytest.approx(3 * coal.platen_speed)
    with pytest.raises(ValueError, match="unknown material preset 'marble'"):
        preset("marble")
    with pytest.raises(ValueError, match="rate"):
        coal.scaled(rate=0)


def test_brazilian_disc_splits_along_the_loaded_diameter():
    out = run_lab_test("brazilian", "coal", n=400, fast=True, seed=1, keep=True)
    result = out["result"]
    # Loaded over flats of 2 alpha = 30 degrees: Hondros' factor (sin 2a - a) / sin a.
    alpha = np.radians(15.0)
    factor = (np.sin(2 * alpha) - alpha) / np.sin(alpha)
    assert factor == pytest.approx(0.9204, abs=1e-4)
    assert result.tensile_strength == pytest.approx(2 * result.peak_force / (np.pi * 0.05 * 1.0) * factor)
    assert out["cracks"] >= 0.01 * out["bonds"]  # it failed, not merely a platen contact
    # Cracks scattered uniformly over a disc would put 42 % of them within D/6 of the
    # loaded diameter ((2/pi)(asin(1/3) + sqrt(8)/9)) and spread as much across it as
    # along it; a split gathers them on it (measured on 3 seeds of ~350 discs: 98-100 %,
    # spread 0.24-0.32).
    assert result.central_fraction > 0.7 and result.spread_ratio < 0.5
    # The force fell from its peak: the test stopped on failure, not on displacement.
    assert result.force[-1] < 0.5 * result.peak_force
    assert "BrazilianResult" in str(result)


def test_biaxial_confinement_strengthens_and_the_servo_holds_it():
    material = COAL.scaled(n=250, rate=3)
    peaks = []
    for sigma3 in (0.5e6, 3e6):
        specimen = rectangular_specimen(material, seed=2, confined=True)
        sim = specimen.sim
        result = biaxial_compression(sim, sigma3, material.platen_speed, max_strain=0.03, records=100)
        # The servo holds the sides near sigma_3 up to the peak.  A proportional servo
        # chasing a wall that must keep moving (the sample dilates) lags by speed/gain:
        # measured 2 % while loading, up to 7 % near the peak, where dilation is fastest
        # (up to 12.8 % on the denser packings whose genesis stress is installed,
        # procedure 4: they dilate faster at the peak).
        k_peak = int(np.argmax(result.axial_stress))
        error = np.abs(result.side_stress[: k_peak + 1] / sigma3 - 1)
        assert np.median(error) < 0.03 and error.max() < 0.15
        peaks.append(result.ucs)
        assert result.confining_stress == sigma3 and "confinement" in str(result)
    # Mohr-Coulomb: the peak deviator grows by N_phi - 1 = 2 sin(phi) / (1 - sin(phi))
    # per unit of sigma_3; at least 1 (phi >= 19.5 deg) for a bonded rock.  Measured
    # 2.6 (phi = 34 deg).
    assert peaks[1] > peaks[0] + 1.0 * (3e6 - 0.5e6)


def test_lab_cli_json_and_errors(capsys):
    assert main(["lab", "uniaxial", "--preset", "coal", "--n", "200", "--fast", "--seed", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"E", "nu", "ucs", "cracks", "particles", "seconds"} <= set(out)
    assert out["particles"] == pytest.approx(200, rel=0.1)
    assert out["E"] > 0 and 0 < out["nu"] < 0.5 and out["ucs"] > 0 and out["cracks"] > 0
    assert main(["lab", "brazilian", "--preset", "limestone-paper", "--n", "150", "--fast", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["material"] == "limestone-paper" and out["tensile_strength"] > 0
    assert main(["lab", "uniaxial", "--preset", "marble"]) == 2
    assert "unknown material preset" in capsys.readouterr().err


def test_lab_record_resumes_without_rerunning(tmp_path):
    from dem.lab import lab_sweep

    path = tmp_path / "runs.jsonl"
    job = dict(test="uniaxial", material=COAL, n=120, fast=True, seed=5)
    first = lab_sweep([job], record=path, workers=1)
    assert first.resumed == 0 and path.exists()
    # A new session (after an interruption) reads the file and runs nothing again...
    again = lab_sweep([job], record=path, workers=1)
    assert again.results == first.results and again.resumed == 1
    # ...but a changed material is a new test.
    changed = lab_sweep([job, dict(job, material=COAL.scaled(friction=0.5))], record=path, workers=1)
    assert changed.resumed == 1 and len(path.read_text().splitlines()) == 2


def test_platen_specimens_are_released_at_rest():
    """A platen specimen leaves its making at rest (dem.lab.specimens._settle_on_platens):
    the free specimen's platen forces balance within RELEASE_BALANCE of their mean and
    stay within RELEASE_STEADY (x 2, one more check interval's drift) 2000 steps later.
    With the fixed 2000-step release alone the coal's 544-disc Brazilian disc (seed 0)
    ended with 746.7 and 756.1 N on its platens (1.25 % apart, their mean moving 0.11 %
    in the next 2000 steps); settled, 0.34 % and 0.02 %."""
    from dem.lab.run import _for_test
    from dem.lab.specimens import RELEASE_BALANCE, RELEASE_STEADY, brazilian_specimen

    sim = brazilian_specimen(_for_test(preset("coal"), "brazilian", 600, False), seed=0).sim
    bottom, top = -sim.wall_force[0, 1], sim.wall_force[1, 1]
    mean = 0.5 * (bottom + top)
    assert mean > 0 and abs(top - bottom) <= RELEASE_BALANCE * mean, (bottom, top)
    sim.run(2000)
    later = 0.5 * (-sim.wall_force[0, 1] + sim.wall_force[1, 1])
    assert abs(later - mean) <= 2 * RELEASE_STEADY * mean, (mean, later)
