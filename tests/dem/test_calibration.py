"""dem.lab.calibration: the tutorial-05 procedure as a function."""

import pytest

from dem.lab.calibration import calibrate, trial_material
from dem.lab import FAST_RATE, run_lab_test
from dem.materials import COAL, preset

N = 150  # discs: a uniaxial test in about a second


@pytest.fixture(scope="module")
def reference():
    """Paper 2's coal (Table 2) on a 150-disc sample and its packing: the figures a
    calibration from a wrong start has to find again."""
    coal = COAL.scaled(packing_modulus=COAL.contact_modulus)
    uniaxial = run_lab_test("uniaxial", coal.scaled(rate=FAST_RATE), n=N, seed=0)
    brazilian = run_lab_test("brazilian", coal.scaled(rate=FAST_RATE), n=N, seed=0)
    return coal, dict(E=uniaxial["E"], nu=uniaxial["nu"], ucs=uniaxial["ucs"],
                      tensile=brazilian["tensile_strength"])


def test_a_wrong_start_is_corrected_to_the_targets(reference, tmp_path):
    coal, figures = reference
    # Half the moduli, 60 % of the bond strengths: E and UCS off by about that much.
    wrong = trial_material(coal, coal.contact_stiffness_ratio, 0.5 * coal.contact_modulus, 1.0,
                           0.6 * coal.tensile_strength)
    targets = {k: figures[k] for k in ("E", "nu", "ucs")}
    result = calibrate(wrong, targets, n=N, tolerance=dict(E=0.05, nu=0.02, ucs=0.05), rounds=3,
                       record=tmp_path / "runs.jsonl", workers=1)
    first = result.rounds[0]
    assert first.misses["E"] < -0.3 and first.misses["ucs"] < -0.2  # the start really was wrong
    assert result.converged and len(result.rounds) >= 2
    assert all(abs(result.misses[k]) <= result.tolerance[k] for k in targets)
    # With the packing fixed, E is proportional to E_c and the UCS to sigma_b: the
    # calibration finds the coal's own parameters again (within the tolerances).
    m = result.material
    assert m.contact_modulus == pytest.approx(coal.contact_modulus, rel=0.08)
    assert m.tensile_strength == pytest.approx(coal.tensile_strength, rel=0.08)
    assert m.bond_modulus == m.contact_modulus and m.cohesion == m.tensile_strength
    assert m.platen_speed == coal.platen_speed  # the runs' faster platens are not stored
    assert "converged" in str(result) and "UCS (MPa)" in result.table()
    # Resumed from its record file: no test runs again, the same answer.
    again = calibrate(wrong, targets, n=N, tolerance=dict(E=0.05, nu=0.02, ucs=0.05), rounds=3,
                      record=tmp_path / "runs.jsonl", workers=1)
    assert again.rounds == result.rounds


def test_a_target_out_of_reach_is_reported_as_missed(reference):
    coal, figures = reference
    # sigma_t / sigma_c is the model's own at a fixed tau_b / sigma_b: three times the
    # tensile strength at the same UCS cannot be reached by sigma_b alone.
    targets = dict(ucs=figures["ucs"], tensile=3 * figures["tensile"])
    result = calibrate(coal, targets, n=N, rounds=2, workers=1)
    assert not result.converged and len(result.rounds) == 2
    assert result.misses["tensile"] < -0.5
    assert "NOT converged" in str(result)


@pytest.mark.parametrize("changes, match", [
    (dict(targets=dict(E=3e9, porosity=0.1)), "unknown target 'porosity'"),
    (dict(targets=dict(E=-3e9)), "target E must be a positive number"),
    (dict(targets=dict(nu=0.6)), "target nu must be below 0.5"),
    (dict(targets={}), "targets must be a non-empty dict"),
    (dict(rounds=0), "rounds must be a whole number of at least 1, got 0"),
    (dict(tolerance=dict(tensile=0.1)), "tolerance for 'tensile' given, but no target"),
    (dict(tolerance=dict(E=-0.1)), "tolerance E must be positive"),
    (dict(seeds=()), "seeds must hold at least one seed"),
    (dict(n=5), "n must be a whole number of at least 10"),
    (dict(rate=0.0), "rate must be positive"),
    (dict(fits=dict(nu=(-0.1, 0.2))), "fit nu must rise"),
    (dict(fits=dict(G=(1, 2))), "unknown fit 'G'"),
    (dict(material="coal"), "material must be a dem.materials.Material"),
])
def test_bad_input_is_refused_before_any_test_runs(changes, match):
    args = dict(material=COAL, targets=dict(E=3e9, ucs=10e6))
    args.update(changes)
    with pytest.raises(ValueError, match=match):
        calibrate(args.pop("material"), args.pop("targets"), **args)


@pytest.mark.parametrize("name, n, rate", [("limestone", 700, 10.0), ("granite", 1000, 5.0)])
def test_the_calibrated_presets_reach_their_papers_figures(name, n, rate):
    """On the sample and at the platen rate they were calibrated on (700 and 1000
    discs, seed 0, see benchmarks/calibrate_presets.py) the presets give the
    calibration's figures again to the last digit, so they meet its tolerances: 5 % on
    E and UCS, 0.02 on nu (limestone reached 0.208 against 0.21 since genesis installs
    its stress; before, on packings below it, nu stayed 0.041 high).  The papers' own
    parameters fail it (procedure 4, the calibrations' round 0: granite-paper E 21.8 GPa,
    UCS 75 MPa; limestone-paper with friction 1.0, E 32.3 GPa, UCS 31.8 MPa).  (Procedure 3, on 300 discs: the figures scattered by the
    packing: seeds 0-2 gave limestone E
    36.8-40.9 GPa, UCS 45-63 MPa; granite E 31.6-34.1 GPa, UCS 140-202 MPa: finer
    samples are stiffer, calibrate on the size you will use.)"""
    material = preset(name)
    targets = material.model if name == "limestone" else material.lab
    out = run_lab_test("uniaxial", material.scaled(rate=rate), n=n, seed=0)
    assert out["E"] == pytest.approx(targets["E"], rel=0.05)
    assert out["ucs"] == pytest.approx(targets["ucs"], rel=0.05)
    assert out["nu"] == pytest.approx(targets["nu"], abs=0.02)
