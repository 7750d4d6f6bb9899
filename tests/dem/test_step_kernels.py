"""The sweep in chunks (on threads: the chunks' heads moved by a second pass) and the
one-thread sweep make the same sums, and the pair forces of :func:`_disc_forces`; a
whole run is the same bits on one and two threads; an old checkpoint's kept inbox is
built anew."""

import hashlib
import pickle

import numba
import numpy as np
import pytest

from dem.bench import STANDARD_PACKING, read_packing, tile_packing
from dem.bonds import ParallelBond
from dem.contact import LinearContact
from dem.neighbours import build_verlet_list, incoming_pairs
from dem.simulation import (ALL_ROWS, BLOCK, FAR_SHARE, N_BLOCK_TERMS, RING_MAX, THREADED_MIN_DISCS, Boundary, Discs,
                            Inbox, Law, Setting, Simulation, Verlet, Walls, _both_passes, _damping_roots,
                            _disc_forces, _disc_pass_serial, _disc_pass_threads, _inbox, _wall_candidates,
                            set_threads)


@pytest.fixture
def two_threads():
    """numba on two threads (or all it has, if fewer) for the test, then back to the
    count it had, so that later tests run as they would alone."""
    before = numba.get_num_threads()
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    yield numba.get_num_threads()
    numba.set_num_threads(before)


def _step(form, chunks, state, verlet, inv_mass, law, walls, dt):
    """One step of the disc kernels on a copy of ``state``, the discs cut into
    ``chunks`` chunks: compiled without threads (``form`` "one thread", one worker) or
    with them ("threads", ``numba.get_num_threads()`` workers); returns what it wrote."""
    x, v, spin, r, mass, inv_inertia, external, gravity, local_damping = (a.copy() if isinstance(a, np.ndarray) else a
                                                                        for a in state)
    kn, ks, mu, beta = law
    shear = verlet.shear.copy()
    blocks = (len(r) + BLOCK - 1) // BLOCK
    energy, moved = np.zeros((blocks, N_BLOCK_TERMS)), np.zeros(blocks)
    root = _damping_roots(verlet.start, verlet.neighbour, inv_mass, beta)
    u = _inbox(verlet.start, verlet.neighbour, chunks)
    wall_start, wall_item = _wall_candidates(x, r, inv_mass, verlet.skin, walls)
    wall_slot = np.zeros((len(wall_item), 2))
    wall_shear = walls.shear.copy()
    kernel = _disc_pass_threads if form == "threads" else _disc_pass_serial
    # The project's own call of the sweep (``_run``'s), from compiled code:
    # ``_both_passes`` builds the chunks' progress counters as a step does.
    workers = numba.get_num_threads() if form == "threads" else 1
    _both_passes(kernel, workers, Discs(x, v, spin, r, inv_mass, inv_inertia, mass, external),
                 verlet._replace(shear=shear),
                 Law(kn, ks, mu, mu, beta), Setting(dt, gravity, local_damping, 1.0, 0.0, 1), root, u,
                 np.zeros((0, 2)), np.zeros(0), (wall_start, wall_item, wall_slot),
                 walls._replace(shear=wall_shear, circle_shear=walls.circle_shear.copy()), energy, moved)
    return dict(x=x, v=v, spin=spin, shear=shear, energy=energy, moved=moved, wall_slot=wall_slot,
                wall_shear=wall_shear, inbox=u)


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
def test_the_chunked_sweep_gives_the_one_chunk_step_to_the_bit(order, two_threads):
    # 2000 discs of the bundled bed, shaken so that pairs touch, part and slide, two of
    # them fixed (no contact between them); random spins, shear history, external
    # forces and local damping, in a box whose walls they touch.  One step of the
    # sweep in one chunk (no heads) is the reference.  Cut into 4 chunks, the heads
    # (discs that a pair of an earlier chunk reaches) moved by a second pass, on one
    # and on two threads, every disc must get the same bits: positions, velocities,
    # spins, shear springs, wall forces and histories.  The ledger sums the heads'
    # terms apart, so it differs from the reference in the last bits only, and is the
    # same bits on one and two threads.  In the bed's order every pair posts within a ring of inboxes; in two
    # beds side by side, those across the seam post past it and are copied in (or,
    # across chunks, to the heads' rows); shuffled, there is no ring.
    x, v, spin, r, mass, inv_mass, inv_inertia, external, verlet, walls = _shaken_bed(order)
    start, neighbour = verlet.start, verlet.neighbour
    kn, ks, mu, beta, dt = 1e6, 8e5, 0.5, 0.3, 1e-6
    for local_damping in (0.0, 0.7):
        state = (x, v, spin, r, mass, inv_inertia, external, np.array([0.0, -9.81]), local_damping)
        whole = _step("one thread", 1, state, verlet, inv_mass, (kn, ks, mu, beta), walls, dt)
        assert len(whole["inbox"].head_disc) == 0
        assert whole["energy"][:, 0].sum() > 0  # some slide or part
        assert np.count_nonzero(whole["wall_slot"]) > 0  # and some touch a wall
        assert not np.array_equal(whole["x"], x)
        chunked = {form: _step(form, 4, state, verlet, inv_mass, (kn, ks, mu, beta), walls, dt)
                   for form in ("one thread", "threads")}
        for form, result in chunked.items():
            for name in ("x", "v", "spin", "shear", "moved", "wall_slot", "wall_shear"):
                assert np.array_equal(result[name], whole[name]), (form, name)
            assert np.allclose(result["energy"], whole["energy"], rtol=1e-12, atol=0.0), form
            assert np.array_equal(result["energy"], chunked["one thread"]["energy"]), form
    # The heads: every disc that a pair of an earlier chunk reaches, and no other.
    u = chunked["one thread"]["inbox"]
    chunk = np.searchsorted(u.chunk_block, np.arange(len(r)) // BLOCK, side="right") - 1
    i = np.repeat(np.arange(len(r)), np.diff(start))
    heads = np.unique(neighbour[chunk[i] < chunk[neighbour]])
    assert len(heads) > 20 and np.array_equal(u.head_disc, heads)
    assert np.array_equal(u.head_start, np.searchsorted(heads // BLOCK, np.arange(len(u.head_start)), side="left"))
    # Each pair's route: its second disc, and the row of its inbox place.
    in_start_check, in_pair_check = incoming_pairs(start, neighbour)
    place = np.empty(len(neighbour), dtype=np.int64)
    place[in_pair_check] = np.arange(len(neighbour))
    for u in (whole["inbox"], chunked["one thread"]["inbox"]):
        chunks = len(u.chunk_block) - 1
        route, far, mask, rows = u.route, u.far_entry, u.ring[0], int(u.ring[1])
        assert np.array_equal(route & np.uint64(0xFFFFFFFF), neighbour)
        row = (route >> np.uint64(32)).astype(np.int64)
        to_head = np.isin(neighbour, u.head_disc)
        for h, disc in enumerate(u.head_disc):  # a head's posts in rows of their own, in order
            mine = in_pair_check[in_start_check[disc]:in_start_check[disc + 1]]
            assert np.array_equal(row[mine], u.head_row[h] + np.arange(len(mine)))
        if order == "shuffled":  # no ring: each pair posts to its own place
            assert mask == ALL_ROWS and rows == 0 and len(far) == 0
            assert np.array_equal(row, place)
            continue
        assert rows == int(mask) + 1 and rows & (rows - 1) == 0 and rows <= RING_MAX and rows < len(neighbour) / 4
        base = chunk[i] * rows if chunks > 1 else 0
        near = (row < chunks * rows) & ~to_head
        assert np.array_equal(row[near], (base + (place & int(mask)))[near])
        past = ~near & ~to_head
        assert sorted(far[:, 1].astype(np.int64)) == sorted(row[past])
        assert np.array_equal(np.sort(far[:, 0].astype(np.int64)), np.sort((base + (place & int(mask)))[past]))
        assert past.sum() * FAR_SHARE <= len(neighbour)  # few post past the ring
        assert to_head.sum() == 0 or row[to_head].min() >= chunks * rows + past.sum()  # past the rings, far rows
        if order == "tiled" and chunks == 1:
            assert past.sum() > 0  # both kinds of post are exercised


def test_chunks_taken_by_whichever_thread_is_free_give_the_same_bits_every_time(two_threads):
    # The threads take the chunks as they come free and move the heads of each chunk
    # once it and all before it are swept, one thread at a time: which thread does
    # what changes from one call to the next.  16 chunks of one block each (two beds
    # side by side, 4000 discs: more than a thousand heads, the heads' lock taken 16
    # times a step), 100 calls on two threads: every one must give the one-thread
    # sweep's bits.  A head moved before every chunk that reads it is swept changes
    # positions (such a pass failed here within 10 calls).  A chunk's end missed by the
    # lock (no second look after releasing it) needs the last two chunks to finish at
    # nearly the same moment: a reviewer's mutant of that kind failed only about 1 call
    # in 3000, so these 100 calls do not guard it; the rule rests on its argument in
    # ``_disc_pass``'s docstring.  With fewer than 2 numba threads this test cannot fail.
    x, v, spin, r, mass, inv_mass, inv_inertia, external, verlet, walls = _shaken_bed("tiled")
    law = (1e6, 8e5, 0.5, 0.3)
    state = (x, v, spin, r, mass, inv_inertia, external, np.array([0.0, -9.81]), 0.7)
    chunks = (len(r) + BLOCK - 1) // BLOCK
    alone = _step("one thread", chunks, state, verlet, inv_mass, law, walls, 1e-6)
    assert len(alone["inbox"].head_disc) > 1000
    assert not np.array_equal(alone["x"], x)
    for call in range(100):
        run = _step("threads", chunks, state, verlet, inv_mass, law, walls, 1e-6)
        for name in ("x", "v", "spin", "shear", "energy", "moved", "wall_slot", "wall_shear"):
            assert np.array_equal(run[name], alone[name]), (call, name)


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
    u = _inbox(start, neighbour, 1)
    in_start, mask = u.in_start, int(u.ring[0])
    widest = int(np.diff(in_start).max())
    assert widest == 149
    if mask != ALL_ROWS:
        assert mask + 1 >= widest
        for i in (n, n - 1, 0):  # each inbox's places in rows of their own
            places = np.arange(in_start[i], in_start[i + 1])
            assert len(np.unique(places & mask)) == len(places)


def test_the_sweep_moves_the_discs_by_the_pair_forces_of_disc_forces():
    # An independent check of the step's pair forces: _disc_forces sums each pair once
    # (into a slot) and then gathers per disc, code of its own.  With no gravity, no
    # external force, no local damping and no wall, a disc's only force is that of its
    # pairs, so one step of the one-chunk sweep must give v0 + F inv_m dt, to the bit
    # (the same additions in the same order), and the same shear springs and sliding work.
    x, v, spin, r, mass, inv_mass, inv_inertia, external, verlet, _ = _shaken_bed("bed")
    n = len(r)
    no_walls = Boundary(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((n, 0)),
                        np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=np.bool_), np.zeros((n, 0)),
                        np.zeros((0, 2)))
    kn, ks, mu, beta, dt = 1e6, 8e5, 0.5, 0.3, 1e-6
    state = (x, v, spin, r, mass, inv_inertia, np.zeros_like(external), np.zeros(2), 0.0)
    step = _step("one thread", 1, state, verlet, inv_mass, (kn, ks, mu, beta), no_walls, dt)
    force, torque, energy = np.zeros((n, 2)), np.zeros(n), np.zeros(3)
    shear = verlet.shear.copy()
    _disc_forces(x, v, spin, r, inv_mass, verlet.start, verlet.neighbour, shear, kn, ks, mu, beta, dt,
                 force, torque, energy)
    free = inv_mass > 0
    assert np.count_nonzero(force[free]) > 0.9 * 2 * free.sum()  # most discs touch
    assert np.array_equal(step["v"], v + (force * inv_mass[:, None]) * dt)
    assert not np.array_equal(step["v"], v)
    assert np.allclose(step["spin"], spin + torque * inv_inertia * dt, rtol=1e-13, atol=0.0)
    assert np.array_equal(step["shear"], shear)
    assert energy[0] > 0 and np.isclose(step["energy"][:, 0].sum(), energy[0], rtol=1e-12, atol=0.0)


def _bonded_bed(threads: int):
    """The bundled bed twice side by side (about 2e4 discs, above
    THREADED_MIN_DISCS), bonded, with local damping, gravity, external forces, some
    discs fixed, and the top wall moving down; its kernels on ``threads`` threads."""
    set_threads(threads)
    width, height, x, r = read_packing(STANDARD_PACKING)
    width, x, r = tile_packing(width, x, r, 2)
    contact = LinearContact(1e6, 1e6, friction=0.5, damping_ratio=0.3)
    dt = 0.2 * np.sqrt(2650.0 * np.pi * r.min() ** 2 / contact.normal_stiffness)
    bond = ParallelBond(modulus=1e6, stiffness_ratio=2.5, tensile_strength=3e3, cohesion=3e3)
    fixed = np.zeros(len(r), bool)
    fixed[::997] = True
    sim = Simulation(x, r, contact, dt=dt, walls=Walls.box(width, height), gravity=(0.0, -9.81), skin=0.5 * r.min(),
                     overlap_tolerance=0.5, local_damping=0.3, fixed=fixed, bond=bond)
    rng = np.random.default_rng(0)
    sim.v[:] = rng.normal(0, 0.02, sim.v.shape)
    sim.v[fixed] = 0.0
    sim.external[:] = rng.normal(0, 1e-4, sim.external.shape)
    sim.bond_contacts(gap=0.05 * r.min())
    sim.wall_velocity[3] = (0.0, -0.5)  # the top wall (Walls.box: left, right, bottom, top)
    return sim


def _digest(sim) -> str:
    h = hashlib.sha256()
    for a in (sim.x, sim.v, sim.spin, sim._shear, sim.wall_shear, sim.wall_force, sim.energy, sim._table.state):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def test_a_bonded_run_on_the_chunked_path_is_the_same_bits_on_one_and_two_threads(two_threads):
    # The whole step on the chunked path (more than one chunk, heads), with bonds that
    # break, local damping, external forces, fixed discs and a moving wall: its
    # chunks are fixed by the number of discs, so one and two threads must give the
    # same bits of every state array after a few hundred steps and neighbour rebuilds.
    runs = {}
    for threads in (1, two_threads):
        sim = _bonded_bed(threads)
        assert len(sim.x) >= THREADED_MIN_DISCS
        sim.run(300)
        runs[threads] = sim
        assert len(sim._kept_inbox[2].head_disc) > 0  # the chunked path, with heads
    one, two = runs[1], runs[two_threads]
    assert numba.get_num_threads() == two_threads
    broken = int((~one.intact).sum())
    assert 0 < broken < len(one.intact)  # some bonds break, not all
    assert one.rebuilds > 0 and one.rebuilds == two.rebuilds
    assert _digest(one) == _digest(two)


def test_a_checkpoint_pickled_with_the_old_kept_inbox_resumes_as_a_fresh_run():
    # Before the chunked sweep, Simulation._kept_inbox was (start, neighbour, threaded,
    # 6-tuple inbox); a checkpoint pickled then keeps it, and its start and neighbour
    # are still the list's arrays after unpickling.  Its inbox must be built anew (the
    # old one given to the kernels was a numba typing error), and the run must go on as
    # the same run never pickled.
    x = np.stack(np.meshgrid(np.arange(10) * 2e-3, np.arange(10) * 2e-3), -1).reshape(-1, 2) + 1e-3
    r = np.full(100, 1.05e-3)

    def settling():
        return Simulation(x, r, LinearContact(1e6, 1e6, friction=0.5, damping_ratio=0.3), walls=Walls.box(0.02, 0.03),
                          gravity=(0, -9.81), overlap_tolerance=0.5)

    fresh, old = settling().run(5), settling().run(5)
    inbox = old._kept_inbox[2]
    assert isinstance(inbox, Inbox)
    old._kept_inbox = (old._start, old._neighbour, False, tuple(inbox[:6]))  # the old layout
    old = pickle.loads(pickle.dumps(old))
    assert old._kept_inbox[0] is old._start and old._kept_inbox[1] is old._neighbour
    old.run(20)
    fresh.run(20)
    assert isinstance(old._kept_inbox[2], Inbox)
    assert not np.array_equal(old.x, x)
    assert _digest(old) == _digest(fresh)
