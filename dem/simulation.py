"""A 2D disc DEM: state as arrays, one compiled loop for many steps.

One step (forces at ``x_n``, then leapfrog to ``x_{n+1}``)::

    assigned contacts (bonds, joints; serial)  ->  one sweep over the discs: each
    disc's row of default-law pairs (its forces summed, and posted to the inbox of
    each pair's second disc), its inbox, assigned forces, wall contacts,
    v += (F + m g + external - local damping) / m dt,  x += v dt  (spin likewise)
    ->  rebuild the Verlet list if a disc or a wall moved more than half the skin

A disc can move as soon as the sweep has passed it: its inbox is full (the pairs that
post to it belong to discs before it), and no later row reads it (rows list only
discs after their own).  On threads the sweep runs over fixed chunks of the discs,
each taken by whichever thread is free; a disc that a pair of an earlier chunk
reaches (a *head* of its chunk) is moved by a second pass, once its chunk and every
chunk before it are swept (:func:`_disc_pass`: one parallel loop a step).
Threads never add to the same disc, each disc sums its pairs in a fixed order, and
the energy ledger is summed in blocks of :data:`BLOCK` discs (the heads' terms apart),
so the result is the same bits for any thread count (:func:`set_threads`).  Per-pair
constants (the dashpots' ``2 beta sqrt(m_eff)``) are taken once per list, not once
per step.

Velocities are stored at half steps (leapfrog, symplectic: no energy drift without
damping).  Cundall's local damping subtracts ``alpha |F| sign(v)`` from each force
component.  Walls are straight lines ``(x - p) . n = 0`` with ``n`` pointing into the
domain, moving with a prescribed velocity, and fixed circles (a container or a
cavity); they are frictional, rigid and infinitely heavy.

Contact models.  Every touching pair that nobody assigned a model to follows the
default linear law (:class:`~dem.contact.LinearContact`, on the Verlet list; its
shear history is carried over at every rebuild).  Assigned contacts live in one
table with a model code per row, per-row parameters and a history of several
columns (:mod:`dem.assigned`): parallel bonds (:mod:`dem.bonds`), which act in
parallel with the pair's default contact, and smooth joints (:mod:`dem.joints`),
which replace it (their pairs are left out of the Verlet list).  The kernels take
their state grouped in named tuples (:data:`Discs`, :data:`Verlet`, :data:`Boundary`,
:data:`Law`, :data:`Setting`, :data:`~dem.assigned.Table`,
:data:`~dem.assigned.CrackLog`, :data:`Ledger`).

The energy ledger (:meth:`Simulation.energy_ledger`) sums every dissipated or input
work from its own force with time-centred velocities, ``(v(n-1/2) + v(n+1/2)) / 2``
(second order in ``dt``), so that stored + dissipated + released - work in
(:meth:`Simulation.energy_balance`) stays constant up to the integrator's error.

Units SI; discs have the out-of-plane thickness ``thickness`` (1 m by default).
"""

from __future__ import annotations

import os
import time
from collections import namedtuple
from dataclasses import dataclass, field

import numba
import numpy as np
from numba import njit, prange

from . import assigned as _assigned
from . import atomic
from .assigned import BOND, JOINT, N_PARAM, N_STATE, CrackLog, Table, assigned_forces
from .bonds import ParallelBond
from .contact import LinearContact, _pair, damping_root
from .joints import SmoothJoint, joint_strain_energy
from .neighbours import (_named, build_verlet_list, build_verlet_list_threads, drop_pairs, incoming_pairs,
                         pair_rows, verlet_pairs)

# numba picks its threading layer at the first parallel launch, and a step launches
# a short parallel loop (two, when the measurements below were made).  TBB, numba's
# first choice where it is installed, builds a task arena at every launch and waits
# for its threads to leave it, which on a loaded machine costs far more than the step.
# Measured on the 1436-disc packing of coal's Brazilian disc (genesis, 490-step
# rounds), 2 threads, load 13: 8-39 ms a step with TBB, 3-9 ms with OpenMP, 0.12-0.47
# ms with workqueue; 0.43-0.51 ms on one thread.
# So the paper-size Brazilian test did not finish in 200 s on two threads (13-16 s on
# one).  workqueue is numba's own pool; it must not be entered by two Python threads
# at once, which cannot happen here: the compiled loop holds the GIL (no ``nogil``).
# A user's NUMBA_THREADING_LAYER is left as it is.
if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "workqueue"

__all__ = ["Walls", "Simulation", "critical_time_step", "ENERGY_TERMS", "set_threads"]


@dataclass(frozen=True, eq=False)
class Walls:
    """Rigid walls (m): straight lines through ``point`` (w, 2) with inward unit
    ``normal`` (w, 2), and circles with ``circle_centre`` (c, 2), ``circle_radius`` (c,)
    holding the discs inside (a container, ``circle_inside`` true) or outside (a
    cavity, false)."""

    point: np.ndarray
    normal: np.ndarray
    circle_centre: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    circle_radius: np.ndarray = field(default_factory=lambda: np.zeros(0))
    circle_inside: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    @classmethod
    def circles(cls, centre, radius, inside) -> "Walls":
        """Only circular walls, e.g. ``Walls.circles([[0, 0]], [0.01], [False])`` for a
        cavity of radius 1 cm."""
        centre = np.atleast_2d(np.asarray(centre, dtype=float))
        radius = np.atleast_1d(np.asarray(radius, dtype=float))
        inside = np.atleast_1d(np.asarray(inside, dtype=bool))
        if not (len(centre) == len(radius) == len(inside)) or np.any(~(radius > 0)):
            raise ValueError("circle walls need one centre, one positive radius and one inside flag each")
        return cls(np.zeros((0, 2)), np.zeros((0, 2)), centre, radius, inside)

    def __add__(self, other: "Walls") -> "Walls":
        return Walls(np.vstack([self.point, other.point]), np.vstack([self.normal, other.normal]),
                     np.vstack([self.circle_centre, other.circle_centre]),
                     np.concatenate([self.circle_radius, other.circle_radius]),
                     np.concatenate([self.circle_inside, other.circle_inside]))

    @classmethod
    def box(cls, width: float, height: float) -> "Walls":
        """The four sides of ``[0, width] x [0, height]``: left, right, bottom, top."""
        for name, value in (("width", width), ("height", height)):
            if not (value > 0 and np.isfinite(value)):
                raise ValueError(f"Walls.box: {name} must be positive and finite, got {float(value)!r} m")
        return cls(
            point=np.array([[0.0, 0.0], [width, 0.0], [0.0, 0.0], [0.0, height]]),
            normal=np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]),
        )

    @classmethod
    def none(cls) -> "Walls":
        return cls(point=np.zeros((0, 2)), normal=np.zeros((0, 2)))


def critical_time_step(mass, radius, contact: LinearContact, inertia=None, bond: ParallelBond | None = None,
                       thickness: float = 1.0) -> float:
    """Largest stable leapfrog step, s: ``min(sqrt(m / k_n), sqrt(m_t / k_s))``.

    A disc on one spring oscillates at ``sqrt(k/m)`` and leapfrog is stable for
    ``dt < 2 sqrt(m/k)``; the bound keeps that margin for up to four contacts acting
    together.  Tangentially, translation and spin share the spring: ``1/m_t = 1/m +
    r^2/I`` (``m/3`` for a solid disc).  A parallel bond adds its springs in parallel
    with the contact's: ``E lambda t`` normal (at most, for equal discs) and that over
    its stiffness ratio in shear.
    """
    mass = np.asarray(mass, dtype=float)
    radius = np.asarray(radius, dtype=float)
    inertia = 0.5 * mass * radius**2 if inertia is None else np.asarray(inertia, dtype=float)
    kn, ks = contact.normal_stiffness, contact.shear_stiffness
    if bond is not None:
        bond_kn = bond.modulus * bond.radius_multiplier * thickness
        kn, ks = kn + bond_kn, ks + bond_kn / bond.stiffness_ratio
    m_t = 1.0 / (1.0 / mass + radius**2 / inertia)
    return float(min(np.sqrt(mass / kn).min(), np.sqrt(m_t / ks).min()))


#: Discs per parallel work item.  Fixed (not the thread count), so that every sum,
#: the energy ledger's included, is done in the same order for any number of threads.
BLOCK = 256

#: The entries of ``Simulation.energy``, J: work dissipated by friction (sliding),
#: dashpots and local damping; work done on the discs by walls and fixed discs (their
#: prescribed motion) and by ``Simulation.external``; strain energy released by
#: bonds that broke (and by smooth joints that lost their bonded strength); the work
#: dissipated by slip on smooth joints, and the strain energy their dilation put into
#: their normal springs (taken from the slip: it counts with a minus sign in
#: :meth:`Simulation.energy_balance`).
ENERGY_TERMS = ("friction", "dashpots", "local_damping", "boundary_work", "external_work", "bond_breakage",
                "joint_slip", "joint_dilation")

# The kernels' state, grouped (numba compiles named tuples of arrays as structs; their
# fields are unpacked at the top of each kernel, so the loops see plain arrays).
#: The discs: positions, half-step velocities and spins, radii, inverse mass and
#: inertia (0 for fixed discs), mass, and the external force (n, 2) N.
Discs = namedtuple("Discs", "x v spin radius inv_mass inv_inertia mass external")
#: The Verlet list (CSR rows ``start``/``neighbour``, the default contact's shear
#: history per slot), positions at its last build, its skin, and the pairs it must
#: leave out (CSR ``drop_start``/``drop_neighbour``: pairs whose model replaces the
#: default contact).
Verlet = namedtuple("Verlet", "start neighbour shear x_ref skin drop_start drop_neighbour")
#: Walls (lines: point, inward normal, velocity now and in the last step, shear history
#: per disc, force on the wall) and circles (centre, radius, inside flag, shear
#: history, force).
Boundary = namedtuple("Boundary", "point normal velocity velocity_before shear force "
                      "circle_centre circle_radius circle_inside circle_shear circle_force")
#: The default linear law (disc-disc and disc-wall), and the step's settings.
Law = namedtuple("Law", "kn ks mu wall_mu beta")
Setting = namedtuple("Setting", "dt gravity local_damping thickness time threads")
#: The energy ledger (see ENERGY_TERMS) and what the time-centred balance needs.
Ledger = namedtuple("Ledger", "energy v_before spin_before last_work")

#: A pair's route on one thread, ``j | q << HALF_BITS``: its second disc ``j`` in the
#: low half of a 64-bit word, its inbox place ``q`` in the high half (so at most 2^32
#: discs and listed pairs, far beyond what memory holds).
HALF_BITS = np.uint64(32)
LOW_HALF = np.uint64(0xFFFFFFFF)

#: ``Discs.external`` when no disc has an external force (see :func:`_disc_pass`).
_NO_EXTERNAL = np.zeros((0, 2))

#: Entries of ENERGY_TERMS summed per block in the parallel passes; the others are
#: summed by the serial pass over the assigned contacts.
N_BLOCK_TERMS = 5

#: Most rows of the one-thread sweep's ring of inboxes (:func:`_inbox`): 4096
#: rows of 6 floats, 192 kB, within a core's L2 cache.
RING_MAX = 4096
#: The ring is as small as leaves at most one listed pair in FAR_SHARE posting past
#: it, and left out (each pair posts to its own row) where that is more than RING_MAX.
FAR_SHARE = 64
#: The mask of no ring: every row is its own.
ALL_ROWS = np.uint64(0xFFFFFFFFFFFFFFFF)
#: Fewest blocks in a chunk of the sweep, and most chunks (:func:`_chunk_count`).  A
#: chunk's first discs are mostly heads (a layer of the bed: measured on the standard
#: bed tiled 10x, 103-139 heads per chunk after the first, 52-145 tiled 2x), so chunks
#: are large: on the 1e5-disc bed 24 chunks of 16 blocks, with about 3 % of the discs
#: heads; up to 64 chunks (an even share for 2 to 64 threads at 1e6 discs).
CHUNK_MIN_BLOCKS = 16
MAX_CHUNKS = 64

#: The entries of :func:`_disc_pass`'s ``progress`` array (int64, ``PROGRESS + chunks``
#: long, zeros at the start of each step): the next chunk to sweep, the lock of the
#: heads' pass (1 while a thread holds it), the first chunk whose heads are not moved
#: yet, then one flag per chunk, 1 once its first pass is done.
NEXT_CHUNK, HEADS_LOCK, HEADS_DONE, PROGRESS = 0, 1, 2, 3

#: Where the sweep's pairs post their forces (:func:`_inbox`).
Inbox = namedtuple("Inbox", "in_start route slot far_start far_entry ring chunk_block head_start head_disc head_row "
                   "head_sum")


@njit(cache=True, inline="always")
def _parted(shear, k, ks):
    """Pair ``k`` parted: the energy left in its shear spring, J, is lost with it (as a
    last slip); its history is cleared."""
    lost = shear[k] * shear[k] / (2.0 * ks)
    shear[k] = 0.0
    return lost


@njit(cache=True)
def _damping_roots(start, neighbour, inv_mass, beta):
    """Per listed pair, :func:`~dem.contact.damping_root` of its effective mass
    ``1 / (1/m_i + 1/m_j)``, or -1 for two fixed discs (no contact between them).
    Taken at every rebuild and run call (masses and fixed discs may change between
    calls), not in every step."""
    root = np.empty(neighbour.shape[0])
    for i in range(start.shape[0] - 1):
        for k in range(start[i], start[i + 1]):
            inv = inv_mass[i] + inv_mass[neighbour[k]]
            root[k] = damping_root(beta, 1.0 / inv) if inv != 0.0 else -1.0
    return root


def _pair_pass(x, v, spin, radius, start, neighbour, shear, root, kn, ks, mu, dt, slot, block_energy):
    """Default-law contact forces of every pair of the half Verlet list into its own slot
    (the step's threaded form before the chunked sweep; now for :func:`_disc_forces`).

    ``slot[k]`` receives, for pair ``k = (i, j)``: the force on ``i`` (x, y), its shear
    component ``fs`` (torques ``r fs`` on both discs) and the dashpots' part of these
    three.  Each pair writes only its own slot, so the rows run in parallel without
    races; the discs then gather their slots (:func:`_gather`).  Sliding work is summed
    per block of rows into ``block_energy[:, 0]``.  ``root[k]`` is the pair's
    :func:`~dem.contact.damping_root`, negative for two fixed discs (which never touch:
    :func:`_damping_roots`).

    It takes plain arrays and numbers, not the named tuples: when it was the step's
    pair loop (before the chunked sweep, which no longer calls it; now only
    :func:`_disc_forces` does), given the tuples, numba's code was a third longer and
    the granular benchmark 4-6 % slower (measured).
    """
    n = x.shape[0]
    sqrt_kn, sqrt_ks = np.sqrt(kn), np.sqrt(ks)
    for b in prange((n + BLOCK - 1) // BLOCK):
        slip_work = 0.0
        for i in range(np.uint64(b * BLOCK), np.uint64(min(b * BLOCK + BLOCK, n))):  # unsigned, as j
            after = i + np.uint64(1)
            xi, yi, ri = x[i, 0], x[i, 1], radius[i]
            vxi, vyi, wi = v[i, 0], v[i, 1], spin[i]
            for k in range(np.uint64(start[i]), np.uint64(start[after])):
                j = np.uint64(neighbour[k])  # unsigned: no test for negative indices (12 % faster)
                dx = x[j, 0] - xi
                dy = x[j, 1] - yi
                rj = radius[j]
                reach = ri + rj
                if dx * dx + dy * dy >= reach * reach or root[k] < 0.0:
                    if shear[k] != 0.0:
                        slip_work += _parted(shear, k, ks)
                    for c in range(6):
                        slot[k, c] = 0.0
                    continue
                shear[k], fx, fy, fs, dfx, dfy, dfs, slip = _pair(
                    dx, dy, v[j, 0] - vxi, v[j, 1] - vyi, wi, spin[j], ri, rj, root[k], shear[k], kn, ks,
                    sqrt_kn, sqrt_ks, mu, dt)
                slot[k, 0] = fx
                slot[k, 1] = fy
                slot[k, 2] = fs
                slot[k, 3] = dfx
                slot[k, 4] = dfy
                slot[k, 5] = dfs
                slip_work += slip
        block_energy[b, 0] += slip_work


@njit(cache=True, inline="always")
def _step_of(threaded, discs, verlet, law, setting, root, inbox, assigned_force, assigned_torque, candidates,
             walls, block_energy, block_moved):
    """One step of the default-law pairs, walls and leapfrog on the grouped state: the
    sweep :func:`_disc_pass` over the chunks and their heads, on ``setting.threads``
    threads if ``threaded`` (``root`` from :func:`_damping_roots`, ``inbox`` from
    :func:`_inbox`), by :func:`_both_passes`.  The threaded and one-thread forms are two
    dispatchers, handed in.  One thread runs the same chunks and heads (measured at
    1e5 discs, one thread, CPU s: 1.00-1.06x, median 1.02x, the time of the sweep in
    one chunk; moving the heads in place instead, their ledger terms summed apart, was
    slower, 1.02-1.04x, and 1.06x at 1e4 discs where there are no heads)."""
    if threaded:
        _both_passes(_disc_pass_threads, setting.threads, discs, verlet, law, setting, root, inbox, assigned_force,
                     assigned_torque, candidates, walls, block_energy, block_moved)
    else:
        _both_passes(_disc_pass_serial, 1, discs, verlet, law, setting, root, inbox, assigned_force,
                     assigned_torque, candidates, walls, block_energy, block_moved)


@njit(cache=True, inline="always")
def _both_passes(kernel, workers, discs, verlet, law, setting, root, inbox, assigned_force, assigned_torque,
                 candidates, walls, block_energy, block_moved):
    """:func:`_disc_pass`'s sweep over the chunks and its pass over the chunks' heads, by
    ``kernel`` (its threaded form on ``workers`` threads, or its one-thread form with
    ``workers`` 1), in one call."""
    d, s, w, u = discs, setting, walls, inbox
    wall_start, wall_item, wall_slot = candidates
    progress = np.zeros(PROGRESS + u.chunk_block.shape[0] - 1, dtype=np.int64)
    kernel(workers,
           d.x, d.v, d.spin, d.radius, d.inv_mass, d.inv_inertia, d.mass, d.external, s.gravity, s.local_damping,
           verlet.start, verlet.neighbour, verlet.shear, root, u.in_start, u.route, u.slot, u.far_start, u.far_entry,
           u.ring, u.chunk_block, u.head_start, u.head_disc, u.head_row, u.head_sum, assigned_force, assigned_torque,
           wall_start, wall_item, wall_slot, w.point, w.normal, w.velocity, w.velocity_before, w.shear,
           w.circle_centre, w.circle_radius, w.circle_inside, w.circle_shear, law.kn, law.ks, law.mu, law.wall_mu,
           law.beta, s.dt, verlet.x_ref, block_energy, block_moved, progress)


@njit(cache=True, inline="always")
def _gather(i, ri, start, in_start, in_pair, slot):
    """Sum the slots of disc ``i``'s pairs, in a fixed order (its own row, then the
    pairs where it is the second disc): force, torque and their dashpot parts.
    ``i`` is unsigned (``np.uint64``), as in the kernels' loops."""
    after = i + np.uint64(1)
    fx, fy, t, dfx, dfy, dt_ = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for k in range(np.uint64(start[i]), np.uint64(start[after])):
        fx += slot[k, 0]
        fy += slot[k, 1]
        t += ri * slot[k, 2]
        dfx += slot[k, 3]
        dfy += slot[k, 4]
        dt_ += ri * slot[k, 5]
    for q in range(np.uint64(in_start[i]), np.uint64(in_start[after])):  # i is the pair's j: opposite force,
        k = np.uint64(in_pair[q])  # same-sign torque (unsigned indices: no test for negative ones)
        fx -= slot[k, 0]
        fy -= slot[k, 1]
        t += ri * slot[k, 2]
        dfx -= slot[k, 3]
        dfy -= slot[k, 4]
        dt_ += ri * slot[k, 5]
    return fx, fy, t, dfx, dfy, dt_


@njit(cache=True, inline="always")
def _line_gap(xi, yi, px, py, nx, ny):
    """Gap between the centre ``(xi, yi)`` of a disc and the line through ``(px, py)``
    with inward unit normal ``(nx, ny)``, m, and the vector ``(dx, dy)`` from the
    centre to its foot on the line (the wall's "centre" as the partner of a pair)."""
    gap = (xi - px) * nx + (yi - py) * ny
    return gap, -nx * gap, -ny * gap


@njit(cache=True, inline="always")
def _circle_gap(xi, yi, cx, cy, radius, inside, ri):
    """Gap between the centre ``(xi, yi)`` of a disc of radius ``ri`` and a circle
    (centre ``(cx, cy)``, ``radius``; holding the disc ``inside`` or outside), m, and
    the vector ``(dx, dy)`` from the centre to its contact point on the circle."""
    ex = xi - cx
    ey = yi - cy
    d = np.sqrt(ex * ex + ey * ey)
    gap = radius - d if inside else d - radius
    if d == 0.0:
        gap = ri  # a disc at the centre of a cavity: no direction, no contact
    sign = 1.0 if inside else -1.0
    dx = sign * ex / d * gap if d > 0.0 else 0.0
    dy = sign * ey / d * gap if d > 0.0 else 0.0
    return gap, dx, dy


@njit(cache=True, inline="always")
def _wall_contact(gap, dx, dy, ux, uy, vxi, vyi, wi, ri, root, old, kn, ks, sqrt_kn, sqrt_ks, mu, dt):
    """Contact of a disc (centre velocity ``(vxi, vyi)``, spin ``wi``, radius ``ri``)
    with a wall at ``gap`` (:func:`_line_gap`, :func:`_circle_gap`) moving at ``(ux,
    uy)``: the wall is the partner with no radius and no spin.  ``root`` is
    :func:`~dem.contact.damping_root` of the disc's mass, ``old`` the shear history.
    Returns ``(touching, shear, fx, fy, fs, dfx, dfy, dfs, slip_work, lost)`` as
    :func:`_pair`, plus the shear energy ``lost`` by a contact that just opened.

    Numbers only, no arrays: the caller reads and writes the walls' arrays.  Given the
    arrays, numba counted references to each of them at every wall contact (two dozen
    atomic calls per contact, measured in the generated code).
    """
    touching = gap < ri
    if touching:
        new, fx, fy, fs, dfx, dfy, dfs, slip = _pair(dx, dy, ux - vxi, uy - vyi, wi, 0.0, ri, 0.0, root, old, kn,
                                                    ks, sqrt_kn, sqrt_ks, mu, dt)
        lost = 0.0
    else:
        new, lost = 0.0, old * old / (2.0 * ks)
        fx, fy, fs, dfx, dfy, dfs, slip = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return touching, new, fx, fy, fs, dfx, dfy, dfs, slip, lost


@njit(cache=True, error_model="numpy")
def _sweep_chunk(heads_pass, chunk, x, v, spin, radius, inv_mass, inv_inertia, mass, external, gravity,
                 local_damping, start, neighbour, shear, root, in_start, route, slot, far_start, far_entry, ring,
                 chunk_block, head_start, head_disc, head_row, head_sum, assigned_force, assigned_torque, wall_start,
                 wall_item, wall_slot, wall_point, wall_normal, wall_velocity, wall_velocity_before, wall_shear,
                 circle_centre, circle_radius, circle_inside, circle_shear, kn, ks, mu, wall_mu, beta, dt, x_ref,
                 block_energy, block_moved):
    """The step of the default-law pairs, walls and leapfrog over chunk ``chunk`` of the
    discs (:func:`_inbox`): its first pass (``heads_pass`` false) or its heads' pass;
    :func:`_disc_pass` runs the chunks, on threads or one after the other.

    Per disc ``i``: its own row of pairs ``(i, j > i)`` is computed and summed in
    registers, and each pair's force on ``i`` is also posted to the inbox of its second
    disc ``j``, whose pairs as second disc lie together (the transposed list's order,
    ``in_start``): to row ``route[k] >> 32`` of ``slot`` (the pair's route, its second
    disc ``j`` in the low half of the same word).  Then ``i`` adds its inbox (in the
    transposed order: the same additions in the same order as :func:`_gather`, so the
    same bits as the gather form), its assigned contacts' forces (bonds, joints;
    zeroed here for the next step), its wall contacts (candidates
    ``wall_start``/``wall_item``, forces to ``wall_slot``), gravity and external force,
    and moves (leapfrog, Cundall's local damping ``alpha |F| sign(v)``); the ledger's
    work is summed per block.

    Why a disc can move as soon as the sweep has passed it: its inbox is filled (those
    pairs' rows come before ``i``'s), and nothing later reads its position, velocity
    or spin (the rows after it list only discs after them).  Within a chunk, the
    inboxes are a ring of ``ring[1]`` rows (``ring[0]`` the mask; the chunk's own ring,
    in the fastest cache, where a row per pair streamed through memory): place ``p``
    of the transposed order goes to row ``chunk ring + (p & mask)``; the rare pair that
    would post too far ahead for the ring posts past it, and ``far_entry`` copies it in
    just before its disc reads its inbox.  Across chunks, a disc that a pair of an
    earlier chunk reaches is a *head* of its chunk (``head_disc``, listed per block
    from ``head_start``): the earlier chunk's thread reads it while this chunk is
    swept, so it must not move yet.  The first pass (``heads_pass`` false) sweeps every
    disc's own row but moves only the others, keeping each head's row sums in
    ``head_sum``; the second (``heads_pass`` true), once this chunk and every chunk
    before it are done, gives the heads their inboxes (``head_row``: each head's posts
    in rows of their own, in the transposed order) and moves them.  The chunks are
    fixed by the number of discs (not the thread count), and each disc's sums are the
    same whichever thread sweeps its chunk and whenever, so the result is the same bits
    for any thread count; below :data:`THREADED_MIN_DISCS` discs there is one chunk and
    no head.  (The threaded form it replaced, pairs into
    slots of their own, then a gather per disc, cost 1.36x the one-chunk sweep's CPU
    time at 1e5 discs, measured with ``benchmarks/dem_step_parts.py`` as it was before
    the change, at the parent of commit 4b079a3; the two passes cost 1.02-1.03x.)

    Work is time-centred: the force of step ``n`` acts while the velocity goes from
    ``v(n - 1/2)`` to ``v(n + 1/2)``, so its work is ``F . (v(n-1/2) + v(n+1/2)) / 2 dt``
    (second order in ``dt``, and exactly the change of the half-step kinetic energy
    when summed over all forces).  Moving walls' velocities are centred likewise.
    Per block, the ledger adds the pairs' sliding, then the discs' terms other than
    the heads', then (second pass) the heads'.  Only this chunk's blocks are written.

    The per-pair code is written out here and in :func:`_pair_pass`, not shared
    through an inlined function: numba's inlining of a function with two returns
    (touching or not) made this loop 1.8x slower (measured); nor is the disc's part
    an inlined function: the arrays passed in tuples (more than 30 arguments cannot
    be inlined) were reference-counted per disc, 5x slower (measured).  It takes
    plain arrays, unpacked from the named tuples by :func:`_step_of` (given the
    tuples, numba's code was 15 % longer and the step slower); the arrays it writes
    must be plain arguments in any case: written through a tuple from the threads,
    the wall shear history was lost (measured: the threaded run drifted from the
    serial one within 5 steps).
    """
    numba.literally(heads_pass)  # a compile-time constant: each pass compiled without the other's code
    assigned = assigned_force.shape[0] > 0
    forced = external.shape[0] > 0  # empty when no disc has an external force
    damped = local_damping > 0.0
    n = x.shape[0]
    nw = wall_point.shape[0]
    sqrt_kn, sqrt_ks = np.sqrt(kn), np.sqrt(ks)
    mask, ring_rows = ring[0], ring[1]
    base = np.uint64(chunk) * ring_rows  # this chunk's ring
    for b in range(chunk_block[chunk], chunk_block[chunk + 1]):
        slip_work = 0.0
        friction, dashpots, local, boundary, external_work, moved = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        h, h_end = head_start[b], head_start[b + 1]
        next_head = np.uint64(head_disc[h]) if h < h_end else np.uint64(n)  # first pass: the next head
        if heads_pass:
            if h == h_end:
                continue
            lo, hi = h, h_end
        else:
            lo, hi = b * BLOCK, min(b * BLOCK + BLOCK, n)
        for at in range(lo, hi):
            if heads_pass:  # its row summed by the first pass, its inbox in rows of its own
                i = np.uint64(head_disc[at])
                after = i + np.uint64(1)
                ri = radius[i]
                fx, fy, t = head_sum[at, 0], head_sum[at, 1], head_sum[at, 2]
                dfx, dfy, dt_ = head_sum[at, 3], head_sum[at, 4], head_sum[at, 5]
                first = np.uint64(head_row[at])
                for o in range(np.uint64(in_start[after] - in_start[i])):
                    q = first + o
                    fx -= slot[q, 0]
                    fy -= slot[q, 1]
                    t += ri * slot[q, 2]
                    dfx -= slot[q, 3]
                    dfy -= slot[q, 4]
                    dt_ += ri * slot[q, 5]
            else:
                i = np.uint64(at)  # unsigned, as j
                after = i + np.uint64(1)
                xi, yi, ri = x[i, 0], x[i, 1], radius[i]
                vxi, vyi, wi = v[i, 0], v[i, 1], spin[i]
                fx, fy, t, dfx, dfy, dt_ = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
                for k in range(np.uint64(start[i]), np.uint64(start[after])):
                    # The pair's second disc and its inbox row, from one word (one load,
                    # one register less in the hottest loop); unsigned: no test for
                    # negative indices (12 % faster).
                    word = route[k]
                    j = word & LOW_HALF
                    q = word >> HALF_BITS
                    dx = x[j, 0] - xi
                    dy = x[j, 1] - yi
                    rj = radius[j]
                    reach = ri + rj
                    if dx * dx + dy * dy >= reach * reach or root[k] < 0.0:
                        if shear[k] != 0.0:
                            slip_work += _parted(shear, k, ks)
                        # Its zeros: adding them changes no bit (the sums are never -0.0),
                        # so the own row skips them.
                        for e in range(6):
                            slot[q, e] = 0.0
                        continue
                    shear[k], px, py, ps, pdx, pdy, pds, slip = _pair(
                        dx, dy, v[j, 0] - vxi, v[j, 1] - vyi, wi, spin[j], ri, rj, root[k], shear[k], kn, ks,
                        sqrt_kn, sqrt_ks, mu, dt)
                    slip_work += slip
                    fx += px
                    fy += py
                    t += ri * ps
                    dfx += pdx
                    dfy += pdy
                    dt_ += ri * pds
                    slot[q, 0] = px
                    slot[q, 1] = py
                    slot[q, 2] = ps
                    slot[q, 3] = pdx
                    slot[q, 4] = pdy
                    slot[q, 5] = pds
                if i == next_head:  # a head: moved by the second pass
                    head_sum[h, 0], head_sum[h, 1], head_sum[h, 2] = fx, fy, t
                    head_sum[h, 3], head_sum[h, 4], head_sum[h, 5] = dfx, dfy, dt_
                    h += 1
                    next_head = np.uint64(head_disc[h]) if h < h_end else np.uint64(n)
                    continue
                for e in range(far_start[i], far_start[after]):  # posts from far discs, into the ring
                    for d in range(6):
                        slot[far_entry[e, 0], d] = slot[far_entry[e, 1], d]
                for p in range(np.uint64(in_start[i]), np.uint64(in_start[after])):
                    q = base + (p & mask)
                    fx -= slot[q, 0]
                    fy -= slot[q, 1]
                    t += ri * slot[q, 2]
                    dfx -= slot[q, 3]
                    dfy -= slot[q, 4]
                    dt_ += ri * slot[q, 5]
            ri = radius[i]
            if assigned:
                fx += assigned_force[i, 0]
                fy += assigned_force[i, 1]
                t += assigned_torque[i]
                assigned_force[i, 0] = 0.0
                assigned_force[i, 1] = 0.0
                assigned_torque[i] = 0.0
            # The wall is infinitely heavy: the dashpots' effective mass is the disc's.
            wall_root = damping_root(beta, mass[i]) if wall_start[after] > wall_start[i] else 0.0
            for wq in range(wall_start[i], wall_start[after]):
                item = wall_item[wq]
                if item < nw:
                    gap, to_x, to_y = _line_gap(x[i, 0], x[i, 1], wall_point[item, 0], wall_point[item, 1],
                                                wall_normal[item, 0], wall_normal[item, 1])
                    ux, uy = wall_velocity[item, 0], wall_velocity[item, 1]
                    old = wall_shear[i, item]
                else:
                    c = item - nw
                    gap, to_x, to_y = _circle_gap(x[i, 0], x[i, 1], circle_centre[c, 0], circle_centre[c, 1],
                                                  circle_radius[c], circle_inside[c], ri)
                    ux, uy = 0.0, 0.0
                    old = circle_shear[i, c]
                touching, new, cfx, cfy, cfs, cdx, cdy, cds, slip, lost = _wall_contact(
                    gap, to_x, to_y, ux, uy, v[i, 0], v[i, 1], spin[i], ri, wall_root, old, kn, ks, sqrt_kn, sqrt_ks,
                    wall_mu, dt)
                if item < nw:
                    wall_shear[i, item] = new
                else:
                    circle_shear[i, item - nw] = new
                wall_slot[wq, 0] = cfx
                wall_slot[wq, 1] = cfy
                friction += slip + lost
                if not touching:
                    continue
                fx += cfx
                fy += cfy
                t += ri * cfs
                dfx += cdx
                dfy += cdy
                dt_ += ri * cds
                if item < nw:  # a moving wall works on the disc, and on its own dashpot's end
                    ux = 0.5 * (wall_velocity[item, 0] + wall_velocity_before[item, 0])
                    uy = 0.5 * (wall_velocity[item, 1] + wall_velocity_before[item, 1])
                    boundary += (cfx * ux + cfy * uy) * dt
                    dashpots += (cdx * ux + cdy * uy) * dt
            if inv_mass[i] == 0.0:
                # Prescribed motion: whatever holds the disc does the work -(F + m g) . v.
                m = mass[i]
                boundary -= ((fx + m * gravity[0]) * v[i, 0] + (fy + m * gravity[1]) * v[i, 1] + t * spin[i]) * dt
                dashpots -= (dfx * v[i, 0] + dfy * v[i, 1] + dt_ * spin[i]) * dt
                x[i, 0] += v[i, 0] * dt
                x[i, 1] += v[i, 1] * dt
            elif damped:
                m, inv_m = mass[i], inv_mass[i]
                for d in range(2):
                    f = fx if d == 0 else fy
                    if forced:
                        f += external[i, d]
                    f += m * gravity[d]
                    damp = 0.0
                    if v[i, d] != 0.0:
                        damp = local_damping * abs(f) * (1.0 if v[i, d] > 0 else -1.0)
                        f -= damp
                    accel = f * inv_m
                    centred = v[i, d] + 0.5 * accel * dt
                    local += damp * centred * dt
                    dashpots -= (dfx if d == 0 else dfy) * centred * dt
                    if forced:
                        external_work += external[i, d] * centred * dt
                    v[i, d] += accel * dt
                    x[i, d] += v[i, d] * dt
                damp = 0.0
                if spin[i] != 0.0:
                    damp = local_damping * abs(t) * (1.0 if spin[i] > 0 else -1.0)
                    t -= damp
                alpha = t * inv_inertia[i]
                centred = spin[i] + 0.5 * alpha * dt
                local += damp * centred * dt
                dashpots -= dt_ * centred * dt
                spin[i] += alpha * dt
            else:
                # The same leapfrog without local damping, written out: its terms
                # would add exact zeros (measured: the disc pass a third faster).
                m, inv_m = mass[i], inv_mass[i]
                ex, ey = 0.0, 0.0
                if forced:
                    ex, ey = external[i, 0], external[i, 1]
                    fx += ex
                    fy += ey
                vx, vy, w = v[i, 0], v[i, 1], spin[i]
                ax = (fx + m * gravity[0]) * inv_m
                ay = (fy + m * gravity[1]) * inv_m
                alpha = t * inv_inertia[i]
                cx = vx + 0.5 * ax * dt
                cy = vy + 0.5 * ay * dt
                cw = w + 0.5 * alpha * dt
                dashpots -= dfx * cx * dt
                dashpots -= dfy * cy * dt
                dashpots -= dt_ * cw * dt
                if forced:
                    external_work += ex * cx * dt
                    external_work += ey * cy * dt
                vx += ax * dt
                vy += ay * dt
                v[i, 0], v[i, 1], spin[i] = vx, vy, w + alpha * dt
                x[i, 0] += vx * dt
                x[i, 1] += vy * dt
            ddx = x[i, 0] - x_ref[i, 0]
            ddy = x[i, 1] - x_ref[i, 1]
            moved = max(moved, ddx * ddx + ddy * ddy)
        if not heads_pass:
            block_energy[b, 0] += slip_work  # the pairs' sliding first, as in _pair_pass
        block_energy[b, 0] += friction
        block_energy[b, 1] += dashpots
        block_energy[b, 2] += local
        block_energy[b, 3] += boundary
        block_energy[b, 4] += external_work
        block_moved[b] = max(block_moved[b], moved) if heads_pass else moved




def _disc_pass(workers, x, v, spin, radius, inv_mass, inv_inertia, mass, external, gravity, local_damping,
               start, neighbour, shear, root, in_start, route, slot, far_start, far_entry, ring, chunk_block,
               head_start, head_disc, head_row, head_sum, assigned_force, assigned_torque, wall_start, wall_item,
               wall_slot, wall_point, wall_normal, wall_velocity, wall_velocity_before, wall_shear, circle_centre,
               circle_radius, circle_inside, circle_shear, kn, ks, mu, wall_mu, beta, dt, x_ref, block_energy,
               block_moved, progress):
    """The step of the default-law pairs, walls and leapfrog: both passes of every chunk
    (:func:`_sweep_chunk`), on ``workers`` threads in one parallel loop (1: on this
    thread, the chunks in order).  ``progress`` (:data:`PROGRESS`) must be zeros.

    The chunks are handed out as the threads come free, not split in advance: each
    worker takes the next chunk (an atomic counter, :mod:`dem.atomic`) until none is
    left, so a thread that the machine slows down (another process on its core, a
    virtual machine's host) sweeps fewer chunks and the other threads sweep more,
    instead of all waiting for it at the end of the step.  The heads of chunk ``c``
    can move once chunks ``0..c`` are swept (no later chunk reads or posts to them);
    after each chunk, its worker moves the heads of every chunk that has become ready,
    in order, if no other worker is doing so (a lock taken with compare-and-swap; a
    worker that finds it taken goes on sweeping, and the holder looks again after
    letting it go, so that no chunk that finished meanwhile is missed).  So the whole
    step is one parallel launch, with no thread waiting for another in it.  Which
    thread does a chunk, and when, changes no sum: the result is the same bits as
    the chunks one after the other on one thread.
    """
    chunks = chunk_block.shape[0] - 1
    heads = head_disc.shape[0] > 0
    for worker in prange(workers):
        while True:
            chunk = atomic.fetch_add(progress, NEXT_CHUNK, 1)
            if chunk >= chunks:
                break
            _sweep_chunk(False, chunk, x, v, spin, radius, inv_mass, inv_inertia, mass, external, gravity,
                         local_damping, start, neighbour, shear, root, in_start, route, slot, far_start, far_entry,
                         ring, chunk_block, head_start, head_disc, head_row, head_sum, assigned_force,
                         assigned_torque, wall_start, wall_item, wall_slot, wall_point, wall_normal, wall_velocity,
                         wall_velocity_before, wall_shear, circle_centre, circle_radius, circle_inside, circle_shear,
                         kn, ks, mu, wall_mu, beta, dt, x_ref, block_energy, block_moved)
            if not heads:
                continue
            atomic.store(progress, PROGRESS + chunk, 1)
            while atomic.compare_swap(progress, HEADS_LOCK, 0, 1):
                ready = atomic.load(progress, HEADS_DONE)
                while ready < chunks and atomic.load(progress, PROGRESS + ready) == 1:
                    _sweep_chunk(True, ready, x, v, spin, radius, inv_mass, inv_inertia, mass, external, gravity,
                                 local_damping, start, neighbour, shear, root, in_start, route, slot, far_start,
                                 far_entry, ring, chunk_block, head_start, head_disc, head_row, head_sum,
                                 assigned_force, assigned_torque, wall_start, wall_item, wall_slot, wall_point,
                                 wall_normal, wall_velocity, wall_velocity_before, wall_shear, circle_centre,
                                 circle_radius, circle_inside, circle_shear, kn, ks, mu, wall_mu, beta, dt, x_ref,
                                 block_energy, block_moved)
                    ready += 1
                atomic.store(progress, HEADS_DONE, ready)
                atomic.store(progress, HEADS_LOCK, 0)
                # Another worker may have finished chunk ``ready`` while the lock was
                # held and found it taken: then this one goes on with its heads.
                if ready == chunks or atomic.load(progress, PROGRESS + ready) == 0:
                    break


def set_threads(threads: int | None) -> int:
    """Run the kernels on ``threads`` threads (None: all that numba was started with,
    ``NUMBA_NUM_THREADS``, by default the number of cores); returns the count in use.
    The results are the same bits for any count."""
    available = numba.config.NUMBA_NUM_THREADS
    if threads is None:
        threads = available
    if not isinstance(threads, (int, np.integer)) or not 1 <= threads <= available:
        raise ValueError(f"threads must be an integer from 1 to {available} (NUMBA_NUM_THREADS), got {threads!r}")
    numba.set_num_threads(int(threads))
    return int(threads)


def _compiled(kernel, parallel: bool):
    """``kernel`` compiled with its ``prange`` loops on threads or as plain loops.

    Both do the same arithmetic in the same order (the blocks are fixed), so they give
    the same bits; the serial one avoids waking threads for every step, which costs
    more than the work itself on small problems or on a loaded machine (measured on a
    two-disc impact, 2 threads, busy machine: 0.37 ms a step instead of 10 us).  Each
    gets its own name, so that numba's disk cache keeps them apart.
    """
    # error_model="numpy": a division by zero gives inf/nan instead of a checked
    # Python exception; the checks on every division cost time in the hot loops.
    return _named(kernel, "_threads" if parallel else "_serial", parallel=parallel, error_model="numpy")


_pair_pass_serial = _compiled(_pair_pass, False)
_disc_pass_threads, _disc_pass_serial = _compiled(_disc_pass, True), _compiled(_disc_pass, False)

#: Fewest discs for which a step runs on threads (below, threads cost more than they
#: save).  Measured with the threaded form the chunked sweep replaced (pairs into slots,
#: then a gather per disc), not re-measured since; 2 cores, quiet machine, workqueue,
#: particle-steps per wall second, 1 -> 2 threads: 1436 discs 3x slower on threads
#: (0.06 against 0.19-0.21 s a 490-step round), 1e4 discs 1.41e7 -> 1.33e7, 2e4
#: 1.30e7 -> 1.58e7, 4e4 1.33e7 -> 1.68e7.
THREADED_MIN_DISCS = 64 * BLOCK


@njit(cache=True)
def _on_threads(threads: int, n: int) -> bool:
    """Whether a step of ``n`` discs runs on ``threads`` threads (else the one-thread
    sweep)."""
    return threads > 1 and n >= THREADED_MIN_DISCS


@njit(cache=True)
def _disc_forces(x, v, spin, radius, inv_mass, start, neighbour, shear, kn, ks, mu, beta, dt,
                 force, torque, energy):
    """Add the forces and torques of all disc-disc contacts of the Verlet list, the
    same sums as the step's sweep (:func:`_disc_pass`; here by :func:`_pair_pass` and
    :func:`_gather`, code of its own); ``energy[0]`` gets the sliding work.  For tests
    and tools: :func:`_run` does not call it."""
    n = x.shape[0]
    in_start, in_pair = incoming_pairs(start, neighbour)
    slot = np.zeros((neighbour.shape[0], 6))
    block_energy = np.zeros(((n + BLOCK - 1) // BLOCK, N_BLOCK_TERMS))
    root = _damping_roots(start, neighbour, inv_mass, beta)
    _pair_pass_serial(x, v, spin, radius, start, neighbour, shear, root, kn, ks, mu, dt, slot, block_energy)
    for i in range(n):
        fx, fy, t, _, _, _ = _gather(np.uint64(i), radius[i], start, in_start, in_pair, slot)
        force[i, 0] += fx
        force[i, 1] += fy
        torque[i] += t
    energy[0] += block_energy[:, 0].sum()


@njit(cache=True)
def _wall_candidates(x, radius, inv_mass, skin, walls):
    """The walls each free disc may touch before the next rebuild (CSR: ``wall_item``
    ``[wall_start[i]:wall_start[i+1]]``, lines ``0..nw-1`` then circles ``nw + c``): those
    closer than the radius plus the skin.  A rebuild comes before a disc or a wall
    has moved half the skin, so no other wall can be reached in between.  Clears the
    shear history of the pairs left out (they are apart)."""
    wall_point, wall_normal = walls.point, walls.normal
    circle_centre, circle_radius, circle_inside = walls.circle_centre, walls.circle_radius, walls.circle_inside
    n, nw, nc = x.shape[0], wall_point.shape[0], circle_centre.shape[0]
    wall_start = np.zeros(n + 1, dtype=np.int64)
    items = np.empty(n * (nw + nc), dtype=np.int64)
    count = 0
    for i in range(n):
        for item in range(nw + nc):
            if item < nw:
                gap = (x[i, 0] - wall_point[item, 0]) * wall_normal[item, 0] + \
                    (x[i, 1] - wall_point[item, 1]) * wall_normal[item, 1]
            else:
                c = item - nw
                d = np.sqrt((x[i, 0] - circle_centre[c, 0]) ** 2 + (x[i, 1] - circle_centre[c, 1]) ** 2)
                gap = circle_radius[c] - d if circle_inside[c] else d - circle_radius[c]
            # Two skins: the candidates are also built at the start of a run, up to half
            # a skin after the Verlet list's reference positions.
            if inv_mass[i] != 0.0 and gap < radius[i] + 2.0 * skin:
                items[count] = item
                count += 1
            elif item < nw:
                walls.shear[i, item] = 0.0
            else:
                walls.circle_shear[i, item - nw] = 0.0
        wall_start[i + 1] = count
    return wall_start, items[:count].copy()


@njit(cache=True)
def _rebuild_verlet(threaded, x, radius, verlet):
    """The Verlet list built anew at ``x`` (shear history carried over; its loops over
    the discs on threads if ``threaded``), without the pairs it must leave out;
    ``x_ref`` set to ``x``."""
    if threaded:
        start, neighbour, shear = build_verlet_list_threads(x, radius, verlet.skin, verlet.start, verlet.neighbour,
                                                            verlet.shear)
    else:
        start, neighbour, shear = build_verlet_list(x, radius, verlet.skin, verlet.start, verlet.neighbour,
                                                    verlet.shear)
    if verlet.drop_neighbour.shape[0] > 0:
        start, neighbour, shear = drop_pairs(start, neighbour, shear, verlet.drop_start, verlet.drop_neighbour)
    verlet.x_ref[:, :] = x
    return Verlet(start, neighbour, shear, verlet.x_ref, verlet.skin, verlet.drop_start, verlet.drop_neighbour)


@njit(cache=True)
def _run_rebuild(threaded, x, radius, inv_mass, verlet, beta, walls):
    """A rebuild in :func:`_run`: the Verlet list (:func:`_rebuild_verlet`), the
    dashpots' roots, the list's inbox and the wall candidates.  Returns ``(verlet,
    root, inbox, wall_start, wall_item)``.  Only the list's search over the discs runs
    on threads: 48-68 ms of a rebuild's 58-96 ms at 1e5 discs, one thread, loaded
    machine (``benchmarks/dem_step_parts.py``); the rest is serial."""
    verlet = _rebuild_verlet(threaded, x, radius, verlet)
    root = _damping_roots(verlet.start, verlet.neighbour, inv_mass, beta)
    inbox = _inbox(verlet.start, verlet.neighbour, _chunk_count(x.shape[0]))
    wall_start, wall_item = _wall_candidates(x, radius, inv_mass, verlet.skin, walls)
    return verlet, root, inbox, wall_start, wall_item


@njit(cache=True)
def _inbox_places(start, in_start, in_pair):
    """Each listed pair's place ``q`` in the transposed order, and the ring for the
    one-thread sweep (:func:`_inbox`): the smallest power of two past which at most one
    pair in :data:`FAR_SHARE` posts, or 0 (no ring) if that is more than
    :data:`RING_MAX`.  A pair of disc ``i`` posts ``q - in_start[i]`` places past the
    first that is still unread when ``i`` is swept."""
    pairs = in_pair.shape[0]
    place = np.empty(pairs, dtype=np.int64)
    for q in range(pairs):
        place[in_pair[q]] = q
    beyond = np.zeros(64, dtype=np.int64)  # beyond[b]: pairs posting 2^(b-1) to 2^b - 1 places on
    for i in range(start.shape[0] - 1):
        for k in range(start[i], start[i + 1]):
            span, b = place[k] - in_start[i], 0
            while span >> b:
                b += 1
            beyond[b] += 1
    ring, far = 1, pairs - beyond[0]  # far: pairs posting ring places or more on
    for b in range(1, 64):
        if far * FAR_SHARE <= pairs:
            break
        ring *= 2
        far -= beyond[b]
    # A disc reads its whole inbox from the ring at once, so the ring must hold the
    # widest inbox (a large disc among small ones, numbered after its neighbours):
    # two places of one inbox in the same row would add one pair's force twice and
    # lose the other's.
    widest = 0
    for i in range(in_start.shape[0] - 1):
        widest = max(widest, in_start[i + 1] - in_start[i])
    while ring < widest:
        ring *= 2
    return place, ring if ring <= RING_MAX else 0


@njit(cache=True)
def _chunk_count(n):
    """How many chunks the sweep cuts ``n`` discs into (:func:`_disc_pass`): one below
    :data:`THREADED_MIN_DISCS`, else as many as leave at least :data:`CHUNK_MIN_BLOCKS`
    blocks each, at most :data:`MAX_CHUNKS`.  Fixed by the disc count, not the thread
    count: the chunks set the order of the ledger's sums."""
    blocks = (n + BLOCK - 1) // BLOCK
    if n < THREADED_MIN_DISCS:
        return 1
    return max(1, min(MAX_CHUNKS, blocks // CHUNK_MIN_BLOCKS))


@njit(cache=True)
def _inbox(start, neighbour, chunks):
    """Where the pairs of the Verlet list ``start``/``neighbour`` post their forces in
    the sweep (:func:`_disc_pass`), cut into ``chunks`` chunks: an :data:`Inbox`.
    Depends on the list only, so :class:`Simulation` keeps it from one run call to the
    next until the list is rebuilt.

    ``in_start`` is the transpose of the list (each disc's pairs as second disc, in
    increasing position ``k``); ``route[k]`` is pair ``k``'s second disc ``j`` and its
    row of ``slot`` in one word, ``j | row << 32`` (:data:`HALF_BITS`).  Chunk ``c``
    covers the blocks ``chunk_block[c]`` to ``chunk_block[c + 1]`` and has its own ring
    of ``ring[1]`` rows (a power of two, at most :data:`RING_MAX`; ``ring[0] = ring[1]
    - 1`` the mask, an array so that it stays unsigned on its way through Python): the
    pair at place ``q`` of the transposed order posts to row ``c ring[1] + (q &
    ring[0])``.  The sweep reads disc ``i``'s inbox (places ``in_start[i]`` on) soon
    after the discs just before ``i`` post to it, so the unread posts all lie within a
    ring's length of the place being read, and the ring (512 rows, 24 kB, on the
    standard bed) stays in the fastest cache, where a row per pair (1.2 MB) streamed
    through memory.  A pair whose second disc comes too far after the first posts past
    the rings, to its own row; ``far_entry[e] = (ring row, own row)``, listed per
    second disc from ``far_start``, has the sweep copy it into the ring just before
    that disc reads its inbox (the ring's size, :func:`_inbox_places`, leaves at most
    one pair in :data:`FAR_SHARE` past it).

    The heads (discs that a pair of an earlier chunk reaches; ``head_disc``, increasing,
    listed per block from ``head_start``) get their posts in rows of their own, from
    ``head_row[h]`` on in the transposed order, and ``head_sum`` (heads, 6) holds
    their own rows' sums between the sweep's two passes.

    Where no ring of at most :data:`RING_MAX` rows does (discs numbered in no spatial
    order, as a packing's genesis leaves them), there is no ring: each pair posts to
    its own place, ``ring = (all ones, 0)``, heads included.
    """
    in_start, in_pair = incoming_pairs(start, neighbour)
    n, pairs = start.shape[0] - 1, neighbour.shape[0]
    blocks = (n + BLOCK - 1) // BLOCK
    chunk_block = np.empty(chunks + 1, dtype=np.int64)
    for c in range(chunks + 1):
        chunk_block[c] = c * blocks // chunks
    chunk_of = np.empty(blocks, dtype=np.int64)  # each block's chunk
    for c in range(chunks):
        chunk_of[chunk_block[c]:chunk_block[c + 1]] = c
    head_index = np.full(n, -1, dtype=np.int64)  # each disc's place among the heads, or -1
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            j = neighbour[k]
            if chunk_of[j // BLOCK] > chunk_of[i // BLOCK]:
                head_index[j] = 0
    heads = 0
    head_start = np.zeros(blocks + 1, dtype=np.int64)
    for i in range(n):
        if head_index[i] == 0:
            head_index[i] = heads
            heads += 1
            head_start[i // BLOCK + 1] += 1
    for b in range(blocks):
        head_start[b + 1] += head_start[b]
    head_disc = np.empty(heads, dtype=np.int64)
    for i in range(n):
        if head_index[i] >= 0:
            head_disc[head_index[i]] = i
    head_row = np.empty(heads, dtype=np.int64)
    head_sum = np.zeros((heads, 6))
    far_start = np.zeros(n + 1, dtype=np.int64)
    route = np.empty(pairs, dtype=np.uint64)
    place, ring = _inbox_places(start, in_start, in_pair)
    if ring == 0:  # no ring: every pair posts to its own place, a head's too
        for h in range(head_row.shape[0]):
            head_row[h] = in_start[head_disc[h]]
        for k in range(pairs):
            route[k] = np.uint64(neighbour[k]) | (np.uint64(place[k]) << HALF_BITS)
        return Inbox(in_start, route, np.zeros((pairs, 6)), far_start, np.zeros((0, 2), dtype=np.uint64),
                     np.array([ALL_ROWS, np.uint64(0)]), chunk_block, head_start, head_disc, head_row, head_sum)
    for i in range(n):  # the pairs that post past the ring, per second disc (not to heads)
        for k in range(start[i], start[i + 1]):
            if head_index[neighbour[k]] < 0 and place[k] - in_start[i] >= ring:
                far_start[neighbour[k] + 1] += 1
    for i in range(n):
        far_start[i + 1] += far_start[i]
    mask = np.uint64(ring - 1)
    far_entry = np.empty((far_start[n], 2), dtype=np.uint64)
    fill = far_start[:n].copy()
    row = chunks * ring  # the rows past the rings: far pairs', then the heads'
    for i in range(n):
        base = chunk_of[i // BLOCK] * ring
        for k in range(start[i], start[i + 1]):
            j, q = neighbour[k], place[k]
            if head_index[j] >= 0:
                continue
            if q - in_start[i] >= ring:
                far_entry[fill[j], 0] = np.uint64(base) + (np.uint64(q) & mask)
                far_entry[fill[j], 1] = np.uint64(row)
                fill[j] += 1
                route[k] = np.uint64(j) | (np.uint64(row) << HALF_BITS)
                row += 1
            else:
                route[k] = np.uint64(j) | ((np.uint64(base) + (np.uint64(q) & mask)) << HALF_BITS)
    for h in range(head_row.shape[0]):
        head_row[h] = row
        row += in_start[head_disc[h] + 1] - in_start[head_disc[h]]
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            j = neighbour[k]
            if head_index[j] >= 0:
                route[k] = np.uint64(j) | (np.uint64(head_row[head_index[j]] + place[k] - in_start[j]) << HALF_BITS)
    return Inbox(in_start, route, np.zeros((row, 6)), far_start, far_entry, np.array([mask, np.uint64(ring)]),
                 chunk_block, head_start, head_disc, head_row, head_sum)


@njit(cache=True)
def _run(steps, discs, verlet, walls, law, setting, table, cracks, ledger, inbox):
    """Advance ``steps`` steps in place; returns the (possibly rebuilt) Verlet list, the
    number of rebuilds and the list's :func:`_inbox` (``inbox``: that of the list given).  The velocities
    before the last step go to
    ``ledger.v_before``, ``ledger.spin_before`` and the ledger's increments of the last
    step to ``ledger.last_work`` (for the time-centred balance of
    :meth:`Simulation.energy_balance`); ``ledger.energy`` accumulates the work of
    :data:`ENERGY_TERMS`.

    One step: assigned contacts (serial: they log cracks in order) -> the sweep over
    the discs: default-law pairs, walls, leapfrog (:func:`_disc_pass`; parallel over
    chunks, then the chunks' heads) -> wall forces summed (serial) -> walls move ->
    rebuild when a disc or a wall moved half the skin.
    """
    x, radius, inv_mass = discs.x, discs.radius, discs.inv_mass
    energy, last_work = ledger.energy, ledger.last_work
    dt = setting.dt
    time = setting.time
    n = x.shape[0]
    nw = walls.point.shape[0]
    blocks = (n + BLOCK - 1) // BLOCK
    block_energy = np.zeros((blocks, N_BLOCK_TERMS))
    block_moved = np.zeros(blocks)
    threaded = _on_threads(setting.threads, n)
    assigned = table.i.shape[0] > 0
    assigned_force = np.zeros((n if assigned else 0, 2))
    assigned_torque = np.zeros(n if assigned else 0)
    # Derived lists, rebuilt from the state at every call (the caller may have moved
    # discs or walls, or fixed discs, since): the dashpots' roots and the wall
    # candidates.  The inbox depends on the Verlet list only: it comes with the call.
    root = _damping_roots(verlet.start, verlet.neighbour, inv_mass, law.beta)
    wall_start, wall_item = _wall_candidates(x, radius, inv_mass, verlet.skin, walls)
    wall_slot = np.zeros((wall_item.shape[0], 2))
    wall_ref = walls.point.copy()
    rebuilds = 0
    for step in range(steps):
        if step == steps - 1:
            ledger.v_before[:, :] = discs.v
            ledger.spin_before[:] = discs.spin
            for term in range(N_BLOCK_TERMS):
                last_work[term] = -block_energy[:, term].sum()
            for term in range(N_BLOCK_TERMS, energy.shape[0]):
                last_work[term] = -energy[term]
        if assigned:
            assigned_forces(x, discs.v, discs.spin, radius, table, setting.thickness, dt, time,
                            assigned_force, assigned_torque, cracks, energy)
        candidates = (wall_start, wall_item, wall_slot)
        _step_of(threaded, discs, verlet, law, setting, root, inbox, assigned_force, assigned_torque, candidates,
                 walls, block_energy, block_moved)
        time += dt
        # Forces on the walls, summed in candidate order (serial: the same bits for
        # any thread count).
        walls.force[:, :] = 0.0
        walls.circle_force[:, :] = 0.0
        for q in range(wall_item.shape[0]):
            item = wall_item[q]
            if item < nw:
                walls.force[item, 0] -= wall_slot[q, 0]
                walls.force[item, 1] -= wall_slot[q, 1]
            else:
                walls.circle_force[item - nw, 0] -= wall_slot[q, 0]
                walls.circle_force[item - nw, 1] -= wall_slot[q, 1]
        wall_moved = 0.0
        wall_point, wall_velocity = walls.point, walls.velocity
        for w in range(nw):
            wall_point[w, 0] += wall_velocity[w, 0] * dt
            wall_point[w, 1] += wall_velocity[w, 1] * dt
            walls.velocity_before[w, 0] = wall_velocity[w, 0]
            walls.velocity_before[w, 1] = wall_velocity[w, 1]
            wall_moved = max(wall_moved, (wall_point[w, 0] - wall_ref[w, 0]) ** 2 + (wall_point[w, 1] - wall_ref[w, 1]) ** 2)
        if 4.0 * max(block_moved.max(), wall_moved) > verlet.skin * verlet.skin:  # a disc or a wall moved half the skin
            verlet, root, inbox, wall_start, wall_item = _run_rebuild(threaded, x, radius, inv_mass, verlet, law.beta,
                                                                      walls)
            wall_slot = np.zeros((wall_item.shape[0], 2))
            wall_ref[:, :] = wall_point
            rebuilds += 1
    if steps > 0:
        for term in range(N_BLOCK_TERMS):
            last_work[term] += block_energy[:, term].sum()
        for term in range(N_BLOCK_TERMS, energy.shape[0]):
            last_work[term] += energy[term]
    for term in range(N_BLOCK_TERMS):
        energy[term] += block_energy[:, term].sum()
    return verlet.start, verlet.neighbour, verlet.shear, rebuilds, inbox


@njit(cache=True)
def _touching_pairs(x, radius, start, neighbour):
    """How many listed pairs touch (counted in a loop, without arrays of every pair)."""
    count = 0
    for i in range(x.shape[0]):
        for k in range(start[i], start[i + 1]):
            j = neighbour[k]
            reach = radius[i] + radius[j]
            if (x[j, 0] - x[i, 0]) ** 2 + (x[j, 1] - x[i, 1]) ** 2 < reach * reach:
                count += 1
    return count


@njit(cache=True)
def _largest_overlap(x, radius, start, neighbour):
    """The listed pair with the largest overlap over the smaller radius: ``(i, j, value)``
    (a loop, not arrays of every pair: at 1e6 discs those would be the peak memory)."""
    best, bi, bj = -np.inf, -1, -1
    for i in range(x.shape[0]):
        for k in range(start[i], start[i + 1]):
            j = neighbour[k]
            d = np.sqrt((x[j, 0] - x[i, 0]) ** 2 + (x[j, 1] - x[i, 1]) ** 2)
            value = (radius[i] + radius[j] - d) / min(radius[i], radius[j])
            if value > best:
                best, bi, bj = value, i, j
    return bi, bj, best


class Simulation:
    """Discs, walls and their contact models, advanced with :meth:`run`.

    Unassigned pairs follow ``contact``; :meth:`bond_contacts` / :meth:`parallel_bonds`
    and :meth:`smooth_joints` assign models to pairs (:mod:`dem.assigned`).

    Parameters
    ----------
    position : (n, 2) array
        Disc centres, m.
    radius : (n,) array
        Disc radii, m (positive).
    contact : LinearContact
    dt : float, optional
        Time step, s; default a fifth of :func:`critical_time_step`.  A larger step than
        the critical one is refused.
    density : float or (n,) array
        kg/m^3; mass ``rho pi r^2 t``, moment of inertia ``m r^2 / 2``.  One value per
        disc scales the masses disc by disc: density (mass) scaling, as PFC users do in
        quasi-static tests, raises the light discs' critical step
        (:func:`critical_time_step`, ``sqrt(m / k)``) without changing a static state
        (see :func:`dem.genesis.mass_scaled_density`).
    walls : Walls, optional
    gravity : (2,) array
        m/s^2.
    local_damping : float
        Cundall's local damping coefficient ``alpha`` (0.7 in PFC's quasi-static tests).
    skin : float, optional
        Verlet skin, m (default half the smallest radius).
    thickness : float
        Out-of-plane thickness, m.
    fixed : (n,) bool array, optional
        Discs that move only with their prescribed velocity.
    overlap_tolerance : float
        Largest initial overlap accepted, as a fraction of the smaller radius.
    wall_friction : float, optional
        Coulomb coefficient of disc-wall contacts (default: the contact's).  0 for
        lubricated platens.
    """

    def __init__(self, position, radius, contact: LinearContact, dt: float | None = None, density: float = 2650.0,
                 walls: Walls | None = None, gravity=(0.0, 0.0), local_damping: float = 0.0,
                 skin: float | None = None, thickness: float = 1.0, fixed=None, overlap_tolerance: float = 0.05,
                 velocity=None, model: str = "linear", bond: ParallelBond | None = None,
                 wall_friction: float | None = None):
        if model != "linear":
            raise ValueError(f"unknown contact model {model!r}; available: 'linear'")
        x = np.array(position, dtype=float)
        r = np.array(radius, dtype=float)
        if x.ndim != 2 or x.shape[1] != 2 or r.shape != (len(x),):
            raise ValueError(f"position must be (n, 2) and radius (n,), got {x.shape} and {r.shape}")
        if len(x) == 0:
            raise ValueError("a Simulation needs at least one disc, got 0 (position and radius are empty)")
        if not np.all(np.isfinite(x)):
            raise ValueError("position contains NaN or infinite values")
        if np.any(~(r > 0)) or not np.all(np.isfinite(r)):
            raise ValueError(f"radius must be positive and finite, got {r[~(r > 0)][:3] if np.any(~(r > 0)) else r}")
        density = np.asarray(density, dtype=float)
        if density.ndim > 0 and density.shape != r.shape:
            raise ValueError(f"density must be one value or one per disc, got shape {density.shape} for {len(r)} discs")
        if not (np.all(density > 0) and np.all(np.isfinite(density)) and thickness > 0):
            raise ValueError(f"density and thickness must be positive, got {float(density.min())!r}, {float(thickness)!r}")
        if not 0 <= local_damping < 1:
            raise ValueError(f"local_damping must be in [0, 1), got {float(local_damping)!r}")
        n = len(x)
        self.contact = contact
        self.wall_friction = float(contact.friction if wall_friction is None else wall_friction)
        if not self.wall_friction >= 0:
            raise ValueError(f"wall_friction must be >= 0, got {self.wall_friction!r}")
        self.x, self.radius = x, r
        self.v = np.zeros((n, 2)) if velocity is None else np.array(velocity, dtype=float).reshape(n, 2)
        self.spin = np.zeros(n)
        self.mass = density * np.pi * r**2 * thickness
        self.inertia = 0.5 * self.mass * r**2
        self.fixed = np.zeros(n, dtype=bool) if fixed is None else np.asarray(fixed, dtype=bool)
        self.external = np.zeros((n, 2))  # per-disc external force, N (fluid coupling later)
        self.gravity = np.asarray(gravity, dtype=float)
        self.local_damping = float(local_damping)
        self.skin = 0.5 * r.min() if skin is None else float(skin)
        self.walls = walls or Walls.none()
        self.wall_point = np.array(self.walls.point, dtype=float)
        self.wall_normal = np.array(self.walls.normal, dtype=float)
        self.wall_velocity = np.zeros_like(self.wall_point)
        # The walls' velocities of the last step (m/s): their work is time-centred.
        self.wall_velocity_before = np.zeros_like(self.wall_point)
        self.wall_force = np.zeros_like(self.wall_point)
        self.wall_shear = np.zeros((n, len(self.wall_point)))
        self.circle_centre = np.array(self.walls.circle_centre, dtype=float).reshape(-1, 2)
        self.circle_radius = np.array(self.walls.circle_radius, dtype=float)
        self.circle_inside = np.array(self.walls.circle_inside, dtype=bool)
        self.circle_shear = np.zeros((n, len(self.circle_radius)))
        self.circle_force = np.zeros((len(self.circle_radius), 2))
        self.critical_dt = critical_time_step(self.mass, r, contact, bond=bond, thickness=thickness)
        self._critical_dt_base = self.critical_dt
        self.dt = 0.2 * self.critical_dt if dt is None else float(dt)
        if not (self.dt > 0):
            raise ValueError(f"dt must be positive, got {self.dt!r} s")
        if self.dt > self.critical_dt:
            raise ValueError(f"dt = {self.dt:.3e} s exceeds the critical time step {self.critical_dt:.3e} s")
        self.energy = np.zeros(len(ENERGY_TERMS))  # J, see ENERGY_TERMS
        # Velocities before the last step and the ledger's work in it: the balance is
        # taken at the last step's time, centred (see energy_balance).
        self.v_before, self.spin_before = self.v.copy(), self.spin.copy()
        self.last_work = np.zeros(len(ENERGY_TERMS))
        self.thickness = float(thickness)
        self.bond = bond
        # The assigned contacts (bonds, then joints) and the crack log: see dem.assigned.
        self._table = _assigned.empty_table()
        self._n_bonds = 0
        self._allocate_cracks(0)
        self._dt_given = dt is not None
        self.time = 0.0
        self.steps = 0
        self.rebuilds = 0
        self._start = np.zeros(0, dtype=np.int64)
        self._neighbour = np.zeros(0, dtype=np.int64)
        self._shear = np.zeros(0)
        self._rebuild()
        self._check_overlaps(overlap_tolerance)

    # ------------------------------------------------- assigned contacts (table)
    # Public views of the table's bond rows (the first _n_bonds): these keep the names
    # and meaning they had when bonds were the only assigned model.
    @property
    def bond_pairs(self) -> np.ndarray:
        """(k, 2) discs ``i < j`` of every parallel bond, intact or broken."""
        k = self._n_bonds
        return np.column_stack([self._table.i[:k], self._table.j[:k]])

    @property
    def intact(self) -> np.ndarray:
        """(k,) bool: the bond holds (a view: bonds are the table's first rows)."""
        return self._table.intact[:self._n_bonds]

    @property
    def bond_fn(self) -> np.ndarray:
        """(k,) bond normal force, N, tension positive (a view of the table)."""
        return self._table.state[:self._n_bonds, 0]

    @property
    def bond_fs(self) -> np.ndarray:
        """(k,) bond shear force, N (along ``t`` on disc ``i``)."""
        return self._table.state[:self._n_bonds, 1]

    @property
    def bond_moment(self) -> np.ndarray:
        """(k,) bond moment, N m."""
        return self._table.state[:self._n_bonds, 2]

    @property
    def n_cracks(self) -> int:
        return int(self._cracks.count[0])

    @n_cracks.setter
    def n_cracks(self, value) -> None:
        self._cracks.count[0] = int(value)

    def _allocate_cracks(self, capacity: int, keep: CrackLog | None = None):
        """A crack log for ``capacity`` more cracks (each row breaks at most once),
        keeping the entries of ``keep``."""
        k = 0 if keep is None else int(keep.count[0])
        log = CrackLog(np.zeros(k + capacity), np.zeros((k + capacity, 2)), np.zeros(k + capacity, dtype=np.int64),
                       np.zeros((k + capacity, 2), dtype=np.int64), np.zeros(k + capacity, dtype=np.int64),
                       np.array([k], dtype=np.int64))
        if keep is not None:
            for new, old in zip(log[:-1], keep[:-1]):
                new[:k] = old[:k]
        self._cracks = log

    def _set_table(self, bonds: Table, joints: Table, keep_cracks: bool) -> None:
        """Make the table bonds-then-joints, drop the joints' pairs from the Verlet list
        and check the time step against the new springs."""
        had_joints = bool(np.any(self._table.model == JOINT))
        self._table = Table(*(np.concatenate([b, j]) for b, j in zip(bonds, joints)))
        self._n_bonds = len(bonds.i)
        self._allocate_cracks(len(self._table.i), self._cracks if keep_cracks else None)
        self._update_critical_dt()
        if had_joints or len(joints.i):
            # The joints' pairs leave (or rejoin) the Verlet list.  Without joints the
            # list stays as it is, so that bonding keeps the run the same bits as before.
            self._rebuild()

    def _rows(self, model: int) -> Table:
        """The table's rows of ``model`` (a copy)."""
        keep = self._table.model == model
        return Table(*(a[keep].copy() for a in self._table))

    def _normalised_pairs(self, pairs, name: str) -> np.ndarray:
        pairs = np.asarray(pairs)
        if pairs.size == 0:
            return np.zeros((0, 2), dtype=np.int64)
        if pairs.ndim != 2 or pairs.shape[1] != 2 or not np.issubdtype(pairs.dtype, np.integer):
            raise ValueError(f"{name}: pairs must be a (k, 2) array of disc indices, got shape {pairs.shape} "
                             f"of {pairs.dtype}")
        n = len(self.x)
        if pairs.min() < 0 or pairs.max() >= n:
            raise ValueError(f"{name}: disc indices must be in 0..{n - 1}, got {pairs.min()}..{pairs.max()}")
        if np.any(pairs[:, 0] == pairs[:, 1]):
            raise ValueError(f"{name}: a pair joins a disc to itself ({pairs[pairs[:, 0] == pairs[:, 1]][0]})")
        pairs = np.sort(pairs.astype(np.int64), axis=1)
        if len(np.unique(pairs, axis=0)) != len(pairs):
            raise ValueError(f"{name}: a pair is listed twice")
        return pairs

    @staticmethod
    def _without(rows: Table, pairs: np.ndarray) -> Table:
        """``rows`` less those on ``pairs`` (k, 2), sorted ``i < j``."""
        if not len(rows.i) or not len(pairs):
            return rows
        n = max(rows.j.max(), pairs.max()) + 1
        gone = np.isin(rows.i * n + rows.j, pairs[:, 0] * n + pairs[:, 1])
        return Table(*(a[~gone] for a in rows))

    def bond_contacts(self, gap: float = 0.0, bond: ParallelBond | None = None) -> int:
        """Bond every pair closer than ``r_i + r_j + gap`` (m); returns the bond count.

        Uses ``bond`` (default: the ``bond`` parameters given at construction).
        Replaces existing bonds; pairs that carry a smooth joint keep it.
        """
        bond = bond or self.bond
        if bond is None:
            raise ValueError("this simulation has no ParallelBond parameters: pass bond=ParallelBond(...)")
        i, j, overlap = self.listed_pairs()
        close = overlap > -gap
        return self.parallel_bonds(np.column_stack([i[close], j[close]]), bond, _replace=True)

    def parallel_bonds(self, pairs, bond: ParallelBond, _replace: bool = False) -> int:
        """Assign parallel bonds with parameters ``bond`` to ``pairs`` (k, 2); returns the
        number of bonds in the simulation.  Added to the existing bonds (a pair bonded
        already gets the new parameters and an unloaded bond)."""
        if not isinstance(bond, ParallelBond):
            raise ValueError(f"bond must be a ParallelBond, got {type(bond).__name__}")
        pairs = self._normalised_pairs(pairs, "parallel_bonds")
        joints = self._rows(JOINT)
        if len(joints.i):
            n = len(self.x)
            pairs = pairs[~np.isin(pairs[:, 0] * n + pairs[:, 1], joints.i * n + joints.j)]
        old = _assigned.empty_table() if _replace else self._without(self._rows(BOND), pairs)
        k = len(pairs)
        param = np.zeros((k, N_PARAM))
        param[:, :6] = [bond.modulus, bond.stiffness_ratio, bond.tensile_strength, bond.cohesion,
                        np.tan(np.radians(bond.friction_angle)), bond.radius_multiplier]
        new = Table(pairs[:, 0].copy(), pairs[:, 1].copy(), np.full(k, BOND, dtype=np.int64), np.ones(k, bool),
                    param, np.zeros((k, N_STATE)))
        bonds = Table(*(np.concatenate([a, b]) for a, b in zip(old, new)))
        self._set_table(bonds, joints, keep_cracks=not _replace)
        return self._n_bonds

    def smooth_joints(self, pairs, normal, normal_stiffness: float, shear_stiffness: float, friction: float = 0.5,
                      dilation_angle: float = 0.0, tensile_strength: float = 0.0, cohesion: float = 0.0,
                      radius_multiplier: float = 1.0, slip=None, gap=None) -> int:
        """Put smooth joints (:mod:`dem.joints`) on ``pairs`` (k, 2), replacing their
        bonds and their default contact; returns the number of joints.

        ``normal``: the joint plane's unit normal, (2,) for all pairs or (k, 2), either
        orientation (each pair's is set from ``i``'s side to ``j``'s).  Stiffness per
        area ``normal_stiffness``, ``shear_stiffness`` (Pa/m); ``friction`` mu;
        ``dilation_angle`` psi (degrees); a bonded joint if ``tensile_strength`` or
        ``cohesion`` (Pa) is positive; ``radius_multiplier`` lambda.  Pairs that carry
        a joint already get the new one.

        ``slip`` (m, >= 0; scalar or (k,), default 0) is the history a joint starts
        with: the slip its plane has already seen.  A joint that forms on a pair of a
        joint set that has been sliding (two discs that meet during shear) starts as if
        it had slid that far, its surfaces already ``tan(psi) slip`` up on each other:
        closure ``U_n = overlap (n_c . n) + tan(psi) slip`` and the accumulated slip
        ``slip``.  Without it a planar dilatant joint set that renews its contacts
        dilates more slowly than ``tan(psi)``: every new contact starts from its bare
        geometric overlap, below the dilation its neighbours have accumulated.

        ``gap`` (m, >= 0; scalar or (k,), default 0) opens each joint by that much at
        assignment: its closure is ``U_n`` above less ``gap``, and it stays inactive (no
        force) until its discs have closed it.  It stands for roughness finer than the
        discs, which keeps two mated faces apart where their grains do not fit
        (:func:`dem.lab.rough_shear.subgrid_gaps`).
        """
        joint = SmoothJoint(normal_stiffness, shear_stiffness, friction, dilation_angle, tensile_strength,
                            cohesion, radius_multiplier)
        pairs = self._normalised_pairs(pairs, "smooth_joints")
        k = len(pairs)
        normal = np.array(normal, dtype=float)
        if normal.shape == (2,):
            normal = np.tile(normal, (k, 1))
        if normal.shape != (k, 2) or not np.all(np.isfinite(normal)):
            raise ValueError(f"smooth_joints: normal must be (2,) or ({k}, 2) finite, got shape {normal.shape}")
        length = np.hypot(normal[:, 0], normal[:, 1])
        if np.any(length == 0):
            raise ValueError("smooth_joints: normal must not be the zero vector")
        normal /= length[:, None]
        i, j = pairs[:, 0], pairs[:, 1]
        d = self.x[j] - self.x[i]
        dist = np.hypot(d[:, 0], d[:, 1])
        cos = np.einsum("kd,kd->k", d, normal) / dist
        normal *= np.where(cos < 0, -1.0, 1.0)[:, None]  # side by n_c . n_j: from i towards j
        param = np.zeros((k, N_PARAM))
        param[:, :6] = [joint.normal_stiffness, joint.shear_stiffness, joint.friction,
                        np.tan(np.radians(joint.dilation_angle)), joint.tensile_strength, joint.cohesion]
        param[:, 6:8] = normal
        param[:, 8] = joint.radius_multiplier
        history = np.zeros(k) if slip is None else np.broadcast_to(np.asarray(slip, dtype=float), (k,)).copy()
        if not np.all(np.isfinite(history) & (history >= 0)):
            raise ValueError(f"smooth_joints: slip must be >= 0 and finite (m), got {slip!r}")
        opening = np.zeros(k) if gap is None else np.broadcast_to(np.asarray(gap, dtype=float), (k,)).copy()
        if not np.all(np.isfinite(opening) & (opening >= 0)):
            raise ValueError(f"smooth_joints: gap must be >= 0 and finite (m), got {gap!r}")
        state = np.zeros((k, N_STATE))
        # Closure along the joint normal: the overlap projected on it, plus the dilation
        # of the slip the joint starts with, less the opening it is given; the joint
        # starts at the normal load that closure implies (none while it is open).
        state[:, 2] = (self.radius[i] + self.radius[j] - dist) * np.abs(cos) + param[:, 3] * history - opening
        state[:, 3] = history
        area = 2.0 * joint.radius_multiplier * np.minimum(self.radius[i], self.radius[j]) * self.thickness
        state[:, 0] = joint.normal_stiffness * area * np.maximum(state[:, 2], 0.0)
        new = Table(i.copy(), j.copy(), np.full(k, JOINT, dtype=np.int64), np.full(k, joint.bonded),
                    param, state)
        joints = self._without(self._rows(JOINT), pairs)
        joints = Table(*(np.concatenate([a, b]) for a, b in zip(joints, new)))
        self._set_table(self._without(self._rows(BOND), pairs), joints, keep_cracks=True)
        return len(joints.i)

    def remove_joints(self, pairs) -> int:
        """Take the smooth joints off ``pairs`` (k, 2): those pairs go back to the default
        contact law (a joint whose discs have slid apart should not push any more, as
        PFC's joint sets drop them).  Pairs without a joint are ignored.  Returns the
        number of joints left."""
        pairs = self._normalised_pairs(pairs, "remove_joints")
        joints = self._rows(JOINT)
        kept = self._without(joints, pairs)
        if len(kept.i) != len(joints.i):
            self._set_table(self._rows(BOND), kept, keep_cracks=True)
        return len(kept.i)

    def joints(self) -> dict:
        """The smooth joints: ``pairs`` (k, 2), ``normal`` (k, 2) (from ``i``'s side to
        ``j``'s), ``normal_force`` (N, compression positive), ``shear_force`` (N),
        ``closure`` (m, the gap is minus it), ``slip`` (accumulated slip distance, m),
        ``area`` (m^2), ``bonded`` (bool) and ``active`` (bool: closed or bonded)."""
        t = self._rows(JOINT)
        area = 2.0 * t.param[:, 8] * np.minimum(self.radius[t.i], self.radius[t.j]) * self.thickness
        return dict(pairs=np.column_stack([t.i, t.j]), normal=t.param[:, 6:8], normal_force=t.state[:, 0],
                    shear_force=t.state[:, 1], closure=t.state[:, 2], slip=t.state[:, 3], area=area,
                    bonded=t.intact, active=t.intact | (t.state[:, 2] >= 0))

    def cracks(self) -> dict:
        """The crack log: ``time`` (s), ``position`` (k, 2) m, ``type`` (0 tensile,
        1 shear), ``pair`` (k, 2) and ``model`` (1 parallel bond, 2 bonded smooth
        joint) of every broken bond, in order of breaking."""
        k, c = self.n_cracks, self._cracks
        return dict(time=c.time[:k].copy(), position=c.xy[:k].copy(), type=c.type[:k].copy(),
                    pair=c.pair[:k].copy(), model=c.model[:k].copy())

    # ------------------------------------------------------------------ helpers
    def _rebuild(self):
        self._start, self._neighbour, self._shear = build_verlet_list(
            self.x, self.radius, self.skin, self._start, self._neighbour, self._shear)
        drop_start, drop_neighbour = self._dropped_pairs()
        if len(drop_neighbour):
            self._start, self._neighbour, self._shear = drop_pairs(self._start, self._neighbour, self._shear,
                                                                   drop_start, drop_neighbour)
        self._x_ref = self.x.copy()

    def _check_overlaps(self, tolerance):
        if not np.isfinite(tolerance):
            return
        i, j, overlap = _largest_overlap(self.x, self.radius, self._start, self._neighbour)
        if overlap > tolerance:
            raise ValueError(
                f"discs {i} and {j} overlap by {overlap:.2f} of the smaller radius at the start "
                f"(tolerance {tolerance})"
            )

    def _dropped_pairs(self):
        """Pairs whose model replaces the default contact (the smooth joints), as CSR
        (kept until the table changes: runs of a few steps call for it often)."""
        if getattr(self, "_dropped_for", None) is not self._table:
            joint = self._table.model == JOINT
            self._dropped = pair_rows(len(self.x), self._table.i[joint], self._table.j[joint])
            self._dropped_for = self._table
        return self._dropped

    def _update_critical_dt(self) -> None:
        """Lower the critical step for the assigned springs (each pair's stiffness over
        the lighter disc's mass, as :func:`critical_time_step`); a default step follows
        it, a step given that is now too large is refused."""
        t = self._table
        critical = self._critical_dt_base
        if len(t.i):
            i, j = t.i, t.j
            rmin = np.minimum(self.radius[i], self.radius[j])
            bond, joint = t.model == BOND, t.model == JOINT
            kn, ks = np.zeros(len(i)), np.zeros(len(i))
            # A bond acts with the default contact (springs in parallel), a joint instead of it.
            bond_kn = t.param[bond, 0] / (self.radius[i] + self.radius[j])[bond] * 2 * t.param[bond, 5] * rmin[bond] \
                * self.thickness
            kn[bond] = self.contact.normal_stiffness + bond_kn
            ks[bond] = self.contact.shear_stiffness + bond_kn / t.param[bond, 1]
            area = 2 * t.param[joint, 8] * rmin[joint] * self.thickness
            kn[joint] = t.param[joint, 0] * area
            ks[joint] = t.param[joint, 1] * area
            m = np.minimum(self.mass[i], self.mass[j])
            inertia = np.minimum(self.inertia[i], self.inertia[j])
            m_t = 1.0 / (1.0 / m + rmin**2 / inertia)
            pairs = min(float(np.sqrt(m / kn).min()), float(np.sqrt(m_t / ks).min()))
            # Only a clearly smaller bound counts: bonds with the construction's
            # parameters are within it up to round-off, and must not move dt by an ulp.
            if pairs < critical * (1.0 - 1e-9):
                critical = pairs
        self.critical_dt = critical
        if not self._dt_given:
            self.dt = 0.2 * critical
        elif self.dt > critical:
            raise ValueError(f"dt = {self.dt:.3e} s exceeds the critical time step {critical:.3e} s "
                             f"of the assigned contacts")

    @property
    def inv_mass(self):
        return np.where(self.fixed, 0.0, 1.0 / self.mass)

    # ---------------------------------------------------------------- stepping
    def run(self, steps: int, progress: bool = False, chunk: int | None = None) -> "Simulation":
        """Advance ``steps`` time steps.

        With ``progress=True`` (or a ``chunk`` size) the steps run in chunks, with a tqdm
        progress bar (``tqdm.auto``: a widget in Jupyter, with ipywidgets installed, text
        on a terminal; none when stderr is a file or a pipe, to keep logs clean).
        Ctrl-C between chunks leaves a consistent state at the last finished chunk:
        :meth:`save` it and :meth:`resume` later.
        """
        if isinstance(steps, bool) or not float(steps).is_integer() or steps < 0:
            raise ValueError(f"steps must be a whole number >= 0, got {steps}")
        steps = int(steps)
        if chunk is not None and not (int(chunk) == chunk and chunk >= 1):
            raise ValueError(f"chunk must be a whole number >= 1 of steps, got {chunk}")
        if not progress and chunk is None:
            return self._run_chunk(steps)
        import sys

        chunk = int(chunk or max(steps // 100, 1))
        bar = None
        # Jupyter's stderr is no terminal, yet it shows the bar: tqdm.auto picks the widget.
        if progress and (sys.stderr.isatty() or "ipykernel" in sys.modules):
            import warnings

            with warnings.catch_warnings():  # without ipywidgets: a text bar, and no warning about it
                warnings.simplefilter("ignore")
                from tqdm.auto import tqdm

            bar = tqdm(total=steps, unit="step", desc="dem")
        done = 0
        try:
            while done < steps:
                n = min(chunk, steps - done)
                self._run_chunk(n)
                done += n
                if bar is not None:
                    bar.update(n)
        finally:
            if bar is not None:
                bar.close()
        return self

    def _kernel_state(self):
        """The state as the kernels take it (named tuples of the arrays, no copies of
        the dynamic ones: the kernels update them in place)."""
        c = self.contact
        # No external force on any disc: an empty array, and the kernels leave its terms
        # out (adding zeros changes no bit, but costs a tenth of the disc's own work).
        external = self.external if np.any(self.external) else _NO_EXTERNAL
        discs = Discs(self.x, self.v, self.spin, self.radius, self.inv_mass, np.where(self.fixed, 0.0, 1.0 / self.inertia),
                      self.mass, external)
        drop_start, drop_neighbour = self._dropped_pairs()
        verlet = Verlet(self._start, self._neighbour, self._shear, self._x_ref, float(self.skin), drop_start,
                        drop_neighbour)
        walls = Boundary(self.wall_point, self.wall_normal, self.wall_velocity, self.wall_velocity_before,
                         self.wall_shear, self.wall_force, self.circle_centre, self.circle_radius, self.circle_inside,
                         self.circle_shear, self.circle_force)
        law = Law(float(c.normal_stiffness), float(c.shear_stiffness), float(c.friction), self.wall_friction,
                  float(c.damping_ratio))
        setting = Setting(self.dt, self.gravity, self.local_damping, self.thickness, self.time,
                          numba.get_num_threads())
        ledger = Ledger(self.energy, self.v_before, self.spin_before, self.last_work)
        return discs, verlet, walls, law, setting, self._table, self._cracks, ledger

    def _inbox_of_list(self):
        """The :func:`_inbox` of the current Verlet list, kept from the last run call
        while the list is the same arrays (runs of a few steps, as the fluid coupling
        makes, would otherwise build it anew at every call).  The same for any thread
        count: the chunks are set by the number of discs.

        A checkpoint pickled before the chunked sweep keeps ``_kept_inbox`` in an older
        layout (start, neighbour, threaded, 6-tuple): its arrays are still the list's,
        but its inbox is not an :data:`Inbox`, so it is built anew."""
        kept = getattr(self, "_kept_inbox", None)
        if (not isinstance(kept, tuple) or len(kept) != 3 or not isinstance(kept[2], Inbox)
                or kept[0] is not self._start or kept[1] is not self._neighbour):
            kept = (self._start, self._neighbour, _inbox(self._start, self._neighbour, _chunk_count(len(self.x))))
            self._kept_inbox = kept
        return kept[2]

    def _run_chunk(self, steps: int) -> "Simulation":
        state = self._kernel_state()
        start, neighbour, shear, rebuilds, inbox = _run(int(steps), *state, self._inbox_of_list())
        self._start, self._neighbour, self._shear = start, neighbour, shear
        self._kept_inbox = (start, neighbour, inbox)
        self.rebuilds += rebuilds
        self.steps += int(steps)
        self.time += int(steps) * self.dt
        return self

    # ------------------------------------------------------------- measurement
    def listed_pairs(self):
        """The Verlet list's pairs ``i, j`` (in the order of its shear history; the
        pairs of smooth joints, which replace the default contact, are not listed) and
        their overlaps ``r_i + r_j - |x_j - x_i|`` (m, positive when touching)."""
        i, j = verlet_pairs(self._start, self._neighbour).T
        return i, j, self.radius[i] + self.radius[j] - np.hypot(*(self.x[j] - self.x[i]).T)

    @property
    def wall_law(self) -> LinearContact:
        """The law of disc-wall contacts (walls and circles): the default linear contact
        with the walls' friction.  Servos read their stiffness from it."""
        c = self.contact
        return LinearContact(c.normal_stiffness, c.shear_stiffness, self.wall_friction, c.damping_ratio)

    def pair_forces(self):
        """Every disc-disc force, model by model: ``(pairs (k, 2), force on j from i
        (k, 2) N, contact points (k, 2) m, model (k,))`` with model 0 for the default
        linear contacts that touch (their elastic part ``k_n delta n - F_s t``: the
        dashpots vanish at rest), :data:`~dem.assigned.BOND` for intact parallel bonds
        (``-(F_n n + F_s t)``, tension positive) and :data:`~dem.assigned.JOINT` for
        smooth joints that carry a force (``F_n n_j - F_s t_j``, on the joint plane).
        A bonded pair appears twice: its contact and its bond act in parallel."""
        i, j, overlap = self.listed_pairs()
        touching = overlap > 0
        i, j, overlap = i[touching], j[touching], overlap[touching]
        d = self.x[j] - self.x[i]
        n = d / np.hypot(d[:, 0], d[:, 1])[:, None]
        t = np.column_stack([-n[:, 1], n[:, 0]])
        groups = [(i, j, (self.contact.normal_stiffness * overlap)[:, None] * n - self._shear[touching, None] * t,
                   0, self.radius[i])]
        table = self._table
        for model in (BOND, JOINT):
            rows = (table.model == model) & (table.intact if model == BOND else
                                             (table.state[:, 0] != 0) | (table.state[:, 1] != 0))
            bi, bj = table.i[rows], table.j[rows]
            fn, fs = table.state[rows, 0], table.state[rows, 1]
            bd = self.x[bj] - self.x[bi]
            dist = np.hypot(bd[:, 0], bd[:, 1])
            if model == BOND:
                bn = bd / dist[:, None]
                sign = -1.0  # the bond pulls i towards j with F_n n + F_s t (tension positive)
            else:
                bn = table.param[rows, 6:8]
                sign = 1.0  # the joint pushes j away from i along its normal (compression positive)
            bt = np.column_stack([-bn[:, 1], bn[:, 0]])
            on_j = sign * fn[:, None] * bn - fs[:, None] * bt
            lever = self.radius[bi] + 0.5 * (dist - self.radius[bi] - self.radius[bj]) if model == JOINT \
                else self.radius[bi]
            groups.append((bi, bj, on_j, model, lever))
        pairs = np.vstack([np.column_stack([g[0], g[1]]) for g in groups])
        forces = np.vstack([g[2] for g in groups])
        models = np.concatenate([np.full(len(g[0]), g[3], dtype=np.int64) for g in groups])
        branch = self.x[pairs[:, 1]] - self.x[pairs[:, 0]]
        unit = branch / np.hypot(branch[:, 0], branch[:, 1])[:, None]
        lever = np.concatenate([g[4] for g in groups])
        points = self.x[pairs[:, 0]] + lever[:, None] * unit
        return pairs, forces, points, models

    def bond_openings(self) -> dict:
        """Every bond, intact or broken, and the normal opening of its contact: the hook
        a fluid model reads its pipe apertures from (paper 2's aperture grows with the
        opening, more once the bond is broken).

        Returns ``pairs`` (k, 2), ``opening`` (k,) m (``|x_j - x_i| - r_i - r_j``:
        positive when the discs stand apart, negative when they overlap) and ``intact``.
        """
        i, j = self.bond_pairs[:, 0], self.bond_pairs[:, 1]
        opening = np.hypot(*(self.x[j] - self.x[i]).T) - self.radius[i] - self.radius[j]
        return dict(pairs=self.bond_pairs.copy(), opening=opening, intact=self.intact.copy())

    def contacts(self) -> int:
        """Number of touching disc-disc pairs (default contacts, with or without a
        bond) plus the active smooth joints."""
        joints = self._table.model == JOINT
        active = int(np.sum(self._table.intact[joints] | (self._table.state[joints, 2] >= 0)))
        return int(_touching_pairs(self.x, self.radius, self._start, self._neighbour)) + active

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy, J (half-step velocities)."""
        return float(0.5 * np.sum(self.mass * np.sum(self.v**2, axis=1)) + 0.5 * np.sum(self.inertia * self.spin**2))

    def strain_energy(self) -> float:
        """Energy stored in the contact springs (discs and walls), in the intact
        parallel bonds and in the smooth joints, J."""
        return self._strain_energy_at(self.x, self.wall_point)

    def _strain_energy_at(self, x, wall_point) -> float:
        """:meth:`strain_energy` with the normal overlaps taken at positions ``x`` and
        walls ``wall_point`` (shear springs and bonds as stored).  As in the kernels,
        two fixed discs have no contact, and fixed discs none with walls."""
        c = self.contact
        i, j = verlet_pairs(self._start, self._neighbour).T
        overlap = np.maximum(self.radius[i] + self.radius[j] - np.hypot(*(x[j] - x[i]).T), 0.0)
        overlap[self.fixed[i] & self.fixed[j]] = 0.0
        reach = np.where(self.fixed, -np.inf, self.radius)  # fixed discs never touch a wall
        walls = 0.0
        for w in range(len(wall_point)):
            g = (x - wall_point[w]) @ self.wall_normal[w]
            walls += 0.5 * c.normal_stiffness * np.sum(np.maximum(reach - g, 0.0) ** 2)
            walls += 0.5 * np.sum(self.wall_shear[:, w] ** 2) / c.shear_stiffness
        for k in range(len(self.circle_radius)):
            d = np.hypot(*(x - self.circle_centre[k]).T)
            g = self.circle_radius[k] - d if self.circle_inside[k] else d - self.circle_radius[k]
            walls += 0.5 * c.normal_stiffness * np.sum(np.maximum(reach - g, 0.0) ** 2)
            walls += 0.5 * np.sum(self.circle_shear[:, k] ** 2) / c.shear_stiffness
        contacts = 0.5 * c.normal_stiffness * np.sum(overlap**2) + 0.5 * np.sum(self._shear**2) / c.shear_stiffness
        return float(contacts + walls + self.bond_energy() + self.joint_energy())

    def bond_energy(self) -> float:
        """Strain energy of the intact parallel bonds, J:
        ``F_n^2 / (2 k_n A) + F_s^2 / (2 k_s A) + M^2 / (2 k_n I)`` each."""
        t = self._rows(BOND)
        k = t.intact
        if not k.any():
            return 0.0
        p = t.param[k]
        rb = p[:, 5] * np.minimum(self.radius[t.i[k]], self.radius[t.j[k]])
        area, inertia = 2.0 * rb * self.thickness, 2.0 * rb**3 * self.thickness / 3.0
        kn = p[:, 0] / (self.radius[t.i[k]] + self.radius[t.j[k]])
        ks = kn / p[:, 1]
        fn, fs, moment = t.state[k, 0], t.state[k, 1], t.state[k, 2]
        return float(np.sum(fn**2 / (2.0 * kn * area) + fs**2 / (2.0 * ks * area) + moment**2 / (2.0 * kn * inertia)))

    def joint_energy(self) -> float:
        """Strain energy of the smooth joints, J: ``F_n^2 / (2 k_n A) + F_s^2 / (2 k_s A)``
        each (zero for open ones, whose forces are zero)."""
        t = self._rows(JOINT)
        if not len(t.i):
            return 0.0
        area = 2.0 * t.param[:, 8] * np.minimum(self.radius[t.i], self.radius[t.j]) * self.thickness
        return float(np.sum(joint_strain_energy(t.state[:, 0], t.state[:, 1], t.param[:, 0], t.param[:, 1], area)))

    def energy_ledger(self) -> dict:
        """Energies in J: stored (kinetic, strain, gravitational potential), dissipated
        so far (friction slip, dashpots, local damping), the work done on the discs
        so far by walls and fixed discs (``boundary_work``) and by
        :attr:`external` forces (``external_work``), the strain energy released by
        broken bonds (``bond_breakage``), the slip work on smooth joints
        (``joint_slip``) and the strain energy their dilation put into their normal
        springs (``joint_dilation``, part of the slip work).  See :meth:`energy_balance`."""
        ledger = dict(kinetic=self.kinetic_energy(), strain=self.strain_energy(), potential=self.potential_energy())
        ledger.update({name: float(value) for name, value in zip(ENERGY_TERMS, self.energy)})
        return ledger

    def energy_balance(self) -> float:
        """Stored + dissipated + released - work done on the discs, J: constant in time
        up to the integrator's error (second order in ``dt``).  Each term is summed
        from its own forces; none is what is left over by the others.

        Taken at the time of the last step's forces, ``t_n``: the state holds positions
        at ``n + 1`` and velocities at ``n + 1/2``, and mixing those would leave an
        error of half a step's work, ``F . v dt / 2`` per contact, first order in
        ``dt`` (measured: 5e-3 of the energy of a vibrating bonded lattice at a
        twentieth of the critical step).  So the kinetic energy is
        ``m v(n-1/2) . v(n+1/2) / 2`` (exactly conserved by leapfrog for a linear
        spring), positions are ``x(n+1) - v(n+1/2) dt``, the springs' and bonds'
        forces are those of step ``n`` as stored, and the last step's work counts half.
        """
        started = self.steps > 0  # before the first step, the state is as given
        dt = self.dt if started else 0.0
        v_before, spin_before = (self.v_before, self.spin_before) if started else (self.v, self.spin)
        x = self.x - self.v * dt
        walls = self.wall_point - self.wall_velocity_before * dt
        kinetic = 0.5 * (np.sum(self.mass * np.sum(v_before * self.v, axis=1))
                         + np.sum(self.inertia * spin_before * self.spin))
        strain = self._strain_energy_at(x, walls)
        potential = float(-np.sum(self.mass * (x @ self.gravity)))
        work = dict(zip(ENERGY_TERMS, self.energy - 0.5 * self.last_work))
        return float(kinetic + strain + potential + work["friction"] + work["dashpots"] + work["local_damping"]
                     + work["bond_breakage"] + work["joint_slip"] - work["joint_dilation"]
                     - work["boundary_work"] - work["external_work"])

    def potential_energy(self) -> float:
        """Gravitational potential energy, J (zero at the origin)."""
        return float(-np.sum(self.mass * (self.x @ self.gravity)))

    # ------------------------------------------------------------- checkpoints
    _STATE = ("x", "v", "spin", "wall_point", "wall_velocity", "wall_velocity_before", "wall_shear", "wall_force",
              "energy", "v_before", "spin_before", "last_work",
              "_start", "_neighbour", "_shear", "_x_ref", "external", "fixed",
              "circle_shear", "circle_force")

    def save(self, path) -> None:
        """Write the whole dynamic state to ``path`` (.npz): discs, walls, the Verlet
        list and its history, the table of assigned contacts (every model's parameters
        and history), the crack log and the ledger, and the masses (checked, not
        restored, by :meth:`resume`: they are the simulation's); :meth:`resume` continues
        bit-identically (``2N`` steps = ``N`` + save + resume + ``N``)."""
        table = {f"table_{name}": value for name, value in zip(Table._fields, self._table)}
        cracks = {f"cracks_{name}": value for name, value in zip(CrackLog._fields, self._cracks)}
        np.savez(path, time=self.time, steps=self.steps, rebuilds=self.rebuilds, dt=self.dt, n_bonds=self._n_bonds,
                 critical_dt=self.critical_dt, radius=self.radius, mass=self.mass,
                 **{name: getattr(self, name) for name in self._STATE}, **table, **cracks)

    def resume(self, path) -> "Simulation":
        """Load a state saved by :meth:`save` into this simulation (same discs)."""
        with np.load(path) as data:
            if data["radius"].shape != self.radius.shape or not np.array_equal(data["radius"], self.radius):
                raise ValueError(f"checkpoint {str(path)!r} holds other discs than this simulation")
            # The masses (density scaling) are not state but set the dynamics: a
            # mass-scaled run resumed into an unscaled simulation would go on with the
            # wrong step for its finest discs.  Checkpoints older than this entry have
            # none: not checked.
            if "mass" in data and not np.allclose(data["mass"], self.mass, rtol=1e-12, atol=0.0):
                raise ValueError(f"checkpoint {str(path)!r} was run with other disc masses than this simulation "
                                 "(density or density scaling differs)")
            saved_dt = float(data["dt"])
            if saved_dt != self.dt:
                # A default step that assigned contacts lowered (a stiff joint) is taken
                # over; a step given at construction must match.
                lowered = "critical_dt" in data and saved_dt == 0.2 * float(data["critical_dt"])
                if self._dt_given or not lowered:
                    raise ValueError(f"checkpoint {str(path)!r} was run with dt = {saved_dt} s, not {self.dt} s")
                self.dt = saved_dt
            for name in self._STATE:
                if name in data:  # checkpoints of older versions lack some entries
                    setattr(self, name, data[name].copy())
            if len(self.energy) < len(ENERGY_TERMS):
                grow = len(ENERGY_TERMS) - len(self.energy)
                self.energy = np.concatenate([self.energy, np.zeros(grow)])
                self.last_work = np.concatenate([self.last_work, np.zeros(grow)])
            if "table_i" in data:
                self._table = Table(*(data[f"table_{name}"].copy() for name in Table._fields))
                self._n_bonds = int(data["n_bonds"])
                self._cracks = CrackLog(*(data[f"cracks_{name}"].copy() for name in CrackLog._fields))
                self.critical_dt = float(data["critical_dt"])
            else:
                self._resume_bonds_only(data)
            self.time, self.steps, self.rebuilds = float(data["time"]), int(data["steps"]), int(data["rebuilds"])
        return self

    def _resume_bonds_only(self, data) -> None:
        """A checkpoint written before the table (bonds only, the construction's
        parameters): rebuild the table from it."""
        pairs = data["bond_pairs"].astype(np.int64).reshape(-1, 2)
        k = len(pairs)
        b = self.bond or ParallelBond(1.0, 1.0, 1.0, 1.0)
        param = np.zeros((k, N_PARAM))
        param[:, :6] = [b.modulus, b.stiffness_ratio, b.tensile_strength, b.cohesion,
                        np.tan(np.radians(b.friction_angle)), b.radius_multiplier]
        state = np.zeros((k, N_STATE))
        state[:, 0], state[:, 1], state[:, 2] = data["bond_fn"], data["bond_fs"], data["bond_moment"]
        self._table = Table(pairs[:, 0].copy(), pairs[:, 1].copy(), np.full(k, BOND, dtype=np.int64),
                            data["intact"].astype(bool), param, state)
        self._n_bonds = k
        self._allocate_cracks(k)
        count = int(data["n_cracks"])
        c = self._cracks
        c.time[:count], c.xy[:count], c.type[:count] = data["crack_time"][:count], data["crack_xy"][:count], \
            data["crack_type"][:count]
        c.pair[:count], c.model[:count], c.count[0] = data["crack_pair"][:count], BOND, count


def timed_run(simulation: Simulation, steps: int) -> dict:
    """Run and time ``steps`` steps: wall and CPU seconds."""
    wall, cpu = time.perf_counter(), time.process_time()
    simulation.run(steps)
    return dict(wall=time.perf_counter() - wall, cpu=time.process_time() - cpu)
