"""The smooth joint (PFC2D ``smoothjoint``; Mas Ivars et al. 2011), in 2D.

A smooth joint replaces the contact of two discs that sit on opposite sides of a
joint plane (a fracture, a bedding plane): its forces act on the plane, with unit
normal ``n_j`` (one per contact, given when the joint is assigned), not along the line
of centres, so that discs slide *along the plane* instead of rolling over each other's
bumps.  Its section is ``A = 2 R t`` (``R = lambda min(r_i, r_j)``, ``t`` the thickness)
and its springs have stiffness per area ``k_n``, ``k_s`` (Pa/m): a plane of joints
between two blocks has the normal and shear stiffness ``k_n``, ``k_s`` whatever the disc
size, because the sections of its contacts tile the plane.

Sign conventions.  At assignment the joint normal is oriented from disc ``i``'s side to
disc ``j``'s: ``n = sign(n_c . n_j) n_j`` with ``n_c`` the unit vector from ``i`` to
``j``; ``t = (-n_y, n_x)``.  The relative displacement of the contact point (``j``'s
surface minus ``i``'s, the contact point on the line of centres, halfway across the
gap) gives per step the closure ``dU_n = -(v_rel . n) dt`` (positive when the blocks
close) and the shear ``dU_s = (v_rel . t) dt``.  Forces are compression positive::

    U_n += dU_n                      (the joint's closure, m; its gap is -U_n)
    F_n += k_n A dU_n
    F_s* = F_s + k_s A dU_s          (trial)
    |F_s*| > mu F_n:  F_s = sign(F_s*) mu F_n,  slip  dU_s^p = (|F_s*| - mu F_n) / (k_s A)
                      F_n += k_n A tan(psi) dU_s^p      (dilation)

The dilation also adds ``tan(psi) dU_s^p`` to ``U_n``: the surfaces ride up on each
other's asperities, so the gap they see is that of the plane less the dilation, and
``F_n = k_n A U_n`` holds throughout for an unbonded joint.  The joint is active while
its gap is <= 0 (``U_n >= 0``) or while it is bonded; when
it opens, its forces drop to zero (the springs' energy is logged as slip work, as for a
contact that parts).  It has no moment: the force acts at the contact point, so the
discs feel only the torques of its lever arms.  The force on ``i`` is
``-F_n n + F_s t``, on ``j`` the opposite.

At assignment the closure is the discs' overlap projected on the normal,
``U_n = (r_i + r_j - |x_j - x_i|) (n_c . n)``, and ``F_n = k_n A U_n``: a joint starts
at the load its own closure implies, and opens exactly when that load is gone (with no
dilation).

A bonded joint (``tensile_strength > 0`` or ``cohesion > 0``) is elastic in shear and
carries tension until ``-F_n / A >= sigma_t`` (tensile crack) or
``|F_s| / A >= c + mu F_n / A`` (shear crack); then it is an ordinary smooth joint for
good, the strain energy it loses in that step logged as ``bond_breakage`` and the
crack logged with the others.

Energy: strain ``F_n^2 / (2 k_n A) + F_s^2 / (2 k_s A)``; slip work (the trapezoidal
rule over the slip distance, as the linear contact's friction); and the work the
dilation puts into the normal springs, ``(F_n + dF_n / 2) tan(psi) dU_s^p`` per step,
which comes out of the slip work (the ledger's ``joint_dilation``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["SmoothJoint", "joint_strain_energy"]


@dataclass(frozen=True)
class SmoothJoint:
    """Smooth-joint parameters (SI units).

    Parameters
    ----------
    normal_stiffness, shear_stiffness : float
        ``k_n``, ``k_s`` per area, Pa/m (paper 3, Table 6: 280e9 and 120e9).
    friction : float
        Coulomb coefficient ``mu`` of the joint plane.
    dilation_angle : float
        ``psi`` in degrees, 0 <= psi < 90.
    tensile_strength, cohesion : float
        Bonded strength, Pa; both 0 (the default) for an unbonded joint.
    radius_multiplier : float
        ``lambda``: joint section half-width over the smaller disc radius.
    """

    normal_stiffness: float
    shear_stiffness: float
    friction: float = 0.5
    dilation_angle: float = 0.0
    tensile_strength: float = 0.0
    cohesion: float = 0.0
    radius_multiplier: float = 1.0

    def __post_init__(self) -> None:
        for name in ("normal_stiffness", "shear_stiffness", "radius_multiplier"):
            value = getattr(self, name)
            if not (value > 0 and np.isfinite(value)):
                raise ValueError(f"{name} must be positive and finite, got {value!r}")
        for name in ("friction", "tensile_strength", "cohesion"):
            value = getattr(self, name)
            if not (value >= 0 and np.isfinite(value)):
                raise ValueError(f"{name} must be >= 0 and finite, got {value!r}")
        if not 0 <= self.dilation_angle < 90:
            raise ValueError(f"dilation_angle must be in [0, 90) degrees, got {self.dilation_angle!r}")

    @property
    def bonded(self) -> bool:
        return self.tensile_strength > 0 or self.cohesion > 0


def joint_strain_energy(fn, fs, normal_stiffness, shear_stiffness, area):
    """Elastic energy of smooth joints with forces ``fn``, ``fs`` (N), stiffness per area
    (Pa/m) and section ``area`` (m^2): J per joint (arrays broadcast)."""
    return fn**2 / (2.0 * normal_stiffness * area) + fs**2 / (2.0 * shear_stiffness * area)


@njit(cache=True, inline="always")
def _joint_energy(fn, fs, kn_a, ks_a):
    return fn * fn / (2.0 * kn_a) + fs * fs / (2.0 * ks_a)


@njit(cache=True, inline="always")
def _joint_update(b, i, j, x, v, spin, radius, param, state, bonded, thickness, dt):
    """One step of smooth joint ``b`` between discs ``i`` and ``j``.

    ``param[b]`` = ``[k_n, k_s, mu, tan(psi), sigma_t, c, n_x, n_y, lambda]`` (the normal
    oriented from ``i``'s side to ``j``'s), ``state[b]`` = ``[F_n, F_s, U_n, slip]``
    (updated in place; ``slip`` is the accumulated slip distance, m).  Returns
    ``(fx, fy, torque_i, torque_j, slip_work, dilation_work, broke, released)``:
    the force on ``i``, the torques on both discs, this step's slip work (including
    the energy lost when the joint opens), the energy the dilation put into the normal
    spring, the crack type if a bonded joint broke (0 tensile, 1 shear, -1 none) and
    the strain energy its breaking released.
    """
    ri, rj = radius[i], radius[j]
    dx = x[j, 0] - x[i, 0]
    dy = x[j, 1] - x[i, 1]
    dist = np.sqrt(dx * dx + dy * dy)
    ncx, ncy = dx / dist, dy / dist
    nx, ny = param[b, 6], param[b, 7]
    tx, ty = -ny, nx
    rb = param[b, 8] * min(ri, rj)
    area = 2.0 * rb * thickness
    kn_a = param[b, 0] * area
    ks_a = param[b, 1] * area
    mu = param[b, 2]
    # Lever arms to the contact point, halfway across the gap on the line of centres.
    ai = ri + 0.5 * (dist - ri - rj)
    aj = dist - ai
    rot = spin[j] * aj + spin[i] * ai
    vrx = v[j, 0] - v[i, 0] + rot * ncy
    vry = v[j, 1] - v[i, 1] - rot * ncx
    dun = -(vrx * nx + vry * ny) * dt
    dus = (vrx * tx + vry * ty) * dt
    fn, fs = state[b, 0], state[b, 1]
    un = state[b, 2] + dun
    state[b, 2] = un
    slip_work, dilation, released, broke = 0.0, 0.0, 0.0, -1
    if not bonded and un < 0.0:
        # The joint opened: inactive, its springs' energy lost with it.
        slip_work = _joint_energy(fn, fs, kn_a, ks_a)
        state[b, 0] = 0.0
        state[b, 1] = 0.0
        return 0.0, 0.0, 0.0, 0.0, slip_work, 0.0, -1, 0.0
    # A joint that was open at the start of the step is loaded only by the part of the
    # step's closure beyond contact (its gap took the rest): min(dU_n, U_n) = U_n then.
    fn += kn_a * (dun if bonded else min(dun, un))
    trial = fs + ks_a * dus
    if bonded:
        if -fn / area >= param[b, 4]:
            broke = 0
        elif abs(trial) / area >= param[b, 5] + mu * fn / area:
            broke = 1
        if broke < 0:
            fs = trial
        else:
            # From now on an ordinary smooth joint: no tension, Coulomb in shear; the
            # strain energy that this drop takes away is the bond's, released.
            before = _joint_energy(fn, trial, kn_a, ks_a)
            if un < 0.0:
                fn, fs = 0.0, 0.0
            else:
                fn = max(fn, 0.0)
                limit = mu * fn
                fs = trial if abs(trial) <= limit else (limit if trial > 0 else -limit)
            released = before - _joint_energy(fn, fs, kn_a, ks_a)
    else:
        limit = mu * max(fn, 0.0)
        if abs(trial) > limit:
            new = limit if trial > 0 else -limit
            slip = (trial - new) / ks_a  # signed slip distance, m
            slip_work = 0.5 * (fs + new) * slip
            state[b, 3] += abs(slip)
            tan_psi = param[b, 3]
            if tan_psi != 0.0:
                dfn = kn_a * tan_psi * abs(slip)
                dilation = (fn + 0.5 * dfn) * tan_psi * abs(slip)
                fn += dfn
                # The surfaces ride up on each other: the gap they see closes by the
                # dilation too, so the joint stays active while it carries load.
                state[b, 2] += tan_psi * abs(slip)
            fs = new
        else:
            fs = trial
    state[b, 0] = fn
    state[b, 1] = fs
    fx = -fn * nx + fs * tx
    fy = -fn * ny + fs * ty
    cross = ncx * fy - ncy * fx  # n_c x F on i: the lever arms are along n_c
    return fx, fy, ai * cross, aj * cross, slip_work, dilation, broke, released
