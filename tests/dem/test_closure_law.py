"""The closure law of a pressing pair's hydraulic aperture (dem.lab.rough_shear.contact_aperture):
linear ``max(a_0 - c, 0)`` against hyperbolic ``a_0^2 / (a_0 + c)`` (Bandis et al. 1983 with
``K_ni = k_n``, ``V_m = a_0``), on the law itself and on a small specimen's records."""

import json

import numpy as np
import pytest

import dem.lab.rough_shear as rough_shear
from dem.lab.rough_shear import (ZERO_STRESS_APERTURE, ApertureSections, contact_aperture, contact_gap,
                                 direct_shear_test, fracture_permeability, joint_apertures, rough_joint_specimen,
                                 shear_run)

A0 = ZERO_STRESS_APERTURE


def test_small_closure_is_the_linear_law_to_first_order():
    # a(c) = a0 - c + c^2 / (a0 + c): the difference from a0 - c is second order, so
    # at c = eps a0 it is eps^2 / (1 + eps) of a0 (a first-order error would be eps).
    for eps in (1e-2, 1e-3, 1e-4):
        c = eps * A0
        hyperbolic = contact_aperture(-c, A0, "hyperbolic")
        assert contact_aperture(-c, A0, "linear") == pytest.approx(A0 - c, rel=1e-14)
        assert hyperbolic - (A0 - c) == pytest.approx(eps**2 / (1 + eps) * A0, rel=1e-6)
        assert hyperbolic - (A0 - c) < 1.01 * eps**2 * A0


def test_half_the_aperture_at_a_closure_of_a0_and_never_shut():
    assert contact_aperture(-A0, A0, "hyperbolic") == pytest.approx(A0 / 2, rel=1e-14)
    assert contact_aperture(-A0, A0, "linear") == 0.0
    closure = A0 * np.logspace(-3, 6, 200)
    a = contact_aperture(-closure, A0, "hyperbolic")
    assert np.all(a > 0)
    # Monotonic: the harder a spot is pressed, the narrower it is; and never below the
    # linear law's: by c^2 / (a0 + c) while c < a0, by all of a0^2 / (a0 + c) once the
    # linear law is shut (c >= a0), both written out from c, not from a.
    assert np.all(np.diff(a) < 0)
    excess = np.where(closure < A0, closure**2 / (A0 + closure), A0**2 / (A0 + closure))
    np.testing.assert_allclose(a - contact_aperture(-closure, A0, "linear"), excess, rtol=1e-9)


def test_open_gaps_are_the_same_under_both_laws():
    gap = np.array([0.0, 1e-7, 3e-6, 2e-4])
    np.testing.assert_array_equal(contact_aperture(gap, A0, "hyperbolic"), A0 + gap)
    np.testing.assert_array_equal(contact_aperture(gap, A0, "linear"), A0 + gap)
    # With a0 = 0 a pressing pair is shut under both.
    assert contact_aperture(-1e-6, 0.0, "hyperbolic") == 0.0 == contact_aperture(-1e-6, 0.0, "linear")


def test_contact_gap_inverts_the_law():
    aperture = np.array([1e-9, 1e-7, 3e-6, A0, 2 * A0, 1e-4])
    for law in ("linear", "hyperbolic"):
        np.testing.assert_allclose(contact_aperture(contact_gap(aperture, A0, law), A0, law), aperture, rtol=1e-9)


def test_a_shut_passage_maps_to_the_documented_floor():
    # An aperture of 0 is taken as 1e-6 a0 under the hyperbolic law: the gap a0 - 1e6 a0.
    assert contact_gap(0.0, A0, "hyperbolic") == pytest.approx(A0 - 1e6 * A0, rel=1e-12)
    assert contact_gap(0.0, A0, "linear") == -A0


def test_a_nan_gap_stays_nan_under_both_laws():
    # A NaN gap must not pass for a pressed pair (a0^2 under the hyperbolic law).
    gap = np.array([np.nan, -A0, 0.0])
    for law in ("linear", "hyperbolic"):
        a = contact_aperture(gap, A0, law)
        assert np.isnan(a[0]) and np.all(np.isfinite(a[1:]))
    assert np.isnan(contact_aperture(np.nan, A0, "hyperbolic"))


def test_empty_bins_beside_a_narrow_passage_are_never_narrower_under_the_hyperbolic_law(monkeypatch):
    # Five bins 1 m apart: a face pair at g = 0 in the first, three empty bins, a fragment
    # in the last with passages of 1 um below and 0 above (section 1 um).  Interpolating
    # the hyperbolic law's gaps (the passage's is a0 - a0^2 / 1 um = -90 um) would give
    # [10, 3.08, 1.82, 1.29, 1] um; its apertures give the linear law's straight line
    # [10, 7.75, 5.5, 3.25, 1] um here (no bin shut, no pressing face pair).
    def sections(spec, a0, law):
        passage = contact_gap(np.cbrt(1e-6**3 + 0.0**3), a0, law)
        none = np.array([-1, -1])
        return ApertureSections(np.array([0.0, passage]), np.array([0.0, 4.0]), none, none, none, 0.0, 4.0)

    monkeypatch.setattr(rough_shear, "aperture_sections", sections)
    monkeypatch.setattr(rough_shear, "aperture_bins",
                        lambda spec, mid, start, stop: (np.arange(5.0), mid.astype(int)))  # bins of 1 m
    _, linear = joint_apertures(None, A0, "linear")
    _, hyperbolic = joint_apertures(None, A0, "hyperbolic")
    np.testing.assert_allclose(linear, [10e-6, 7.75e-6, 5.5e-6, 3.25e-6, 1e-6], rtol=1e-12)
    assert np.all(hyperbolic >= linear)
    np.testing.assert_allclose(hyperbolic, linear, rtol=1e-12)


def test_a_bad_law_is_one_clear_error():
    with pytest.raises(ValueError, match="closure_law must be one of"):
        contact_aperture(-1e-6, A0, "hyperbolical")
    with pytest.raises(ValueError, match="closure_law must be one of"):
        shear_run(2e6, 1e-3, closure_law="Bandis")  # before the specimen is built


def test_hyperbolic_permeability_is_never_below_the_linear_one():
    # At 5 MPa the linear law shuts the joints pressed by more than a0 = 10 um (k_n
    # 280 GPa/m: sigma_n / k_n = 18 um); the hyperbolic law leaves each a0^2/(a0+c).
    # Pointwise a_hyp >= max(a0 - c, 0), so the chain's k can only be higher, at every
    # record; it is strictly higher where something presses.
    spec = rough_joint_specimen(jrc=12.0, n=400, seed=1)
    seen = []

    def observe(spec_, u):
        seen.append({law: (joint_apertures(spec_, A0, law)[1], fracture_permeability(spec_, A0, law).permeability)
                     for law in ("linear", "hyperbolic")})

    result = direct_shear_test(spec, 5e6, 0.2e-3, records=3, closure_law="hyperbolic", on_record=observe)
    assert result.closure_law == "hyperbolic" and result.summary()["closure_law"] == "hyperbolic"
    assert len(seen) == 3
    for record, k in zip(seen, result.permeability):
        (a_lin, k_lin), (a_hyp, k_hyp) = record["linear"], record["hyperbolic"]
        assert np.all(a_hyp >= a_lin)
        assert k_hyp > k_lin
        assert k == pytest.approx(k_hyp, rel=1e-12)  # the records were taken with the law asked for
    assert np.any(seen[0]["linear"][0] == 0.0)  # the linear law shut some bins
    assert np.all(seen[0]["hyperbolic"][0] > 0)

    # Where nothing presses (the upper block lifted off by 1 mm) the two laws agree.
    spec.sim.x[spec.upper] += [0.0, 1e-3]
    np.testing.assert_array_equal(joint_apertures(spec, A0, "linear")[1], joint_apertures(spec, A0, "hyperbolic")[1])
    assert (fracture_permeability(spec, A0, "linear").permeability
            == fracture_permeability(spec, A0, "hyperbolic").permeability)


def test_command_line_closure_law(capsys):
    from dem.cli import main

    base = ["shear", "--jrc", "10", "--discs", "150", "--normal-stress", "5e6", "--displacement", "1e-4"]
    # The slices (dem.lab.slices) keep the linear law: asking for another is an error,
    # not silently ignored; an unknown name is argparse's error.
    assert main(base + ["--slices", "2", "--closure-law", "hyperbolic"]) == 2
    err = capsys.readouterr().err
    assert "--closure-law" in err and "--slices" in err
    with pytest.raises(SystemExit):
        main(base + ["--closure-law", "bandis"])
    assert "invalid choice: 'bandis'" in capsys.readouterr().err
    # The law asked for reaches the records: the JSON says which, and at 5 MPa (linear
    # joints shut from 2.8 MPa) the hyperbolic permeability is the higher.
    k = {}
    for law in ("linear", "hyperbolic"):
        assert main(base + ["--closure-law", law, "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["closure_law"] == law
        k[law] = out["permeability_initial"]
    assert k["hyperbolic"] > k["linear"]
