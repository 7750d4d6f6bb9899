"""Measurements on regular packings with known answers."""

import numpy as np
import pytest

from dem import LinearContact, Simulation
from dem.measure import Circle, _lens_area, coordination_number, porosity, stress_tensor


def hexagonal_packing(rows=30, cols=30, radius=1e-3, overlap=0.0):
    s = 2 * radius - overlap
    x, y = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
    x = (x + 0.5 * (y % 2)) * s
    y = y * s * np.sqrt(3) / 2
    return np.column_stack([x.ravel(), y.ravel()]), np.full(rows * cols, radius), s


def test_lens_area_limits():
    assert _lens_area(0.0, 1.0, 2.0)[()] == pytest.approx(np.pi)          # nested
    assert _lens_area(3.0, 1.0, 2.0)[()] == 0.0                            # apart
    # Two unit circles one radius apart: 2 pi / 3 - sqrt(3) / 2.
    assert _lens_area(1.0, 1.0, 1.0)[()] == pytest.approx(2 * np.pi / 3 - np.sqrt(3) / 2)


def test_hexagonal_packing_porosity_and_coordination():
    x, r, s = hexagonal_packing(overlap=1e-9)
    sim = Simulation(x, r, LinearContact(1e6, 1e6))
    centre = x[len(x) // 2 + 15]
    circle = Circle(tuple(centre), 10e-3)
    # Densest packing of equal discs: porosity 1 - pi / (2 sqrt 3) = 0.0931.  The exact
    # disc-circle intersections leave only the lattice's discreteness: 2 % of it.
    assert porosity(sim, circle) == pytest.approx(1 - np.pi / (2 * np.sqrt(3)), rel=2e-2)
    assert coordination_number(sim, circle) == pytest.approx(6.0)


def test_stress_of_an_isotropically_compressed_hexagonal_packing():
    k, delta = 1e6, 1e-6
    x, r, s = hexagonal_packing(overlap=delta)
    sim = Simulation(x, r, LinearContact(k, k))
    circle = Circle(tuple(x[len(x) // 2 + 15]), 8e-3)
    sigma = stress_tensor(sim, circle)
    # Three contacts per disc, each F = k delta along the 3 lattice directions
    # (sum of n n^T = 3/2 I), cell area sqrt(3)/2 s^2: sigma = -sqrt(3) k delta / s I.
    expected = -np.sqrt(3) * k * delta / s
    # Only the porosity of the circle (0.07 % off the lattice's) limits the agreement.
    assert sigma[0, 0] == pytest.approx(expected, rel=5e-3)
    assert sigma[1, 1] == pytest.approx(expected, rel=5e-3)
    assert abs(sigma[0, 1]) < 0.02 * abs(expected)
