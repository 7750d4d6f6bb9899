"""Assigned contacts: one table of the pairs that carry a model of their own.

PFC and Yade give every contact a model; here the touching pairs that nobody assigned
use the simulation's default :class:`~dem.contact.LinearContact` (on the Verlet list,
where contacts come and go), and the pairs a user assigns a model to live in one table,
row ``b``:

========  =======================================  =====================================
model     ``param[b]``                             ``state[b]`` (history)
========  =======================================  =====================================
BOND      ``E, k_n/k_s, sigma_c, c, tan(phi),      ``F_n, F_s, M, 0`` (tension positive)
          lambda`` (:mod:`dem.bonds`)
JOINT     ``k_n, k_s, mu, tan(psi), sigma_t, c,    ``F_n, F_s, U_n, slip`` (compression
          n_x, n_y, lambda`` (:mod:`dem.joints`)   positive)
========  =======================================  =====================================

plus ``intact[b]`` (the bond, or a joint's bonded strength, holds).  A parallel bond
acts in parallel with the pair's default contact (PFC's linear parallel-bond model); a
smooth joint replaces it (its pairs are left out of the Verlet list).  The table is
keyed by pair, not by Verlet slot, so its history survives every neighbour-list
rebuild, and a joint whose discs moved apart further than the skin keeps its state.
Bonds come first in the table, then joints, so that :attr:`Simulation.bond_fn` and
friends are plain views of its columns.

The pass over the table is serial (cracks are logged in row order) and adds its
forces to per-disc arrays that the parallel disc pass gathers: the same bits for any
thread count.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .bonds import _bond_energy
from .joints import _joint_update

__all__ = ["BOND", "JOINT", "MODEL_NAMES", "N_PARAM", "N_STATE", "Table", "CrackLog"]

#: Model codes of the rows of the table.
BOND, JOINT = 1, 2
MODEL_NAMES = {BOND: "parallel bond", JOINT: "smooth joint"}
#: Columns of ``param`` and ``state``.
N_PARAM, N_STATE = 9, 4

#: The table: ``i``, ``j`` (m,) discs (``i < j``), ``model`` (m,) codes, ``intact`` (m,)
#: bool, ``param`` (m, N_PARAM), ``state`` (m, N_STATE).
Table = namedtuple("Table", "i j model intact param state")
#: The crack log: ``time`` (k,), ``xy`` (k, 2), ``type`` (k,) 0 tensile / 1 shear,
#: ``pair`` (k, 2), ``model`` (k,) code of the broken row, ``count`` (1,) entries used.
CrackLog = namedtuple("CrackLog", "time xy type pair model count")


def empty_table() -> Table:
    return Table(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, bool),
                 np.zeros((0, N_PARAM)), np.zeros((0, N_STATE)))


@njit(cache=True, inline="always")
def _log_crack(cracks, time, x, i, j, nx, ny, ri, dist, rj, kind, model):
    k = cracks.count[0]
    if k < cracks.time.shape[0]:
        cracks.time[k] = time
        cracks.xy[k, 0] = x[i, 0] + nx * (ri + 0.5 * (dist - ri - rj))
        cracks.xy[k, 1] = x[i, 1] + ny * (ri + 0.5 * (dist - ri - rj))
        cracks.type[k] = kind
        cracks.pair[k, 0] = i
        cracks.pair[k, 1] = j
        cracks.model[k] = model
        cracks.count[0] = k + 1


@njit(cache=True)
def assigned_forces(x, v, spin, radius, table, thickness, dt, time, force, torque, cracks, energy):
    """Update every row of the table, add its forces and torques to ``force`` (n, 2)
    and ``torque`` (n,), break and log.

    ``energy`` gets, J: ``[5]`` the strain energy released by bonds that broke (and by
    joints that lost their bonded strength), ``[6]`` the joints' slip work, ``[7]`` the
    work their dilation put into their normal springs.

    A parallel bond breaking at step ``n`` last acted on the discs at step ``n - 1``,
    and the ledger's work is time-centred: the energy it releases is taken at
    ``n - 1/2``, the mean of its strain energy before and after the step's increment
    (second order in ``dt``, as the rest of the ledger).
    """
    released, slipped, dilated = 0.0, 0.0, 0.0
    for b in range(table.i.shape[0]):
        i, j = table.i[b], table.j[b]
        code = table.model[b]
        if code == BOND:
            if not table.intact[b]:
                continue
            param, state = table.param, table.state
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            dist = np.sqrt(dx * dx + dy * dy)
            nx, ny = dx / dist, dy / dist
            tx, ty = -ny, nx
            rot = spin[j] * radius[j] + spin[i] * radius[i]
            vrx = v[j, 0] - v[i, 0] - rot * tx
            vry = v[j, 1] - v[i, 1] - rot * ty
            vn = vrx * nx + vry * ny
            vt = vrx * tx + vry * ty
            rb = param[b, 5] * min(radius[i], radius[j])
            area = 2.0 * rb * thickness
            inertia = 2.0 * rb * rb * rb * thickness / 3.0
            kn = param[b, 0] / (radius[i] + radius[j])
            ks = kn / param[b, 1]
            before = _bond_energy(state[b, 0], state[b, 1], state[b, 2], kn, ks, area, inertia)
            state[b, 0] += kn * area * vn * dt
            state[b, 1] += ks * area * vt * dt
            state[b, 2] += kn * inertia * (spin[j] - spin[i]) * dt
            fn, fs, moment = state[b, 0], state[b, 1], state[b, 2]
            sigma = fn / area + abs(moment) * rb / inertia
            tau = abs(fs) / area
            kind = -1
            if sigma >= param[b, 2]:
                kind = 0
            elif tau >= param[b, 3] - (fn / area) * param[b, 4]:
                kind = 1
            if kind >= 0:
                table.intact[b] = False
                released += 0.5 * (before + _bond_energy(fn, fs, moment, kn, ks, area, inertia))
                _log_crack(cracks, time, x, i, j, nx, ny, radius[i], dist, radius[j], kind, BOND)
                state[b, 0] = 0.0
                state[b, 1] = 0.0
                state[b, 2] = 0.0
                continue
            # Tension (fn > 0) pulls i towards j; the shear force acts along t on i.
            fx = fn * nx + fs * tx
            fy = fn * ny + fs * ty
            force[i, 0] += fx
            force[i, 1] += fy
            force[j, 0] -= fx
            force[j, 1] -= fy
            torque[i] += radius[i] * fs + moment
            torque[j] += radius[j] * fs - moment
        elif code == JOINT:
            fx, fy, ti, tj, slip, dilation, broke, lost = _joint_update(
                b, i, j, x, v, spin, radius, table.param, table.state, table.intact[b], thickness, dt)
            slipped += slip
            dilated += dilation
            if broke >= 0:
                table.intact[b] = False
                released += lost
                dx = x[j, 0] - x[i, 0]
                dy = x[j, 1] - x[i, 1]
                dist = np.sqrt(dx * dx + dy * dy)
                _log_crack(cracks, time, x, i, j, dx / dist, dy / dist, radius[i], dist, radius[j], broke, JOINT)
            force[i, 0] += fx
            force[i, 1] += fy
            force[j, 0] -= fx
            force[j, 1] -= fy
            torque[i] += ti
            torque[j] += tj
    energy[5] += released
    energy[6] += slipped
    energy[7] += dilated
