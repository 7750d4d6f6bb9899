"""The thick-walled cylinder's strength (dem.lab.hollow_theory) against independent
solutions: the equilibrium ODE integrated numerically with the stresses on the yield
line (collapse), the plane-strain poroelastic displacement problem solved numerically
(drained onset), and the limits the formulas must meet."""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from dem.lab.hollow import lame_onset_pressure
from dem.lab.hollow_theory import (brittle_plastic_collapse_pressure, drained_collapse_pressure,
                                   drained_hoop_factor, drained_onset_pressure, flow_factor,
                                   mohr_coulomb_collapse_pressure, mohr_coulomb_fit)

A, B = 10.65e-3, 18.9e-3  # paper 4's radii, m
UCS = 46e6


def _radial_stress_at_outside(pressure, friction_angle, drained):
    """sigma'_r at b (compression positive) from sigma'_r(a) = 0, every radius on the
    yield line sigma'_theta = UCS + N sigma'_r, and equilibrium with the seepage force
    of steady radial flow (drained) or none (jacketed)."""
    n = flow_factor(friction_angle)
    seepage = pressure / np.log(B / A) if drained else 0.0

    def slope(r, s):
        return [(UCS + (n - 1) * s[0] - seepage) / r]

    return solve_ivp(slope, (A, B), [0.0], rtol=1e-10, atol=1.0).y[0, -1]


@pytest.mark.parametrize("degrees", [0.0, 15.0, 30.0, 40.0])
def test_jacketed_collapse_is_where_the_yielded_wall_meets_the_load(degrees):
    """Integrated out from the cavity, the yielded wall's radial stress at b is the
    collapse pressure (within 1e-6: the ODE's tolerance)."""
    phi = np.radians(degrees)
    expected = _radial_stress_at_outside(0.0, phi, drained=False)
    assert mohr_coulomb_collapse_pressure(UCS, phi, A, B) == pytest.approx(expected, rel=1e-6)


def test_jacketed_collapse_tends_to_tresca():
    """phi -> 0: UCS ln(b/a) (the formula's limit, continuous to 1e-6)."""
    assert mohr_coulomb_collapse_pressure(UCS, 1e-7, A, B) == pytest.approx(UCS * np.log(B / A), rel=1e-6)
    assert mohr_coulomb_collapse_pressure(UCS, 0.0, A, B) == pytest.approx(UCS * np.log(B / A), rel=1e-12)


@pytest.mark.parametrize("degrees", [0.0, 20.0, 35.0])
def test_drained_collapse_does_not_depend_on_friction(degrees):
    """Drained, the yielded wall returns to sigma'_r = 0 at b exactly at UCS ln(b/a):
    1 % below, it arrives in compression (the wall holds more); 1 % above, in tension
    (no statically admissible field)."""
    phi = np.radians(degrees)
    p_c = drained_collapse_pressure(UCS, A, B)
    assert p_c == pytest.approx(UCS * np.log(B / A))
    assert abs(_radial_stress_at_outside(p_c, phi, drained=True)) < 1e-6 * UCS
    assert _radial_stress_at_outside(0.99 * p_c, phi, drained=True) > 0
    assert _radial_stress_at_outside(1.01 * p_c, phi, drained=True) < 0


def _poroelastic_hoop_at_cavity(nu):
    """The plane-strain drained annulus solved apart: r u = I(r)/M + C1 r^2 + C2 with
    I = integral of s p ds, the constants from sigma_r(a) = 0 and sigma_r(b) = -P
    (tension positive; G = 1, P = 1), the total hoop stress at a."""
    lam, g = 2 * nu / (1 - 2 * nu), 1.0
    m = lam + 2 * g

    def p(s):
        return np.log(s / A) / np.log(B / A)

    def stresses(s, c1, c2):
        i = quad(lambda t: t * p(t), A, s)[0]
        u = (i / m + c1 * s * s + c2) / s
        du = p(s) / m + 2 * c1 - u / s
        return m * du + lam * u / s - p(s), lam * du + m * u / s - p(s)

    rows = [[stresses(s, *e)[0] - stresses(s, 0, 0)[0] for e in ((1, 0), (0, 1))] for s in (A, B)]
    rhs = [0.0 - stresses(A, 0, 0)[0], -1.0 - stresses(B, 0, 0)[0]]
    c1, c2 = np.linalg.solve(rows, rhs)
    return -stresses(A, c1, c2)[1]


@pytest.mark.parametrize("nu", [0.1, 0.21, 0.3])
def test_drained_hoop_factor_is_the_poroelastic_solution(nu):
    assert drained_hoop_factor(A, B, nu) == pytest.approx(_poroelastic_hoop_at_cavity(nu), rel=1e-6)
    assert drained_onset_pressure(UCS, A, B, nu) == pytest.approx(UCS / _poroelastic_hoop_at_cavity(nu), rel=1e-6)


def test_drained_hoop_factor_tends_to_lame():
    """kappa -> 0 (nu -> 1/2): the pore pressure no longer strains the rock, Lamé's
    2 b^2 / (b^2 - a^2)."""
    lame = 2 * B**2 / (B**2 - A**2)
    assert drained_hoop_factor(A, B, 0.5 - 1e-9) == pytest.approx(lame, rel=1e-6)
    assert drained_hoop_factor(A, B, 0.21) < lame  # the seepage force unloads the cavity's wall


def test_brittle_plastic_between_onset_and_collapse():
    """No residual strength: the onset.  The residual equal to the peak: the plastic
    collapse (within the sampling of the failed zone's radius).  In between, between."""
    phi = np.radians(30.0)
    onset = lame_onset_pressure(UCS, A, B)
    plastic = mohr_coulomb_collapse_pressure(UCS, phi, A, B)
    assert brittle_plastic_collapse_pressure(UCS, phi, 0.0, 0.0, A, B) == pytest.approx(onset, rel=1e-9)
    assert brittle_plastic_collapse_pressure(UCS, phi, UCS, phi, A, B) == pytest.approx(plastic, rel=1e-3)
    middle = brittle_plastic_collapse_pressure(UCS, phi, 0.2 * UCS, phi, A, B)
    assert onset < middle < plastic


def test_mohr_coulomb_fit_recovers_the_envelope():
    phi, c = np.radians(25.0), 12e6
    n = flow_factor(phi)
    ucs = 2 * c * np.sqrt(n)
    assert ucs == pytest.approx(2 * c * np.cos(phi) / (1 - np.sin(phi)))
    s3 = np.array([0.0, 2e6, 5e6, 10e6])
    fit = mohr_coulomb_fit(s3, ucs + n * s3)
    assert fit["friction_angle"] == pytest.approx(phi, rel=1e-9)
    assert fit["cohesion"] == pytest.approx(c, rel=1e-9)
    assert fit["ucs"] == pytest.approx(ucs, rel=1e-9) and fit["residual"] < 1e-3


@pytest.mark.parametrize("call, message", [
    (lambda: mohr_coulomb_collapse_pressure(UCS, 0.3, B, A), "inner_radius < outer_radius"),
    (lambda: mohr_coulomb_collapse_pressure(UCS, -0.1, A, B), "friction_angle"),
    (lambda: drained_hoop_factor(A, B, 0.5), "poisson_ratio"),
    (lambda: mohr_coulomb_fit([1e6], [5e7]), "two confinements"),
    (lambda: mohr_coulomb_fit([0, 1e6], [5e7, 4e7]), "falls with the confinement"),
])
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()
