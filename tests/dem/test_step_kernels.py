"""The one-thread sweep and the threaded slot-and-gather step make the same sums."""

import numpy as np
import pytest

from dem.bench import STANDARD_PACKING, read_packing
from dem.neighbours import build_verlet_list, incoming_pairs
from dem.bench import tile_packing
from dem.simulation import (ALL_ROWS, BLOCK, FAR_SHARE, N_BLOCK_TERMS, RING_MAX, Boundary, Verlet, Walls, _damping_roots,
                            _disc_pass_serial, _inbox, _pair_pass_serial, _wall_candidates)


def _step(fused, state, verlet, inv_mass, law, walls, dt):
    """One step of the disc kernels on a copy of ``state``; returns what it wrote."""
    x, v, spin, r, mass, inv_inertia, external, gravity, local_damping = (a.copy() if isinstance(a, np.ndarray) else a
                                                                        for a in state)
    kn, ks, mu, beta = law
    shear = verlet.shear.copy()
    blocks = (len(r) + BLOCK - 1) // BLOCK
    energy, moved = np.zeros((blocks, N_BLOCK_TERMS)), np.zeros(blocks)
    root = _damping_roots(verlet.start, verlet.neighbour, inv_mass, beta)
    in_start, in_pair, slot, far_start, far_entry, ring_mask = _inbox(not fused, verlet.start, verlet.neighbour)
    wall_start, wall_item = _wall_candidates(x, r, inv_mass, verlet.skin, walls)
    wall_slot = np.zeros((len(wall_item), 2))
    if not fused:
        _pair_pass_serial(x, v, spin, r, verlet.start, verlet.neighbour, shear, root, kn, ks, mu, dt, slot, energy)
    _disc_pass_serial(fused, x, v, spin, r, inv_mass, inv_inertia, mass, external, gravity, local_damping,
                      verlet.start, verlet.neighbour, shear, root, in_start, in_pair, slot, far_start, far_entry,
                      ring_mask, np.zeros((0, 2)),
                      np.zeros(0), wall_start, wall_item, wall_slot, walls.point, walls.normal, walls.velocity,
                      walls.velocity_before, walls.shear.copy(), walls.circle_centre, walls.circle_radius,
                      walls.circle_inside, walls.circle_shear.copy(), kn, ks, mu, mu, beta, dt, verlet.x_ref,
                      energy, moved)
    return dict(x=x, v=v, spin=spin, shear=shear, energy=energy, moved=moved, wall_slot=wall_slot, slot=slot,
                inbox_of=in_pair, in_start=in_start, far_entry=far_entry, ring_mask=ring_mask)


def _shaken_bed(order: str):
    """2000 discs of the bundled bed (two copies side by side: 4000), in the bed's
    order or shuffled, shaken: positions, velocities, spins, shear history and
    external forces, two discs fixed, in a box."""
    rng = np.random.default_rng(1)
    width, height, x, r = read_packing(STANDARD_PACKING)
    x, r = x[:2000] + rng.normal(0, 0.02 * r.min(), (2000, 2)), r[:2000]
    if order == "tiled":  # the pairs across the seam post past the ring
        width, x, r = tile_packing(width, x, r, 2)
    if order == "shuffled":  # neighbours far apart in the numbering: no ring
        keep = rng.permutation(len(r))
        x, r = x[keep], r[keep]
    n = len(r)
    v = rng.normal(0, 0.05, x.shape)
    spin = rng.normal(0, 50.0, len(r))
    mass = 2650.0 * np.pi * r**2
    inv_mass = 1.0 / mass
    inv_mass[[0, 1]] = 0.0
    inv_inertia = np.where(inv_mass > 0, 2.0 / (mass * r**2), 0.0)
    external = rng.normal(0, 1e-3, x.shape)
    empty = np.zeros(0, dtype=np.int64)
    start, neighbour, _ = build_verlet_list(x, r, 0.5 * r.min(), empty, empty, np.zeros(0))
    shear = rng.normal(0, 0.05, len(neighbour))
    verlet = Verlet(start, neighbour, shear, x.copy(), 0.5 * r.min(), empty, empty)
    box = Walls.box(width, 0.5 * height)
    walls = Boundary(box.point, box.normal, np.zeros((4, 2)), np.zeros((4, 2)), rng.normal(0, 0.01, (n, 4)),
                     np.zeros((4, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=np.bool_), np.zeros((n, 0)),
                     np.zeros((0, 2)))
    return x, v, spin, r, mass, inv_mass, inv_inertia, external, verlet, walls


@pytest.mark.parametrize("order", ["bed", "tiled", "shuffled"])
def test_the_sweep_gives_the_gathered_step_to_the_bit(order):
    # 2000 discs of the bundled bed, shaken so that pairs touch, part and slide, two of
    # them fixed (no contact between them); random spins, shear history, external
    # forces and local damping, in a box whose walls they touch.  One step of the
    # one-thread sweep (pairs, inboxes and leapfrog fused) and of the threaded form
    # (every pair's slot, then per disc its gather and leapfrog, here on one thread)
    # must write the same bits: positions, velocities, spins, shear springs, the
    # ledger's block sums and the wall forces.  In the bed's order every pair posts
    # within the sweep's ring of inboxes; in two beds side by side, those across the
    # seam post past it and are copied in; shuffled, there is no ring.
    x, v, spin, r, mass, inv_mass, inv_inertia, external, verlet, walls = _shaken_bed(order)
    start, neighbour = verlet.start, verlet.neighbour
    kn, ks, mu, beta, dt = 1e6, 8e5, 0.5, 0.3, 1e-6
    for local_damping in (0.0, 0.7):
        state = (x, v, spin, r, mass, inv_inertia, external, np.array([0.0, -9.81]), local_damping)
        gathered = _step(False, state, verlet, inv_mass, (kn, ks, mu, beta), walls, dt)
        swept = _step(True, state, verlet, inv_mass, (kn, ks, mu, beta), walls, dt)
        touching = np.count_nonzero(gathered["slot"][:, 0])
        assert 0.3 * len(neighbour) < touching < len(neighbour)  # both kinds of pair are exercised
        assert gathered["energy"][:, 0].sum() > 0  # and some slide or part
        assert np.count_nonzero(gathered["wall_slot"]) > 0  # and some touch a wall
        assert not np.array_equal(gathered["x"], x)
        for name in ("x", "v", "spin", "shear", "energy", "moved", "wall_slot"):
            assert np.array_equal(swept[name], gathered[name]), name
    # Each pair's route: its second disc, and the ring row of its inbox place (or, past
    # the ring, its own row, copied to that ring row before the disc reads its inbox).
    in_start_check, in_pair_check = incoming_pairs(start, neighbour)
    place = np.empty(len(neighbour), dtype=np.int64)
    place[in_pair_check] = np.arange(len(neighbour))
    route, far, mask = swept["inbox_of"], swept["far_entry"], swept["ring_mask"][0]
    assert np.array_equal(route & np.uint64(0xFFFFFFFF), neighbour)
    row = (route >> np.uint64(32)).astype(np.int64)
    if order == "shuffled":  # no ring: each pair posts to its own place
        assert mask == ALL_ROWS and len(far) == 0
        assert np.array_equal(row, place)
        return
    ring = int(mask) + 1
    assert ring & (ring - 1) == 0 and ring <= RING_MAX and ring < len(neighbour) / 4  # a small power of two
    near = row < ring
    assert np.array_equal(row[near], place[near] & int(mask))
    assert sorted(far[:, 1].astype(np.int64)) == sorted(row[~near])
    assert np.array_equal(np.sort(far[:, 0].astype(np.int64)), np.sort(place[~near] & int(mask)))
    assert (~near).sum() * FAR_SHARE <= len(neighbour)  # few post past the ring
    if order == "tiled":
        assert (~near).sum() > 0  # both kinds of post are exercised


def test_the_ring_holds_the_widest_inbox():
    # A chain of 10,000 discs, each touching the next, and one large disc numbered last
    # that touches the first 149: every one of its 149 pairs posts into its inbox, far
    # ahead of the chain's.  The chain alone needs a ring of 2 rows; the large disc
    # reads 149 places at once, which must fall in 149 different rows (or no ring).
    n = 10_000
    rows = [[i + 1] for i in range(n - 1)] + [[]]
    for j in range(149):
        rows[j].append(n)
    rows.append([])
    start = np.zeros(n + 2, dtype=np.int64)
    start[1:] = np.cumsum([len(row) for row in rows])
    empty = np.zeros(0, dtype=np.int64)
    x = np.column_stack([np.arange(3.0), np.zeros(3)])
    _, template, _ = build_verlet_list(x, np.ones(3), 0.5, empty, empty, np.zeros(0))
    neighbour = np.array([k for row in rows for k in row], dtype=template.dtype)
    in_start, in_pair, slot, far_start, far_entry, ring_mask = _inbox(False, start, neighbour)
    mask = int(ring_mask[0])
    widest = int(np.diff(in_start).max())
    assert widest == 149
    if mask != ALL_ROWS:
        assert mask + 1 >= widest
        for i in (n, n - 1, 0):  # each inbox's places in rows of their own
            places = np.arange(in_start[i], in_start[i + 1])
            assert len(np.unique(places & mask)) == len(places)
