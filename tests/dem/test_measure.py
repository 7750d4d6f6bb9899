"""Measurements on regular packings with known answers."""

import numpy as np
import pytest

from dem import LinearContact, Simulation
from dem.gallery import hexagonal_packing
from dem.measure import Circle, _lens_area, coordination_number, porosity, stress_tensor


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
    # Disc by disc: an inner disc of the compressed lattice carries the lattice's stress
    # over its own area, i.e. sigma / (1 - porosity) (6 contacts, each half its own).
    from dem.measure import contact_forces, disc_stress

    per_disc = disc_stress(sim)
    inner = len(x) // 2 + 15
    solid = np.pi * r[0] ** 2 / (np.sqrt(3) / 2 * s**2)
    assert per_disc[inner, 0, 0] == pytest.approx(expected / solid, rel=1e-9)
    assert per_disc[inner, 0, 1] == pytest.approx(0.0, abs=1e-9 * abs(expected))
    # Summed with the disc volumes it is the whole assembly's Love-Weber sum.
    volume = np.pi * r**2 * sim.thickness
    pairs, forces, _ = contact_forces(sim)
    love = -np.einsum("ka,kb->ab", forces, sim.x[pairs[:, 1]] - sim.x[pairs[:, 0]])
    np.testing.assert_allclose(np.einsum("k,kab->ab", volume, per_disc), love, rtol=1e-12)


@pytest.mark.parametrize("ratio", [1.0, 2.5, 1e6])
def test_bonded_hexagonal_lattice_has_the_lattice_elastic_constants(ratio):
    # Affine uniaxial strain of a bonded triangular lattice (discs moved kinematically).
    # Lattice theory, bonds of normal stiffness K_n and shear K_t = K_n / ratio:
    # lambda = sqrt(3)/4 (K_n - K_t), mu = sqrt(3)/4 (K_n + K_t) per unit thickness, so
    # sigma_xx = (lambda + 2 mu) eps and sigma_yy = lambda eps (nu = 1/3 for K_t = 0).
    from dem.bonds import ParallelBond

    x, r, s = hexagonal_packing(rows=24, cols=24)
    modulus = 1e9
    bond = ParallelBond(modulus, ratio, tensile_strength=1e12, cohesion=1e12)
    strain_rate = 10.0
    sim = Simulation(x, r, LinearContact(1e6, 1e6), bond=bond, fixed=np.ones(len(x), bool),
                     velocity=np.column_stack([strain_rate * x[:, 0], np.zeros(len(x))]), dt=1e-8)
    sim.bond_contacts(gap=1e-9)
    steps = 1000
    sim.run(steps)
    eps = strain_rate * steps * sim.dt
    kn = modulus * 2 * r[0] / (2 * r[0])  # bond stiffness k_n A = E 2R t / (r_i + r_j) = E t
    kt = kn / ratio
    lam, mu = np.sqrt(3) / 4 * (kn - kt), np.sqrt(3) / 4 * (kn + kt)
    sigma = stress_tensor(sim, Circle(tuple(x[len(x) // 2 + 12]), 7e-3))
    # The lattice stretches by 1e-4 (geometric non-linearity ~eps) and the circle's
    # porosity is the lattice's to 0.1 %: agreement within 0.5 %.
    assert sigma[0, 0] == pytest.approx((lam + 2 * mu) * eps, rel=5e-3)
    assert sigma[1, 1] == pytest.approx(lam * eps, rel=5e-3, abs=5e-3 * mu * eps)
    assert abs(sigma[0, 1]) < 1e-3 * mu * eps
