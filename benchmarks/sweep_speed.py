"""Speed-up of sweeps on dask.distributed: 1 against 2 (or more) worker processes.

Run:  python benchmarks/sweep_speed.py [--workers 1 2] [--skip-lab] [--tutorial05]

* ``paper1-table3`` in full (5 block counts x 2 directions x 5 realizations = 50
  Voronoi solves), through ``fracnet.papers.table3_flows``;
* a calibration-sized series of lab tests: uniaxial and Brazilian tests of the coal
  (600-disc fast specimens) over 4 bond-strength ratios and 2 seeds = 16 tests, as
  tutorial 05's strength series runs them (``dem.lab.lab_sweep``);
* with ``--tutorial05``, tutorial 05 run as a script with ``WORKERS=1`` and
  ``WORKERS=2``: first in full, from an empty record file each; then its calibration
  alone (the regression series and the calibration rounds, 38 + 4 per round small
  tests), from a record file that already holds the four paper-size tests (a 3006-disc
  uniaxial and a 1089-disc Brazilian test, before and after calibration: single long
  runs that no sweep can share out, see below); the printed tables must be identical;
* the engine's own cost: sweeps of 200 and 800 runs of a function that returns at once
  give the cost per run.

Every configuration runs in a fresh process (no packing or result cached from another
one).  That process first starts its local cluster with an empty sweep that also
loads the case's numba kernels in every worker, timed apart (a session pays it once:
later sweeps reuse the cluster and its warm workers), then times the sweep.  The
results of every configuration, less the seconds that runs report about themselves,
are compared with the serial ones by a SHA-256 and must be identical.  Wall-clock
seconds on this machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

CASES = {
    "paper1-table3 (50 solves)": (
        "from fracnet.papers import TABLE3, table3_flows, warm_kernels as warm\n"
        "work = lambda w: {str(k): v.tolist() for k, v in table3_flows([v[0] for v in TABLE3.values()], 5,"
        " workers=w)[0].items()}\n"),
    "coal lab series (16 tests)": (
        "from dem.lab import lab_sweep, warm_kernels as warm\nfrom dem.materials import COAL\n"
        "jobs = [dict(test=t, material=COAL.scaled(cohesion=r * COAL.tensile_strength), fast=True, seed=s)"
        " for r in (0.25, 0.5, 1.0, 2.0) for t in ('uniaxial', 'brazilian') for s in range(2)]\n"
        "work = lambda w: lab_sweep(jobs, workers=w).results\n"),
}

RUNNER = '''
import hashlib, json, sys, time
from fracrock.sweep import sweep
sys.path.insert(0, {here!r})
from sweep_speed import nothing, without_timings
{case}
workers = {workers}
t0 = time.perf_counter()
sweep(nothing, [], workers=workers, warm=warm)
if workers == 1 and warm is not None:
    warm()  # the serial path loads the kernels in this process
start = time.perf_counter() - t0
t0 = time.perf_counter(); result = without_timings(work(workers)); seconds = time.perf_counter() - t0
digest = hashlib.sha256(json.dumps(result, sort_keys=True).encode()).hexdigest()
print(json.dumps(dict(start=start, seconds=seconds, digest=digest)))
'''


def nothing(i: int = 0) -> dict:
    """A run that does no work: what is left is the engine's overhead."""
    return dict(i=i)


def without_timings(value):
    """A result without the wall-clock seconds a run reports about itself: they differ
    from run to run, the physics must not."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def in_fresh_process(case: str, workers: int) -> dict:
    code = RUNNER.format(here=HERE, case=case, workers=workers)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1",
               PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--skip-lab", action="store_true")
    parser.add_argument("--overhead-runs", type=int, default=200)
    parser.add_argument("--tutorial05", action="store_true", help="also time tutorial 05 in full (minutes)")
    parser.add_argument("--fast", action="store_true",
                        help="tutorial 05 in its fast mode (a quick check of this script)")
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f}")
    n = args.overhead_runs
    cases = dict(CASES)
    if args.skip_lab:
        cases.pop("coal lab series (16 tests)")
    cases[f"{n} empty runs"] = f"warm = None\nwork = lambda w: sweep(nothing, [dict(i=i) for i in range({n})], workers=w).results\n"
    cases[f"{4 * n} empty runs"] = (f"warm = None\nwork = lambda w: sweep(nothing, [dict(i=i) for i in range({4 * n})],"
                                    " workers=w).results\n")
    times = {}
    for label, case in cases.items():
        reference = None
        for workers in args.workers:
            r = in_fresh_process(case, workers)
            times[label, workers] = r["seconds"]
            reference = reference or r["digest"]
            speedup = times[label, args.workers[0]] / r["seconds"]
            print(f"{label:28s} workers {workers}: {r['seconds']:7.2f} s (cluster start {r['start']:.2f} s)"
                  + (f"  speed-up {speedup:.2f}x" if workers != args.workers[0] else "")
                  + ("  same results" if r["digest"] == reference else "  RESULTS DIFFER"), flush=True)
    for workers in args.workers:
        per_run = (times[f"{4 * n} empty runs", workers] - times[f"{n} empty runs", workers]) / (3 * n)
        print(f"  engine cost, {workers} worker(s): {per_run * 1e3:.2f} ms per run")
    if args.tutorial05:
        tutorial05(args.workers, args.fast)


def _run_tutorial05(workers: int, figures: str, fast: bool) -> tuple[float, str]:
    """Wall seconds of tutorial 05 on ``workers`` and its printed output from the
    comparison table on (the lines that say how many tests ran differ)."""
    # One numba thread in the serial run too, as in every worker: a fair 1-against-2.
    env = dict(os.environ, WORKERS=str(workers), FIGURES_DIR=figures, MPLBACKEND="Agg", FAST=str(int(fast)),
               NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "05_bonded_disc_calibration.py"], cwd=os.path.join(REPO, "tutorials"),
                         env=env, check=True, capture_output=True, text=True).stdout
    # Leave out the lines that carry timings or say how many tests were run now.
    lines = [line for line in out.splitlines() if "tests run now" not in line and not line.endswith(" s")]
    return time.perf_counter() - t0, "\n".join(lines)


def tutorial05(worker_counts, fast: bool = False) -> None:
    """Tutorial 05 in full, then its calibration alone (the paper-size tests taken from
    the record file of the first full run)."""
    paper_size = []
    full = {}
    for workers in worker_counts:
        with tempfile.TemporaryDirectory() as figures:
            seconds, table = _run_tutorial05(workers, figures, fast)
            full[workers] = seconds
            record = os.path.join(figures, "05_lab_runs.jsonl")
            with open(record) as f:
                runs = [json.loads(line) for line in f]
            if not paper_size:
                reference = table
                # The paper-size tests are the tutorial's only jobs that do not set `fast`.
                paper_size = [run for run in runs if "fast" not in run["params"]]
                if len(paper_size) != 4:
                    raise RuntimeError(f"expected tutorial 05's 4 paper-size tests in its record, found {len(paper_size)}")
                cost = [(run["params"]["test"], run["seconds"]) for run in paper_size]
        same = "same output" if table == reference else "OUTPUT DIFFERS"
        speedup = f"  speed-up {full[worker_counts[0]] / seconds:.2f}x" if workers != worker_counts[0] else ""
        print(f"{'tutorial 05 in full':28s} workers {workers}: {seconds:7.2f} s{speedup}  {same}", flush=True)
    print("  its paper-size tests (seconds, serial run): " + ", ".join(f"{k} {v:.1f}" for k, v in cost))
    alone = {}
    for workers in worker_counts:
        with tempfile.TemporaryDirectory() as figures:
            with open(os.path.join(figures, "05_lab_runs.jsonl"), "w") as f:
                f.writelines(json.dumps(run, sort_keys=True) + "\n" for run in paper_size)
            seconds, table = _run_tutorial05(workers, figures, fast)
        alone[workers] = seconds
        same = "same output" if table == reference else "OUTPUT DIFFERS"
        speedup = f"  speed-up {alone[worker_counts[0]] / seconds:.2f}x" if workers != worker_counts[0] else ""
        print(f"{'tutorial 05, calibration':28s} workers {workers}: {seconds:7.2f} s{speedup}  {same}", flush=True)

if __name__ == "__main__":
    main()
