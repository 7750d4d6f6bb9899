"""Kirsch's full field (fem_check.kirsch.kirsch_stresses): its boundary conditions at the
hole and far away, and equilibrium in between."""

import numpy as np
import pytest

from fem_check.kirsch import kirsch_hoop_stress, kirsch_stresses

S_H, S_h, P, A = 13.88e6, 9.25e6, 20e6, 0.1


def test_hole_wall_and_far_field():
    theta = np.linspace(0, 2 * np.pi, 37)
    radial, hoop, shear = kirsch_stresses(A, theta, S_H, S_h, P, A)
    assert radial == pytest.approx(np.full_like(theta, P), rel=1e-12)  # the wall carries the borehole pressure
    assert hoop == pytest.approx(kirsch_hoop_stress(theta, S_H, S_h, P), rel=1e-12)
    assert np.abs(shear).max() < 1e-6 * S_H
    # Far away: the in-situ stresses, turned into polar components.
    radial, hoop, shear = kirsch_stresses(1e4 * A, theta, S_H, S_h, P, A)
    c, s = np.cos(theta), np.sin(theta)
    assert radial == pytest.approx(S_H * c**2 + S_h * s**2, rel=1e-6)
    assert hoop == pytest.approx(S_H * s**2 + S_h * c**2, rel=1e-6)
    assert shear == pytest.approx(-(S_H - S_h) * s * c, abs=1e-6 * S_H)


def test_equilibrium():
    """d sigma_r / dr + (1/r) d tau / d theta + (sigma_r - sigma_t) / r = 0 (no body force),
    by central differences to their truncation error."""
    r, theta, h = 1.7 * A, np.linspace(0.1, 3.0, 13), 1e-5
    d_radial = (kirsch_stresses(r + h * A, theta, S_H, S_h, P, A)[0]
                - kirsch_stresses(r - h * A, theta, S_H, S_h, P, A)[0]) / (2 * h * A)
    d_shear = (kirsch_stresses(r, theta + h, S_H, S_h, P, A)[2] - kirsch_stresses(r, theta - h, S_H, S_h, P, A)[2]) / (2 * h)
    radial, hoop, _ = kirsch_stresses(r, theta, S_H, S_h, P, A)
    residual = d_radial + d_shear / r + (radial - hoop) / r
    assert np.abs(residual).max() * A < 1e-6 * S_H
    with pytest.raises(ValueError, match="hole radius"):
        kirsch_stresses(0.5 * A, 0.0, S_H, S_h, P, A)
