"""Uniaxial compression of a bonded triangular lattice against lattice elasticity."""

import numpy as np
import pytest

from dem import LinearContact, Simulation
from dem.bonds import ParallelBond
from dem.gallery import hexagonal_packing
from dem.lab.procedures import platens, uniaxial_compression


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


