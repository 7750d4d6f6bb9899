"""Sample genesis: seeded, at the confining stress, few floaters."""

import numpy as np
import pytest

from dem.genesis import rectangular_sample


def test_genesis_is_seeded_and_reaches_the_confining_stress():
    a = rectangular_sample(0.01, 0.01, 2.5e-4, porosity=0.15, confining_stress=1e5, seed=1)
    b = rectangular_sample(0.01, 0.01, 2.5e-4, porosity=0.15, confining_stress=1e5, seed=1)
    np.testing.assert_array_equal(a.position, b.position)
    assert a.wall_stress == pytest.approx(1e5, rel=1e-2)
    # Radii stay in [r_min, 1.66 r_min]; every disc inside the final box, up to its
    # elastic overlap with the walls: sigma 2r / k_n ~ 0.2 % of r on average, several
    # times that on the discs that end a force chain (measured: 1.1 % of r).
    assert a.radius.min() >= 2.5e-4 and a.radius.max() <= 1.66 * 2.5e-4
    tol = 0.03 * 2.5e-4
    assert np.all(a.position - a.radius[:, None] > -tol)
    assert np.all(a.position + a.radius[:, None] < np.array([a.width, a.height]) + tol)
    # At a low confining stress the packing relaxes towards the 2D jamming porosity of
    # such a size mix (~0.18-0.19); rattlers (fewer than 2 contacts) stay a minority.
    assert 0.15 <= a.porosity < 0.22
    assert a.floating < 0.25 * len(a.radius) and a.coordination > 2.0


def test_genesis_bad_input():
    with pytest.raises(ValueError, match="porosity"):
        rectangular_sample(0.01, 0.01, 2.5e-4, porosity=1.5)
