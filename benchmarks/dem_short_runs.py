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

from dem.bench import bonded_sample as _bench_sample
from dem.simulation import Simulation, set_threads


def bonded_sample(n: int, seed: int = 0) -> Simulation:
    """The bonded benchmark's sample (:func:`dem.bench.bonded_sample`), platens closing."""
    return _bench_sample(n, seed)[0]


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
