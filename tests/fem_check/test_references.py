"""Continuum references against their formulas, with convergence orders."""

import json

import numpy as np
import pytest

from fem_check import (hubbert_willis, kirsch_breakdown, kirsch_hoop_stress, lame_displacement, lame_stresses,
                       lame_study, local_cubic_law, radial_darcy, stokes_channel)
from fem_check.cli import main


def test_lame_formula_boundary_values():
    ri, ro, pi, po = 0.01, 0.02, 3e6, 10e6
    sr, st, sz = lame_stresses(np.array([ri, ro]), ri, ro, pi, po, poisson=0.2)
    np.testing.assert_allclose(sr, [-pi, -po])  # tension positive: a pressure is -sigma_r
    # Plane strain: sigma_z = nu (sigma_r + sigma_theta), constant through the wall.
    np.testing.assert_allclose(sz, 0.2 * (sr + st))
    # With P_i = 0 the largest compression is the hoop stress at the cavity, 2 P_0 r_0^2 / (r_0^2 - r_i^2).
    st0 = lame_stresses(ri, ri, ro, 0.0, po)[1]
    assert -st0 == pytest.approx(2 * po * ro**2 / (ro**2 - ri**2))


@pytest.mark.parametrize("element, order", [("p1", 1.0), ("p2", 2.0)])
def test_lame_convergence_orders(element, order):
    study = lame_study(element=element, refinements=3)
    # Observed orders of the stress L2 errors within 0.1 of the theory (P1: 1, P2: 2).
    assert study.order_sigma_r[-1] == pytest.approx(order, abs=0.1)
    assert study.order_sigma_theta[-1] == pytest.approx(order, abs=0.1)
    assert study.error_sigma_theta[-1] < (0.01 if element == "p1" else 2e-4)
    assert study.error_displacement[-1] < (2e-3 if element == "p1" else 1e-5)


def test_lame_samples_along_a_ray():
    study = lame_study(element="p2", refinements=3)
    r = np.array(study.samples["r"])
    sr, st, _ = lame_stresses(r, 0.01065, 0.0189, 0.0, 35e6)
    assert len(r) == 20
    # Point values come from an L2 projection of the element-wise stress, least
    # accurate at the boundary: 0.5 % of the load there, far less inside.
    np.testing.assert_allclose(study.samples["sigma_theta"], st, atol=5e-3 * 35e6)
    np.testing.assert_allclose(study.samples["sigma_r"], sr, atol=5e-3 * 35e6)
    np.testing.assert_allclose(study.samples["sigma_theta"][1:-1], st[1:-1], atol=1e-3 * 35e6)
    _, _, sz = lame_stresses(r, 0.01065, 0.0189, 0.0, 35e6, poisson=0.21)
    np.testing.assert_allclose(study.samples["sigma_z"], sz, atol=5e-3 * 35e6)
    u = lame_displacement(r, 0.01065, 0.0189, 0.0, 35e6, 34e9, 0.21)
    np.testing.assert_allclose(study.samples["u_r"], u, rtol=1e-5)


def test_lame_displacement_matches_strain():
    # u/r is the hoop strain: eps_t = ((1 - nu^2) s_t - nu (1 + nu) s_r) / E in plane strain.
    ri, ro, po, e, nu = 0.01, 0.03, 5e6, 20e9, 0.3
    r = np.linspace(ri, ro, 7)
    sr, st, _ = lame_stresses(r, ri, ro, 0.0, po, nu)
    eps_t = ((1 - nu**2) * st - nu * (1 + nu) * sr) / e
    np.testing.assert_allclose(lame_displacement(r, ri, ro, 0.0, po, e, nu) / r, eps_t, rtol=1e-12)


def test_kirsch_formula_and_breakdown():
    assert kirsch_hoop_stress(0.0, 13.88e6, 9.25e6) == pytest.approx(3 * 9.25e6 - 13.88e6)
    assert hubbert_willis(13.88e6, 9.25e6, 2.0e6, 6.64e6) == pytest.approx(9.23e6)
    result = kirsch_breakdown(13.88e6, 9.25e6, 2.0e6, 6.64e6, plate_half_width=4.0, refinement=2)
    assert result.relative_difference < 0.01
    np.testing.assert_allclose(result.hoop_stress_fe, result.hoop_stress_kirsch, atol=0.01 * 13.88e6)


def test_kirsch_finite_plate_effect_shrinks():
    small = kirsch_breakdown(13.88e6, 9.25e6, 2.0e6, 6.64e6, plate_half_width=0.5, refinement=1)
    large = kirsch_breakdown(13.88e6, 9.25e6, 2.0e6, 6.64e6, plate_half_width=2.0, refinement=1)
    assert small.relative_difference > 0.05 > large.relative_difference


def test_stokes_between_plates_is_the_cubic_law():
    r = stokes_channel(2e-4, 5e-3, 50.0, 1e-3)
    assert r.Q_stokes == pytest.approx(2e-4**3 * 50.0 / (12e-3 * 5e-3), rel=1e-9)


def test_rough_channel_cubic_law_over_predicts_more_with_roughness():
    diffs = [stokes_channel(1e-4, 1e-3, 100.0, 1e-3, roughness_amplitude=f * 1e-4, wavelength=2.5e-4).rel_diff
             for f in (0.05, 0.15, 0.25)]
    assert all(d < 0 for d in diffs) and diffs[0] > diffs[1] > diffs[2]


def test_rough_channel_is_mesh_converged():
    coarse = stokes_channel(1e-4, 1e-3, 100.0, 1e-3, roughness_amplitude=2e-5, wavelength=2.5e-4, refinement=1)
    fine = stokes_channel(1e-4, 1e-3, 100.0, 1e-3, roughness_amplitude=2e-5, wavelength=2.5e-4, refinement=2)
    assert coarse.Q_stokes == pytest.approx(fine.Q_stokes, rel=1e-3)


def test_local_cubic_law_is_the_harmonic_mean_of_a_cubed():
    a = lambda x: 1e-4 * (1 + 0.5 * np.sin(2 * np.pi * x))  # noqa: E731
    x = (np.arange(20000) + 0.5) / 20000
    expected = 1e5 / (12e-3 * np.mean(1 / a(x) ** 3))
    assert local_cubic_law(a, 1.0, 1e5, 1e-3) == pytest.approx(expected, rel=1e-6)


def test_radial_darcy_converges():
    # The reaction flux of P2 elements converges like h^4 (observed 12-15x per halving).
    errors = [radial_darcy(0.01, 0.05, 1e-14, 1e6, 1e-3, refinement=k).rel_diff for k in (0, 1, 2)]
    assert errors[2] < 1e-5 and errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8


def test_cli_json(capsys):
    assert main(["radial-darcy", "--inner-radius", "0.01", "--outer-radius", "0.05", "--permeability", "1e-14",
                 "--dp", "1e6", "--viscosity", "1e-3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rel_diff"] < 1e-5
    assert main(["cubic-law", "--aperture", "1e-4", "--length", "1e-3", "--dp", "100", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"Q_stokes", "Q_cubic_law", "Q_local_cubic_law", "rel_diff"}
    assert main(["lame", "--refinements", "2", "--element", "p1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["levels"]) == 2 and len(out["samples"]["r"]) == 20
    assert main(["kirsch", "--sigma-H", "13.88e6", "--sigma-h", "9.25e6", "--tensile-strength", "2e6",
                 "--pore-pressure", "6.64e6", "--refinement", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["breakdown_pressure_formula"] == pytest.approx(9.23e6)


def test_cli_bad_input(capsys):
    assert main(["radial-darcy", "--inner-radius", "0.05", "--outer-radius", "0.01", "--permeability", "1e-14",
                 "--dp", "1e6"]) == 2
    assert "error" in capsys.readouterr().err
    assert main(["cubic-law", "--aperture", "1e-4", "--length", "1e-3", "--dp", "1", "--roughness-amplitude", "1e-4"]) == 2
