"""Barton's peak shear strength against a hand value and its limits."""

import numpy as np
import pytest

from dem.shear_theory import barton_peak_shear


def test_hand_value():
    # sigma_n 5 MPa, JRC 10, JCS 100 MPa, phi_r 30 deg: log10(20) = 1.30103, the angle
    # is 30 + 13.0103 = 43.0103 deg, tan 43.0103 deg = 0.932851: tau = 4.66426 MPa.
    assert barton_peak_shear(5e6, 10, 100e6, 30) == pytest.approx(4.66426e6, rel=1e-5)


def test_limits():
    sigma = np.array([1e6, 5e6, 20e6])
    # A planar joint (JRC 0), or walls no stronger than the stress: friction alone.
    np.testing.assert_allclose(barton_peak_shear(sigma, 0, 100e6, 30), sigma * np.tan(np.radians(30)))
    assert barton_peak_shear(50e6, 15, 50e6, 30) == pytest.approx(50e6 * np.tan(np.radians(30)))
    # Rougher joints are stronger; the friction coefficient tau / sigma_n falls with
    # stress, as the roughness term JRC log10(JCS / sigma_n) does.
    tau = barton_peak_shear(5e6, np.array([2, 8, 14, 20]), 185e6, 30)
    assert np.all(np.diff(tau) > 0)
    ratio = barton_peak_shear(sigma, 14, 185e6, 30) / sigma
    assert np.all(np.diff(ratio) < 0)


@pytest.mark.parametrize("args, name", [
    ((-1e6, 10, 100e6, 30), "sigma_n"), ((0.0, 10, 100e6, 30), "sigma_n"),
    ((5e6, -1, 100e6, 30), "jrc"), ((5e6, 21, 100e6, 30), "jrc"),
    ((5e6, 10, 0.0, 30), "jcs"), ((5e6, 10, 100e6, 90), "phi_r_deg"), ((5e6, 10, 100e6, -5), "phi_r_deg"),
    ((1e3, 20, 100e6, 30), ">= 90"), ((100e6, 20, 1e6, 10), "< 0"),
])
def test_bad_input(args, name):
    with pytest.raises(ValueError, match=name):
        barton_peak_shear(*args)
