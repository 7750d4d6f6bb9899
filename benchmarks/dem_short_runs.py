"""Per-call cost of ``Simulation.run`` in short runs, as the disc-fluid coupling calls it.

Run:  python benchmarks/dem_short_runs.py [--n 2000] [--calls 400] [--steps 5] [--repeats 3]

A bonded sample of about ``n`` discs (the coal of :func:`dem.bench.bonded_benchmark`,
packed by :func:`dem.genesis.rectangular_sample`, every contact bonded, platens
closing) is advanced ``calls`` times by ``sim.run(steps)``: the fluid coupling runs
the discs 5 steps between two pressure solves, so what each call sets up (the wall
candidates, the pair buffers, the state's named tuples) counts as much as the steps.
Prints microseconds per call and per step (CPU and wall) for each repeat, with the
load.  To compare two source trees, run it with ``PYTHONPATH`` set to each in turn.
"""

import argparse
import os
import time

import numpy as np

from dem.bonds import ParallelBond
from dem.contact import LinearContact
from dem.genesis import rectangular_sample
from dem.simulation import Simulation, Walls, set_threads


def bonded_sample(n: int, seed: int = 0) -> Simulation:
    r_min, ratio, porosity = 0.5e-3, 1.66, 0.15
    mean_area = np.pi * r_min**2 * (1 + ratio + ratio**2) / 3
    width = np.sqrt(n * mean_area / (1 - porosity) / 2.0)
    contact = LinearContact(2.4e9, 2.4e9 / 2.5, friction=0.71, damping_ratio=0.0)
    sample = rectangular_sample(width, 2 * width, r_min, ratio, porosity, contact=contact, density=1635.0,
                                confining_stress=1e5, seed=seed, steps_per_stage=500)
    bond = ParallelBond(modulus=2.4e9, stiffness_ratio=2.5, tensile_strength=7e6, cohesion=7e6)
    sim = Simulation(sample.position, sample.radius, contact, density=1635.0, local_damping=0.7,
                     walls=Walls.box(sample.width, sample.height), bond=bond, overlap_tolerance=np.inf)
    sim.bond_contacts(gap=1e-3 * r_min)
    sim.wall_velocity[2] = [0.0, 0.025]
    sim.wall_velocity[3] = [0.0, -0.025]
    return sim


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=2000)
    parser.add_argument("--calls", type=int, default=400)
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    set_threads(args.threads)
    sim = bonded_sample(args.n)
    sim.run(args.steps)  # compile (or load numba's cache)
    for repeat in range(args.repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        for _ in range(args.calls):
            sim.run(args.steps)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        print(f"{len(sim.radius)} bonded discs, sim.run({args.steps}) x {args.calls}, {args.threads} thread(s): "
              f"{cpu / args.calls * 1e6:.0f} us CPU per call ({cpu / args.calls / args.steps * 1e6:.0f} per step), "
              f"{wall / args.calls * 1e6:.0f} us wall; load {os.getloadavg()[0]:.1f}", flush=True)


if __name__ == "__main__":
    main()
