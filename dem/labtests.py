"""Virtual lab tests on bonded samples: uniaxial compression between platens.

The sample sits between a bottom and a top platen (rigid walls); its sides are free
(unconfined).  The platens close at a constant speed; the axial stress is the mean
platen force over the sample width (compression positive, Pa).  Strains are measured
on the discs, as strain gauges would be, so that the platen contacts' compliance does
not enter: axial from the mean heights of the top and bottom 5 % of the discs, lateral
from the width between the outermost 5 % on each side.  The test stops when the stress has fallen
below ``stop_fraction`` of its peak.  Derived: Young's modulus and Poisson's ratio
from a straight-line fit between 10 % and 50 % of the peak stress (the linear part),
UCS at the peak, and crack counts against strain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .simulation import Simulation, Walls

__all__ = ["UniaxialResult", "uniaxial_compression"]


@dataclass(frozen=True, eq=False)
class UniaxialResult:
    """Curves (arrays, one entry per record) and derived properties (SI)."""

    axial_strain: np.ndarray
    lateral_strain: np.ndarray
    axial_stress: np.ndarray  # Pa, compression positive
    cracks: np.ndarray        # cumulative count
    youngs_modulus: float
    poisson_ratio: float
    ucs: float
    peak_strain: float

    def __str__(self) -> str:
        return (f"UniaxialResult: E {self.youngs_modulus / 1e9:.3f} GPa, nu {self.poisson_ratio:.3f}, "
                f"UCS {self.ucs / 1e6:.3f} MPa at strain {self.peak_strain:.2e}, {int(self.cracks[-1])} cracks")


def _width(sim, side):
    """Sample width from the mean extent of the discs on each side (m)."""
    left = sim.x[side[0], 0] - sim.radius[side[0]]
    right = sim.x[side[1], 0] + sim.radius[side[1]]
    return float(right.mean() - left.mean())


def uniaxial_compression(sim: Simulation, platen_speed: float, max_strain: float, records: int = 200,
                         stop_fraction: float = 0.5, fit_range=(0.1, 0.5)) -> UniaxialResult:
    """Compress ``sim`` between its bottom (wall 0) and top (wall 1) platens.

    ``sim`` must have exactly two straight walls, bottom then top, with normals +y and
    -y (see :func:`platens`), and is advanced in place.  ``platen_speed`` (m/s) is the
    closing speed of the two together; the test runs to ``max_strain`` or until the
    stress falls below ``stop_fraction`` of its peak.
    """
    if len(sim.wall_point) != 2 or not np.allclose(sim.wall_normal, [[0, 1], [0, -1]]):
        raise ValueError("the simulation needs exactly two platens: bottom (normal +y) then top (normal -y)")
    if not (platen_speed > 0 and max_strain > 0):
        raise ValueError("platen_speed and max_strain must be positive")
    height0 = float(sim.wall_point[1, 1] - sim.wall_point[0, 1])
    x, y = sim.x[:, 0], sim.x[:, 1]
    band_x, band_y = 0.05 * np.ptp(x), 0.05 * np.ptp(y)
    side = (np.flatnonzero(x < x.min() + band_x), np.flatnonzero(x > x.max() - band_x))
    ends = (np.flatnonzero(y < y.min() + band_y), np.flatnonzero(y > y.max() - band_y))
    gauge = lambda: float(sim.x[ends[1], 1].mean() - sim.x[ends[0], 1].mean())  # noqa: E731
    gauge0 = gauge()
    width0 = _width(sim, side)
    sim.wall_velocity[0] = [0.0, 0.5 * platen_speed]
    sim.wall_velocity[1] = [0.0, -0.5 * platen_speed]
    total_steps = int(np.ceil(max_strain * height0 / (platen_speed * sim.dt)))
    per_record = max(total_steps // records, 1)
    strain, lateral, stress, cracks = [0.0], [0.0], [0.0], [sim.n_cracks]
    peak = 0.0
    while len(strain) <= records:
        sim.run(per_record)
        force = 0.5 * (-sim.wall_force[0, 1] + sim.wall_force[1, 1])  # pushing the platens apart
        sigma = force / (width0 * sim.thickness)
        strain.append((gauge0 - gauge()) / gauge0)
        lateral.append((_width(sim, side) - width0) / width0)
        stress.append(sigma)
        cracks.append(sim.n_cracks)
        peak = max(peak, sigma)
        if peak > 0 and sigma < stop_fraction * peak and strain[-1] > 0:
            break
    strain, lateral, stress, cracks = map(np.array, (strain, lateral, stress, cracks))
    k_peak = int(np.argmax(stress))
    pre = np.arange(k_peak + 1)
    lo, hi = fit_range
    linear = pre[(stress[pre] >= lo * stress[k_peak]) & (stress[pre] <= hi * stress[k_peak])]
    if len(linear) < 3:
        linear = pre[1:max(k_peak, 3)]
    youngs = float(np.polyfit(strain[linear], stress[linear], 1)[0])
    poisson = float(np.polyfit(strain[linear], lateral[linear], 1)[0])  # lateral expansion is positive
    return UniaxialResult(strain, lateral, stress, cracks, youngs, poisson, float(stress[k_peak]), float(strain[k_peak]))


def platens(bottom: float, top: float) -> Walls:
    """Two platens: ``y = bottom`` (normal +y) and ``y = top`` (normal -y)."""
    return Walls(np.array([[0.0, bottom], [0.0, top]]), np.array([[0.0, 1.0], [0.0, -1.0]]))
