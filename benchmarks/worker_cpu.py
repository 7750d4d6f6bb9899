"""Where a run's CPU goes inside a dask worker: the same runs in a bare process and on
local clusters of 1 and 2 workers, with dask's and the process's settings varied one at
a time.

Run:  python benchmarks/worker_cpu.py [--cases voronoi lab] [--repeats 2]
                                      [--variants as-is dask-defaults gc-freeze ...]

A sweep's runs took 6-23 % more CPU on two workers than serially while two bare
processes side by side lose nothing (``benchmarks/contention.py``): the loss is inside
the worker processes.  This script takes one run and repeats it (after a first run that
loads its kernels and packings, not counted):

* ``voronoi``: paper 1's largest realization (10,212 blocks, generated and solved in x
  and y: ``fracnet.papers.voronoi_flows``), about 0.1 s;
* ``voronoi-1188``: one of its short realizations (1188 blocks), about 11 ms;
* ``lab``: a uniaxial test of the coal on the 600-disc fast specimen
  (``dem.lab.run.lab_run``), about 1 s.

Modes, each in a fresh process: ``bare`` (the runs in a plain process, no dask
imported), ``bare x2`` (two plain processes side by side), ``1 worker`` and
``2 workers`` (a local cluster made as ``fracrock.sweep`` makes it, one task per worker
repeating the run).  For every run it records, in the thread that ran it:

* CPU seconds (``time.thread_time``) and wall seconds;
* minor page faults and voluntary / involuntary context switches
  (``getrusage(RUSAGE_THREAD)``) and migrations between cores
  (``/proc/thread-self/sched``);
* the seconds this thread spent in the garbage collector (``gc.callbacks``) and the
  collections of each generation;
* the CPU seconds every *other* thread of the process took meanwhile
  (``/proc/self/task/*/stat``, 10 ms ticks), by thread name: dask's event loop, the
  profiler, the memory monitor, OpenBLAS or numba pools if any.

Variants (``--variants``), on the clusters only unless said:

* ``glibc-defaults``: glibc's own allocator settings, as a serial sweep runs (the bare
  process too; the first line printed, the reference of the ratios) and as the workers
  ran before ``WORKER_MALLOC``;
* ``as-is``: ``fracrock.sweep``'s settings (``LOCAL_CLUSTER_CONFIG``,
  ``WORKER_ENVIRONMENT``, ``WORKER_MALLOC``; the bare process with ``WORKER_MALLOC``,
  as are the bare processes of the variants below);
* ``dask-defaults``: none of them (dask's own configuration, profiler included, and
  its ``MALLOC_TRIM_THRESHOLD_=65536``);
* ``profiler-on``: as-is with the statistical profiler back on;
* ``gc-freeze``: ``gc.freeze()`` in each worker after its warm-up (the bare process
  too): the objects of distributed, numpy and scipy leave the collector's generations.
  A local cluster's workers now do this themselves (``fracrock.sweep`` freezes at
  worker start and after each warm-up), so in workers this variant is the as-is case;
  it still changes the bare process;
* ``gc-off``: the collector disabled during the runs (a diagnostic: what it costs at
  all);
* ``switch-50ms``: ``sys.setswitchinterval(0.05)`` (the GIL handed to a waiting thread
  after 50 ms instead of 5 ms);
* ``arena-1``: ``MALLOC_ARENA_MAX=1`` (the run's thread allocates from glibc's main
  arena, as in a bare process, rather than an arena of its own);
* ``pinned``: each worker held to its own core (``os.sched_setaffinity``);
* ``quiet``: as-is with the heartbeats, monitors and tick all slowed to 10 s (what the
  event loop's housekeeping costs the run).

What it found here (load 4-6, other jobs on the machine; the noise between fresh
processes is 5-10 %): the collector costs 0.00-0.06 ms a run, the workers' other threads
(event loop, heartbeats) 0.5-3 ms a 90 ms Voronoi run and 8-26 ms a 1 s lab test, the
profiler 15-20 ms more; there are no BLAS or numba pool threads; gc.freeze, the switch
interval, pinning and slower heartbeats change nothing beyond the noise per run (a
later look at whole sweeps found a full collection of 0.1 s in one worker in two of
three Table 3 sweeps, outside the runs this script times: workers now freeze).  The one
systematic difference was page faults: the Voronoi run took 3500 or 5085 a run in a
bare process (by where address-space randomisation put its big arrays against 2 MiB
huge pages), 5085 in workers with glibc's defaults, 12,000-18,000 with dask's
MALLOC_TRIM_THRESHOLD_=65536, and 2-3 with ``fracrock.sweep.WORKER_MALLOC``.  The lab
test faults 0-3 pages a run whatever the settings.  Paper 1's short runs (1188 blocks,
11 ms) in a worker: 10.9-12.3 ms against 11.5-11.8 ms bare and 12.1-12.2 ms for two bare
processes side by side (load 2-3).

Printed per case, mode and variant: the median run's CPU (ms) and its range, its ratio
to the bare process's median in the same benchmark run, and per run the collector's
ms, page faults, switches, migrations and the other threads' CPU ms.  The load is
printed beside each line: on a loaded machine compare CPU, not wall, and compare only
lines of one benchmark run.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import resource
import statistics
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

CASES = ("voronoi", "voronoi-1188", "lab")
VARIANTS = ("as-is", "glibc-defaults", "dask-defaults", "profiler-on", "gc-freeze", "gc-off", "switch-50ms",
            "arena-1", "pinned", "quiet")
#: Variants that also apply to a bare process (the others are dask settings).
BARE_VARIANTS = ("as-is", "glibc-defaults", "gc-freeze", "gc-off", "switch-50ms", "arena-1")


# ------------------------------------------------------------------ in the process that runs
def _make_run(case: str):
    """The run of ``case`` as a function of no arguments."""
    if case == "voronoi":
        from fracnet.papers import voronoi_flows, warm_kernels

        warm_kernels()
        return lambda: voronoi_flows(0.1, 0.1, 10212, seed=3)
    if case == "voronoi-1188":  # one of paper 1's short runs (about 11 ms)
        from fracnet.papers import voronoi_flows, warm_kernels

        warm_kernels()
        return lambda: voronoi_flows(0.1, 0.1, 1188, seed=3)
    if case == "lab":
        from dem.lab.run import lab_run, material_fields, warm_kernels
        from dem.materials import COAL

        warm_kernels()
        material = material_fields(COAL)
        return lambda: lab_run("uniaxial", material, fast=True, seed=0)
    raise ValueError(f"case must be one of {CASES}, got {case!r}")


class _GCTimer:
    """Seconds this thread spends in the garbage collector, and collections by generation."""

    def __init__(self):
        self.thread = threading.get_ident()
        self.seconds, self.counts, self._t0 = 0.0, [0, 0, 0], None
        gc.callbacks.append(self)

    def __call__(self, phase, info):
        if threading.get_ident() != self.thread:
            return
        if phase == "start":
            self._t0 = time.thread_time()
        elif self._t0 is not None:
            self.seconds += time.thread_time() - self._t0
            self.counts[info["generation"]] += 1
            self._t0 = None

    def close(self):
        gc.callbacks.remove(self)


def _thread_counters() -> dict:
    """This thread's CPU, wall, page faults, switches and migrations so far."""
    ru = resource.getrusage(resource.RUSAGE_THREAD)
    migrations = 0
    try:
        with open("/proc/thread-self/sched") as f:
            for line in f:
                if line.startswith("se.nr_migrations"):
                    migrations = int(line.split(":")[1])
    except OSError:
        pass
    return dict(cpu=time.thread_time(), wall=time.perf_counter(), minflt=ru.ru_minflt, nvcsw=ru.ru_nvcsw,
                nivcsw=ru.ru_nivcsw, migrations=migrations)


def _threads_cpu() -> dict:
    """CPU seconds of every thread of this process so far, by native thread id."""
    ticks = os.sysconf("SC_CLK_TCK")
    out = {}
    for tid in os.listdir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{tid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        out[int(tid)] = (int(fields[11]) + int(fields[12])) / ticks
    return out


def _thread_names() -> dict:
    names = {t.native_id: t.name for t in threading.enumerate()}
    for tid in os.listdir("/proc/self/task"):
        tid = int(tid)
        if tid not in names:
            try:
                with open(f"/proc/self/task/{tid}/comm") as f:
                    names[tid] = "native:" + f.read().strip()
            except OSError:
                names[tid] = "native:?"
    return names


def apply_variant(variant: str, core: int | None = None) -> None:
    """What a variant changes inside the process that runs (after its warm-up)."""
    if variant == "switch-50ms":
        sys.setswitchinterval(0.05)
    if variant == "pinned" and core is not None:
        os.sched_setaffinity(0, {core})


def repeat_run(case: str, repeats: int, variant: str = "as-is", core: int | None = None,
               start_at: float | None = None) -> dict:
    """Run ``case`` once to warm it up, then ``repeats`` times, measuring each run."""
    run = _make_run(case)
    run()
    apply_variant(variant, core)
    if variant == "gc-freeze":
        gc.collect()
        gc.freeze()
    if start_at is not None:  # side by side: start together
        time.sleep(max(0.0, start_at - time.time()))
    timer = _GCTimer()
    me = threading.get_native_id()
    before_threads = _threads_cpu()
    runs = []
    try:
        for _ in range(repeats):
            if variant == "gc-off":
                gc.disable()
            gc0, counts0, threads0, c0 = timer.seconds, list(timer.counts), _threads_cpu(), _thread_counters()
            run()
            c1, threads1 = _thread_counters(), _threads_cpu()
            if variant == "gc-off":
                gc.enable()
            others = sum(v - threads0.get(k, 0.0) for k, v in threads1.items() if k != me)
            runs.append(dict({k: c1[k] - c0[k] for k in c0}, gc=timer.seconds - gc0,
                             collections=[a - b for a, b in zip(timer.counts, counts0)], others=others))
    finally:
        timer.close()
    after_threads, names = _threads_cpu(), _thread_names()
    threads = {}
    for tid, cpu in after_threads.items():
        if tid == me:
            continue
        name = names.get(tid, "?")
        threads[name] = threads.get(name, 0.0) + cpu - before_threads.get(tid, 0.0)
    environment = {k: os.environ.get(k) for k in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                                   "MKL_NUM_THREADS", "MALLOC_TRIM_THRESHOLD_", "MALLOC_ARENA_MAX")}
    return dict(runs=runs, threads=threads, pid=os.getpid(), objects=len(gc.get_objects()),
                frozen=gc.get_freeze_count(), thresholds=gc.get_threshold(), switch=sys.getswitchinterval(),
                environment=environment, n_threads=len(after_threads))


def _cluster_settings(variant: str):
    """The dask configuration and worker environment of a variant."""
    import fracrock.sweep as sweep

    config, env, malloc = dict(sweep.LOCAL_CLUSTER_CONFIG), dict(sweep.WORKER_ENVIRONMENT), dict(sweep.WORKER_MALLOC)
    if variant == "glibc-defaults":
        malloc = {"MALLOC_TRIM_THRESHOLD_": None}  # dask's default removed: glibc's own
    if variant == "dask-defaults":
        config, malloc = {}, {}  # dask's MALLOC_TRIM_THRESHOLD_=65536 left in place
    if variant == "profiler-on":
        config["distributed.worker.profile.enabled"] = True
    if variant == "arena-1":
        malloc["MALLOC_ARENA_MAX"] = "1"
    if variant == "quiet":
        config.update({"distributed.admin.tick.interval": "10s", "distributed.worker.memory.monitor-interval": "10s",
                       "distributed.admin.system-monitor.interval": "10s",
                       "distributed.scheduler.worker-ttl": "600s", "distributed.worker.heartbeat": "10s",
                       "distributed.client.heartbeat": "10s", "distributed.client.scheduler-info-interval": "10s"})
    return config, env, malloc


def on_cluster(case: str, repeats: int, n_workers: int, variant: str) -> dict:
    """The runs on a local cluster of ``n_workers``, one task per worker repeating the run."""
    import fracrock.sweep as sweep

    config, env, malloc = _cluster_settings(variant)
    sweep.LOCAL_CLUSTER_CONFIG, sweep.WORKER_ENVIRONMENT, sweep.WORKER_MALLOC = config, env, malloc
    entry = sweep._local_client(n_workers)
    client = entry["client"]
    workers = sorted(client.scheduler_info()["workers"])
    start_at = time.time() + (20.0 if case == "lab" else 8.0)  # after every worker's warm-up
    futures = [client.submit(repeat_run, case, repeats, variant, core if variant == "pinned" else None, start_at,
                             workers=[address], pure=False, allow_other_workers=False)
               for core, address in enumerate(workers)]
    time.sleep(max(0.0, start_at - time.time()))
    p0 = time.process_time()  # this process (scheduler, client, nannies) while the runs run
    results = client.gather(futures)
    own = time.process_time() - p0
    sweep.close_local_clusters()
    return dict(workers=results, own=own)


def child(mode: str, case: str, repeats: int, variant: str, start_at: float | None = None) -> None:
    """In a fresh process: print the measurement as one line of JSON."""
    if mode == "bare":
        out = dict(workers=[repeat_run(case, repeats, variant, None, start_at)], own=0.0)
    else:
        out = on_cluster(case, repeats, int(mode), variant)
    print(json.dumps(out))


# ------------------------------------------------------------------ the benchmark
def _fresh(mode: str, case: str, repeats: int, variant: str, start_at=None, wait=True):
    code = (f"import sys; sys.path.insert(0, {HERE!r}); import worker_cpu; "
            f"worker_cpu.child({mode!r}, {case!r}, {repeats}, {variant!r}, {start_at!r})")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1",
               PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    if mode == "bare":
        # A bare process with the workers' allocator settings, or in `glibc-defaults`
        # with glibc's own (as a serial sweep runs).
        from fracrock.sweep import WORKER_MALLOC

        for name in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_ARENA_MAX"):
            env.pop(name, None)
        if variant != "glibc-defaults":
            env.update(WORKER_MALLOC)
        if variant == "arena-1":
            env["MALLOC_ARENA_MAX"] = "1"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    return _result(proc) if wait else proc


def _result(proc) -> dict:
    out, err = proc.communicate()
    if proc.returncode:
        raise RuntimeError(f"a measuring process failed:\n{err[-3000:]}")
    return json.loads(out.strip().splitlines()[-1])


def _bare_pair(case: str, repeats: int, variant: str) -> dict:
    start_at = time.time() + (25.0 if case == "lab" else 10.0)
    procs = [_fresh("bare", case, repeats, variant, start_at, wait=False) for _ in range(2)]
    results = [_result(p) for p in procs]
    return dict(workers=[r["workers"][0] for r in results], own=0.0)


def _summary(label: str, result: dict, reference: float | None) -> float:
    runs = [run for worker in result["workers"] for run in worker["runs"]]
    cpu = [1e3 * run["cpu"] for run in runs]
    median = statistics.median(cpu)
    n = len(runs)

    def per_run(key):
        return sum(run[key] for run in runs) / n

    ratio = f"x{median / reference:.3f}" if reference else "x1    "
    threads: dict = {}
    for worker in result["workers"]:
        for name, seconds in worker["threads"].items():
            threads[name] = threads.get(name, 0.0) + seconds
    busy = ", ".join(f"{name} {1e3 * s / n:.1f}" for name, s in sorted(threads.items(), key=lambda kv: -kv[1])
                     if s > 0)
    wall = statistics.median(1e3 * run["wall"] for run in runs)
    collections = [sum(run["collections"][g] for run in runs) / n for g in range(3)]
    w0 = result["workers"][0]
    print(f"  {label:22s} CPU {median:7.1f} ms ({min(cpu):.1f}-{max(cpu):.1f}) {ratio}  wall {wall:7.1f}  "
          f"gc {1e3 * per_run('gc'):5.2f} ms ({collections[0]:.0f}/{collections[1]:.1f}/{collections[2]:.2f})  "
          f"faults {per_run('minflt'):7.0f}  switches {per_run('nvcsw'):5.1f}+{per_run('nivcsw'):4.1f}  "
          f"migrations {per_run('migrations'):4.1f}  others {1e3 * per_run('others'):5.1f} ms  "
          f"load {os.getloadavg()[0]:.1f}", flush=True)
    print(f"  {'':22s} objects {w0['objects']} (frozen {w0['frozen']}), {w0['n_threads']} threads; "
          f"other threads' CPU per run (ms): {busy or 'none'}; main process {1e3 * result['own'] / n:.1f} ms a run",
          flush=True)
    return median


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    parser.add_argument("--variants", nargs="+", default=["glibc-defaults", "as-is", "dask-defaults"],
                        choices=VARIANTS)
    parser.add_argument("--modes", nargs="+", default=["bare", "bare x2", "1", "2"],
                        choices=["bare", "bare x2", "1", "2"])
    parser.add_argument("--repeats", type=int, default=1, help="the whole measurement, interleaved")
    parser.add_argument("--runs", type=int, default=0, help="runs per process (default: voronoi 20, lab 4)")
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores; load {os.getloadavg()[0]:.2f} at the start; Python {sys.version.split()[0]}",
          flush=True)
    for case in args.cases:
        runs = args.runs or {"voronoi": 20, "voronoi-1188": 100, "lab": 4}[case]
        print(f"{case}: {runs} runs per process", flush=True)
        for repeat in range(args.repeats):
            reference = None
            for variant in args.variants:
                for mode in args.modes:
                    if mode.startswith("bare") and variant not in BARE_VARIANTS:
                        continue  # a dask setting: the bare process has none
                    result = _bare_pair(case, runs, variant) if mode == "bare x2" else _fresh(mode, case, runs,
                                                                                            variant)
                    label = {"bare": "bare", "bare x2": "bare x2", "1": "1 worker", "2": "2 workers"}[mode]
                    median = _summary(f"{label}, {variant}", result, reference)
                    if reference is None:
                        reference = median


if __name__ == "__main__":
    main()
