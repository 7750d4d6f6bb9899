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
    # At a low confining stress the frictionless packing relaxes to the 2D jamming
    # porosity of such a size mix (~0.17-0.18; measured 0.180); rattlers (fewer than 2
    # contacts) stay few (measured 13 of 239) and the rest is close to the isostatic 4
    # contacts per disc of frictionless jammed discs (measured 3.43 on average).
    assert 0.15 <= a.porosity < 0.20
    assert a.floating < 0.10 * len(a.radius) and a.coordination > 3.0


def test_genesis_bad_input():
    with pytest.raises(ValueError, match="porosity"):
        rectangular_sample(0.01, 0.01, 2.5e-4, porosity=1.5)


def test_carve_an_annulus_keeps_whole_discs_at_the_packing_density():
    from dem.genesis import carve, rectangular_sample

    sample = rectangular_sample(0.04, 0.04, 5e-4, seed=4, steps_per_stage=300)
    outer, inner = 0.018, 0.006
    x, r = carve(sample, (0.02, 0.02), outer, inner)
    d = np.hypot(x[:, 0], x[:, 1])
    assert np.all(d + r <= outer) and np.all(d - r >= inner)
    # Away from the rims (one largest diameter in), the ring is as dense as the packing.
    band = (d > inner + 2 * r.max()) & (d < outer - 2 * r.max())
    ring = np.pi * ((outer - 2 * r.max()) ** 2 - (inner + 2 * r.max()) ** 2)
    solid = np.pi * np.sum(r[band] ** 2)
    assert solid / ring == pytest.approx(1 - sample.porosity, abs=0.05)
    with pytest.raises(ValueError, match="outer_radius > inner_radius"):
        carve(sample, (0.02, 0.02), 0.005, 0.006)
