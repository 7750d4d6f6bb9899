"""Linear contact: normal and shear springs, viscous dashpots, Coulomb friction.

Sign conventions (2D, unit thickness).  For a pair ``(i, j)``, ``n`` is the unit vector
from the centre of ``i`` towards ``j`` and ``t = (-n_y, n_x)``.  The overlap
``delta = r_i + r_j - |x_j - x_i|`` is positive in contact.  The normal force
``F_n = k_n delta - c_n v_n`` (``v_n`` the normal relative velocity of ``j`` with respect
to ``i``, negative while approaching) pushes the discs apart; the shear force ``F_s``
(along ``t``, acting on ``i``) is updated incrementally, ``F_s += k_s v_t dt``, and capped
by ``mu max(F_n, 0)``; while it slides its dashpot is off.  The dashpots
``c = 2 beta sqrt(m_eff k)`` give a restitution coefficient
``exp(-pi beta / sqrt(1 - beta^2))`` for a head-on collision (PFC's "full" dashpot mode:
the normal force may turn slightly attractive just before separation).

The kernel is compiled with numba; :func:`pair_forces_reference` is the same law in
plain numpy, used by the tests to check the kernel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["LinearContact", "pair_forces_reference"]


@dataclass(frozen=True)
class LinearContact:
    """Parameters of the linear contact model.

    Parameters
    ----------
    normal_stiffness, shear_stiffness : float
        ``k_n``, ``k_s`` in N/m (per unit thickness: the discs are 1 m thick unless the
        simulation's ``thickness`` says otherwise).
    friction : float
        Coulomb coefficient ``mu``.
    damping_ratio : float
        Critical damping ratio ``beta`` of the normal and shear dashpots (0 <= beta < 1).
    """

    normal_stiffness: float
    shear_stiffness: float
    friction: float = 0.5
    damping_ratio: float = 0.0

    def __post_init__(self) -> None:
        if not (self.normal_stiffness > 0 and self.shear_stiffness > 0):
            raise ValueError(
                f"normal_stiffness and shear_stiffness must be positive (N/m), got "
                f"{self.normal_stiffness!r}, {self.shear_stiffness!r}"
            )
        if not self.friction >= 0:
            raise ValueError(f"friction must be >= 0, got {self.friction!r}")
        if not 0 <= self.damping_ratio < 1:
            raise ValueError(f"damping_ratio must be in [0, 1), got {self.damping_ratio!r}")

    @classmethod
    def from_modulus(cls, modulus: float, stiffness_ratio: float, radius_i, radius_j, thickness=1.0, **kw):
        """PFC's deformability form: ``k_n = A E_c / L`` with ``A = 2 r_mean t``,
        ``L = r_i + r_j``; ``k_s = k_n / (k_n/k_s)``.  (For equal discs ``k_n = E_c t``.)"""
        r_mean = 0.5 * (radius_i + radius_j)
        kn = modulus * 2.0 * r_mean * thickness / (radius_i + radius_j)
        return cls(normal_stiffness=kn, shear_stiffness=kn / stiffness_ratio, **kw)


@njit(cache=True, inline="always")
def _pair(dx, dy, vx, vy, wi, wj, ri, rj, damping_root, shear, kn, ks, sqrt_kn, sqrt_ks, mu, dt):
    """Force on ``i`` from ``j`` for one contact, and its parts.

    ``(dx, dy)`` is ``x_j - x_i``, ``(vx, vy)`` is ``v_j - v_i``; ``wi, wj`` the spins.
    The dashpots ``c = 2 beta sqrt(m_eff k)`` come as :func:`damping_root`
    ``2 beta sqrt(m_eff)`` of the pair times ``sqrt_kn = sqrt(k_n)`` or ``sqrt_ks``:
    those square roots (and the effective mass's division) are the same for every
    step, so the callers take them once per pair or per run (measured: the pair loop
    30 % faster than with them inside it).
    Returns ``(shear, fx, fy, fs, dfx, dfy, dfs, slip_work)``: the updated shear
    (spring) force; the force on ``i`` ``(fx, fy)`` and its component ``fs`` along
    ``t`` (the torques are ``ri fs`` on ``i`` and ``rj fs`` on ``j``); the dashpots'
    part of them ``(dfx, dfy, dfs)``, which the caller turns into dissipated work with
    time-centred velocities; and the work dissipated by sliding in this step.
    ``ri`` or ``rj`` may be 0 (a wall).  Inlined into the loops that call it: as a
    called function, passing its arguments cost more than its arithmetic (measured: the
    whole step 1.9x faster inlined).

    The sliding work is the trapezoidal rule over the step's slip distance
    ``(trial - shear_new) / k_s``: the friction force at the start and at the end of
    the step, averaged (``(shear_old + shear_new) / 2``), so that it is second order in
    ``dt`` and consistent with the spring energy ``shear^2 / (2 k_s)`` kept in the
    ledger.
    """
    dist = np.sqrt(dx * dx + dy * dy)
    inv_dist = 1.0 / dist
    nx, ny = dx * inv_dist, dy * inv_dist
    tx, ty = -ny, nx
    overlap = ri + rj - dist
    # Relative velocity of the contact points (j's surface minus i's surface).
    rolling = wj * rj + wi * ri
    vrx = vx - rolling * tx
    vry = vy - rolling * ty
    vn = vrx * nx + vry * ny
    vt = vrx * tx + vry * ty
    cn = damping_root * sqrt_kn  # c = 2 beta sqrt(m_eff k)
    cs = damping_root * sqrt_ks
    fn = kn * overlap - cn * vn
    trial = shear + ks * vt * dt
    limit = mu * max(fn, 0.0)
    if abs(trial) > limit:
        new = limit if trial > 0 else -limit
        slip = 0.5 * (shear + new) * (trial - new) / ks
        damp_s = 0.0
    else:
        new = trial
        slip = 0.0
        damp_s = cs * vt
    fs = new + damp_s
    damp_n = cn * vn  # the dashpot's normal force on i is +cn vn along n
    return (new, -fn * nx + fs * tx, -fn * ny + fs * ty, fs,
            damp_n * nx + damp_s * tx, damp_n * ny + damp_s * ty, damp_s, slip)


@njit(cache=True, inline="always")
def damping_root(beta, m_eff):
    """``2 beta sqrt(m_eff)``, kg^(1/2): the dashpot coefficient ``c = 2 beta
    sqrt(m_eff k)`` over ``sqrt(k)``, for :func:`_pair`."""
    return 2.0 * beta * np.sqrt(m_eff)


def pair_forces_reference(x, v, spin, radius, mass, pairs, shear, contact: LinearContact, dt):
    """Numpy version of the contact law for a list of ``pairs`` (k, 2), for testing.

    Returns per-disc forces (n, 2), torques (n,) and the updated shear forces (k,).
    """
    i, j = pairs[:, 0], pairs[:, 1]
    d = x[j] - x[i]
    dist = np.hypot(d[:, 0], d[:, 1])
    n = d / dist[:, None]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    overlap = radius[i] + radius[j] - dist
    touching = overlap > 0
    vrel = v[j] - v[i] - ((spin[j] * radius[j] + spin[i] * radius[i])[:, None] * t)
    vn = np.einsum("kd,kd->k", vrel, n)
    vt = np.einsum("kd,kd->k", vrel, t)
    m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
    cn = 2 * contact.damping_ratio * np.sqrt(m_eff * contact.normal_stiffness)
    cs = 2 * contact.damping_ratio * np.sqrt(m_eff * contact.shear_stiffness)
    fn = contact.normal_stiffness * overlap - cn * vn
    new_shear = shear + contact.shear_stiffness * vt * dt
    limit = contact.friction * np.maximum(fn, 0)
    sliding = np.abs(new_shear) > limit
    new_shear = np.where(sliding, np.sign(new_shear) * limit, new_shear)
    fs = np.where(sliding, new_shear, new_shear + cs * vt)
    new_shear = np.where(touching, new_shear, 0.0)
    force_i = (-fn[:, None] * n + fs[:, None] * t) * touching[:, None]
    force = np.zeros_like(x)
    np.add.at(force, i, force_i)
    np.add.at(force, j, -force_i)
    torque = np.zeros(len(x))
    np.add.at(torque, i, radius[i] * fs * touching)
    np.add.at(torque, j, radius[j] * fs * touching)
    return force, torque, new_shear
