"""Aperture-stress laws, joint normal stress and the fitting routine."""

import numpy as np
import pytest

from fracnet import Network
from fracnet.aperture import (aperture_under_stress, barton_bandis_aperture, edge_normal_stress,
                              fit_aperture_law, linear_closure_aperture, stress_tensor)


def test_linear_closure_and_bounds():
    a = linear_closure_aperture(3.6e-5, np.array([0.0, 5e6, 1e8, -1e7]), 354.5e9, 7.3e-6, 5e-5)
    np.testing.assert_allclose(a, [3.6e-5, 3.6e-5 - 5e6 / 354.5e9, 7.3e-6, 5e-5])


def test_barton_bandis_limits():
    kni, vm, a0 = 1e11, 2e-5, 5e-5
    small = barton_bandis_aperture(a0, 1.0, kni, vm)
    assert (a0 - small) == pytest.approx(1.0 / kni, rel=1e-5)  # initial slope 1 / k_ni
    assert a0 - barton_bandis_aperture(a0, 1e12, kni, vm) == pytest.approx(vm, rel=1e-3)  # closure -> V_m


def test_normal_stress_of_rotated_joints():
    # Compression 10 MPa along y and 4 MPa along x (compression positive inputs).
    sigma = stress_tensor(4e6, 10e6)
    theta = np.radians([0, 90, 30])
    nodes = np.vstack([[0, 0], np.column_stack([np.cos(theta), np.sin(theta)])])
    net = Network(nodes=nodes, edges=[[0, 1], [0, 2], [0, 3]], aperture=1e-4)
    sn = edge_normal_stress(net, sigma, pore_pressure=1e6)
    # Horizontal joint: its normal is y, so sigma_n = 10 MPa; vertical: 4 MPa.
    expected = 4e6 * np.sin(theta) ** 2 + 10e6 * np.cos(theta) ** 2 - 1e6
    np.testing.assert_allclose(sn, expected, rtol=1e-12)


def test_aperture_under_stress_needs_stiffness():
    net = Network(nodes=[[0, 0], [1, 0]], edges=[[0, 1]], aperture=4e-5)
    with pytest.raises(ValueError, match="normal_stiffness"):
        aperture_under_stress(net, stress_tensor(1e6, 1e6))
    stiff = Network(nodes=[[0, 0], [1, 0]], edges=[[0, 1]], aperture=4e-5, normal_stiffness=1e12,
                    residual_aperture=1e-5)
    closed = aperture_under_stress(stiff, stress_tensor(0.0, 5e6))
    assert closed.aperture[0] == pytest.approx(4e-5 - 5e6 / 1e12)


def test_fit_recovers_table6_parameters():
    # Synthetic lab points from the Table 6 average (paper 1, Eq. 11), 2 % noise.
    a0, kn, ares, ls = 3.609e-5, 354.5e9, 0.730e-5, 0.05
    law = lambda a: a**3 / (12 * ls)  # noqa: E731
    sigma = np.linspace(0.5e6, 12e6, 24)
    rng = np.random.default_rng(0)
    k = law(np.maximum(a0 - sigma / kn, ares)) * np.exp(rng.normal(0, 0.02, len(sigma)))
    fit = fit_aperture_law(sigma, k, law)
    for value, err, true in ((fit.a0, fit.a0_stderr, a0), (fit.normal_stiffness, fit.normal_stiffness_stderr, kn),
                             (fit.residual_aperture, fit.residual_aperture_stderr, ares)):
        assert abs(value - true) <= 4 * err + 1e-3 * true
        assert 0 < err < 0.1 * true
    assert fit.r_squared > 0.99
    with pytest.raises(ValueError, match="positive"):
        fit_aperture_law(sigma, -k, law)
