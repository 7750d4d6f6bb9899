"""dem's granular and bonded benchmarks on two source trees, interleaved in one run.

Run:  python benchmarks/dem_before_after.py BEFORE_TREE AFTER_TREE [--repeats 5] [--steps 1000]
      [--bonded-n 10000] [--threads 1] [--tile 1] [--kinds granular bonded]

Each tree is a checkout of this repository (e.g. ``git archive main | tar -x -C /tmp/main``).
Every measurement is ``python -m dem bench granular|bonded --json`` in a fresh process
with ``PYTHONPATH`` set to the tree, alternating before / after, so that both see the
same machine load; one untimed warm-up per tree and benchmark fills numba's cache
first.  Prints each run, then per benchmark the range of particle-steps per CPU-second
for both trees and the range and median of the ratio after / before of neighbouring
pairs, and the 1-minute load average.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys


def bench(tree, kind, steps, bonded_n, threads, tile=1):
    command = [sys.executable, "-m", "dem", "bench", kind, "--steps", str(steps), "--json"]
    if kind == "bonded":
        command += ["--n", str(bonded_n)]
    else:
        command += ["--threads", str(threads), "--tile", str(tile)]
    env = dict(os.environ, PYTHONPATH=tree, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS="1")
    out = subprocess.run(command, capture_output=True, text=True, env=env, cwd=tree, check=True)
    return json.loads(out.stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--bonded-n", type=int, default=10000)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--kinds", nargs="+", default=["granular", "bonded"])
    parser.add_argument("--tile", type=int, default=1, help="granular: copies of the 1e4-disc bed side by side")
    args = parser.parse_args()
    trees = {"before": os.path.abspath(args.before), "after": os.path.abspath(args.after)}
    for kind in args.kinds:
        for tree in trees.values():
            bench(tree, kind, 20, min(args.bonded_n, 500), args.threads)  # warm numba's cache
        speed = {"before": [], "after": []}
        ratios = []
        for repeat in range(args.repeats):
            order = ("before", "after") if repeat % 2 == 0 else ("after", "before")
            for name in order:
                r = bench(trees[name], kind, args.steps, args.bonded_n, args.threads, args.tile)
                speed[name].append(r["particle_steps_per_cpu_s"])
                digest = r.get("state_checksum", "")[:12]
                print(f"{kind:8s} {name:6s} {r['n']} discs {r['steps']} steps: {speed[name][-1]:.3e} "
                      f"particle-steps/CPU-s {digest} load {os.getloadavg()[0]:.2f}", flush=True)
            ratios.append(speed["after"][-1] / speed["before"][-1])
        print(f"{kind}: before {min(speed['before']):.3e}-{max(speed['before']):.3e}, after "
              f"{min(speed['after']):.3e}-{max(speed['after']):.3e} particle-steps/CPU-s; after/before "
              f"{min(ratios):.3f}-{max(ratios):.3f}, median {statistics.median(ratios):.3f}", flush=True)


if __name__ == "__main__":
    main()
