"""Uniaxial compression of a bonded triangular lattice against lattice elasticity."""

import numpy as np
import pytest

from dem import LinearContact, Simulation
from dem.bonds import ParallelBond
from dem.gallery import hexagonal_packing
from dem.labtests import platens, uniaxial_compression


def test_uniaxial_lattice_modulus_and_poisson_ratio():
    # 32 columns: the free edges (outer discs have 4 bonds, not 6) soften the sample by
    # 12 % at 12 columns, 2 % at 24; the soft contacts stiffen it by ~2 %.
    x, r, s = hexagonal_packing(rows=20, cols=32)
    kn_bond, ratio = 1e10, 2.5
    bond = ParallelBond(kn_bond, ratio, tensile_strength=1e12, cohesion=1e12)
    # Contacts 100x softer than the bonds: they stiffen the compressed bond directions
    # by ~1 %, and the platens load the end rows through them.
    sim = Simulation(x, r, LinearContact(1e8, 1e8, friction=0.0), bond=bond, local_damping=0.7,
                     walls=platens(x[:, 1].min() - r[0], x[:, 1].max() + r[0]))
    sim.bond_contacts(gap=1e-9)
    result = uniaxial_compression(sim, platen_speed=0.01, max_strain=2e-4, records=20, fit_range=(0.3, 0.95))
    kt = kn_bond / ratio
    lam, mu = np.sqrt(3) / 4 * (kn_bond - kt), np.sqrt(3) / 4 * (kn_bond + kt)
    youngs, nu = 4 * mu * (lam + mu) / (lam + 2 * mu), lam / (lam + 2 * mu)
    assert result.youngs_modulus == pytest.approx(youngs, rel=0.04)
    # The lateral gauges sit on the free edges, which bulge less regularly: measured
    # 0.165-0.172 for 24-48 columns against 0.176.
    assert result.poisson_ratio == pytest.approx(nu, abs=0.015)
    assert result.cracks[-1] == 0 and "UniaxialResult" in str(result)


@pytest.mark.parametrize("angle, size", [(0.0, 20), (45.0, 50)])
def test_square_lattice_moduli(angle, size):
    """Bonded square lattice: E = K_n / t and nu = 0 along its axes; at 45 degrees
    E = 2 K_n K_s / (t (K_n + K_s)), nu = (K_n - K_s) / (K_n + K_s)."""
    from dem.gallery import square_packing

    x, r, _ = square_packing(size, size, angle=angle)
    bond_modulus, ratio, k_contact = 1e10, 2.5, 1e8
    bond = ParallelBond(bond_modulus, ratio, tensile_strength=1e12, cohesion=1e12)
    sim = Simulation(x, r, LinearContact(k_contact, k_contact, friction=0.0), bond=bond, local_damping=0.7,
                     walls=platens(x[:, 1].min() - r[0], x[:, 1].max() + r[0]))
    sim.bond_contacts(gap=1e-9)
    result = uniaxial_compression(sim, platen_speed=0.01, max_strain=2e-4, records=20, fit_range=(0.3, 0.95))
    # Per bond: the bond's springs (k A = E t for equal discs, lambda = 1) and the
    # contact's, which touch from the start and stay compressed.
    kn, ks = bond_modulus + k_contact, bond_modulus / ratio + k_contact
    if angle == 0.0:
        youngs, nu, rel = kn, 0.0, 0.01
    else:
        # The free edges (outer discs have 2 bonds, not 4) soften it: -4 % at 30 x 30,
        # -3.4 % at 40 x 40, -1.2 % at 50 x 50.
        youngs, nu, rel = 2 * kn * ks / (kn + ks), (kn - ks) / (kn + ks), 0.025
    assert result.youngs_modulus == pytest.approx(youngs, rel=rel)
    assert result.poisson_ratio == pytest.approx(nu, abs=0.01)
