"""Plate with a circular hole (Kirsch) and the Hubbert-Willis breakdown pressure.

Far-field stresses ``sigma_H`` along x and ``sigma_h`` along y and a borehole pressure
``p_w``, all compression positive (rock-mechanics loads).  Round the hole (radius a) the
hoop stress, compression positive, at angle ``theta`` from the ``sigma_H`` direction is::

    sigma_theta = sigma_H + sigma_h - 2 (sigma_H - sigma_h) cos(2 theta) - p_w

Its least compressive value sits at theta = 0: ``3 sigma_h - sigma_H - p_w``.  Tensile
failure when the effective hoop stress ``sigma_theta - P_0`` reaches ``-T`` gives the
Hubbert-Willis breakdown pressure ``P_b = 3 sigma_h - sigma_H + T - P_0`` (paper 2, Eq. 11).

The FE model is a quarter plate of half-width ``L`` with symmetry planes; a finite plate
carries the far field on its sides, so the hoop stress at the hole approaches Kirsch
as ``L / a`` grows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .elasticity import element_from_name, polar_stresses, solve_plane_strain
from .meshes import quarter_plate_with_hole

__all__ = ["kirsch_hoop_stress", "kirsch_stresses", "hubbert_willis", "KirschResult", "kirsch_breakdown"]


def kirsch_hoop_stress(theta, sigma_H, sigma_h, borehole_pressure=0.0):
    """Hoop stress at the hole wall (Pa, compression positive); theta from sigma_H."""
    theta = np.asarray(theta, dtype=float)
    return sigma_H + sigma_h - 2 * (sigma_H - sigma_h) * np.cos(2 * theta) - borehole_pressure


def kirsch_stresses(r, theta, sigma_H, sigma_h, borehole_pressure=0.0, hole_radius=1.0):
    """Kirsch's full field round the hole: radial, hoop and shear stress (Pa, compression
    positive) at radius ``r`` (m, ``>= hole_radius``) and angle ``theta`` from sigma_H::

        sigma_r  = S (1 - a^2/r^2) + D (1 - 4 a^2/r^2 + 3 a^4/r^4) cos 2 theta + p a^2/r^2
        sigma_t  = S (1 + a^2/r^2) - D (1 + 3 a^4/r^4) cos 2 theta - p a^2/r^2
        tau_rt   = -D (1 + 2 a^2/r^2 - 3 a^4/r^4) sin 2 theta

    with ``S = (sigma_H + sigma_h) / 2``, ``D = (sigma_H - sigma_h) / 2``, ``p`` the
    borehole pressure (Jaeger, Cook & Zimmerman, Fundamentals of Rock Mechanics, 2007,
    Sect. 8.4 and 8.5).  At ``r = a`` the hoop stress is :func:`kirsch_hoop_stress`."""
    r = np.asarray(r, dtype=float)
    theta = np.asarray(theta, dtype=float)
    if np.any(r < hole_radius * (1 - 1e-12)):
        raise ValueError(f"r must be at least the hole radius {hole_radius!r} m, got min {float(np.min(r))!r}")
    mean, half = 0.5 * (sigma_H + sigma_h), 0.5 * (sigma_H - sigma_h)
    q2, q4 = (hole_radius / r) ** 2, (hole_radius / r) ** 4
    c, s = np.cos(2 * theta), np.sin(2 * theta)
    radial = mean * (1 - q2) + half * (1 - 4 * q2 + 3 * q4) * c + borehole_pressure * q2
    hoop = mean * (1 + q2) - half * (1 + 3 * q4) * c - borehole_pressure * q2
    shear = -half * (1 + 2 * q2 - 3 * q4) * s
    return radial, hoop, shear


def hubbert_willis(sigma_H, sigma_h, tensile_strength, pore_pressure=0.0):
    """Breakdown pressure ``P_b = 3 sigma_h - sigma_H + T - P_0`` (Pa, compression positive)."""
    return 3 * sigma_h - sigma_H + tensile_strength - pore_pressure


@dataclass(frozen=True)
class KirschResult:
    """FE breakdown pressure against Hubbert-Willis, and the hoop stress round the hole."""

    breakdown_pressure_fe: float
    breakdown_pressure_formula: float
    plate_half_width: float
    hole_radius: float
    theta: list          # sample angles from sigma_H, rad
    hoop_stress_fe: list  # Pa, compression positive, at p_w = P_b (FE)
    hoop_stress_kirsch: list

    @property
    def relative_difference(self) -> float:
        """``|P_b(FE) - P_b| / |P_b|``; when Hubbert-Willis gives ``P_b = 0`` (e.g.
        ``sigma_H = 3 sigma_h`` with ``T = P_0 = 0``), relative to the largest hoop stress
        round the hole instead, the problem's stress scale."""
        difference = abs(self.breakdown_pressure_fe - self.breakdown_pressure_formula)
        scale = abs(self.breakdown_pressure_formula) or max(map(abs, self.hoop_stress_kirsch), default=0.0)
        return difference / scale if scale > 0 else difference


def _hole_hoop_stress(mapped, sigma_H, sigma_h, borehole_pressure, youngs, poisson, element, angles, hole_radius, half_width):
    tol = 1e-9 * half_width
    hole = mapped.facets_where(lambda rho, t: rho < tol)
    right = mapped.facets_where(lambda rho, t: (rho > 1 - tol) & (t < np.pi / 4))
    top = mapped.facets_where(lambda rho, t: (rho > 1 - tol) & (t > np.pi / 4))
    solution = solve_plane_strain(
        mapped, element, youngs, poisson, [(hole, borehole_pressure), (right, sigma_H), (top, sigma_h)]
    )
    # Just inside the wall.
    r = hole_radius * (1 + 1e-9)
    points = np.vstack([r * np.cos(angles), r * np.sin(angles)])
    return -polar_stresses(*points, *solution.stress_at(points))[1]  # compression positive


def kirsch_breakdown(
    sigma_H: float,
    sigma_h: float,
    tensile_strength: float,
    pore_pressure: float = 0.0,
    hole_radius: float = 0.1,
    plate_half_width: float | None = None,
    youngs: float = 10e9,
    poisson: float = 0.25,
    element: str = "p2",
    refinement: int = 2,
) -> KirschResult:
    """Breakdown pressure from the FE hoop stress, against Hubbert-Willis.

    The problem is linear in the borehole pressure, so two solves (far field alone,
    then unit borehole pressure) give the hoop stress at theta = 0 as a line in ``p_w``;
    breakdown is where ``sigma_theta - P_0 = -T``.  Stresses in Pa, compression positive.
    Elastic constants do not enter the stresses of this traction problem.
    """
    if not (tensile_strength >= 0 and np.isfinite(tensile_strength)):
        raise ValueError(f"tensile_strength must be >= 0 (Pa, the magnitude of the tension the rock bears), "
                         f"got {float(tensile_strength)!r}")
    for name, value in (("sigma_H", sigma_H), ("sigma_h", sigma_h), ("pore_pressure", pore_pressure)):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {float(value)!r} Pa")
    if not (hole_radius > 0 and np.isfinite(hole_radius)):
        raise ValueError(f"hole_radius must be positive, got {float(hole_radius)!r} m")
    if plate_half_width is None:
        plate_half_width = 40.0 * hole_radius
    mapped = quarter_plate_with_hole(hole_radius, plate_half_width, refinement)
    scalar = element_from_name(element)
    angles = np.linspace(0.0, np.pi / 2, 19)
    args = (youngs, poisson, scalar, angles, hole_radius, plate_half_width)
    far = _hole_hoop_stress(mapped, sigma_H, sigma_h, 0.0, *args)
    unit = _hole_hoop_stress(mapped, 0.0, 0.0, 1.0, *args)
    # sigma_theta(0) = far[0] + p_w unit[0]; breakdown: far[0] + p_b unit[0] - P_0 = -T
    p_b = (-tensile_strength + pore_pressure - far[0]) / unit[0]
    return KirschResult(
        breakdown_pressure_fe=float(p_b),
        breakdown_pressure_formula=float(hubbert_willis(sigma_H, sigma_h, tensile_strength, pore_pressure)),
        plate_half_width=float(plate_half_width),
        hole_radius=float(hole_radius),
        theta=angles.tolist(),
        hoop_stress_fe=(far + p_b * unit).tolist(),
        hoop_stress_kirsch=kirsch_hoop_stress(angles, sigma_H, sigma_h, p_b).tolist(),
    )
