"""Constitutive laws of fracture flow, each a small plain function.

Stated with their units so they can be read like the formulas in a textbook.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Fluid", "WATER", "cubic_law_conductance"]


@dataclass(frozen=True)
class Fluid:
    """A Newtonian fluid.

    Parameters
    ----------
    viscosity : float
        Dynamic viscosity ``mu`` in Pa s.
    bulk_modulus : float
        Bulk modulus ``K_f`` in Pa, used only by transient (compressible) flow.
    """

    viscosity: float = 1.0e-3
    bulk_modulus: float = 2.2e9

    def __post_init__(self) -> None:
        if not (self.viscosity > 0 and np.isfinite(self.viscosity)):
            raise ValueError(f"viscosity must be positive (Pa s), got {self.viscosity!r}")
        if not (self.bulk_modulus > 0 and np.isfinite(self.bulk_modulus)):
            raise ValueError(f"bulk_modulus must be positive (Pa), got {self.bulk_modulus!r}")


#: Water at about 20 C.
WATER = Fluid(viscosity=1.0e-3, bulk_modulus=2.2e9)


def cubic_law_conductance(aperture, length, viscosity: float, width=1.0) -> np.ndarray:
    """Hydraulic conductance of parallel-plate fractures (the cubic law).

    ``C = w a^3 / (12 mu L)`` so that the flow rate is ``Q = C (p_1 - p_2)``.

    Parameters
    ----------
    aperture : array
        Hydraulic aperture ``a``, m.
    length : array
        Length ``L`` along the flow, m.
    viscosity : float
        ``mu``, Pa s.
    width : array or float
        Out-of-plane width ``w``, m (1 m gives flow per unit thickness).

    Returns
    -------
    array
        Conductance in m^3 / (Pa s).
    """
    aperture = np.asarray(aperture, dtype=float)
    # a * a * a, not a**3: numpy's power of an array takes 10x as long (0.034-0.039
    # against 0.003 s for 1e6 edges, a measurable part of a 1e6-edge solve), and the
    # product is within one unit in the last place of it (at most 2.2e-16 relative on
    # 1e6 random apertures).
    return np.asarray(width) * (aperture * aperture * aperture) / (12.0 * viscosity * np.asarray(length))
