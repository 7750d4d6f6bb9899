"""Speed of the disc DEM on the standard granular benchmark, against LIGGGHTS on the same bed.

Run:  python benchmarks/dem_speed.py [--steps 2000] [--sizes 1 10] [--repeats 4] [--threads 1 2]
                                     [--capacity] [--no-liggghts]

Tiles the settled 1e4-disc bed bundled in ``dem/data`` 1, 10 or 100 times (1e4, 1e5,
1e6 discs) and runs ``python -m dem bench granular`` in a fresh process for each size
and thread count, reporting particle-steps per CPU-second (per wall-second with
threads), contacts per disc, rebuilds, peak memory and the final state's checksum
(equal for every thread count).  When ``liggghts`` is on PATH, LIGGGHTS 3.8 runs the
same bed with the same physics (``benchmarks/liggghts``), interleaved with dem's
one-thread runs, and the ratio dem / LIGGGHTS of particle-steps per CPU-second is
printed for each pair and as a median: the target is measured side by side, which
is robust to the machine's load.

With more than one thread count, each repeat prints the speed-up per wall-second of
every thread count against that repeat's one-thread run, and a median at the end.
``--capacity`` measures, in the same repeat, what the machine itself gives: T
independent one-thread copies run at once (T the largest thread count), and their
summed wall rate over the one-thread run's is the machine's capacity for T-way work
at that moment (T on T free cores; less where the cores are shared, as on a virtual
machine whose host is busy).  No threaded code can beat it, so the speed-up is printed
beside it and as a fraction of it.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def start_dem(copies, steps, threads, packing=None):
    """Start one benchmark process (``run_dem`` waits for it)."""
    packing = "STANDARD_PACKING" if packing is None else repr(packing)
    code = ("import json, resource; from dem.bench import STANDARD_PACKING, granular_benchmark; "
            f"r = granular_benchmark({packing}, {steps}, {copies}, threads={threads}); "
            "r['peak_memory_mb'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024; print(json.dumps(r))")
    env = dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS=str(max(threads, 1)))
    env["PYTHONPATH"] = REPO + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)


def finish_dem(process):
    out, err = process.communicate()
    if process.returncode != 0:
        raise RuntimeError(f"dem benchmark process failed:\n{err}")
    return json.loads(out.strip().splitlines()[-1])


def run_dem(copies, steps, threads, packing=None):
    return finish_dem(start_dem(copies, steps, threads, packing))


def capacity(copies, steps, ways, packing=None):
    """Summed particle-steps per wall-second of ``ways`` one-thread copies run at once."""
    processes = [start_dem(copies, steps, 1, packing) for _ in range(ways)]
    return sum(finish_dem(p)["particle_steps_per_s"] for p in processes)


def run_liggghts(n, steps):
    out = subprocess.run(["bash", os.path.join(HERE, "liggghts", "run_liggghts.sh"), str(n), str(steps)],
                         capture_output=True, text=True, check=True)
    values = dict(line.split("=", 1) for line in out.stdout.strip().splitlines()[-2:])
    return float(values["particle_steps_per_cpu_s"])


def load():
    return os.getloadavg()[0]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 10, 100])
    parser.add_argument("--repeats", type=int, default=2, help="interleaved dem/LIGGGHTS pairs per size")
    parser.add_argument("--threads", type=int, nargs="+", default=[1], help="thread counts for dem")
    parser.add_argument("--packing", default=None, help="default: dem.bench.STANDARD_PACKING")
    parser.add_argument("--capacity", action="store_true",
                        help="also run T one-thread copies at once: the machine's own T-way capacity")
    parser.add_argument("--no-liggghts", action="store_true", help="skip the peer even where it is installed")
    args = parser.parse_args()
    if 1 not in args.threads and (len(args.threads) > 1 or args.capacity):
        parser.error("speed-ups and --capacity are measured against one thread: include 1 in --threads")
    peer = shutil.which("liggghts") is not None and args.packing is None and not args.no_liggghts
    if not peer:
        print("LIGGGHTS skipped (not on PATH, another packing, or --no-liggghts): no side-by-side ratio", flush=True)
    ways = max(args.threads)
    for copies in args.sizes:
        steps = max(args.steps // copies, 20) if copies > 10 else args.steps
        n = 10000 * copies
        ratios, speedups, capacities = [], {t: [] for t in args.threads if t > 1}, []
        for repeat in range(args.repeats):
            wall = {}
            for threads in args.threads:
                r = run_dem(copies, steps, threads, args.packing)
                print(f"dem      {r['n']:8d} discs, {r['steps']:5d} steps, {threads} thread(s): "
                      f"{r['particle_steps_per_cpu_s']:.3e} particle-steps/CPU-s ({r['particle_steps_per_s']:.3e} "
                      f"per wall-s), {r['contacts_per_particle']:.2f} contacts/disc, {r['neighbour_rebuilds']} "
                      f"rebuilds, peak {r['peak_memory_mb']:.0f} MB, checksum {r['state_checksum'][:12]}, "
                      f"load {load():.1f}", flush=True)
                wall[threads] = r["particle_steps_per_s"]
                if threads == 1:
                    ours = r["particle_steps_per_cpu_s"]
            for threads in speedups:
                speedups[threads].append(wall[threads] / wall[1])
                print(f"         1 -> {threads} threads: {speedups[threads][-1]:.2f}x per wall-second", flush=True)
            if args.capacity and ways > 1:
                capacities.append(capacity(copies, steps, ways, args.packing) / wall[1])
                print(f"         {ways} one-thread copies at once: {capacities[-1]:.2f}x one alone (the machine's "
                      f"{ways}-way capacity now), load {load():.1f}", flush=True)
            if peer and 1 in args.threads:
                theirs = run_liggghts(n, steps)
                ratios.append(ours / theirs)
                print(f"liggghts {n:8d} discs, {steps:5d} steps: {theirs:.3e} particle-steps/CPU-s, "
                      f"dem / LIGGGHTS = {ratios[-1]:.2f}, load {load():.1f}", flush=True)
        if ratios:
            print(f"== {n} discs: dem / LIGGGHTS per CPU-second {min(ratios):.2f}-{max(ratios):.2f}, "
                  f"median {statistics.median(ratios):.2f} over {len(ratios)} pairs", flush=True)
        for threads, values in speedups.items():
            print(f"== {n} discs: 1 -> {threads} threads {min(values):.2f}-{max(values):.2f}x, "
                  f"median {statistics.median(values):.2f} over {len(values)} pairs", flush=True)
        if capacities:
            print(f"== {n} discs: {ways} one-thread copies at once {min(capacities):.2f}-{max(capacities):.2f}x "
                  f"one alone, median {statistics.median(capacities):.2f}", flush=True)


if __name__ == "__main__":
    main()
