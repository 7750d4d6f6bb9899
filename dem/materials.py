"""Bonded-disc materials of the three studies, with their samples and loading rates.

A :class:`Material` holds the micro-parameters a bonded-disc model needs (disc sizes,
density, linear contact, parallel bond) together with the sample sizes, platen speeds
and the laboratory (and published model) properties the tests compare against.

* ``COAL`` — paper 2, Table 2 (PFC2D, calibrated against the coal of a coal mine).
* ``GRANITE`` — paper 3's granite of the shear tests, calibrated with this code
  (:func:`dem.lab.calibration.calibrate`) to Table 5's lab figures; ``GRANITE_PAPER``
  holds paper 3's own Table 4 parameters (PFC2D).
* ``LIMESTONE`` — paper 4's limestone, calibrated with this code to the paper's
  uniaxial and Brazilian figures; ``LIMESTONE_PAPER`` holds paper 4's Table 2
  parameters (PFC3D, which in 2D give a UCS of about 30 MPa instead of 46).

The papers' parameters do not give the papers' figures here (another code, and paper
4's are 3D), hence the calibrated presets; ``benchmarks/calibrate_presets.py`` reruns
their calibration and prints what it reached.

What a paper does not give is filled in and marked ``assumed`` in the field's comment.

Running fast
------------
The papers' samples have 3e3-3e4 discs and their platens move slowly; for a quick run
:meth:`Material.scaled` coarsens the discs and speeds up the platens, by two documented
rules:

* **particle count** — ``r_min`` (and with it every radius) is scaled so the uniaxial
  sample holds about ``n`` discs; the sample keeps its size.  With ``k_n = E_c t`` the
  contact stiffness does not depend on the radius, so the elastic constants stay the
  same to within the scatter of the packing; strengths scatter more on fewer discs.
* **loading rate** — the test stays quasi-static while the platens take many wave
  transit times ``H / c`` (``c = sqrt(E_c / rho)``) to reach the peak, i.e.
  ``eps_peak c / v >= ~30``.  The coal at the paper's 0.05 m/s takes ~100 (eps_peak
  0.004, c 1.2 km/s).  Measured on 800-disc coal samples, two seeds each, UCS against
  the paper's rate: 0.3x: -0.2 and -3 %; 3x: +2 and +7 %; 10x: +22 and +30 %
  (E -6 %); 30x: +75 %.  So ``fast`` runs use ``rate=3`` (~30 transit times) and no
  more.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .bonds import ParallelBond
from .contact import LinearContact

__all__ = ["Material", "COAL", "GRANITE", "LIMESTONE", "GRANITE_PAPER", "LIMESTONE_PAPER", "PRESETS", "preset"]


@dataclass(frozen=True)
class Material:
    """A bonded-disc material and its lab samples (SI units, stresses in Pa).

    The linear contact follows PFC's deformability form ``k_n = E_c t`` (``A E_c / L``
    with ``A = 2 r_mean t`` and ``L = r_i + r_j``), ``k_s = k_n / (k_n/k_s)``; the bond
    is :class:`~dem.bonds.ParallelBond` with its own modulus and stiffness ratio.
    """

    name: str
    source: str
    density: float
    r_min: float
    radius_ratio: float
    porosity: float
    contact_modulus: float
    contact_stiffness_ratio: float
    friction: float
    bond_modulus: float
    bond_stiffness_ratio: float
    tensile_strength: float
    cohesion: float
    friction_angle: float
    radius_multiplier: float
    uniaxial_size: tuple       # (width, height), m
    brazilian_diameter: float  # m
    platen_speed: float        # uniaxial and biaxial, m/s (both platens together)
    brazilian_speed: float     # m/s
    genesis_stress: float      # isotropic stress the sample is packed to before bonding
    packing_modulus: float | None = None  # genesis contact modulus; None: contact_modulus
    lab: dict = field(default_factory=dict)    # measured on the rock: E, nu, ucs, tensile
    model: dict = field(default_factory=dict)  # the paper's own DEM result, same keys

    def contact(self, thickness: float = 1.0) -> LinearContact:
        kn = self.contact_modulus * thickness
        return LinearContact(kn, kn / self.contact_stiffness_ratio, friction=self.friction)

    def packing_key(self) -> tuple:
        """What the packing depends on: two materials with the same key get the same
        packing for a seed, whatever their bonds (as a calibration sweep needs)."""
        modulus = self.contact_modulus if self.packing_modulus is None else self.packing_modulus
        return (self.density, self.r_min, self.radius_ratio, self.porosity, modulus, self.genesis_stress)

    def bond(self) -> ParallelBond:
        return ParallelBond(self.bond_modulus, self.bond_stiffness_ratio, self.tensile_strength,
                            self.cohesion, self.friction_angle, self.radius_multiplier)

    def discs_in(self, area: float) -> float:
        """Expected number of discs filling ``area`` (m^2) at the material's porosity."""
        mean_area = np.pi * self.r_min**2 * (1 + self.radius_ratio + self.radius_ratio**2) / 3
        return (1 - self.porosity) * area / mean_area

    @property
    def uniaxial_discs(self) -> int:
        return int(round(self.discs_in(self.uniaxial_size[0] * self.uniaxial_size[1])))

    def scaled(self, n: int | None = None, rate: float = 1.0, **changes) -> "Material":
        """The same material with about ``n`` discs in the uniaxial sample (radii scaled)
        and platens ``rate`` times faster; ``changes`` replace other fields (e.g. a
        calibration's ``bond_modulus``)."""
        if n is not None and not n >= 10:
            raise ValueError(f"n must be at least 10 discs, got {n!r}")
        if not rate > 0:
            raise ValueError(f"rate must be positive, got {rate!r}")
        r_min = self.r_min if n is None else self.r_min * np.sqrt(self.uniaxial_discs / n)
        return replace(self, r_min=float(r_min), platen_speed=self.platen_speed * rate,
                       brazilian_speed=self.brazilian_speed * rate, **changes)


COAL = Material(
    name="coal", source="paper 2, Table 2 (PFC2D)",
    density=1635.0, r_min=0.5e-3, radius_ratio=1.66, porosity=0.15,
    contact_modulus=2.4e9, contact_stiffness_ratio=2.5, friction=0.71,
    bond_modulus=2.4e9, bond_stiffness_ratio=2.5, tensile_strength=7.0e6, cohesion=7.0e6,
    friction_angle=0.0,      # a plain shear strength, as the paper
    radius_multiplier=1.0,   # assumed (PFC's default)
    uniaxial_size=(0.05, 0.1), brazilian_diameter=0.05, platen_speed=0.05, brazilian_speed=0.025,
    genesis_stress=1e5,      # assumed: 1 % of the UCS
    lab=dict(E=2.97e9, nu=0.32, ucs=10.30e6, tensile=2.00e6),
    model=dict(E=3.06e9, nu=0.31, ucs=10.46e6, tensile=1.98e6),
)

GRANITE_PAPER = Material(
    name="granite-paper", source="paper 3, Tables 4-5 (PFC2D)",
    density=2205.0, r_min=0.12e-3, radius_ratio=1.66, porosity=0.15,  # porosity assumed
    contact_modulus=17.4e9, contact_stiffness_ratio=1.9, friction=0.5,  # friction assumed
    bond_modulus=17.4e9, bond_stiffness_ratio=1.9, tensile_strength=56e6, cohesion=56e6,
    friction_angle=30.0, radius_multiplier=1.0,
    uniaxial_size=(0.038, 0.076),  # the 38 mm cores, twice as high (assumed)
    brazilian_diameter=0.038, platen_speed=0.05, brazilian_speed=0.025,  # speeds assumed
    genesis_stress=1e6,      # assumed: 0.5 % of the UCS
    lab=dict(E=36.72e9, nu=0.226, ucs=184.91e6),
    model=dict(E=36.85e9, nu=0.225, ucs=184.29e6),
)

LIMESTONE_PAPER = Material(
    name="limestone-paper", source="paper 4, Table 2 (PFC3D parameters, used in 2D)",
    density=2600.0, r_min=0.85e-3 / 1.33, radius_ratio=1.66, porosity=0.15,  # mean radius 0.85 mm
    contact_modulus=30e9, contact_stiffness_ratio=1.0, friction=0.5,  # friction assumed
    bond_modulus=20e9, bond_stiffness_ratio=1.4, tensile_strength=30e6, cohesion=30e6,
    friction_angle=0.0, radius_multiplier=1.0,
    uniaxial_size=(0.0378, 0.1), brazilian_diameter=0.05, platen_speed=0.005, brazilian_speed=0.005,
    genesis_stress=0.4e6,
    lab=dict(),  # the paper gives ranges (UCS 30-250 MPa, E 15-55 GPa), not one rock
    model=dict(E=34e9, nu=0.21, ucs=46e6, tensile=6e6),
)

# Calibrated by this code (dem.lab.calibration.calibrate, no fits: from the paper's
# parameters, steered by paper 2's slopes); `python benchmarks/calibrate_presets.py`
# reruns both and prints these figures.  The packing stays the paper parameters' one
# (packing_modulus), as in the calibration.
GRANITE = replace(
    GRANITE_PAPER, name="granite",
    source="calibrated by this code (dem.lab.calibration.calibrate; python benchmarks/calibrate_presets.py "
           "--material granite) from paper 3's Table 4 parameters to its Table 5 lab figures (E 36.72 GPa, "
           "nu 0.226, UCS 184.91 MPa; no tensile target), on a scaled uniaxial sample of 1000 discs (983; the "
           "paper's radii put ~30,000 in it), seed 0, platens 5x, packed with the stress installed by scaling "
           "(procedure 4): reached E 36.62 GPa, nu 0.230, UCS 184.93 MPa in 2 rounds (misses -0.3 %, +0.004, "
           "+0.0 %), with specimens released after a fixed 2000 steps; released at rest (lab procedure 5) the "
           "same parameters give UCS 187.56 MPa (+1.4 %).  Calibrated at that count: use about it "
           "(Material.scaled(n=1000), or --n 1000)",
    # As printed (repr): the rounds' figures depend on the last digits (a bonded
    # sample's failure is chaotic: rounded to 6 digits, the UCS moves by 2 %).
    contact_modulus=28675628640.924034, contact_stiffness_ratio=1.7580076177863155,
    bond_modulus=28675628640.924034, bond_stiffness_ratio=1.7580076177863155,
    tensile_strength=138136414.30079877, cohesion=138136414.30079877, packing_modulus=17400000000.0,
)
LIMESTONE = replace(
    LIMESTONE_PAPER, name="limestone",
    source="calibrated by this code (dem.lab.calibration.calibrate; python benchmarks/calibrate_presets.py "
           "--material limestone) from paper 4's Table 2 parameters, with disc friction 1.0 (the paper gives "
           "none) and the bonds' kn/ks at the contacts' (paper 1.4), to paper 4's uniaxial and Brazilian "
           "figures (E 34 GPa, nu 0.21, UCS 46 MPa, sigma_t 6 MPa), on a scaled sample of 700 discs (689; the "
           "paper's radii put ~1390 in it) and a 360-disc Brazilian disc, seed 0, platens 10x, packed with "
           "the stress installed by scaling (procedure 4): reached E 34.05 GPa, nu 0.208, UCS 45.38 MPa, "
           "sigma_t 7.90 MPa in 4 rounds (misses +0.1 %, -0.002, -1.4 %, +32 %): not converged, sigma_t is out "
           "of reach (sigma_t/UCS is this model's own, 0.17, against the paper's 0.13).  At the paper's radii "
           "(1382 discs) the same parameters give about the same figures (benchmarks/preset_sizes.py)",
    friction=1.0,
    contact_modulus=33865694968.43549, contact_stiffness_ratio=1.423196987617364,
    bond_modulus=22577129978.956993, bond_stiffness_ratio=1.423196987617364,
    tensile_strength=42665982.823550016, cohesion=42665982.823550016, packing_modulus=30000000000.0,
)

PRESETS = {m.name: m for m in (COAL, GRANITE, LIMESTONE, GRANITE_PAPER, LIMESTONE_PAPER)}


def preset(name: str) -> Material:
    """A material by name: ``"coal"``, ``"granite"``, ``"limestone"`` (calibrated by this
    code), ``"granite-paper"`` or ``"limestone-paper"`` (the papers' parameters)."""
    if name not in PRESETS:
        raise ValueError(f"unknown material preset {name!r}; available: {sorted(PRESETS)}")
    return PRESETS[name]
