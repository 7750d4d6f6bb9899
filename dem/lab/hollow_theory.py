"""How strong a thick-walled cylinder is under external pressure: onset and collapse.

Paper 4's hollow cylinder (:mod:`dem.lab.hollow`): an annulus ``a < r < b`` (``a`` the
cavity's radius, ``b`` the outside's), the cavity empty at 0, the outside at ``P``.
Stresses here are *compression positive* (as the rock-mechanics texts these formulas
come from), plane strain, and the rock's strength is Mohr-Coulomb,

    sigma_1 = UCS + N sigma_3,   N = (1 + sin phi) / (1 - sin phi),
    UCS = 2 c cos phi / (1 - sin phi) = 2 c sqrt(N)

(``c`` the cohesion, ``phi`` the friction angle; :func:`mohr_coulomb_fit` measures them
from biaxial tests).  In the wall ``sigma_theta`` is the largest stress and
``sigma_r`` the least (``sigma_r = 0`` at the cavity).

Two ways the pressure can load the wall:

* **Jacketed** (an impermeable membrane round the sample; the lab tests of Ewy & Cook
  1990): ``P`` is a traction on the outside, no pore pressure in the wall.  Elastic
  (Lamé), the hoop stress at the cavity is ``2 P b^2 / (b^2 - a^2)``: the first failure
  (*onset*) at ``P = UCS (1 - (a/b)^2) / 2`` (:func:`dem.lab.hollow.lame_onset_pressure`).
  Elastic-perfectly-plastic, the wall collapses once it has yielded all through
  (:func:`mohr_coulomb_collapse_pressure`)::

      P_c = UCS / (N - 1) ((b/a)^(N - 1) - 1)    (-> UCS ln(b/a) as phi -> 0)

  integrating ``d sigma_r / dr = (sigma_theta - sigma_r) / r`` out from the cavity with
  ``sigma_theta`` on the yield line: the radial stress the wall builds up confines the
  rock behind, and the more so the larger ``phi``.

* **Drained** (paper 4's test and its model: the fluid flows through the wall into the
  cavity).  In steady radial flow the pore pressure is ``p = P ln(r/a) / ln(b/a)``; the
  rock's strength acts on the *effective* stress ``sigma' = sigma - p`` (Biot 1).  At the
  outside ``sigma'_r = P - p = 0``: the load does not arrive as a traction but as the
  seepage force ``-dp/dr`` spread through the wall.  Equilibrium in effective stress,
  ``d sigma'_r / dr = (sigma'_theta - sigma'_r) / r - dp/dr``, with ``sigma'_r = 0`` at
  both surfaces; with ``sigma'_theta`` on the yield line and ``x = ln(r/a)``,
  ``d sigma'_r / dx = UCS - P / ln(b/a) + (N - 1) sigma'_r``, whose solution from 0
  returns to 0 at ``b`` only if ``P = UCS ln(b/a)``; for a larger ``P`` it runs into
  tension and stays there.  So the drained collapse is (:func:`drained_collapse_pressure`)::

      P_c = UCS ln(b/a)           whatever phi

  the wall in uniaxial compression (``sigma'_r = 0``, ``sigma'_theta = UCS``) all
  through: the fluid takes away the confinement the jacketed wall builds up.  The
  drained elastic onset (:func:`drained_onset_pressure`) is a little *higher* than the
  jacketed one: the seepage force loads the wall through its thickness, not at its
  outside, and the hoop stress at the cavity is ``2.49 P`` instead of Lamé's ``2.93 P``
  for paper 4's radii (nu 0.21).

A *brittle* rock, whose strength drops once it has failed, fails below the plastic
collapse: with no strength left after the peak it fails at the onset (the lower
figure); :func:`brittle_plastic_collapse_pressure` gives the jacketed collapse for a
residual strength in between.

Units SI (Pa, m, radians).
"""

from __future__ import annotations

import numpy as np

__all__ = ["flow_factor", "mohr_coulomb_collapse_pressure", "drained_collapse_pressure", "drained_onset_pressure",
           "drained_hoop_factor", "brittle_plastic_collapse_pressure", "mohr_coulomb_fit"]


def _check_radii(inner_radius, outer_radius):
    if not (0 < inner_radius < outer_radius and np.isfinite(outer_radius)):
        raise ValueError(f"need 0 < inner_radius < outer_radius (m), got {inner_radius!r} and {outer_radius!r}")


def _check_angle(friction_angle, name="friction_angle"):
    if not (0 <= friction_angle < np.pi / 2):
        raise ValueError(f"{name} must be in [0, pi/2) radians, got {friction_angle!r}")


def flow_factor(friction_angle: float) -> float:
    """Mohr-Coulomb's ``N = (1 + sin phi) / (1 - sin phi)`` (``phi`` in radians)."""
    _check_angle(friction_angle)
    s = np.sin(friction_angle)
    return float((1 + s) / (1 - s))


def mohr_coulomb_collapse_pressure(ucs: float, friction_angle: float, inner_radius: float,
                                   outer_radius: float) -> float:
    """External pressure (Pa) at which a jacketed elastic-perfectly-plastic Mohr-Coulomb
    annulus has yielded all through: ``UCS / (N - 1) ((b/a)^(N - 1) - 1)``, ``UCS ln(b/a)``
    at ``phi = 0`` (Tresca)."""
    _check_radii(inner_radius, outer_radius)
    ratio = outer_radius / inner_radius
    k = flow_factor(friction_angle) - 1
    if k < 1e-12:
        return float(ucs * np.log(ratio))
    return float(ucs / k * (ratio**k - 1))


def drained_collapse_pressure(ucs: float, inner_radius: float, outer_radius: float) -> float:
    """External pressure (Pa) at which a drained annulus (steady radial flow into the
    cavity at 0) of elastic-perfectly-plastic Mohr-Coulomb rock collapses:
    ``UCS ln(b/a)``, whatever the friction angle (see the module docstring)."""
    _check_radii(inner_radius, outer_radius)
    return float(ucs * np.log(outer_radius / inner_radius))


def drained_hoop_factor(inner_radius: float, outer_radius: float, poisson_ratio: float) -> float:
    """Hoop stress at the cavity over ``P`` (compression positive) of an elastic drained
    annulus in steady radial flow, plane strain, Biot 1::

        2 (b^2 - kappa I_b / P) / (b^2 - a^2),   kappa = (1 - 2 nu) / (1 - nu),
        I_b / P = b^2 / 2 - (b^2 - a^2) / (4 ln(b/a))   (integral of r p dr over the wall)

    (the pore pressure enters as a steady temperature field would; ``kappa = 0`` gives
    Lamé's ``2 b^2 / (b^2 - a^2)``)."""
    _check_radii(inner_radius, outer_radius)
    if not (-1 < poisson_ratio < 0.5):
        raise ValueError(f"poisson_ratio must be in (-1, 0.5), got {poisson_ratio!r}")
    a2, b2 = inner_radius**2, outer_radius**2
    kappa = (1 - 2 * poisson_ratio) / (1 - poisson_ratio)
    integral = b2 / 2 - (b2 - a2) / (4 * np.log(outer_radius / inner_radius))
    return float(2 * (b2 - kappa * integral) / (b2 - a2))


def drained_onset_pressure(ucs: float, inner_radius: float, outer_radius: float, poisson_ratio: float) -> float:
    """External pressure (Pa) at which the drained elastic hoop stress at the cavity
    (:func:`drained_hoop_factor`) reaches the UCS (the pore pressure is 0 there)."""
    return float(ucs / drained_hoop_factor(inner_radius, outer_radius, poisson_ratio))


def brittle_plastic_collapse_pressure(ucs: float, friction_angle: float, residual_ucs: float,
                                      residual_friction_angle: float, inner_radius: float, outer_radius: float,
                                      samples: int = 2001) -> float:
    """Jacketed collapse (Pa) of an elastic-brittle-plastic annulus: rock that has
    failed keeps only a residual strength (``residual_ucs``, ``residual_friction_angle``).

    With the failed zone out to ``c``, its radial stress there is
    ``s_c = UCS_r / (N_r - 1) ((c/a)^(N_r - 1) - 1)``; the elastic ring ``c < r < b``
    under ``s_c`` inside and ``P`` outside is at the peak strength at ``c``,
    ``sigma_theta(c) = UCS + N s_c``, which with Lamé's ``sigma_theta(c) =
    (2 P b^2 - s_c (b^2 + c^2)) / (b^2 - c^2)`` gives ``P(c)``.  The zone grows with
    ``P`` while ``P(c)`` rises; the collapse is the first maximum of ``P(c)`` from
    ``c = a`` (the onset, ``c = a``, when ``P(c)`` falls at once: the brittle case,
    ``residual_ucs = 0`` and ``phi_r = 0``)."""
    _check_radii(inner_radius, outer_radius)
    _check_angle(residual_friction_angle, "residual_friction_angle")
    a, b = inner_radius, outer_radius
    n_peak, n_res = flow_factor(friction_angle), flow_factor(residual_friction_angle)
    c = np.linspace(a, b, samples)[:-1]
    if n_res - 1 < 1e-12:
        s_c = residual_ucs * np.log(c / a)
    else:
        s_c = residual_ucs / (n_res - 1) * ((c / a) ** (n_res - 1) - 1)
    p = ((ucs + n_peak * s_c) * (b**2 - c**2) + s_c * (b**2 + c**2)) / (2 * b**2)
    falls = np.flatnonzero(np.diff(p) < 0)
    return float(p[falls[0]] if len(falls) else p[-1])


def mohr_coulomb_fit(confining_stress, peak_stress) -> dict:
    """Mohr-Coulomb from peak strengths at several confinements (Pa, compression
    positive): the least-squares line ``sigma_1 = UCS + N sigma_3``, its friction angle
    ``phi = asin((N - 1) / (N + 1))`` (radians) and cohesion ``c = UCS / (2 sqrt N)``.

    Returns ``dict(ucs, N, friction_angle, cohesion, residual)`` (``residual``: the rms
    misfit of ``sigma_1``, Pa)."""
    s3 = np.asarray(confining_stress, dtype=float)
    s1 = np.asarray(peak_stress, dtype=float)
    if s3.shape != s1.shape or s3.ndim != 1 or len(s3) < 2 or len(np.unique(s3)) < 2:
        raise ValueError("need peak stresses at two confinements or more, as two arrays of one length")
    if np.any(s3 < 0) or np.any(s1 <= s3):
        raise ValueError("need confining_stress >= 0 and peak_stress above it (Pa, compression positive)")
    slope, intercept = np.polyfit(s3, s1, 1)
    if not slope >= 1:
        raise ValueError(f"the peak strength falls with the confinement (slope {slope:.3g} < 1): no Mohr-Coulomb fit")
    residual = float(np.sqrt(np.mean((s1 - intercept - slope * s3) ** 2)))
    return dict(ucs=float(intercept), N=float(slope), friction_angle=float(np.arcsin((slope - 1) / (slope + 1))),
                cohesion=float(intercept / (2 * np.sqrt(slope))), residual=residual)
