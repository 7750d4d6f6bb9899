"""Where a step of the granular benchmark spends its time, part by part, on one thread.

Run:  NUMBA_NUM_THREADS=1 python benchmarks/dem_step_parts.py [--tile 10] [--calls 30] [--steps 2000]

Builds the benchmark's bed (``--tile`` copies of the bundled 1e4-disc bed side by side)
and times, in CPU seconds of the process (``time.process_time``: a kernel compiled with threads may run on numba's worker thread even when it is the only one), each part of a step
called on its own (minimum and maximum of three rounds of ``--calls`` calls):

- the threaded step's two parallel loops, compiled here without threads: the pairs'
  forces (:func:`dem.simulation._pair_pass`) and the discs' gather and leapfrog
  (:func:`dem.simulation._disc_pass` on threads' form);
- the one-thread sweep (the same step fused into one pass, what one thread runs);
- what :func:`dem.simulation._run` does outside them: per step, the walls' forces
  and motion and the largest displacement; per rebuild, the Verlet list (whose search
  over the discs runs on threads), the dashpots' roots, the inbox and the wall
  candidates (serial);

then runs ``--steps`` steps to count the rebuilds, and prints the share of a step's
work that no parallel loop covers (the serial fraction ``s`` of the threaded step),
with Amdahl's bound ``1 / (s + (1 - s) / 2)`` for two threads, and the bound against
the one-thread sweep (which one thread runs instead of the threaded form).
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
from dem.simulation import (BLOCK, N_BLOCK_TERMS, Simulation, Walls, _damping_roots, _disc_pass_serial, _inbox,
                            _pair_pass_serial, _run_rebuild, _wall_candidates, set_threads)


@njit
def _disc_part(fused, d, verlet, root, inbox, candidates, w, law, s, energy, moved):
    in_start, in_pair, slot, far_start, far_entry, ring_mask = inbox
    wall_start, wall_item, wall_slot = candidates
    none = np.zeros((0, 2))
    # Two calls, not one with ``fused``: the kernel takes its first argument as a
    # compile-time constant (a literal True or False), one compiled form each.
    if fused:
        _disc_pass_serial(True, d.x, d.v, d.spin, d.radius, d.inv_mass, d.inv_inertia, d.mass, d.external,
                          s.gravity, s.local_damping, verlet.start, verlet.neighbour, verlet.shear, root,
                          in_start, in_pair, slot, far_start, far_entry, ring_mask, none, none[:, 0], wall_start,
                          wall_item, wall_slot, w.point, w.normal, w.velocity, w.velocity_before, w.shear,
                          w.circle_centre, w.circle_radius, w.circle_inside, w.circle_shear, law.kn, law.ks, law.mu,
                          law.wall_mu, law.beta, s.dt, verlet.x_ref, energy, moved)
    else:
        _disc_pass_serial(False, d.x, d.v, d.spin, d.radius, d.inv_mass, d.inv_inertia, d.mass, d.external,
                          s.gravity, s.local_damping, verlet.start, verlet.neighbour, verlet.shear, root,
                          in_start, in_pair, slot, far_start, far_entry, ring_mask, none, none[:, 0], wall_start,
                          wall_item, wall_slot, w.point, w.normal, w.velocity, w.velocity_before, w.shear,
                          w.circle_centre, w.circle_radius, w.circle_inside, w.circle_shear, law.kn, law.ks, law.mu,
                          law.wall_mu, law.beta, s.dt, verlet.x_ref, energy, moved)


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


def cpu_per_call(f, calls):
    f()
    rounds = []
    for _ in range(3):
        t = time.process_time()
        for _ in range(calls):
            f()
        rounds.append((time.process_time() - t) / calls)
    return min(rounds), max(rounds)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--tile", type=int, default=10)
    parser.add_argument("--calls", type=int, default=30)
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
    threads_inbox = _inbox(True, verlet.start, verlet.neighbour)
    sweep_inbox = _inbox(False, verlet.start, verlet.neighbour)
    d = discs

    parts = {
        "pairs (parallel)": lambda: _pair_pass_serial(
            d.x, d.v, d.spin, d.radius, verlet.start, verlet.neighbour, verlet.shear, root, law.kn, law.ks, law.mu,
            setting.dt, threads_inbox[2], energy),
        "discs (parallel)": lambda: _disc_part(False, d, verlet, root, threads_inbox, candidates, walls, law, setting,
                                               energy, moved),
        "one-thread sweep": lambda: _disc_part(True, d, verlet, root, sweep_inbox, candidates, walls, law, setting,
                                               energy, moved),
        "walls, displacement (serial)": lambda: _outside_loops(wall_item, candidates[2], walls, setting.dt, moved),
        "rebuild (per rebuild)": lambda: _run_rebuild(True, d.x, d.radius, d.inv_mass, verlet, law.beta, walls),
        "its list search (parallel)": lambda: build_verlet_list_threads(d.x, d.radius, verlet.skin, verlet.start,
                                                                        verlet.neighbour, verlet.shear),
    }
    cost = {}
    for name, f in parts.items():
        calls = args.calls if "(per" not in name and "search" not in name else max(args.calls // 10, 2)
        cost[name] = cpu_per_call(f, calls)
        print(f"{name:30s} {cost[name][0] * 1e3:8.3f}-{cost[name][1] * 1e3:8.3f} ms CPU a call", flush=True)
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
    parallel = cost["pairs (parallel)"][0] + cost["discs (parallel)"][0] + rebuilds_per_step * search
    serial = cost["walls, displacement (serial)"][0] + rebuilds_per_step * (rebuild - search)
    sweep = cost["one-thread sweep"][0] + cost["walls, displacement (serial)"][0] + rebuilds_per_step * rebuild
    s = serial / (parallel + serial)
    print(f"threaded step: {parallel * 1e3:.3f} ms in parallel loops, {serial * 1e3:.3f} ms outside them "
          f"(serial fraction {s:.2%}); Amdahl on 2 threads {1 / (s + (1 - s) / 2):.2f}x against the threaded form "
          f"on one thread, {sweep / (parallel / 2 + serial):.2f}x against the one-thread sweep; load "
          f"{os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
