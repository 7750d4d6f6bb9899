"""Shear strength of rock joints from theory, to set beside a direct-shear test.

Sign convention: the joint normal stress ``sigma_n`` is compression positive (rock
mechanics), in Pa, as are the strengths.
"""

from __future__ import annotations

import numpy as np

__all__ = ["barton_peak_shear"]


def barton_peak_shear(sigma_n, jrc, jcs, phi_r_deg):
    """Barton's peak shear strength of a rough joint (the JRC-JCS criterion).

    ``tau = sigma_n tan(phi_r + JRC log10(JCS / sigma_n))``, the angle in degrees.

    Parameters
    ----------
    sigma_n : float or array
        Effective normal stress on the joint, Pa, compression positive (> 0).
    jrc : float or array
        Joint roughness coefficient, 0 to 20 (0: a planar joint, ``tau = sigma_n
        tan(phi_r)``).
    jcs : float or array
        Joint wall compressive strength, Pa (> 0; the rock's UCS for fresh walls).
    phi_r_deg : float or array
        Residual friction angle, degrees, 0 to 90 (exclusive).

    Returns
    -------
    float or array
        Peak shear stress, Pa.

    Notes
    -----
    The roughness term ``JRC log10(JCS / sigma_n)`` is the dilation angle the
    asperities add at peak; it shrinks as ``sigma_n`` rises and vanishes at
    ``sigma_n = JCS``, where asperities are sheared off rather than ridden over.
    Barton and Choubey (1977) advise keeping the total angle below about 70 degrees
    (low stress, ``sigma_n / JCS`` under about 0.01); the formula is not clipped here,
    but a total of 90 degrees or more (no finite strength) or below 0 (a negative
    strength, sigma_n far above JCS) raises ValueError.
    """
    sigma_n = np.asarray(sigma_n, dtype=float)
    jrc = np.asarray(jrc, dtype=float)
    jcs = np.asarray(jcs, dtype=float)
    phi_r = np.asarray(phi_r_deg, dtype=float)
    if np.any(~(sigma_n > 0)) or np.any(~np.isfinite(sigma_n)):
        raise ValueError(f"sigma_n must be a positive, finite compressive stress (Pa), got {sigma_n!r}")
    if np.any(~((jrc >= 0) & (jrc <= 20))):
        raise ValueError(f"jrc must be within Barton's scale 0 to 20, got {jrc!r}")
    if np.any(~(jcs > 0)) or np.any(~np.isfinite(jcs)):
        raise ValueError(f"jcs must be a positive, finite strength (Pa), got {jcs!r}")
    if np.any(~((phi_r >= 0) & (phi_r < 90))):
        raise ValueError(f"phi_r_deg must be an angle from 0 to 90 degrees (exclusive), got {phi_r!r}")
    angle = phi_r + jrc * np.log10(jcs / sigma_n)
    if np.any(angle >= 90):
        raise ValueError(
            f"phi_r + JRC log10(JCS / sigma_n) reaches {np.max(angle):.4g} degrees (>= 90): sigma_n is "
            "too low against JCS for Barton's criterion"
        )
    if np.any(angle < 0):
        raise ValueError(
            f"phi_r + JRC log10(JCS / sigma_n) falls to {np.min(angle):.4g} degrees (< 0): sigma_n is "
            "so far above JCS that the criterion gives a negative strength"
        )
    tau = sigma_n * np.tan(np.radians(angle))
    return float(tau) if tau.ndim == 0 else tau
