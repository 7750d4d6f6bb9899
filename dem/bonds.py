"""Parallel bonds (Potyondy and Cundall 2004, in 2D) with breakage and a crack log.

A parallel bond is a patch of elastic springs between two discs, acting in parallel
with their linear contact.  Its section is ``2 R t`` wide (``R = lambda min(r_i, r_j)``,
``t`` the thickness), with area ``A = 2 R t`` and second moment ``I = 2 R^3 t / 3``; the
springs have normal and shear stiffness per area ``k_n = E / (r_i + r_j)``,
``k_s = k_n / (k_n / k_s)``.  Forces and moment are updated incrementally::

    F_n += k_n A v_n dt      (tension positive: separating discs pull on the bond)
    F_s += k_s A v_t dt
    M   += k_n I (omega_j - omega_i) dt

The largest edge stresses ``sigma = F_n / A + |M| R / I`` (tension positive) and
``tau = |F_s| / A`` are checked every step: the bond breaks in tension when
``sigma >= sigma_c`` and in shear when ``tau >= c - (F_n / A) tan(phi)`` (a plain shear
strength when ``phi = 0``; paper 3's cohesion and friction angle otherwise).  A broken
bond is gone for good; its contact goes on as a linear frictional one.  Every break is
logged as a crack: time, position (the bond's centre), type (0 tensile, 1 shear) and the
pair of discs.

The bond's strain energy is ``F_n^2 / (2 k_n A) + F_s^2 / (2 k_s A) + M^2 / (2 k_n I)``
(:func:`bond_strain_energy`); when a bond breaks, that energy is released (to the
discs' motion and, through it, to the dampers) and the energy ledger logs it.

Bonds are rows of the table of assigned contacts (:mod:`dem.assigned`, model
``BOND``), which holds each bond's own parameters and its history ``F_n, F_s, M``; its
kernel updates them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["ParallelBond", "TENSILE", "SHEAR", "bond_strain_energy"]

TENSILE, SHEAR = 0, 1


@dataclass(frozen=True)
class ParallelBond:
    """Parallel-bond parameters (SI units).

    Parameters
    ----------
    modulus : float
        Bond effective modulus ``E`` (Pa).
    stiffness_ratio : float
        ``k_n / k_s`` of the bond springs.
    tensile_strength : float
        ``sigma_c`` (Pa).
    cohesion : float
        Shear strength at zero normal stress ``c`` (Pa).
    friction_angle : float
        ``phi`` in degrees; 0 makes the shear strength the plain value ``c``.
    radius_multiplier : float
        ``lambda``: bond radius over the smaller disc radius.
    """

    modulus: float
    stiffness_ratio: float
    tensile_strength: float
    cohesion: float
    friction_angle: float = 0.0
    radius_multiplier: float = 1.0

    def __post_init__(self) -> None:
        for name in ("modulus", "stiffness_ratio", "tensile_strength", "cohesion", "radius_multiplier"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if not 0 <= self.friction_angle < 90:
            raise ValueError(f"friction_angle must be in [0, 90) degrees, got {self.friction_angle!r}")


def bond_strain_energy(fn, fs, moment, radius_i, radius_j, bond: ParallelBond, thickness: float = 1.0):
    """Elastic energy held by bonds with normal force ``fn``, shear force ``fs`` (N) and
    moment ``moment`` (N m) between discs of radii ``radius_i``, ``radius_j`` (m): J,
    per bond (arrays broadcast)."""
    rb = bond.radius_multiplier * np.minimum(radius_i, radius_j)
    area = 2.0 * rb * thickness
    inertia = 2.0 * rb**3 * thickness / 3.0
    kn = bond.modulus / (np.asarray(radius_i) + np.asarray(radius_j))
    ks = kn / bond.stiffness_ratio
    return fn**2 / (2.0 * kn * area) + fs**2 / (2.0 * ks * area) + moment**2 / (2.0 * kn * inertia)


@njit(cache=True, inline="always")
def _bond_energy(fn, fs, moment, kn, ks, area, inertia):
    return fn * fn / (2.0 * kn * area) + fs * fs / (2.0 * ks * area) + moment * moment / (2.0 * kn * inertia)
