"""Speed-up of sweeps on dask.distributed: 1 against 2 (or more) worker processes.

Run:  python benchmarks/sweep_speed.py [--workers 1 2] [--repeats 2] [--skip-lab]
                                      [--tutorial05 [--full] [--paper-size-record FILE]]
                                      [--serial-heap (with --workers 1 ...)] [--skip-empty]
      python benchmarks/sweep_speed.py --timeline --paper-size-record FILE [--workers 2]
                                      [--against /work/main] [--repeats 2] [--fast]

A local cluster's workers keep glibc's freed heap (``fracrock.sweep.WORKER_MALLOC``),
a serial sweep runs with glibc's defaults: ``--serial-heap`` also runs the serial
configuration with the workers' settings, so that the speed-up is given against both
(paper 1's Table 3, allocation-heavy, faults 0-180 pages instead of 19,000-21,000 with
them, its CPU the same within the noise: 0.60-0.74 s against 0.62-0.74 s at load 4-5;
the lab tests allocate almost nothing and do not change).

* ``paper1-table3`` in full (5 block counts x 5 realizations, each realization one
  network solved in both directions: 25 runs, 50 solves), through
  ``fracnet.papers.table3_flows``;
* the same, scheduled as it runs (``SHARE_ONCE_SECONDS = 0``: batches, as a sweep too
  long to be given to the workers once), for the two engines side by side (``--skip-batched``
  leaves it out);
* a calibration-sized series of lab tests: uniaxial and Brazilian tests of the coal
  (600-disc fast specimens) over 4 bond-strength ratios and 2 seeds = 16 tests, as
  tutorial 05's strength series runs them (``dem.lab.lab_sweep``);
* with ``--tutorial05``, tutorial 05 run as a script with ``WORKERS=1`` and
  ``WORKERS=2``: its calibration alone (the regression series and the calibration
  rounds), from a record file that already holds the four paper-size tests (a
  3006-disc uniaxial and a 1089-disc Brazilian test, before and after calibration:
  single long runs that no sweep can share out), made by a first full run (add
  ``--full`` to time that full run too) or taken from ``--paper-size-record``; the
  printed tables must be identical;
* with ``--timeline`` (alone), tutorial 05's calibration on the last ``--workers``
  count under ``benchmarks/sweep_timeline.py``, optionally interleaved with another
  checkout's (``--against``): the wall-clock events of its process and workers
  (process start, imports, the cluster's start, warm-ups, each sweep and its runs per
  worker with their idle gaps, the tutorial's serial work between the sweeps, the
  cluster's close at exit), and the wall seconds by segment, min-max over repeats;
* the engine's own cost: sweeps of 200 and 800 runs of a function that returns at once
  give the cost per run, scheduled as they run (batches) and given to the workers once
  (the runs taken as the workers get free, sent back in groups).

Every configuration runs in a fresh process (no packing or result cached from another
one).  That process first starts its local cluster with an empty sweep that also loads
the case's numba kernels in every worker, timed apart (a session pays it once: later
sweeps reuse the cluster and its warm workers), then times the sweep.  The results of
every configuration, less the seconds that runs report about themselves, are compared
with the serial ones by a SHA-256 and must be identical.

What it prints, for the note (wall-clock seconds mean little on a loaded machine; CPU
seconds and the schedule do):

* ``wall``: the sweep's wall seconds;
* ``runs' CPU``: the runs' own CPU seconds (``time.thread_time`` of the thread that ran
  each), summed, and the longest; on N workers against 1, how much slower runs get
  side by side (``benchmarks/contention.py`` measures what the machine itself allows);
* ``all CPU``: CPU seconds of every process of the sweep (this one, with dask's
  scheduler and client, and the workers), so ``engine`` = all - runs: what the waiting
  cluster burns a second (measured apart) times the wall seconds, and the rest per task;
  and the engine's CPU split into this process's (scheduler, client, nannies) and the
  workers' beyond their runs (their event loops: messages, heartbeats);
* per worker: its runs' CPU and wall seconds, and where it was idle while the sweep
  ran: before its first run (the first task's way from the client), in gaps between
  runs (a round trip to the scheduler between two tasks, or waiting for a core), and
  after its last run until the sweep returned;
* bounds on a quiet machine of N cores, from the serial runs' CPU: the critical path
  (``max(longest run, total / N)``), the engine (``(runs + engine CPU) / N``), and a
  simulation of this engine's schedule (its order, batches and two tasks in flight per
  worker, or for a sweep short enough to be given to the workers once, one task per
  worker taking the next run as it gets free; each task taking its runs' serial CPU
  plus the engine's CPU per task measured here, plus the waiting cluster's burn): the
  speed-up it predicts.  The
  engine's figures are measured on this machine as it is: on a loaded one every
  message between processes costs more (each wakes a process that must wait for a
  core), so the estimate is then pessimistic.
"""

from __future__ import annotations

import argparse
import hashlib
import heapq
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

CASES = {
    "paper1-table3 (25 runs)": (
        "from fracnet.papers import TABLE3, table3_flows, realization_cost as cost, warm_kernels as warm\n"
        "def work(w):\n"
        "    values, result = table3_flows([v[0] for v in TABLE3.values()], 5, workers=w)\n"
        "    return {str(k): v.tolist() for k, v in sorted(values.items())}, result\n"),
    # The same sweep scheduled as it runs (batches), as before short sweeps were given once:
    # the two engines side by side in one benchmark run.
    "paper1-table3, batched": (
        "import fracrock.sweep\nfracrock.sweep.SHARE_ONCE_SECONDS = 0.0\n"
        "from fracnet.papers import TABLE3, table3_flows, realization_cost as cost, warm_kernels as warm\n"
        "def work(w):\n"
        "    values, result = table3_flows([v[0] for v in TABLE3.values()], 5, workers=w)\n"
        "    return {str(k): v.tolist() for k, v in sorted(values.items())}, result\n"),
    "coal lab series (16 tests)": (
        "from dem.lab import lab_sweep, warm_kernels as warm\nfrom dem.lab.run import lab_cost as cost\n"
        "from dem.materials import COAL\n"
        "jobs = [dict(test=t, material=COAL.scaled(cohesion=r * COAL.tensile_strength), fast=True, seed=s)"
        " for r in (0.25, 0.5, 1.0, 2.0) for t in ('uniaxial', 'brazilian') for s in range(2)]\n"
        "def work(w):\n"
        "    result = lab_sweep(jobs, workers=w)\n"
        "    return result.results, result\n"),
}

RUNNER = '''
import json, sys, time
sys.path.insert(0, {here!r})
from fracrock.sweep import sweep
from sweep_speed import nothing, digest, tree_cpu
{case}
workers = {workers}
t0 = time.perf_counter()
sweep(nothing, [], workers=workers, warm=warm)
if workers == 1 and warm is not None:
    warm()  # the serial path loads the kernels in this process
start = time.perf_counter() - t0
idle = 0.0
if workers > 1:  # what the waiting cluster burns a second (heartbeats, monitors)
    c0 = tree_cpu(); time.sleep(1.0); idle = tree_cpu() - c0
c0, t0, e0, p0 = tree_cpu(), time.perf_counter(), time.time(), time.process_time()
value, result = work(workers)
seconds, cpu, own = time.perf_counter() - t0, tree_cpu() - c0, time.process_time() - p0
runs = [[r.cpu_seconds, r.seconds, r.started - e0, r.worker, cost(r.params) if cost else 1.0] for r in result.runs]
print(json.dumps(dict(start=start, seconds=seconds, digest=digest(value), cpu=cpu, runs=runs, tasks=result.tasks,
                      idle=idle, own=own, predicted=result.predicted,
                      share_once=sys.modules["fracrock.sweep"].SHARE_ONCE_SECONDS)))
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


def digest(value) -> str:
    return hashlib.sha256(json.dumps(without_timings(value), sort_keys=True).encode()).hexdigest()


def tree_cpu() -> float:
    """CPU seconds (user + system) of this process and all its children so far."""
    import psutil

    me = psutil.Process()
    total = 0.0
    for p in [me] + me.children(recursive=True):
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total


def in_fresh_process(case: str, workers: int, heap_kept: bool = False) -> dict:
    """``case`` on ``workers`` in a fresh process; ``heap_kept``: that process with the
    allocator settings of a local cluster's workers (``fracrock.sweep.WORKER_MALLOC``),
    for a serial run on equal terms with them (a serial sweep runs with glibc's own)."""
    from fracrock.sweep import WORKER_MALLOC

    code = RUNNER.format(here=HERE, case=case, workers=workers)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1",
               PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    for name in WORKER_MALLOC:
        env.pop(name, None)
    if heap_kept:
        env.update(WORKER_MALLOC)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


# ------------------------------------------------------------------ a quiet machine's schedule
def simulate(seconds: list[float], costs: list[float], n_workers: int, per_task: float = 0.0,
             predicted: float | None = None, share_once: float | None = None) -> tuple[float, int]:
    """Wall seconds of a sweep on ``n_workers`` free cores, scheduled as
    ``fracrock.sweep`` schedules it, and the tasks it makes.

    A sweep ``predicted`` (its CPU seconds as the sweep predicted them) shorter than
    ``share_once`` (default ``SHARE_ONCE_SECONDS``) is given to the workers once: a task
    per worker, each taking the next run, the costliest first, as soon as it is free
    (a take costs microseconds: none counted), the sweep ending ``per_task`` after the
    last run.  Otherwise:

    ``seconds`` are the runs' CPU seconds alone (a serial run's), ``costs`` their
    ``cost`` (all 1 without one), in the order of the parameter sets.  As the engine
    does: the costliest first, two tasks per worker in flight, the first ones a run
    each, the next sized by ``_batch_size`` from the seconds per cost of the runs
    finished so far; a free worker takes the oldest waiting task, which lasts its runs'
    seconds plus ``per_task`` (the engine's CPU a task).
    """
    from fracrock.sweep import SHARE_ONCE_SECONDS, _batch_size, _longest_first

    share_once = SHARE_ONCE_SECONDS if share_once is None else share_once
    if predicted is not None and predicted < share_once:
        longest_first, _ = _longest_first(list(seconds), list(costs))
        ends = [0.0] * min(n_workers, len(longest_first))  # when each worker gets free
        for run in longest_first:
            heapq.heapreplace(ends, ends[0] + run)  # the first free worker takes the next run
        return max(ends) + per_task, len(ends)
    order, ordered_costs = _longest_first(list(zip(seconds, costs)), list(costs))
    waiting = [s for s, _ in order]
    waiting_costs = list(ordered_costs)
    rates: list[float] = []
    ready: list[list[tuple[float, float]]] = []  # tasks submitted, not started: [(seconds, cost)]
    free = list(range(n_workers))  # workers with nothing to do
    running: list[tuple[float, int, list]] = []  # (finish time, worker, its runs)
    now, tasks = 0.0, 0

    def submit(size):
        nonlocal tasks
        batch = list(zip(waiting[:size], waiting_costs[:size]))
        del waiting[:size], waiting_costs[:size]
        ready.append(batch)
        tasks += 1

    def start_tasks():
        while free and ready:
            batch = ready.pop(0)
            heapq.heappush(running, (now + sum(s for s, _ in batch) + per_task, free.pop(0), batch))

    for _ in range(min(len(waiting), 2 * n_workers)):
        submit(1)
    start_tasks()
    while running:
        now, worker, batch = heapq.heappop(running)
        free.append(worker)
        rates += [s / c for s, c in batch]
        if waiting:
            submit(_batch_size(rates, waiting_costs, n_workers))
        start_tasks()
    return now, tasks


def _idle(runs: list, seconds: float) -> str:
    """Where a worker's wall seconds went: ``runs`` are its (CPU, wall, start) triples,
    the start counted from the sweep's start, ``seconds`` the sweep's wall seconds."""
    runs = sorted(runs, key=lambda run: run[2])
    first = runs[0][2]
    gaps = [b[2] - (a[2] + a[1]) for a, b in zip(runs, runs[1:])]
    gaps = [g for g in gaps if g > 5e-4]  # runs of one task follow each other within microseconds
    tail = seconds - (runs[-1][2] + runs[-1][1])
    return (f"{len(runs)} runs, CPU {sum(c for c, _, _ in runs):.3f} s, wall {sum(w for _, w, _ in runs):.3f} s; "
            f"idle {1e3 * first:.0f} ms before its first run, {1e3 * sum(gaps):.0f} ms in {len(gaps)} gaps "
            f"between runs, {1e3 * tail:.0f} ms after its last")


def report(label: str, serial: dict, r: dict, workers: int) -> None:
    """The lines of the note for one configuration (``serial``: the 1-worker one)."""
    cpu = [run[0] for run in r["runs"]]
    runs_cpu = sum(cpu)
    line = (f"  runs' CPU {runs_cpu:.3f} s (longest {max(cpu):.3f} s), all processes' CPU {r['cpu']:.3f} s")
    if workers == 1:
        print(line, flush=True)
        return
    engine = r["cpu"] - runs_cpu
    # The engine's CPU: what the cluster burns a second while it waits (measured apart,
    # times this sweep's wall seconds) and the rest, per task.
    idle = r["idle"] * r["seconds"]
    per_task = max(engine - idle, 0.0) / max(r["tasks"], 1)
    serial_cpu = [run[0] for run in serial["runs"]]
    total = sum(serial_cpu)
    print(line + f", engine {engine:.3f} s ({1e3 * r['idle']:.0f} ms a second idle, the rest "
          f"{1e3 * per_task:.1f} ms a task, {r['tasks']} tasks); "
          f"runs side by side x{runs_cpu / total:.2f} the serial runs' CPU", flush=True)
    print(f"  engine CPU: this process (scheduler and client) {r['own']:.3f} s, the workers beyond their runs "
          f"{engine - r['own']:.3f} s", flush=True)
    # Fresh processes on a virtual machine can differ by up to ~1.8x in the CPU the same
    # runs take (measured: paper 1's 25 runs 1.2-2.35 s, quiet), which alone moves the
    # ratio of two processes' wall times.  Scaled to equal work (the serial process's
    # wall, as if its runs had cost what they cost in this one), the ratio is the
    # engine's and the schedule's, not the processes' luck.
    print(f"  wall speed-up this pair {serial['seconds'] / r['seconds']:.2f}x; at equal work "
          f"(the serial wall x {runs_cpu / total:.2f}, the runs' CPU here / serially) "
          f"{serial['seconds'] * runs_cpu / total / r['seconds']:.2f}x", flush=True)
    by_worker: dict = {}
    for c, wall, started, worker, _ in r["runs"]:
        by_worker.setdefault(worker, []).append((c, wall, started))
    print("  per worker: " + "; ".join(_idle(v, r["seconds"]) for v in by_worker.values()), flush=True)
    critical = max(max(serial_cpu), total / workers)
    costs = [run[4] for run in serial["runs"]]
    quiet, tasks = simulate(serial_cpu, costs, workers, per_task, r.get("predicted"), r.get("share_once"))
    # The waiting cluster's burn over the quiet sweep's own length, shared by the cores.
    quiet += r["idle"] * quiet / workers
    engine_bound = (total + per_task * tasks + r["idle"] * quiet) / workers
    print(f"  quiet {workers} cores, from the serial runs' CPU {total:.3f} s: critical path {critical:.3f} s "
          f"(<= {total / critical:.2f}x), with the engine's CPU {engine_bound:.3f} s (<= {total / engine_bound:.2f}x), "
          f"this engine's schedule {quiet:.3f} s in {tasks} tasks -> {total / quiet:.2f}x", flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=1, help="fresh processes per configuration")
    parser.add_argument("--skip-lab", action="store_true")
    parser.add_argument("--skip-batched", action="store_true", help="leave out paper 1 scheduled as it runs")
    parser.add_argument("--overhead-runs", type=int, default=200)
    parser.add_argument("--tutorial05", action="store_true", help="also time tutorial 05's calibration (minutes)")
    parser.add_argument("--full", action="store_true", help="with --tutorial05: also time its first, full run")
    parser.add_argument("--paper-size-record", help="with --tutorial05: a record file of tutorial 05 holding its "
                        "four paper-size tests (e.g. tutorials/figures/05_lab_runs.jsonl), instead of a first full run")
    parser.add_argument("--fast", action="store_true",
                        help="tutorial 05 in its fast mode (a quick check of this script)")
    parser.add_argument("--serial-heap", action="store_true",
                        help="also run the serial configuration with the workers' allocator settings "
                        "(fracrock.sweep.WORKER_MALLOC) and give the speed-up against it too")
    parser.add_argument("--skip-empty", action="store_true", help="leave out the engine's cost per run")
    parser.add_argument("--timeline", action="store_true",
                        help="only tutorial 05's calibration on the last --workers count, with a wall-clock timeline "
                        "of its process, cluster, warm-ups, runs and exit (needs --paper-size-record)")
    parser.add_argument("--against", help="with --timeline: another checkout (e.g. /work/main) run interleaved")
    parser.add_argument("--keep", help="with --timeline: a folder to keep each run's events and record file in")
    args = parser.parse_args()
    if args.timeline:
        if not args.paper_size_record:
            parser.error("--timeline needs --paper-size-record FILE (a record holding tutorial 05's paper-size tests)")
        print(f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f}")
        timeline(args.workers[-1], args.paper_size_record, args.against, args.repeats, args.fast, args.keep)
        return
    if args.serial_heap and args.workers[0] != 1:
        # The heap-kept configuration is the serial one (a process of its own with
        # WORKER_MALLOC); on a cluster those settings are the workers' already.
        parser.error(f"--serial-heap compares against the serial run, so --workers must start with 1, "
                     f"got --workers {' '.join(map(str, args.workers))}")
    print(f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f}")
    n = args.overhead_runs
    cases = dict(CASES)
    if args.skip_lab:
        cases.pop("coal lab series (16 tests)")
    if args.skip_batched:
        cases.pop("paper1-table3, batched")
    for k in (n, 4 * n) if not args.skip_empty else ():
        cases[f"{k} empty runs"] = (f"warm = cost = None\nwork = lambda w: (lambda r: (r.results, r))(sweep(nothing, "
                                    f"[dict(i=i) for i in range({k})], workers=w))\n")
    for k in (n, 4 * n) if not args.skip_empty else ():  # predicted short: a task per worker, each run an event
        cases[f"{k} empty runs, shared once"] = (
            f"warm = cost = None\nwork = lambda w: (lambda r: (r.results, r))(sweep(nothing, "
            f"[dict(i=i) for i in range({k})], workers=w, seconds_per_cost=1e-6))\n")
    times, starts = {}, {}
    for label, case in cases.items():
        reference = serial = None
        configurations = [(w, False) for w in args.workers]
        if args.serial_heap and "empty" not in label:
            configurations.insert(1, (args.workers[0], True))
        for repeat in range(args.repeats):
            for workers, heap_kept in configurations:
                r = in_fresh_process(case, workers, heap_kept)
                times.setdefault((label, workers, heap_kept), []).append(r["seconds"])
                starts.setdefault((label, workers), []).append(r["start"])
                reference = reference or r["digest"]
                if workers == args.workers[0] and not heap_kept:
                    serial = r
                speedup = ""
                if workers != args.workers[0]:
                    speedup = f"  speed-up {min(times[label, args.workers[0], False]) / r['seconds']:.2f}x"
                    if (label, args.workers[0], True) in times:
                        speedup += (f" ({min(times[label, args.workers[0], True]) / r['seconds']:.2f}x against "
                                    "the serial run with the workers' heap settings)")
                name = f"{workers}, heap kept" if heap_kept else f"{workers}"
                print(f"{label:28s} workers {name}: wall {r['seconds']:7.3f} s (cluster start {r['start']:.2f} s)"
                      + speedup + ("  same results" if r["digest"] == reference else "  RESULTS DIFFER")
                      + f"  load {os.getloadavg()[0]:.1f}", flush=True)
                if "empty" not in label:
                    report(label, serial, r, workers)
    for shared in ("", ", shared once"):
        for workers in args.workers:
            if args.skip_empty:
                break
            per_run = (min(times[f"{4 * n} empty runs{shared}", workers, False])
                       - min(times[f"{n} empty runs{shared}", workers, False])) / (3 * n)
            print(f"  engine cost{shared}, {workers} worker(s): {per_run * 1e3:.2f} ms per run")
    if args.tutorial05:
        lab = "coal lab series (16 tests)"
        start = {w: min(starts[lab, w]) for w in args.workers if (lab, w) in starts}
        tutorial05(args.workers, args.fast, args.full, args.paper_size_record, start)


# ------------------------------------------------------------------ tutorial 05
def _run_tutorial05(workers: int, figures: str, fast: bool, repo: str = REPO,
                    timeline: str | None = None) -> tuple[float, float, str]:
    """Wall and CPU seconds (this process's children: the tutorial and its workers) of
    tutorial 05 on ``workers``, and its printed output less the lines that carry
    timings or say how many tests ran now.  ``repo``: the checkout whose tutorial and
    packages run (this one by default); ``timeline``: a file for the events of
    ``benchmarks/sweep_timeline.py``, which then runs the tutorial (its end, as this
    process sees it, is logged there too)."""
    # One numba thread in the serial run too, as in every worker: a fair 1-against-2.
    env = dict(os.environ, WORKERS=str(workers), FIGURES_DIR=figures, MPLBACKEND="Agg", FAST=str(int(fast)),
               NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               PYTHONPATH=repo + os.pathsep + os.environ.get("PYTHONPATH", ""))
    command = [sys.executable, "05_bonded_disc_calibration.py"]
    if timeline is not None:
        from sweep_timeline import PATH_VARIABLE

        # The probe (from this checkout) runs the tutorial and is preloaded by its workers,
        # before the sweep's own preload.
        env.update({PATH_VARIABLE: timeline, "DASK_DISTRIBUTED__WORKER__PRELOAD": '["sweep_timeline"]',
                    "PYTHONPATH": repo + os.pathsep + HERE + os.pathsep + os.environ.get("PYTHONPATH", "")})
        command = [sys.executable, os.path.join(HERE, "sweep_timeline.py"), "05_bonded_disc_calibration.py"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(command, cwd=os.path.join(repo, "tutorials"),
                         env=env, check=True, capture_output=True, text=True).stdout
    seconds = time.perf_counter() - t0
    if timeline is not None:
        with open(timeline, "a") as f:
            f.write(json.dumps(dict(t=time.time(), what="exit seen by the benchmark", pid=0, cpu=0.0)) + "\n")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    lines = [line for line in out.splitlines() if "tests run now" not in line and not line.endswith(" s")]
    return seconds, cpu, "\n".join(lines)


def _record(figures: str) -> list[dict]:
    with open(os.path.join(figures, "05_lab_runs.jsonl")) as f:
        return [json.loads(line) for line in f]


def _sweeps(entries: list[dict]) -> list[list[dict]]:
    """The runs of a record file, by the sweep that ran them (in the order they ran)."""
    groups: dict = {}
    for e in entries:
        groups.setdefault(e.get("sweep"), []).append(e)
    return sorted(groups.values(), key=lambda g: min(e["started"] for e in g))


def tutorial05(worker_counts, fast: bool = False, full: bool = False, paper_size_record: str | None = None,
               cluster_start: dict | None = None) -> None:
    """Tutorial 05's calibration alone (its paper-size tests taken from the record of
    a first full run, or from ``paper_size_record``), on each worker count; optionally
    the full run timed too.  ``cluster_start``: seconds to start a local cluster of N
    workers with the lab's kernels, by N (added to the quiet-machine estimate)."""
    from dem.lab.run import lab_cost

    if paper_size_record is None or full:
        with tempfile.TemporaryDirectory() as figures:
            seconds, cpu, _ = _run_tutorial05(worker_counts[0], figures, fast)
            runs = _record(figures)
    else:
        with open(paper_size_record) as f:
            runs = [json.loads(line) for line in f]
    paper_size = [run for run in runs if "fast" not in run["params"]]  # the only tests without `fast`
    if len(paper_size) != 4:
        raise RuntimeError(f"expected tutorial 05's 4 paper-size tests in its record, found {len(paper_size)}")
    if full:
        print(f"{'tutorial 05 in full':28s} workers {worker_counts[0]}: wall {seconds:7.2f} s, CPU {cpu:.2f} s; "
              "its paper-size tests (CPU s): "
              + ", ".join(f"{r['params']['test']} {r['cpu_seconds']:.1f}" for r in paper_size), flush=True)
    serial = reference = None
    for workers in worker_counts:
        with tempfile.TemporaryDirectory() as figures:
            with open(os.path.join(figures, "05_lab_runs.jsonl"), "w") as f:
                f.writelines(json.dumps(run, sort_keys=True) + "\n" for run in paper_size)
            seconds, cpu, table = _run_tutorial05(workers, figures, fast)
            entries = _record(figures)[len(paper_size):]
        reference = reference or table
        same = "same output" if table == reference else "OUTPUT DIFFERS"
        runs_cpu = sum(e["cpu_seconds"] for e in entries)
        sweeps = _sweeps(entries)
        speedup = f"  speed-up {serial['seconds'] / seconds:.2f}x" if serial else ""
        print(f"{'tutorial 05, calibration':28s} workers {workers}: wall {seconds:7.2f} s{speedup}  {same}  "
              f"load {os.getloadavg()[0]:.1f}", flush=True)
        print(f"  {len(entries)} tests in {len(sweeps)} sweeps ({', '.join(str(len(g)) for g in sweeps)} tests), "
              f"runs' CPU {runs_cpu:.2f} s (longest {max(e['cpu_seconds'] for e in entries):.2f} s), "
              f"all processes' CPU {cpu:.2f} s", flush=True)
        if serial is None:
            serial = dict(seconds=seconds, cpu=cpu, runs_cpu=runs_cpu, sweeps=sweeps)
            continue
        by_worker: dict = {}
        for e in entries:
            by_worker.setdefault(e["worker"], []).append(e["cpu_seconds"])
        print("  per worker: " + "; ".join(f"{len(v)} tests, CPU {sum(v):.2f} s" for v in by_worker.values())
              + f"; runs side by side x{runs_cpu / serial['runs_cpu']:.2f} the serial runs' CPU", flush=True)
        # On a quiet machine: the tutorial's own work (imports, fits, figures: the serial
        # run's CPU less its tests'), the cluster's start, and each sweep's schedule on
        # `workers` free cores from the serial run's CPU per test.
        rest = serial["cpu"] - serial["runs_cpu"]
        start = (cluster_start or {}).get(workers)
        quiet = critical = rest + (start or 0.0)
        for group in serial["sweeps"]:
            cpus = [e["cpu_seconds"] for e in group]
            costs = [lab_cost(e["params"]) for e in group]
            quiet += simulate(cpus, costs, workers)[0]
            critical += max(max(cpus), sum(cpus) / workers)
        started = f"cluster start {start:.2f} s" if start is not None else "cluster start not counted"
        print(f"  quiet {workers} cores, from the serial run (tests' CPU {serial['runs_cpu']:.2f} s, the rest "
              f"{rest:.2f} s, {started}): critical paths {critical:.2f} s (<= {serial['cpu'] / critical:.2f}x), "
              f"this engine's schedules {quiet:.2f} s -> {serial['cpu'] / quiet:.2f}x", flush=True)


# ------------------------------------------------------------------ tutorial 05's timeline
def _read_events(path: str) -> list[dict]:
    with open(path) as f:
        return sorted((json.loads(line) for line in f), key=lambda e: e["t"])


def timeline_report(events: list[dict], entries: list[dict], n_cores: int = 2) -> dict:
    """Print where a run of the tutorial spent its wall-clock time (the events of
    ``benchmarks/sweep_timeline.py`` and the record's runs), and return its segments
    (wall seconds by name) for a summary over repeats."""
    began = next(e for e in events if e["what"] == "process began")
    t0, main_pid = began["t"], began["pid"]
    workers = [e["pid"] for e in events if e["what"] == "worker process began"]
    names = {main_pid: "main"} | {pid: f"worker {k + 1}" for k, pid in enumerate(workers)}
    at = lambda what, pid=main_pid: [e for e in events if e["what"] == what and e["pid"] == pid]  # noqa: E731
    print("  events (wall seconds since the tutorial's process began; CPU seconds of that process so far):")
    for e in events:
        label = names.get(e["pid"], "benchmark")
        extra = {k: v for k, v in e.items() if k not in ("t", "cpu", "pid", "what")}
        print(f"    {e['t'] - t0:8.2f}  {label:9s} {e['what']:30s} CPU {e['cpu']:7.2f}"
              + (f"  {extra}" if extra else ""))
    # Each worker's start, from the start's beginning (start_workers, or the first sweep's cluster).
    start = next((e["t"] for e in events if e["what"] in ("start_workers begin", "local client begin")), t0)
    for pid in workers:
        phases = {e["what"]: e for e in events if e["pid"] == pid}
        up, imported = phases["worker process began"], phases.get("worker imports done")
        warm0, warm1 = phases.get("warm begin"), phases.get("warm end")
        print(f"  {names[pid]}: process began {up['t'] - start:.2f} s after the start began, imports done "
              + (f"{imported['t'] - up['t']:.2f} s later ({imported['cpu']:.2f} CPU s)" if imported else "?")
              + (f", warm-up {warm0['t'] - start:.2f}-{warm1['t'] - start:.2f} s ({warm1['cpu'] - warm0['cpu']:.2f} "
                 f"CPU s; {warm0['cpu'] - imported['cpu']:.2f} CPU s between imports and warm-up)"
                 if warm0 and warm1 and imported else ""))
    # The sweeps that ran runs: a record entry names the start of its sweep (time.time()).
    begins, ends = at("sweep begin"), at("sweep end")
    groups: dict = {}
    for entry in entries:
        groups.setdefault(entry["sweep"], []).append(entry)
    segments: dict = {}
    last = t0
    serial_names = iter(("before the first sweep", "between the sweeps", "after the second sweep"))
    for k, (stamp, runs) in enumerate(sorted(groups.items())):
        begin = max((e for e in begins if e["t"] <= stamp + 1e-3), key=lambda e: e["t"])
        end = min((e for e in ends if e["t"] >= begin["t"]), key=lambda e: e["t"])
        segments[next(serial_names, f"serial {k}")] = begin["t"] - last
        first = min(r["started"] for r in runs)
        final = max(r["started"] + r["seconds"] for r in runs)
        cpus = [r["cpu_seconds"] for r in runs]
        critical = max(max(cpus), sum(cpus) / n_cores)
        client = [e for e in events if e["what"].startswith("local client") and begin["t"] <= e["t"] <= end["t"]]
        started_cluster = [e for e in client if e["what"] == "local client begin" and not e.get("running")]
        # The workers' warm-ups since the sweep before (begun by start_workers, they may
        # precede this sweep).
        warms = [(e["what"], e["t"]) for e in events
                 if e["what"] in ("warm begin", "warm end") and last < e["t"] <= end["t"]]
        if started_cluster:
            # What this sweep waited for: the cluster's start (or, begun by start_workers,
            # what was left of it) and the workers' warm-up, which start_workers runs
            # inside that start and a sweep after it.  Both checkouts alike: the wait from
            # the local client's begin until the cluster is up and warm, and of that the
            # time the workers' warm-up ran (their own events: first begin to last end).
            c0 = started_cluster[0]["t"]
            c1 = min(e["t"] for e in client if e["what"] == "local client end" and e["t"] >= c0)
            warm_begins = [t for what, t in warms if what == "warm begin"]
            warm_ends = [t for what, t in warms if what == "warm end"]
            ready = max([c1] + warm_ends)
            warm = max(max(warm_ends) - max(min(warm_begins), c0), 0.0) if warm_begins and warm_ends else 0.0
            segments[f"sweep {k + 1}: waiting for the cluster"] = ready - c0 - warm
            segments[f"sweep {k + 1}: warm-up"] = warm
            segments[f"sweep {k + 1}: before its first run, the rest"] = first - begin["t"] - (ready - c0)
        else:
            segments[f"sweep {k + 1}: before its first run"] = first - begin["t"]
        segments[f"sweep {k + 1}: runs"] = final - first
        segments[f"sweep {k + 1}: after its last run"] = end["t"] - final
        print(f"  sweep {k + 1}: {len(runs)} runs from {first - t0:.2f} to {final - t0:.2f} s ({final - first:.2f} s; "
              f"critical path of these runs' CPU on {n_cores} cores {critical:.2f} s, longest {max(cpus):.2f} s, "
              f"sum {sum(cpus):.2f} s); began {begin['t'] - t0:.2f}, ended {end['t'] - t0:.2f}")
        for pid in sorted({r["worker"] for r in runs}):
            mine = sorted((r for r in runs if r["worker"] == pid), key=lambda r: r["started"])
            gaps = [b["started"] - (a["started"] + a["seconds"]) for a, b in zip(mine, mine[1:])]
            busy = sum(r["seconds"] for r in mine)
            print(f"    {names.get(pid, pid)}: {len(mine)} runs, CPU {sum(r['cpu_seconds'] for r in mine):.2f} s, "
                  f"wall {busy:.2f} s; idle {mine[0]['started'] - first:.2f} s after the sweep's first run began, "
                  f"{sum(gaps):.3f} s in gaps (largest {max(gaps, default=0):.3f}), "
                  f"{final - (mine[-1]['started'] + mine[-1]['seconds']):.2f} s at the end")
        last = end["t"]
    script_end = at("script end")
    close_begin, close_end = at("cluster close begin"), at("cluster close end")
    exit_seen = [e["t"] for e in events if e["what"] == "exit seen by the benchmark"]
    segments[next(serial_names, "after the sweeps")] = (script_end[0]["t"] if script_end else last) - last
    if close_begin and close_end and script_end:
        segments["exit: before the cluster's close"] = close_begin[0]["t"] - script_end[0]["t"]
        segments["exit: the cluster's close"] = close_end[0]["t"] - close_begin[0]["t"]
        if exit_seen:
            segments["exit: after the close"] = exit_seen[0] - close_end[0]["t"]
    elif script_end and exit_seen:
        segments["exit"] = exit_seen[0] - script_end[0]["t"]
    total = (exit_seen[0] if exit_seen else events[-1]["t"]) - t0
    first_run = min(e["started"] for e in entries) - t0 if entries else float("nan")
    print("  wall by segment: " + ", ".join(f"{k} {v:.2f}" for k, v in segments.items())
          + f"; total {total:.2f} s (segments {sum(segments.values()):.2f}); the first run began at "
          f"{first_run:.2f} s", flush=True)
    segments["total"] = total
    segments["first run began"] = first_run
    return segments


def timeline(workers: int, paper_size_record: str, against: str | None, repeats: int, fast: bool,
             keep: str | None = None) -> None:
    """Tutorial 05's calibration on ``workers`` with the timeline probe, this checkout
    and ``against`` (another checkout, e.g. main) interleaved, ``repeats`` times; the
    events and record files are kept in ``keep`` if given."""
    with open(paper_size_record) as f:
        paper_size = [json.loads(line) for line in f]
    paper_size = [run for run in paper_size if "fast" not in run["params"]]
    if len(paper_size) != 4:
        raise RuntimeError(f"expected tutorial 05's 4 paper-size tests in {paper_size_record}, found {len(paper_size)}")
    repos = [("this checkout", REPO)] + ([("against " + against, against)] if against else [])
    summary: dict = {}
    reference = None
    for repeat in range(repeats):
        for label, repo in repos:
            with tempfile.TemporaryDirectory() as figures:
                with open(os.path.join(figures, "05_lab_runs.jsonl"), "w") as f:
                    f.writelines(json.dumps(run, sort_keys=True) + "\n" for run in paper_size)
                events_path = os.path.join(figures, "timeline.jsonl")
                load = os.getloadavg()[0]
                seconds, cpu, table = _run_tutorial05(workers, figures, fast, repo=repo, timeline=events_path)
                entries = _record(figures)[len(paper_size):]
                events = _read_events(events_path)
                if keep is not None:  # the events and runs, to look at again
                    name = f"{'this' if repo == REPO else 'against'}-{repeat + 1}"
                    os.makedirs(keep, exist_ok=True)
                    shutil.copy(events_path, os.path.join(keep, f"{name}-events.jsonl"))
                    shutil.copy(os.path.join(figures, "05_lab_runs.jsonl"), os.path.join(keep, f"{name}-runs.jsonl"))
            reference = reference or table
            runs_cpu = sum(e["cpu_seconds"] for e in entries)
            print(f"tutorial 05 calibration, {label}, workers {workers}, repeat {repeat + 1}: wall {seconds:.2f} s, "
                  f"all processes' CPU {cpu:.2f} s (runs {runs_cpu:.2f} s, the rest {cpu - runs_cpu:.2f} s), "
                  f"load {load:.1f} -> {os.getloadavg()[0]:.1f}, "
                  + ("same output" if table == reference else "OUTPUT DIFFERS"), flush=True)
            segments = timeline_report(events, entries)
            summary.setdefault(label, []).append(dict(segments, cpu=cpu, rest=cpu - runs_cpu))
    print("summary (min-max over repeats; wall s by segment, CPU s):")
    for label, rows in summary.items():
        keys = list(dict.fromkeys(k for row in rows for k in row))
        print(f"  {label}: " + ", ".join(
            f"{k} {min(r.get(k, 0) for r in rows):.2f}-{max(r.get(k, 0) for r in rows):.2f}" for k in keys))


if __name__ == "__main__":
    main()
