"""A wall-clock timeline of a script's sweeps: where a process that sweeps on a local
cluster spends its time, in it and in its workers.

Run:  FRACROCK_TIMELINE=events.jsonl python benchmarks/sweep_timeline.py SCRIPT.py

(``benchmarks/sweep_speed.py --timeline`` runs tutorial 05 so and prints the timeline.)
The script runs as ``__main__`` (``runpy``), unchanged; this module wraps, in this
process, :func:`fracrock.sweep.sweep`, the start of a local cluster
(``_local_client``), :func:`fracrock.sweep.start_workers` where it exists, and the
cluster's close at exit, and appends one JSON line per event to ``$FRACROCK_TIMELINE``:
``t`` (seconds since the epoch), ``cpu`` (this process's CPU seconds so far), ``pid``,
``what``.  The workers of a local cluster preload this module too
(``DASK_DISTRIBUTED__WORKER__PRELOAD``, which the sweep keeps before its own preload):
each logs when its process began (from ``/proc``), when its imports were done (this
module imported: distributed and numpy are), when dask had set it up, and the start
and end of its warm-up (``fracrock.sweep._warm_worker``, wrapped in the worker).  The
runs themselves are in the sweep's record file (``started``, ``seconds``,
``cpu_seconds``, ``worker``).  Nothing here changes what the script computes; the
wrapping costs microseconds an event.
"""

from __future__ import annotations

import json
import os
import sys
import time

PATH_VARIABLE = "FRACROCK_TIMELINE"


def process_began(pid: int | None = None) -> float:
    """When process ``pid`` (this one by default) began, seconds since the epoch (to a
    clock tick, 10 ms): ``/proc/PID/stat``'s start time after boot plus the boot time,
    taken from the clock since boot (``/proc/stat``'s ``btime`` is whole seconds, off
    by up to one)."""
    with open(f"/proc/{pid or os.getpid()}/stat") as f:
        ticks = int(f.read().rsplit(")", 1)[1].split()[19])  # field 22: starttime
    boot = time.time() - time.clock_gettime(time.CLOCK_BOOTTIME)
    return boot + ticks / os.sysconf("SC_CLK_TCK")


def log(what: str, **fields) -> None:
    """Append one event (a JSON line; one short write with O_APPEND, so the lines of
    several processes do not mix)."""
    path = os.environ.get(PATH_VARIABLE)
    if not path:
        return
    event = dict(t=fields.pop("t", time.time()), cpu=time.process_time(), pid=os.getpid(), what=what, **fields)
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, (json.dumps(event) + "\n").encode())
    finally:
        os.close(fd)


# ------------------------------------------------------------------ in a worker (preloaded)
def _in_worker() -> bool:
    return os.environ.get("FRACROCK_SWEEP_SCRATCH") is not None and __name__ != "__main__"


def dask_setup(worker) -> None:
    """dask calls it in a worker that preloads this module, once the worker has started."""
    log("worker set up")


def _wrap_warm_worker() -> None:
    import fracrock.sweep as sweep_module

    warm_worker = sweep_module._warm_worker
    if getattr(warm_worker, "timed", False):
        return

    def timed(warm):
        log("warm begin")
        try:
            return warm_worker(warm)
        finally:
            log("warm end")

    timed.timed = True
    sweep_module._warm_worker = timed  # a task names it by module and name: this one runs


if _in_worker():
    log("worker process began", t=process_began())
    log("worker imports done")
    _wrap_warm_worker()


# ------------------------------------------------------------------ in the script's process
def _wrap(module, name: str, begin: str, end: str, detail=None) -> None:
    function = getattr(module, name, None)
    if function is None:
        return

    def timed(*args, **kwargs):
        t = time.time()  # before the detail, which may take time (an import)
        log(begin, t=t, **(detail(*args, **kwargs) if detail else {}))
        try:
            return function(*args, **kwargs)
        finally:
            log(end)

    setattr(module, name, timed)


def _sweep_detail(function, parameter_sets, *args, **kwargs) -> dict:
    return dict(function=getattr(function, "__qualname__", str(function)), workers=kwargs.get("workers"))


def main(script: str) -> None:
    log("process began", t=process_began())
    import runpy

    import fracrock.sweep as sweep_module

    log("probe imported fracrock.sweep")

    def local_client_detail(n_workers, *args, **kwargs):
        return dict(n_workers=n_workers, running=bool(sweep_module._running(n_workers)))

    _wrap(sweep_module, "sweep", "sweep begin", "sweep end", _sweep_detail)
    _wrap(sweep_module, "_local_client", "local client begin", "local client end", local_client_detail)
    _wrap(sweep_module, "start_workers", "start_workers begin", "start_workers end")
    _wrap(sweep_module, "close_local_clusters", "cluster close begin", "cluster close end")
    import atexit

    atexit.register(log, "atexit done")  # registered first: runs after the cluster's close
    sys.argv = [script]
    sys.path.insert(0, os.path.dirname(os.path.abspath(script)))
    log("script begin")
    runpy.run_path(script, run_name="__main__")
    log("script end")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: FRACROCK_TIMELINE=events.jsonl python benchmarks/sweep_timeline.py SCRIPT.py")
    main(sys.argv[1])
