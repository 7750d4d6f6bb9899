"""Where a step of the granular benchmark spends its time, part by part, on one thread.

Run:  NUMBA_NUM_THREADS=1 python benchmarks/dem_step_parts.py [--tile 10] [--calls 30] [--steps 2000]

Builds the benchmark's bed (``--tile`` copies of the bundled 1e4-disc bed side by side)
and times, in CPU seconds of the process (``time.process_time``: a kernel compiled with
threads may run on numba's worker thread even when it is the only one), each part of a
step called on its own (minimum and maximum over ``--rounds`` rounds, default 3, of ``--calls`` calls, the parts
taken in turn in each round):

- the sweep (:func:`dem.simulation._disc_pass`) over the chunks that this many discs
  are cut into (:func:`dem.simulation._chunk_count`), its two passes (every disc but
  the chunks' heads, then the heads; :func:`dem.simulation._sweep_chunk`), timed here
  apart, each over every chunk in order; on threads both run in the step's one
  parallel loop;
- the same sweep in one chunk (no heads: what one thread ran on any bed before the
  chunks, and still runs below ``THREADED_MIN_DISCS`` discs), to show what the chunks
  cost;
- what :func:`dem.simulation._run` does outside them: per step, the walls' forces
  and motion and the largest displacement; per rebuild, the Verlet list (whose search
  over the discs runs on threads), the dashpots' roots, the inbox and the wall
  candidates (serial);

then runs ``--steps`` steps to count the rebuilds, and prints the share of a step's
work that no parallel loop covers (the serial fraction ``s``), with Amdahl's bound
``1 / (s + (1 - s) / 2)`` for two threads (one thread runs the same chunked sweep),
and that bound against the one-chunk sweep.  The heads' pass is counted with the
parallel work, which overstates the bound a little: it runs one worker at a time, under
the heads' lock, between the other workers' chunks (and the last chunk's heads after
every chunk is swept).  It times all first passes, then all heads' passes; a step runs
each chunk's heads after it, the same work in another order.
The calls repeat one step on the same state, so the physics is not the point here;
only the cost of each part is.
"""

import argparse
import os
import time

import numpy as np
from numba import njit

from dem.bench import STANDARD_PACKING, read_packing, tile_packing
from dem.contact import LinearContact
from dem.neighbours import build_verlet_list_threads
from dem.simulation import (BLOCK, N_BLOCK_TERMS, Simulation, Walls, _chunk_count, _damping_roots, _sweep_chunk,
                            _inbox, _run_rebuild, _wall_candidates, set_threads)


@njit
def _disc_part(heads_pass, d, verlet, root, u, candidates, w, law, s, energy, moved):
    """One pass of the sweep over every chunk, in order, on this thread, with the inbox ``u``."""
    wall_start, wall_item, wall_slot = candidates
    none = np.zeros((0, 2))
    # Two calls, not one with ``heads_pass``: the chunk's kernel takes its first
    # argument as a compile-time constant (a literal True or False), one compiled form each.
    for chunk in range(len(u.chunk_block) - 1):
        if heads_pass:
            _sweep_chunk(True, chunk, d.x, d.v, d.spin, d.radius, d.inv_mass, d.inv_inertia, d.mass, d.external,
                         s.gravity, s.local_damping, verlet.start, verlet.neighbour, verlet.shear, root,
                         u.in_start, u.route, u.slot, u.far_start, u.far_entry, u.ring, u.chunk_block, u.head_start,
                         u.head_disc, u.head_row, u.head_sum, none, none[:, 0], wall_start, wall_item, wall_slot,
                         w.point, w.normal, w.velocity, w.velocity_before, w.shear, w.circle_centre, w.circle_radius,
                         w.circle_inside, w.circle_shear, law.kn, law.ks, law.mu, law.wall_mu, law.beta, s.dt,
                         verlet.x_ref, energy, moved)
        else:
            _sweep_chunk(False, chunk, d.x, d.v, d.spin, d.radius, d.inv_mass, d.inv_inertia, d.mass, d.external,
                         s.gravity, s.local_damping, verlet.start, verlet.neighbour, verlet.shear, root,
                         u.in_start, u.route, u.slot, u.far_start, u.far_entry, u.ring, u.chunk_block, u.head_start,
                         u.head_disc, u.head_row, u.head_sum, none, none[:, 0], wall_start, wall_item, wall_slot,
                         w.point, w.normal, w.velocity, w.velocity_before, w.shear, w.circle_centre, w.circle_radius,
                         w.circle_inside, w.circle_shear, law.kn, law.ks, law.mu, law.wall_mu, law.beta, s.dt,
                         verlet.x_ref, energy, moved)


@njit
def _outside_loops(wall_item, wall_slot, walls, dt, block_moved):
    """What ``_run`` does per step outside the kernels: the walls' forces summed, the
    walls moved, the largest displacement."""
    nw = walls.point.shape[0]
    walls.force[:, :] = 0.0
    for q in range(wall_item.shape[0]):
        item = wall_item[q]
        if item < nw:
            walls.force[item, 0] -= wall_slot[q, 0]
            walls.force[item, 1] -= wall_slot[q, 1]
    for w in range(nw):
        walls.point[w, 0] += walls.velocity[w, 0] * dt
        walls.point[w, 1] += walls.velocity[w, 1] * dt
    return block_moved.max()


def cpu_per_call(parts, rounds=3):
    """CPU seconds a call of each part (dict name -> (function, calls)) in each of
    ``rounds`` rounds; the rounds go through all the parts in turn, so that they
    share the machine's load."""
    times = {name: [] for name in parts}
    for f, _ in parts.values():
        f()
    for _ in range(rounds):
        for name, (f, count) in parts.items():
            t = time.process_time()
            for _ in range(count):
                f()
            times[name].append((time.process_time() - t) / count)
    return times


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--tile", type=int, default=10)
    parser.add_argument("--calls", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=3, help="rounds through all the parts (min and max printed)")
    parser.add_argument("--steps", type=int, default=2000, help="steps run to count the rebuilds (0: skip)")
    args = parser.parse_args()
    set_threads(1)
    width, height, x, r = read_packing(STANDARD_PACKING)
    if args.tile > 1:
        width, x, r = tile_packing(width, x, r, args.tile)
    contact = LinearContact(1e6, 1e6, friction=0.5, damping_ratio=0.3)
    dt = 0.2 * np.sqrt(2650.0 * np.pi * r.min() ** 2 / 1e6)

    def bed():
        return Simulation(x, r, contact, dt=dt, walls=Walls.box(width, height), gravity=(0.0, -9.81),
                          skin=0.5 * r.min(), overlap_tolerance=0.5)

    sim = bed()
    sim.run(5)
    discs, verlet, walls, law, setting, _, _, _ = sim._kernel_state()
    n = len(r)
    blocks = (n + BLOCK - 1) // BLOCK
    energy, moved = np.zeros((blocks, N_BLOCK_TERMS)), np.zeros(blocks)
    root = _damping_roots(verlet.start, verlet.neighbour, discs.inv_mass, law.beta)
    wall_start, wall_item = _wall_candidates(discs.x, discs.radius, discs.inv_mass, verlet.skin, walls)
    candidates = (wall_start, wall_item, np.zeros((len(wall_item), 2)))
    chunks = _chunk_count(n)
    chunked = _inbox(verlet.start, verlet.neighbour, chunks)
    whole = _inbox(verlet.start, verlet.neighbour, 1)
    d = discs
    print(f"{n} discs, {len(verlet.neighbour)} listed pairs, {chunks} chunks, {len(chunked.head_disc)} heads "
          f"({len(chunked.head_disc) / n:.2%}), ring of {int(chunked.ring[1])} rows", flush=True)

    def sweep(u, heads_pass):
        return lambda: _disc_part(heads_pass, d, verlet, root, u, candidates, walls, law, setting, energy, moved)

    parts = {
        "sweep, first pass (parallel)": sweep(chunked, False),
        "sweep, heads pass (one worker at a time)": sweep(chunked, True),
        "sweep in one chunk": sweep(whole, False),
        "walls, displacement (serial)": lambda: _outside_loops(wall_item, candidates[2], walls, setting.dt, moved),
        "rebuild (per rebuild)": lambda: _run_rebuild(True, d.x, d.radius, d.inv_mass, verlet, law.beta, walls),
        "its list search (parallel)": lambda: build_verlet_list_threads(d.x, d.radius, verlet.skin, verlet.start,
                                                                        verlet.neighbour, verlet.shear),
    }
    calls = {name: args.calls if "(per" not in name and "search" not in name else max(args.calls // 10, 2)
             for name in parts}
    times = cpu_per_call({name: (f, calls[name]) for name, f in parts.items()}, args.rounds)
    cost = {name: (min(t), max(t)) for name, t in times.items()}
    for name in parts:
        print(f"{name:30s} {cost[name][0] * 1e3:8.3f}-{cost[name][1] * 1e3:8.3f} ms CPU a call "
              f"(median {np.median(times[name]) * 1e3:.3f})", flush=True)
    # Round by round (the parts of one round ran close together in time): the chunked
    # sweep's two passes over the sweep in one chunk.
    ratio = (np.array(times["sweep, first pass (parallel)"]) + np.array(times["sweep, heads pass (one worker at a time)"])) \
        / np.array(times["sweep in one chunk"])
    print(f"chunked sweep / sweep in one chunk, round by round: {ratio.min():.3f}-{ratio.max():.3f}, "
          f"median {np.median(ratio):.3f}", flush=True)
    rebuilds_per_step = 9 / 2000  # measured on the 1e5-disc bed; counted below unless --steps 0
    if args.steps:
        run = bed()
        t = time.process_time()
        run.run(args.steps)
        cpu = time.process_time() - t
        rebuilds_per_step = run.rebuilds / args.steps
        print(f"{args.steps} steps on one thread: {n * args.steps / cpu:.3e} particle-steps per CPU-s, "
              f"{run.rebuilds} rebuilds", flush=True)
    rebuild, search = cost["rebuild (per rebuild)"][0], cost["its list search (parallel)"][0]
    passes = cost["sweep, first pass (parallel)"][0] + cost["sweep, heads pass (one worker at a time)"][0]
    parallel = passes + rebuilds_per_step * search
    serial = cost["walls, displacement (serial)"][0] + rebuilds_per_step * (rebuild - search)
    whole = cost["sweep in one chunk"][0] + cost["walls, displacement (serial)"][0] + rebuilds_per_step * rebuild
    s = serial / (parallel + serial)
    print(f"a step: {parallel * 1e3:.3f} ms in parallel loops, {serial * 1e3:.3f} ms outside them (serial fraction "
          f"{s:.2%}); Amdahl on 2 threads {1 / (s + (1 - s) / 2):.2f}x against one thread (the same passes), "
          f"{whole / (parallel / 2 + serial):.2f}x against the sweep in one chunk; load {os.getloadavg()[0]:.1f}")

if __name__ == "__main__":
    main()
