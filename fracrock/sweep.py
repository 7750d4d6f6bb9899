"""Parameter sweeps: one function, a table of parameter sets, runs on dask.distributed.

A paper's table is a sweep of independent runs (block counts x realizations, a
calibration's lab tests, an orthogonal design of injections).  :func:`sweep` runs
``function(**params)`` for every parameter set:

* ``workers=1`` runs them one after another in this process, without dask (for
  debugging: breakpoints and tracebacks work as usual);
* ``workers=N`` runs them on a ``distributed.LocalCluster`` of ``N`` single-threaded
  worker processes (default: one per core), started by the first such sweep and kept
  for the next ones until the process exits (:func:`close_local_clusters` closes it
  sooner); :func:`start_workers` begins that start in the background, so that the
  workers import and warm up while the script imports and sets up;
* ``scheduler="tcp://host:8786"`` joins a running cluster (started by hand with
  ``dask scheduler`` / ``dask worker``, or by dask-jobqueue on SLURM or PBS).  Its
  workers are started as their owner chose: to give them what a local cluster's
  workers get (:data:`WORKER_ENVIRONMENT`, :data:`WORKER_MALLOC` and the quieter
  housekeeping of :data:`LOCAL_CLUSTER_CONFIG`), start each as
  ``fracrock.sweep.worker_command("tcp://host:8786")`` prints (for dask-jobqueue,
  its variables in ``job_script_prologue`` and ``worker_extra_args=["--nthreads",
  "1"]``).

Whatever runs them, the results are the same bit for bit: each run depends only on its
parameters (a run that needs random numbers takes its seed from them, see
:func:`seed_for`), never on the order it ran in or on the worker.  Results must be
JSON-like (dicts, lists, numbers, strings; numpy scalars and arrays are converted), so
that they can be recorded exactly: Python writes floats to JSON with the shortest
representation that reads back to the same double.

On a cluster, short runs travel several to a task once the first ones have shown how
long a run takes (:data:`BATCH_SECONDS`): a task's own cost, a few milliseconds, would
otherwise eat the gain of a second worker on runs of tens of milliseconds.  A sweep that
can predict its own length (``cost`` and ``seconds_per_cost``) and is short
(:data:`SHARE_ONCE_SECONDS`) is given to a local cluster's workers once instead (POSIX;
batched elsewhere), one task per worker: each worker takes the next run, longest
first, as soon as it has finished one (no worker idles while runs wait) and sends its
finished runs back in groups (:data:`REPORT_SECONDS`); the runs lost with a worker
that died are run again after the others, one task a run, and a run lost again is
reported as failed (:data:`LOST_RUN`).  One predicted shorter than starting the workers
(:data:`CLUSTER_START_SECONDS`) runs serially unless told how many workers to use.

With a ``record`` file every finished run is appended as it arrives (one JSON line);
a sweep started again with the same file skips the runs it holds, so an interrupted
sweep (Ctrl-C, a lost job) resumes where it stopped (a short sweep given once may also
run again the finished runs it had not yet sent: :data:`REPORT_SECONDS`).  A local
cluster's workers ignore SIGINT: a Ctrl-C in a terminal, which reaches every process
of its process group, interrupts only the sweep's own process, and the workers stay
for the next sweep.  A run that raises is reported with its parameters and error, and
the others go on; so is a run that kills its worker process (a crash in compiled code),
however many do.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import gc
import hashlib
import json
import os
import queue
import shlex
import shutil
import sys
import tempfile
import threading
import time
import traceback
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Mapping

import numpy as np

__all__ = ["Run", "SweepResult", "Record", "sweep", "seed_for", "run_key", "start_workers", "close_local_clusters",
           "worker_command",
           "LOCAL_CLUSTER_CONFIG", "WORKER_ENVIRONMENT", "WORKER_MALLOC", "BATCH_SECONDS",
           "MIN_TASK_SECONDS", "SHARE_ONCE_SECONDS", "REPORT_SECONDS", "CLUSTER_START_SECONDS",
           "ShortSweepWarning"]


def _jsonable(value):
    """``value`` with numpy scalars and arrays turned into Python numbers and lists."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"a sweep result must be JSON-like (dict, list, number, string), got {type(value).__name__}")


def run_key(function_name: str, params: Mapping) -> str:
    """The identity of one run: the function's name and its parameters as canonical JSON
    (sorted keys), so equal parameter sets give equal keys in any order of insertion."""
    return json.dumps({"function": function_name, "params": _jsonable(params)}, sort_keys=True,
                      separators=(",", ":"))


def seed_for(params: Mapping, salt: str = "") -> int:
    """A 63-bit seed derived from the parameters alone (SHA-256 of their canonical JSON).

    Use it in a run that needs random numbers but has no ``seed`` parameter: the run
    then gives the same result on any worker and in any order.
    """
    text = json.dumps(_jsonable(params), sort_keys=True, separators=(",", ":")) + salt
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little") >> 1


def _name(function: Callable) -> str:
    return f"{function.__module__}.{function.__qualname__}"


@dataclass(frozen=True)
class Run:
    """One finished run: its parameters, its result (``None`` if it failed), the error
    (``"TypeName: message"``, ``None`` if it succeeded), its wall-clock seconds and
    where its time went: ``cpu_seconds`` (the CPU time of the thread that ran it,
    ``time.thread_time``: its own work, not the worker's communication threads nor
    other processes), ``started`` (when it started, seconds since the epoch) and
    ``worker`` (the id of the process that ran it).  These describe the run, never its
    result; a benchmark draws the sweep's timeline from them."""

    params: dict
    result: dict | None
    error: str | None = None
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    started: float = 0.0
    worker: int = 0

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass(frozen=True)
class SweepResult:
    """The runs in the order of the parameter sets, and how they were run.

    ``engine`` is ``"dask.distributed"`` or ``"serial"``; ``resumed`` counts the runs
    taken from the record file instead of being run again; ``tasks`` the dask tasks
    that carried the runs (several short runs travel in one, see
    :data:`BATCH_SECONDS`; 0 when serial); ``predicted`` the CPU seconds the runs still
    to run (not in the record) were expected to take on one core (``None`` without
    ``seconds_per_cost``); ``note`` why
    the sweep ran as it did when that was not what was asked for ("" otherwise).
    """

    runs: list[Run]
    engine: str
    workers: int
    seconds: float
    resumed: int = 0
    tasks: int = 0
    predicted: float | None = None
    note: str = ""

    @property
    def results(self) -> list:
        """The result of every run (``None`` where it failed)."""
        return [run.result for run in self.runs]

    @property
    def failed(self) -> list[Run]:
        return [run for run in self.runs if not run.ok]

    def raise_failures(self) -> "SweepResult":
        """Raise ``RuntimeError`` listing the failed runs' parameters and errors, if any."""
        if self.failed:
            lines = [f"  {json.dumps(run.params, sort_keys=True)}: {run.error}" for run in self.failed]
            raise RuntimeError(f"{len(self.failed)} of {len(self.runs)} runs failed:\n" + "\n".join(lines))
        return self


def _entry(key: str, run: Run) -> dict:
    """A finished run as the record file holds it (less the sweep's start)."""
    return dict(key=key, params=run.params, result=run.result, error=run.error, seconds=run.seconds,
                cpu_seconds=run.cpu_seconds, started=run.started, worker=run.worker)


def _run_of(entry: dict) -> Run:
    """The run of a record entry (:func:`_entry`; files from before the CPU seconds,
    start and worker were recorded read 0 for them)."""
    return Run(entry["params"], entry["result"], entry.get("error"), entry["seconds"], entry.get("cpu_seconds", 0.0),
               entry.get("started", 0.0), entry.get("worker", 0))


class Record:
    """Finished runs kept in a JSON-lines file (one run a line), so a sweep resumes.

    Only successful runs are taken back when a sweep starts again: a failed run is run
    again (its error may have been a lost worker).  A line cut short by an interruption
    is ignored.
    """

    def __init__(self, path):
        self.path = Path(path)
        self._runs: dict[str, Run] = {}
        if self.path.exists():
            with open(self.path) as f:
                for line in f:
                    try:
                        entry = json.loads(line)
                    except json.JSONDecodeError:
                        continue  # a line cut short when the sweep was killed
                    if entry.get("error") is None and "key" in entry:
                        self._runs[entry["key"]] = _run_of(entry)

    def __len__(self) -> int:
        return len(self._runs)

    def get(self, key: str) -> Run | None:
        return self._runs.get(key)

    def add(self, key: str, run: Run, sweep: float | None = None) -> None:
        """Append ``run`` (a line); ``sweep``, the start of the sweep that ran it
        (seconds since the epoch), tells the sweeps of one record file apart."""
        if run.ok:
            self._runs[key] = run
        self.path.parent.mkdir(parents=True, exist_ok=True)
        entry = dict(_entry(key, run), sweep=sweep)
        with open(self.path, "a") as f:
            f.write(json.dumps(entry, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())


def _call(function: Callable, params: dict) -> Run:
    """Run one parameter set; an exception becomes the run's error, not the sweep's."""
    started, t0, c0 = time.time(), time.perf_counter(), time.thread_time()

    def timed(result, error):
        return Run(params, result, error, time.perf_counter() - t0, time.thread_time() - c0, started, os.getpid())

    try:
        result = _jsonable(function(**params))
        # Through JSON and back: what a record file would hold, so that a resumed sweep
        # and a fresh one return identical objects.
        return timed(json.loads(json.dumps(result)), None)
    except Exception as error:  # noqa: BLE001 - a failed run is reported, the sweep goes on
        last = traceback.extract_tb(error.__traceback__)[-1]
        where = f" ({os.path.basename(last.filename)}:{last.lineno})"
        return timed(None, f"{type(error).__name__}: {error}{where}")


def _call_batch(function: Callable, batch: list) -> list[Run]:
    """Run several parameter sets in one task (see :data:`BATCH_SECONDS`)."""
    return [_call(function, params) for params in batch]


def _encode(key: str, run: Run) -> str:
    """One finished run as a line of JSON (what the record file holds, less the sweep)."""
    return json.dumps(_entry(key, run), sort_keys=True)


def _decode(line: str) -> tuple[str, Run]:
    """The key and the run of a line made by :func:`_encode` (the same numbers to the
    last bit: JSON writes a float with the digits that read back to the same double)."""
    entry = json.loads(line)
    return entry["key"], _run_of(entry)


def _run_share(function: Callable, runs: Iterable, send: Callable[[list], None], report_seconds: float,
               clock: Callable[[], float] = time.perf_counter) -> list[str]:
    """The runs ``(key, params)`` one after another, as ``runs`` hands them out (a list,
    or :func:`_claimed`: the next run no other worker has taken), their lines
    (:func:`_encode`) handed to ``send`` in groups.  The time is looked at after each
    run: once ``report_seconds`` have passed since the last group was sent (or since the
    start), the runs finished so far go as one group, and the rest when ``runs`` has no
    more.  A finished run is so sent once ``report_seconds`` have passed since the last
    send, or with the next run to finish, whichever is later: a short run that finished
    just before a long one waits for the long one.  A run that raises past
    :func:`_call` (a ``KeyboardInterrupt``, a ``SystemExit``) stops the runs, but the
    finished ones not yet sent are sent first.  Returns every line, in the order run."""
    lines: list[str] = []
    unsent: list[str] = []
    sent = clock()
    try:
        for key, params in runs:
            lines.append(_encode(key, _call(function, params)))
            unsent.append(lines[-1])
            now = clock()
            if now - sent >= report_seconds:
                send(unsent)
                unsent, sent = [], now
    finally:
        if unsent:  # the last group (no run left), or the runs finished before one raised
            send(unsent)
    return lines


#: How a claims counter (:func:`_claimed`) writes its number: always the same width,
#: so that a write covers the one before.
_COUNTER = b"%20d"


def _open_claims(counter: str) -> None:
    """A new claims counter (:func:`_claimed`) at ``counter``: no run taken yet."""
    with open(counter, "wb") as f:
        f.write(_COUNTER % 0)


def _claimed(runs: list, counter: str, max_takes: int | None = None) -> Iterable:
    """The runs of ``runs`` that this process takes, in their order: each time the one
    before has finished, the next one that no worker has taken yet, up to ``max_takes``
    runs (no limit: ``None``).

    ``counter`` is a file (one a sweep, on the disk that a local cluster's workers and
    its client share, :func:`_open_claims`) holding the index of the next run to take;
    a take reads it and writes it plus one under an exclusive ``flock``, so exactly one
    process takes each run (a process that dies lets go of the lock with its file).  A
    counter that is gone or closed (-1: the sweep has ended or was interrupted,
    :func:`_close_claims`) ends the takes after the run in progress.  A take waits
    5-7 us here (6-9 us of CPU), against 24-38 us (34-51 us, and the files to remove)
    for a file created per run with ``O_EXCL``, and 1.6-3.4 ms (1.1-1.7 ms of the
    processes' CPU) for a ``get`` from the scheduler's ``distributed.Queue``, a round
    trip worker -> scheduler -> worker (``benchmarks/sweep_takes.py``, load 2-3)."""
    import fcntl  # POSIX only: see sweep()'s share_once

    try:
        fd = os.open(counter, os.O_RDWR)
    except FileNotFoundError:
        return  # the sweep is over
    try:
        taken = 0
        while max_takes is None or taken < max_takes:
            taken += 1
            fcntl.flock(fd, fcntl.LOCK_EX)
            try:
                index = int(os.pread(fd, len(_COUNTER % 0), 0))
                if 0 <= index < len(runs):
                    os.pwrite(fd, _COUNTER % (index + 1), 0)
            finally:
                fcntl.flock(fd, fcntl.LOCK_UN)
            if not 0 <= index < len(runs):
                return
            yield runs[index]
    finally:
        os.close(fd)


def _close_claims(counter: str) -> None:
    """End the takes of a claims counter (:func:`_claimed`): -1 written under its lock
    (a worker that holds the file open reads it at its next take and stops), then the
    file removed (a worker yet to open it finds none)."""
    import fcntl

    try:
        fd = os.open(counter, os.O_RDWR)
    except FileNotFoundError:
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        os.pwrite(fd, _COUNTER % -1, 0)
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
        os.unlink(counter)


def _call_share(function: Callable, runs: list, counter: str, topic: str, sweep_id: str,
                report_seconds: float, max_takes: int | None = None) -> list[str]:
    """One worker's part of a short sweep (:data:`SHARE_ONCE_SECONDS`): the runs it
    takes from ``runs`` (:func:`_claimed` with the claims ``counter``: the next one no
    other worker has taken, as soon as it has finished one, up to ``max_takes``), sent
    to the client in groups (:func:`_run_share`), as a dask event on ``topic`` (one message, with no
    reply awaited) that holds ``dict(sweep=sweep_id, lines=[...])``: a finished run is
    sent once ``report_seconds`` (:data:`REPORT_SECONDS`) have passed since the last
    send, or with the next run to finish, whichever is later, and the last ones when no
    run is left to take.  An interrupted sweep so loses only the runs in progress and
    the finished ones not yet sent.  Returns every line, in case an event was lost."""
    from distributed import get_worker

    worker = get_worker()

    def send(lines: list[str]) -> None:
        worker.log_event(topic, dict(sweep=sweep_id, lines=lines))

    return _run_share(function, _claimed(runs, counter, max_takes), send, report_seconds)


#: Short runs travel in batches: a dask task costs the engine 1-4 ms of CPU (more on a
#: loaded machine: scheduling, transfers, the result's gathering and release, in this
#: process and in the worker), which halves the speed-up of runs of ~20 ms (paper 1's
#: Voronoi solves).  Once runs have finished, each new task takes as many runs as fill
#: about this many seconds by the time they are expected to take, but never more than a
#: share of the work left that keeps every worker busy to the end ...
BATCH_SECONDS = 0.25

#: ... unless that share is shorter than this many seconds: the task then takes runs up
#: to this length (or all that are left).  Near the end of a sweep the share shrinks
#: towards single runs of a few milliseconds, each costing the engine about as much as
#: it computes (paper 1's Table 3 ended in 11 one-run tasks of 2-6 ms); a worker left
#: idle for at most this long at the end costs less.  Batching changes when runs
#: finish, never what they return.
MIN_TASK_SECONDS = 0.05


#: A sweep on a local cluster predicted to take less than this many CPU seconds in all
#: (the sum of its runs' ``cost`` times ``seconds_per_cost``) is given to the workers
#: once (POSIX, where the workers can share a file lock; batched elsewhere,
#: :data:`BATCH_SECONDS`): one task per worker, each holding every run, and each worker
#: takes the next run no other worker has taken, longest first, as soon as it has
#: finished one (:func:`_claimed`).  The runs a worker that died had taken and not
#: sent (the one that killed it, the finished ones not yet sent) are run again once
#: every task has ended, one task a run, each taking one run, so that a run that kills
#: its worker again loses no other run with it; a run lost again is reported as failed
#: (:data:`LOST_RUN`).  A task sent while a worker runs
#: costs that worker and the scheduler several milliseconds of CPU (tens on a loaded
#: machine), and a worker waits a round trip to the scheduler between two tasks:
#: paper 1's Table 3 (0.6 s of runs) spent 0.16-0.21 s of CPU on 14-16 tasks at load
#: 8-9 (the cluster's housekeeping included), a quarter of its work.  Given once, the
#: engine costs two tasks whatever the number of runs, and an event per
#: group of runs (:data:`REPORT_SECONDS`): paper 1's Table 3 on 2 workers took 0.12-0.20 s
#: of the engine's CPU in all at load 3, 0.03-0.09 s beyond the idle cluster's 20-50 ms a
#: second, once the workers import this module and freeze their imports' objects as they
#: start (0.30-0.35 s in all with an event per run, no preload and no freeze).
#: The runs are taken, not shared out in advance, because the costs predict the runs
#: only roughly: side by side on two workers the largest of Table 3's realizations slowed
#: more than the small ones, and with shares fixed in advance (longest processing time
#: first, balanced by predicted cost) one worker's share took 0.82-0.83 s of CPU, the
#: other's 0.63-0.65 s, which then waited 200-224 ms idle at the end (quiet).  Taken one
#: by one, longest first, the workers end at most one run apart (the shortest ones come
#: last): in five sweeps of Table 3 at load 3, the first worker to end waited 18-57 ms
#: for the other, against 84-347 ms with fixed shares, interleaved
#: (``benchmarks/sweep_speed.py --skip-lab --skip-batched --skip-empty``).  A take is a
#: counter in a file both workers see, read and written under a lock, 5-7 us; the
#: scheduler's ``distributed.Queue`` or a counter under its ``Lock`` would cost a round
#: trip (or four) to the scheduler a run, 1.6-3.4 ms (7-14 ms) at load 2-3
#: (``benchmarks/sweep_takes.py``).
#: A longer sweep is scheduled as it runs (:data:`BATCH_SECONDS`), and so is a sweep on a
#: cluster given by ``scheduler``, whose workers may not share a disk.
SHARE_ONCE_SECONDS = 2.0

#: The dask event topic on which the workers of a short sweep given once send their runs back.
EVENT_TOPIC = "fracrock-sweep-runs"

#: A worker of a short sweep given once sends its finished runs back in groups, one event each
#: (:func:`_run_share`): a finished run is sent once this many wall seconds have passed
#: since the last send, or with the next run to finish, whichever is later (the time
#: is looked at after each run, so a short run finished just before a long one waits
#: for the long one, and runs longer than this go back one by one).  Every event
#: crosses three processes (worker, scheduler, client) and wakes each: 0.4-0.5 ms of
#: CPU in all, so paper 1's Table 3 sent one event per run, 25, for about 11 ms of the
#: engine's CPU (measured at load 5: 26 runs that return at once against 2).  A sweep
#: interrupted (Ctrl-C, a killed process) loses the runs in progress and the finished
#: ones not yet sent, which it runs again when it resumes.
REPORT_SECONDS = 0.2

#: Wall seconds to start a local cluster of two worker processes and load the kernels
#: in each, on two free cores: each worker is a fresh Python that imports distributed
#: (0.45 s of CPU) and then the run's packages and numba kernels (0.6 s for paper 1).
#: A sweep of ``N`` workers gains ``T (1 - 1/N)`` on runs of ``T`` seconds, so when no
#: local cluster is running yet and ``T`` is below this times ``N / (N - 1)``, a sweep
#: left to choose (``workers=None``) runs serially, and one told ``workers=N`` warns
#: (:class:`ShortSweepWarning`) and does as told.
CLUSTER_START_SECONDS = 1.5


class ShortSweepWarning(UserWarning):
    """A sweep told to start worker processes for runs shorter than their start."""


def _serial_is_sooner(predicted: float, n_workers: int) -> bool:
    """Whether runs of ``predicted`` CPU seconds finish sooner serially than on
    ``n_workers`` workers still to be started: ``T < start + T / N``."""
    return n_workers > 1 and predicted < CLUSTER_START_SECONDS * n_workers / (n_workers - 1)


def _work_seconds(run: Run) -> float:
    """The seconds a run's work took, to size the next batches: its CPU seconds, which a
    loaded machine does not stretch (a run waiting for a core takes longer by the clock,
    and wall-clock rates shrank the batches just when tasks cost most), unless the run
    mostly waited (a sleep, a file, a subprocess): then its wall seconds.  At load 15 on
    two cores a run still gets 13 % of a core, above the 10 % taken here for waiting."""
    return run.cpu_seconds if run.cpu_seconds >= 0.1 * run.seconds else run.seconds


def _batch_size(rates: list[float], costs: list[float], n_workers: int) -> int:
    """Runs in the next task, taken from the front of the waiting runs.

    ``rates`` are the seconds per unit of cost of the runs finished so far (their
    :func:`_work_seconds`), ``costs`` the costs of the runs still waiting, in the order
    they will be sent (all 1 when the sweep was given no ``cost``: the rates are then
    the runs' seconds).  A run is
    expected to take its cost times the median rate; the task takes runs while their
    expected seconds add up to at most :data:`BATCH_SECONDS` and their cost to at most
    the cost left shared over twice the workers (or their seconds to at most
    :data:`MIN_TASK_SECONDS`), and at least one run.
    """
    if not rates or not costs:
        return 1
    rate = float(np.median(rates))
    share = sum(costs) / (2 * n_workers)
    size, seconds, cost = 0, 0.0, 0.0
    slack = 1 + 1e-9  # round-off in the sums: 25 runs of 0.01 s fill 0.25 s
    for c in costs:
        seconds += c * rate
        cost += c
        if seconds > BATCH_SECONDS * slack or (cost > share * slack and seconds > MIN_TASK_SECONDS * slack):
            break
        size += 1
    return max(1, size)


def _longest_first(todo: list, costs: list[float]) -> tuple[list, list[float]]:
    """The runs and their costs, costliest first; equal costs keep their order."""
    order = sorted(range(len(todo)), key=lambda i: -costs[i])
    return [todo[i] for i in order], [costs[i] for i in order]


def _costs(cost: Callable | None, todo: list) -> list[float]:
    """The relative cost of every waiting run (1 each without a ``cost`` function)."""
    if cost is None:
        return [1.0] * len(todo)
    values = []
    for _, params in todo:
        c = cost(params)
        if not (isinstance(c, (int, float, np.integer, np.floating)) and np.isfinite(c) and c > 0):
            raise ValueError(f"cost must return a positive number for every run, got {c!r} for "
                             f"{json.dumps(params, sort_keys=True)[:200]}")
        values.append(float(c))
    return values


def _progress_bar(total: int, enabled: bool | None, description: str):
    if enabled is None:  # auto: on a terminal, or in Jupyter (a widget)
        enabled = sys.stderr.isatty() or "ipykernel" in sys.modules
    if not enabled or total == 0:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="run", desc=description)


def sweep(function: Callable, parameter_sets: Iterable[Mapping], record=None, workers: int | None = None,
          scheduler: str | None = None, progress: bool | None = None, warm: Callable | None = None,
          cost: Callable | None = None, seconds_per_cost: float | None = None) -> SweepResult:
    """Run ``function(**params)`` for every parameter set.

    Parameters
    ----------
    function : callable
        A module-level function (workers import it by name) returning a JSON-like dict.
    parameter_sets : iterable of dict
        Keyword arguments of each run (JSON-like values).
    record : path, optional
        JSON-lines file of finished runs: runs already in it are not run again.
    workers : int, optional
        1: in this process, without dask.  N > 1: a ``LocalCluster`` of N processes
        with one thread each, which ignore SIGINT (a Ctrl-C interrupts this process
        only; a cluster that has lost its workers all the same is replaced by a fresh
        one).  Default: one per core (``os.cpu_count()``), or serial
        when the sweep predicts (``seconds_per_cost``) that its runs take less time
        than starting the workers would cost (:data:`CLUSTER_START_SECONDS`; the
        result's ``note`` says so); a cluster this process already runs, or is
        starting (:func:`start_workers`), is used whatever the prediction.
    scheduler : str, optional
        Address of a running dask scheduler to use instead of a local cluster.
    progress : bool, optional
        A progress bar (``tqdm.auto``: a widget in Jupyter, text on a terminal).
        Default: shown on a terminal and in Jupyter, not when output is redirected.
    warm : callable, optional
        Run once in every worker process before the sweep (e.g. a tiny simulation that
        loads the numba kernels from their cache), so no run pays for it; the objects
        the worker then holds (kernels, caches) are taken out of the garbage collector's
        reach (``gc.freeze``: still freed by reference counting, but never walked by a
        collection, nor collected as part of a reference cycle), so that no run pays for
        walking them either.  This happens in every worker of the cluster, also on a
        cluster given by ``scheduler``: its workers stay so frozen for as long as they
        live (as workers started by :func:`worker_command` freeze themselves anyway).
    cost : callable, optional
        ``cost(params)``: a run's expected cost in any unit (a disc count, a block
        count), positive.  On a cluster the runs then start longest first, so that no
        worker is left with a long run while the others are idle at the end (longest
        processing time first, which keeps the finish within 4/3 of the best possible
        share-out), and batches are filled by the seconds per unit of cost measured so
        far.  The results do not depend on it.
    seconds_per_cost : float, optional
        The CPU seconds one unit of ``cost`` takes on one core, an estimate (of every
        run, without ``cost``): the sweep then predicts its length before any run, to
        give a short sweep to a local cluster's workers once (:data:`SHARE_ONCE_SECONDS`;
        POSIX, batched elsewhere) and to run one shorter than a cluster's start
        serially.  The results do not depend on it.

    Returns
    -------
    SweepResult
    """
    params_list = [dict(_jsonable(p)) for p in parameter_sets]
    if workers is not None and (int(workers) != workers or workers < 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    if workers is not None and scheduler is not None:
        raise ValueError("give either workers (a local cluster) or scheduler (a running one), not both")
    t0, started = time.perf_counter(), time.time()
    name = _name(function)
    keys = [run_key(name, p) for p in params_list]
    book = Record(record) if record is not None else None
    runs: dict[str, Run] = {}
    if book is not None:
        runs = {k: book.get(k) for k in keys if book.get(k) is not None}
    resumed = len(runs)
    todo = [(k, p) for k, p in zip(keys, params_list) if k not in runs]
    todo = list({k: (k, p) for k, p in todo}.values())  # a parameter set listed twice runs once
    n_workers = int(workers) if workers is not None else (os.cpu_count() or 1)
    costs = _costs(cost, todo)
    if seconds_per_cost is not None and (isinstance(seconds_per_cost, (bool, np.bool_)) or not (
            isinstance(seconds_per_cost, (int, float, np.integer, np.floating))
            and np.isfinite(seconds_per_cost) and seconds_per_cost > 0)):
        raise ValueError(f"seconds_per_cost must be a positive number of seconds, got {seconds_per_cost!r}")
    predicted = sum(costs) * seconds_per_cost if seconds_per_cost is not None else None
    note = ""
    if scheduler is None and predicted is not None and todo and not (_running(n_workers) or n_workers in _STARTING):
        if _serial_is_sooner(predicted, n_workers):
            why = (f"{len(todo)} runs predicted at {predicted:.2g} s of CPU in all: starting {n_workers} worker "
                   f"processes (about {CLUSTER_START_SECONDS:g} s) pays back only on runs of "
                   f"{CLUSTER_START_SECONDS * n_workers / (n_workers - 1):.2g} s or more")
            if workers is None:
                n_workers, note = 1, f"ran serially: {why}"
            else:
                warnings.warn(f"{why}: serially (one worker) it would finish sooner", ShortSweepWarning,
                              stacklevel=2)

    def finished(key, run, bar):
        runs[key] = run
        if book is not None:
            book.add(key, run, sweep=started)
        if bar is not None:
            bar.update(1)

    tasks = 0
    if scheduler is None and n_workers == 1:
        engine = "serial"
        if todo and warm is not None:
            warm()
        bar = _progress_bar(len(todo), progress, name.rsplit(".", 1)[-1])
        try:
            for key, params in todo:
                finished(key, _call(function, params), bar)
        finally:
            if bar is not None:
                bar.close()
    else:
        engine = "dask.distributed"
        # Given once only where the workers can share a file lock (fcntl.flock: POSIX),
        # and so a disk: a local cluster's.
        share_once = (scheduler is None and os.name == "posix" and predicted is not None
                      and predicted < SHARE_ONCE_SECONDS)
        n_workers, tasks = _run_on_dask(function, todo, finished, scheduler, n_workers, progress, warm, name,
                                        costs, share_once)
    ordered = [runs[k] for k in keys]
    return SweepResult(ordered, engine, n_workers, time.perf_counter() - t0, resumed, tasks, predicted, note)


#: Worker processes being started now, and what their start changed in this process:
#: the environment's values before dask's nanny wrote its own (``None``: unset).  The
#: nannies of a cluster start their workers concurrently, on the cluster's event-loop
#: thread, so the first start saves and the last one to finish restores (a start that
#: restored on its own would put back the values another start had just written).
_STARTS = dict(count=0, environment={})
_STARTS_LOCK = threading.Lock()

#: The name dask gives the process of a nanny's worker (``distributed.nanny.WorkerProcess``),
#: which multiprocessing hands to :func:`multiprocessing.spawn.get_preparation_data`.
_DASK_WORKER_PROCESS = "Dask Worker process (from Nanny)"


def _worker_start(keys: Iterable[str]) -> Callable[[], None]:
    """Begin the start of a worker process; returns the function that ends it, leaving
    this process's environment as it was before (only the first call of it does anything).

    dask's nanny copies the variables it starts its worker with
    (``distributed.nanny.pre-spawn-environ``, and a ``PYTHONHASHSEED`` of its own) into
    ``os.environ`` before each start -- the cluster's first, and every restart after a
    crash, a memory-limit kill or ``client.restart()``: the spawned process inherits its
    environment from there.  Left there they would reach every process this one starts
    later (a serial run in a subprocess with MALLOC_TRIM_THRESHOLD_ set, a program's BLAS
    held to one thread); the ``keys`` are put back as they were when the start ends.

    While a start is in flight, the worker's spawn does not run the main script
    (:func:`_spawn_without_main`).
    """
    _hide_main_from_worker_spawns()
    with _STARTS_LOCK:
        if _STARTS["count"] == 0:
            _STARTS["environment"] = {}
        for key in keys:
            _STARTS["environment"].setdefault(key, os.environ.get(key))
        _STARTS["count"] += 1
    ended = False

    def end() -> None:
        nonlocal ended
        with _STARTS_LOCK:
            if ended:
                return
            ended = True
            _STARTS["count"] -= 1
            if _STARTS["count"] == 0:
                for key, value in _STARTS["environment"].items():
                    if value is None:
                        os.environ.pop(key, None)
                    else:
                        os.environ[key] = value

    return end


def _spawn_without_main(get_preparation_data: Callable) -> Callable:
    """multiprocessing's ``spawn.get_preparation_data`` (what a spawned child is told of
    its parent), which for a worker of a local cluster started now (:func:`_worker_start`)
    leaves out the parent's main script.

    multiprocessing's "spawn" runs the parent's main script again in each child (as
    ``__mp_main__``), by its path or its module name.  A script or a tutorial that calls
    :func:`sweep` at its top level, with no ``if __name__ == "__main__":`` guard, would
    then start a cluster inside every worker and fail.  The workers need nothing from
    that script (run functions defined in it travel by value, pickled by cloudpickle),
    so their spawn is told of no main script, as in Jupyter.  Only the spawn is changed:
    the script's own ``__file__`` and ``__spec__`` stay as they are (a script that reads
    ``Path(__file__)`` while the workers start, as it may after :func:`start_workers`,
    finds it), and processes other than those workers are spawned as multiprocessing does."""

    @functools.wraps(get_preparation_data)
    def prepared(name, *args, **kwargs):
        data = get_preparation_data(name, *args, **kwargs)
        if name == _DASK_WORKER_PROCESS and _STARTS["count"] > 0:
            data.pop("init_main_from_path", None)
            data.pop("init_main_from_name", None)
        return data

    prepared.fracrock_hides_main = True
    return prepared


def _hide_main_from_worker_spawns() -> None:
    """Put :func:`_spawn_without_main` in place of multiprocessing's
    ``spawn.get_preparation_data`` (once: its spawns of other processes are unchanged)."""
    from multiprocessing import spawn

    with _STARTS_LOCK:
        if not getattr(spawn.get_preparation_data, "fracrock_hides_main", False):
            spawn.get_preparation_data = _spawn_without_main(spawn.get_preparation_data)


@functools.lru_cache(maxsize=None)
def _sweep_nanny():
    """dask's ``Nanny`` for a local cluster's workers (a class made on first use, so that
    importing this module does not import distributed).

    Its workers start with :data:`WORKER_ENVIRONMENT`, whatever this process's
    environment says (dask lets a variable it finds there win), and every start of a
    worker, first or restart, is one :func:`_worker_start`.  It ends as soon as the
    worker's process exists (spawn copies the environment when it forks): the nanny's
    own start ends later, once the new worker has reported back to it, after the
    scheduler has seen it -- after ``client.restart()`` has returned."""
    import asyncio

    from distributed import Nanny

    class SweepNanny(Nanny):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.pre_spawn_env.update(WORKER_ENVIRONMENT)

        def _worker_forked(self) -> bool:
            # self.process: dask's WorkerProcess; its .process: the AsyncProcess of this
            # start (a new one each start), whose pid is set once the fork is done.
            process = getattr(self.process, "process", None)
            return process is not None and process.pid is not None

        async def _end_when_forked(self, end) -> None:
            while not self._worker_forked():
                await asyncio.sleep(0.005)
            end()

        async def instantiate(self):
            end = _worker_start(self.pre_spawn_env)
            watch = asyncio.ensure_future(self._end_when_forked(end))
            try:
                return await super().instantiate()
            finally:
                watch.cancel()
                end()

    return SweepNanny


def _freeze_garbage_collector() -> None:
    """Collect the garbage, then take every object this process holds now out of the
    garbage collector's reach (``gc.freeze``): in a worker as it starts, the modules and
    functions of distributed and numpy, about 62,600 objects; after a warm-up also those
    of scipy, numba and the kernels (about 208,000 in all after paper 1's
    ``fracnet.papers.warm_kernels``), which it keeps to its end anyway.  Python walks
    every object it tracks in a full collection, which it starts by itself after enough
    allocations: 105 ms of CPU in one of the two workers in two of three sweeps of paper
    1's Table 3 (25 runs, at load 5), in a run or in the worker's event loop.  Frozen
    objects are never walked again; reference counting still frees them when their
    last reference goes, but a reference cycle among them is never collected (only a
    cycle of objects alive at the freeze: the garbage is collected first).  The objects
    made later are collected as usual."""
    gc.collect()
    gc.freeze()


def dask_setup(worker) -> None:
    """Run by dask in each worker that preloads this module
    (``distributed.worker.preload``, as a local cluster's workers do: see
    :data:`LOCAL_CLUSTER_CONFIG`) once the worker has started: its imports' objects
    out of the garbage collector's reach (:func:`_freeze_garbage_collector`), and, in
    a local cluster's worker, SIGINT ignored (:func:`_ignore_interrupts`)."""
    if SCRATCH_VARIABLE in os.environ:  # set for a local cluster's workers only
        _ignore_interrupts()
    _freeze_garbage_collector()


def _ignore_interrupts() -> None:
    """SIGINT ignored in this process (a local cluster's worker).  Ctrl-C in a terminal
    sends SIGINT to every process of the terminal's process group, and a local
    cluster's workers are in that of the process that started them: a worker that took
    it closed itself and its nanny, for good, and the next sweep in that process waited
    forever for workers.  Only the process that runs the sweep is to see the Ctrl-C (a
    ``KeyboardInterrupt``; it then stops the takes of the runs, :func:`_close_claims`);
    the cluster stops its workers with their nanny's own message and SIGTERM.  Called
    from the worker's main thread (its event loop), the one that may set handlers."""
    import signal

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _warm_worker(warm: Callable | str) -> str:
    """A sweep's ``warm`` in a worker (a function, or its dotted name, imported here),
    and the objects it made (kernels, caches) out of the garbage collector's reach
    (:func:`_freeze_garbage_collector`).  Sent by name, it also imports this module in
    a worker that did not preload it.  Returns the warm-up's own name (:func:`_name`):
    a name given by a package's re-export (``dem.lab.warm_kernels``) is that of the
    function's module (``dem.lab.run.warm_kernels``), the name a sweep looks it up by."""
    if isinstance(warm, str):
        import importlib

        module, _, attribute = warm.rpartition(".")
        warm = getattr(importlib.import_module(module), attribute)
    warm()
    _freeze_garbage_collector()
    return _name(warm)


#: The environment variable that names, in the workers of a local cluster, a folder they
#: all see (and this process), removed with the cluster: for what the runs of a sweep
#: can share rather than each worker computing it again (``dem.lab.specimens`` keeps
#: its packings there).  Unset in a serial sweep and on a cluster given by ``scheduler``.
SCRATCH_VARIABLE = "FRACROCK_SWEEP_SCRATCH"

#: Local clusters started by :func:`sweep`, by worker count: started on first use and
#: kept for the next sweeps of this process (a tutorial runs many small sweeps, and a
#: cluster takes seconds to start), closed when the process exits.
_LOCAL = {}
_LOCAL_LOCK = threading.RLock()


#: The dask configuration a local cluster is started with (``dask.config.set`` while it
#: starts; its workers are spawned with it).
#
# One thread per worker process: the kernels are single-threaded numpy/numba code,
# and processes sidestep the GIL (and the kernels' own threads are held to one per
# worker, so N workers use N cores).  The workers' own log is silenced: a run's error
# comes back as its Run.error, a lost worker as an exception here, and what is left
# is noise (heartbeats that miss a scheduler shutting down at exit).
# Worker saturation 1: a worker is handed its next run only when it is free, so
# runs of unequal length (a lab series) share out evenly instead of queueing two
# deep behind a long one.
# The cluster's own housekeeping, quieter: an idle 2-worker cluster took 112 ms of
# CPU a second (6 % of this machine's two cores, taken from the runs) with dask's
# defaults, 10-25 ms with these (2 s windows, at load 3 and at load 10).  Off: the workers' statistical profiler (it samples
# every thread's stack every 10 ms, for the dashboard) and work stealing (with
# saturation 1 the tasks wait on the scheduler, and there is nothing to steal).
# Slower: the event-loop watchdog's tick (20 ms -> 1 s), the workers' memory check
# (100 ms -> 1 s: a run past the memory limit is still stopped, a second later) and
# the system monitor (0.5 -> 2 s, only the dashboard's plots).
# Preloaded: this module, imported by each worker as it starts rather than by its first
# task (40 ms of CPU a worker, on the sweep's clock: Python compiles the module anew when
# it may not write bytecode caches, 13 ms when it reads them), and its dask_setup, which
# takes the objects of the worker's imports out of the garbage collector's reach.
LOCAL_CLUSTER_CONFIG = {"distributed.scheduler.worker-saturation": 1.0,
                        "distributed.worker.preload": ["fracrock.sweep"],
                        "distributed.worker.profile.enabled": False,
                        "distributed.scheduler.work-stealing": False,
                        "distributed.admin.tick.interval": "1s",
                        "distributed.worker.memory.monitor-interval": "1s",
                        "distributed.admin.system-monitor.interval": "2s"}

#: Environment variables of a local cluster's workers: the kernels' thread pools held to
#: one thread (N workers use N cores).  They are set before each worker process starts,
#: whatever this process's environment says: OpenBLAS and OpenMP read theirs once, when
#: numpy is imported, and a worker imports numpy (with distributed) before dask applies
#: the variables it was given; a shell's OPENBLAS_NUM_THREADS=2 gave every worker two
#: BLAS threads while its environment said 1.
WORKER_ENVIRONMENT = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                      "MKL_NUM_THREADS": "1"}

#: glibc's allocator in a local cluster's workers: arrays of up to 32 MiB come from the
#: heap rather than a mapping of their own, and up to 256 MiB of freed heap is kept, so
#: that a run reuses the pages of the run before instead of asking the kernel for fresh
#: zeroed ones.  With glibc's defaults (a serial run's) the freed memory is handed back and
#: faulted in anew: paper 1's 10212-block realization took 3500 or 5085 page faults a run
#: (which of the two depends on where address-space randomisation puts its big arrays
#: against the 2 MiB transparent huge pages: a process that imports distributed
#: mostly got 5085), and 2-3 with these settings (``benchmarks/worker_cpu.py``); paper 1's
#: Table 3 serially 19,000-21,000 faults, 0-180 with them, its CPU the same within the
#: noise (0.60-0.74 s with them, 0.62-0.74 s without, at load 4-5;
#: ``benchmarks/sweep_speed.py --serial-heap``).  dask's own
#: default, MALLOC_TRIM_THRESHOLD_=65536 (hand memory back at once, so that its memory
#: monitor sees it go), cost the largest realization 12,000-18,000 faults and 15-30 %
#: more CPU than a serial run.  A worker then holds on to the
#: largest heap its runs have needed: a run's memory, which it needs anyway, less what a
#: sweep's runs share.  Settings in this process's environment take precedence.
WORKER_MALLOC = {"MALLOC_MMAP_THRESHOLD_": str(32 * 2**20), "MALLOC_TRIM_THRESHOLD_": str(256 * 2**20)}


def _preload_settings() -> dict:
    """The workers' preload settings: the modules the current dask configuration
    preloads (``distributed.worker.preload``, a list or, from a ``DASK_...`` variable,
    one name), then this module (:data:`LOCAL_CLUSTER_CONFIG`) unless they hold it.
    ``distributed.worker.preload-argv`` is kept; given as one list per module, it gets
    an empty one for this module, so that dask finds as many as there are modules (a
    flat list of words is every module's, and this module's ``dask_setup`` takes none)."""
    import dask

    preload = dask.config.get("distributed.worker.preload", None)
    preload = [preload] if isinstance(preload, str) else list(preload or [])
    argv = dask.config.get("distributed.worker.preload-argv", None)
    argv = list(argv) if isinstance(argv, (list, tuple)) else argv
    for module in LOCAL_CLUSTER_CONFIG["distributed.worker.preload"]:
        if module not in preload:
            preload.append(module)
            if argv and not isinstance(argv[0], str):
                argv.append([])
    return {"distributed.worker.preload": preload,
            "distributed.worker.preload-argv": [] if argv is None else argv}


def worker_command(scheduler: str = "tcp://host:8786", n_workers: int | None = None) -> str:
    """The shell command that starts ``n_workers`` dask worker processes for sweeps on
    the cluster at ``scheduler``, as a local cluster's workers run: one thread each, the
    kernels' thread pools held to one thread and glibc's heap kept
    (:data:`WORKER_ENVIRONMENT`, :data:`WORKER_MALLOC`, set before the worker imports
    numpy), the profiler, the memory check and this module preloaded as
    :data:`LOCAL_CLUSTER_CONFIG` sets them, this module after the modules this
    process's dask configuration preloads (as ``DASK_...`` variables; the workers must
    be able to import ``fracrock``, as they must to run a sweep).  The scheduler's own
    settings (worker saturation 1, no work stealing) belong to ``dask scheduler``: the
    same variables given to it.

    Without ``n_workers`` the command says ``--nworkers -1``: dask then starts one worker
    per core of the host the command runs on (the process that prints the command often
    runs elsewhere, on a login node with other cores).  The address and the values are
    quoted for a POSIX shell.  For example ``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False
    NUMBA_NUM_THREADS=1 ... dask worker tcp://host:8786 --nworkers -1 --nthreads 1``."""
    if not isinstance(scheduler, str) or not scheduler:
        raise ValueError(f"scheduler must be an address such as 'tcp://host:8786', got {scheduler!r}")
    if n_workers is not None and (isinstance(n_workers, bool) or int(n_workers) != n_workers or n_workers < 1):
        raise ValueError(f"n_workers must be a positive integer, got {n_workers!r}")
    variables = dict(WORKER_ENVIRONMENT, **WORKER_MALLOC)
    settings = dict(LOCAL_CLUSTER_CONFIG, **_preload_settings())  # the user's preloads kept
    if not settings["distributed.worker.preload-argv"]:
        del settings["distributed.worker.preload-argv"]  # dask's default, no need to say it
    for key, value in settings.items():
        # dask reads DASK_A__B_C as the key a.b-c (it takes _ and - in a key as one).
        # A list as JSON, which dask reads back (it parses a value as a Python literal).
        text = json.dumps(value) if isinstance(value, list) else str(value)
        variables["DASK_" + key.upper().replace(".", "__").replace("-", "_")] = text
    words = [f"{name}={shlex.quote(value)}" for name, value in variables.items()]
    # -1: dask's "CPU_COUNT + 1 + nworkers", one worker per core where the workers run.
    words += ["dask", "worker", shlex.quote(scheduler), "--nworkers", str(-1 if n_workers is None else int(n_workers)),
              "--nthreads", "1"]
    return " ".join(words)


def _running(n_workers: int) -> bool:
    """Whether this process already runs a local cluster of ``n_workers`` workers, with
    its workers: each nanny running (one whose worker died and is being started again
    is running; one that closed, as a worker stopped by a Ctrl-C closed it before its
    workers ignored SIGINT, is not, and its worker would never come back)."""
    entry = _LOCAL.get(n_workers)
    if entry is None or entry["client"].status != "running":
        return False
    # Imported only here: a serial sweep in a process without a cluster asks too, and
    # importing distributed costs it about 1 s of CPU where Python writes no bytecode.
    from distributed.core import Status

    nannies = list(entry["cluster"].workers.values())
    return len(nannies) == n_workers and all(nanny.status == Status.running for nanny in nannies)


def _has_workers(entry: dict) -> bool:
    """Whether a local cluster (an entry of ``_LOCAL``) has a worker left: a nanny
    running.  A nanny whose worker died as it started again (a crashing run handed to
    the new worker at once, before it had told its nanny it was up) closes for good,
    and the cluster forgets it; many runs that kill their workers can so use up a
    cluster's nannies."""
    from distributed.core import Status

    return any(nanny.status == Status.running for nanny in list(entry["cluster"].workers.values()))


def _local_client(n_workers: int):
    """This process's local cluster of ``n_workers`` processes (an entry of ``_LOCAL``:
    its cluster, client, warm-ups done and scratch folder), started now unless it runs
    already; one being started in the background (:func:`start_workers`) is waited for."""
    _await_start(n_workers)
    return _local_cluster(n_workers)


def _local_cluster(n_workers: int):
    """:func:`_local_client`'s cluster, without waiting for a start in the background
    (which itself calls this); one thread at a time (a sweep and a start in the
    background), so that no two clusters of the same size are started at once."""
    with _LOCAL_LOCK:
        return _local_cluster_unlocked(n_workers)


def _local_cluster_unlocked(n_workers: int):
    import atexit
    import logging

    import dask
    from distributed import Client, LocalCluster

    if _running(n_workers):
        return _LOCAL[n_workers]
    if n_workers in _LOCAL:  # a cluster that has lost its workers: a fresh one instead
        _close_local_cluster(_LOCAL.pop(n_workers))
    # The workers' environment is set before they start (dask's nanny spawns them with
    # `pre-spawn-environ`; a variable it finds in this process's environment wins, which
    # is why the nanny puts the thread counts back in).
    spawn = dict(dask.config.get("distributed.nanny.pre-spawn-environ"), **WORKER_MALLOC, **WORKER_ENVIRONMENT)
    settings = dict(LOCAL_CLUSTER_CONFIG, **_preload_settings(), **{"distributed.nanny.pre-spawn-environ": spawn})
    # A folder all the workers see, for what runs can share (SCRATCH_VARIABLE).
    scratch = tempfile.mkdtemp(prefix="fracrock-sweep-")
    cluster = None
    try:
        with dask.config.set(settings):
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                   worker_class=_sweep_nanny(),
                                   dashboard_address=None, silence_logs=logging.CRITICAL,
                                   env=dict(WORKER_ENVIRONMENT, **{SCRATCH_VARIABLE: scratch}))
        client = Client(cluster)
    except BaseException:
        # A cluster that did not start (no free port, a worker that died at birth, ^C)
        # leaves nothing behind: no scratch folder, no half-started processes.
        if cluster is not None:
            with contextlib.suppress(Exception):  # the start's own error is the one to see
                cluster.close()
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    entry = dict(cluster=cluster, client=client, warmed=set(), scratch=scratch)
    _LOCAL[n_workers] = entry
    if len(_LOCAL) == 1:
        atexit.register(close_local_clusters)
    return entry


def close_local_clusters() -> None:
    """Close the local clusters that sweeps and :func:`start_workers` started (done at
    exit anyway); a start in the background is waited for first, so that its workers
    are closed too."""
    for n_workers in list(_STARTING):
        with contextlib.suppress(Exception):  # a start that failed left nothing to close
            _await_start(n_workers)
    while _LOCAL:
        _, entry = _LOCAL.popitem()
        _close_local_cluster(entry)


def _close_local_cluster(entry: dict) -> None:
    """Close one local cluster (an entry of ``_LOCAL``) and remove its scratch folder;
    a cluster that has lost its workers may fail to close cleanly, which is ignored."""
    try:
        with contextlib.suppress(Exception):
            entry["client"].close()
        with contextlib.suppress(Exception):
            entry["cluster"].close()
    finally:
        shutil.rmtree(entry["scratch"], ignore_errors=True)


#: Local clusters being started in the background (:func:`start_workers`), by worker
#: count: the thread that starts one, the start it waits for first (an earlier call's)
#: and the error it ended with (``None``: none, or not ended yet).
_STARTING: dict = {}
_STARTING_LOCK = threading.Lock()


def start_workers(workers: int | None = None, warm: Callable | str | None = None) -> bool:
    """Begin starting the local cluster of ``workers`` processes (default one per core)
    that this process's next sweeps on that many workers will use, and return at once:
    its workers start (and run ``warm``) while this process goes on with its own work
    (imports, a first set-up), and the first sweep that needs them waits for what is
    left of their start.  Returns whether a start began: not for ``workers=1`` (a
    serial sweep needs none), so that a script can call it with the worker count it will
    sweep on, whatever it is.

    ``warm`` is the sweep's ``warm`` (run once in every worker, see :func:`sweep`; the
    sweep then does not run it again), or its dotted name (``"dem.lab.run.warm_kernels"``):
    a name lets this process start the workers before it has imported the package that
    holds it (the workers import it; a name that does not import is the first sweep's
    error).  An error of the start (no free port, a worker that died at birth) is
    raised by the first sweep that waits for it.

    The start runs on a thread of this process while the script goes on, and two
    things it does are seen by the whole process while it runs:

    * from the beginning of each worker's spawn until its process exists (the workers
      spawn at once: 67-96 ms in all for two workers at load 2), dask's nanny has put
      the workers' variables into ``os.environ`` (:data:`WORKER_ENVIRONMENT`,
      :data:`WORKER_MALLOC`, ``distributed.nanny.pre-spawn-environ``,
      ``PYTHONHASHSEED=6640`` unless set): the spawn inherits them from there, and
      dask gives no other way (its nanny's ``env`` is set in the worker after it has
      imported numpy).  :func:`_worker_start` puts them back after.  A subprocess this
      process starts in that window inherits them, and a library this process loads
      in it reads them: numba, or scipy's own OpenBLAS, loaded then get one thread
      (numpy's is loaded already, by this module).  Where this process's own thread
      pools matter, import them before calling it;
    * from the cluster's start until all its workers have come up (3.3-3.6 s of a
      3.3-3.7 s start of two workers at load 2-3), the dask configuration of
      :data:`LOCAL_CLUSTER_CONFIG` (with the workers' preloads and
      ``pre-spawn-environ``) is this process's (``dask.config.set``, which dask's
      scheduler and nannies read as they are made): dask used in this process
      meanwhile (another cluster started) sees it.

    As in a sweep's own start, the main script is not run again in the workers and its
    ``__file__`` stays (:func:`_spawn_without_main`).  Call it at the top of a script,
    before the imports it overlaps with (those of the script's own package)."""
    if workers is not None and (isinstance(workers, bool) or int(workers) != workers or workers < 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    if warm is not None and not callable(warm) and not (isinstance(warm, str) and "." in warm.strip(".")):
        raise ValueError(f"warm must be a function or its dotted name ('package.module.function'), got {warm!r}")
    n_workers = int(workers) if workers is not None else (os.cpu_count() or 1)
    if n_workers == 1:
        return False
    with _STARTING_LOCK:
        job = dict(before=_STARTING.get(n_workers), error=None)
        job["thread"] = threading.Thread(target=_start_in_background, args=(n_workers, warm, job),
                                         name=f"fracrock-start-{n_workers}-workers")
        _STARTING[n_workers] = job
        # Not a daemon: a process that ends before the start does waits for it (at
        # exit, before the cluster's close), so that no worker is left behind.
        job["thread"].start()
    return True


def _start_in_background(n_workers: int, warm, job: dict) -> None:
    """The thread of :func:`start_workers`: the cluster (after an earlier call's start,
    whatever it ended with), then ``warm`` in its workers; an error is kept in ``job``
    for :func:`_await_start`."""
    try:
        if job["before"] is not None:
            job["before"]["thread"].join()
            job["before"] = None
        entry = _local_cluster(n_workers)
        if warm is not None:
            _warm_workers(entry, warm)
    except BaseException as error:  # noqa: BLE001 - raised by the sweep that waits for it
        job["error"] = error


def _await_start(n_workers: int) -> None:
    """Wait for the start in the background of a local cluster of ``n_workers``
    (:func:`start_workers`), if one was begun; raise its error."""
    job = _STARTING.get(n_workers)
    if job is None:
        return
    job["thread"].join()
    with _STARTING_LOCK:
        if _STARTING.get(n_workers) is job:  # not a later call's start (which waits for this one)
            del _STARTING[n_workers]
    if job["error"] is not None:
        raise job["error"]


def _warm_workers(entry: dict, warm: Callable | str) -> None:
    """``warm`` (a function or its dotted name) once in every worker of a cluster (an
    entry of ``_LOCAL``, or of a cluster given by address), unless done before."""
    name = warm if isinstance(warm, str) else _name(warm)
    if name not in entry["warmed"]:
        # Both names: the one given, and the function's own (a dotted name may be a
        # re-export's), which the next sweep, given the function, looks up.
        entry["warmed"].update(entry["client"].run(_warm_worker, warm).values())
        entry["warmed"].add(name)


#: The error of the runs not run when a local cluster lost all its workers (:func:`_has_workers`).
CLUSTER_LOST = ("RuntimeError: the local cluster lost all its workers (runs that kill their worker, over and "
                "over); the next sweep starts a fresh cluster, and a sweep resumed from its record runs it again")

#: The error of a run whose worker was lost while it ran, or before it sent the run,
#: twice (:func:`_run_shared_once`): in the first round and in the second, where each
#: task takes one run.
LOST_RUN = "RuntimeError: its worker was lost while it ran (twice); the run is run again when the sweep resumes"


#: The error of the runs of a task that dask gave up on (``KilledWorker``), scheduled as
#: the sweep runs (:data:`BATCH_SECONDS`): its worker died each time the task ran or
#: waited there (``distributed.scheduler.allowed-failures`` + 1 times), as when one of
#: its runs crashes its process (or, unluckily, the run of a task beside it did).
KILLED_TASK = ("RuntimeError: its worker died each time dask ran its task (a run of that task kills its worker "
               "process?); the run is run again when the sweep resumes")


def _run_shared_once(client, function, todo, costs, n_workers, finished, bar, scratch,
                     alive: Callable[[], bool] = lambda: True) -> int:
    """Run a short sweep (:data:`SHARE_ONCE_SECONDS`) as one task per worker, each
    taking the next run, longest first, as soon as it has finished one (:func:`_claimed`,
    a counter file in ``scratch``), and record each run as its event arrives; returns the
    number of tasks.

    A run whose worker was lost while it ran it (dask runs the task again elsewhere, and
    that task finds the run claimed), or that had finished there but was not yet sent
    (:data:`REPORT_SECONDS`), is missing when every task has ended: the missing runs get
    a second round, one task a run (each takes one run, so that a run that kills its
    worker takes no other run with it), and a run missing again is reported as failed
    (:data:`LOST_RUN`), so that a run that kills its worker does not stop the sweep.  A
    task that dask gives up on (``KilledWorker``: its retries killed worker after worker,
    as a task that takes run after crashing run does) ends with no lines, like a task
    whose worker died: its runs are missing.  ``alive()`` says whether the cluster
    still has a worker: one that has lost them all (:data:`CLUSTER_LOST`) ends the
    sweep, its runs not yet run reported as failed, instead of waiting for ever."""
    runs, _ = _longest_first(todo, costs)
    pending = dict(runs)  # this sweep's runs not yet recorded, with their parameters as given
    # The events (each a group of lines) and the tasks' ends arrive on the client's own
    # thread; this one takes them from a queue, in the order they came, and records
    # each run once.
    arrivals: queue.SimpleQueue = queue.SimpleQueue()
    # One topic for every sweep: the scheduler keeps the last events of each topic it
    # has seen (distributed.admin.low-level-log-length, 1000 by default), and an event
    # is a group of lines, so up to 1000 groups, each of one or many runs' lines; a topic
    # per sweep would keep every short sweep's lines for as long as the cluster lives,
    # one topic for all keeps at most 1000 groups.  An event of another sweep (a run of
    # an interrupted earlier sweep still finishing on a worker) is ignored.
    topic = EVENT_TOPIC
    sweep_id = uuid.uuid4().hex
    client.subscribe_topic(topic, lambda event: arrivals.put(("lines", event[1])))

    def take(line: str) -> None:
        key, run = _decode(line)
        if key in pending:  # this sweep's, not yet recorded
            # The parameters as given (JSON has turned tuples into lists), as on the other paths.
            finished(key, dataclasses.replace(run, params=pending.pop(key)), bar)

    tasks = 0
    try:
        for attempt in range(2):
            left = [(key, pending[key]) for key, _ in runs if key in pending]
            if not left or not alive():
                break
            # First round: one task a worker, each taking runs until none is left.  Second
            # round (the runs lost): one task a run, each taking one.
            n_tasks, max_takes = (min(n_workers, len(left)), None) if attempt == 0 else (len(left), 1)
            tasks += _claims_round(client, function, left, n_tasks, take, arrivals,
                                   os.path.join(scratch, f"claims-{sweep_id}-{attempt}"), topic, sweep_id, attempt,
                                   pending, max_takes, alive)
    finally:
        client.unsubscribe_topic(topic)
    error = LOST_RUN if alive() else CLUSTER_LOST
    for key, params in list(pending.items()):
        finished(key, Run(params, None, error), bar)
    return tasks


def _claims_round(client, function, runs, n_tasks, take, arrivals, counter, topic, sweep_id, attempt,
                  pending, max_takes=None, alive: Callable[[], bool] = lambda: True) -> int:
    """One round of a short sweep: ``n_tasks`` tasks that take ``runs`` one by one with
    the claims ``counter``, a file path, each up to ``max_takes`` runs
    (:func:`_call_share`).  The lines that arrive are handed to ``take`` (which takes
    their runs out of ``pending``) until ``pending`` is empty or every task has ended
    (a task dask gave up on, ``KilledWorker``, ended with no lines), or until the
    cluster has no worker left (``alive()``, looked at each second that nothing
    arrives).  Returns ``n_tasks``."""
    from distributed import KilledWorker

    _open_claims(counter)
    try:
        # One message to the scheduler for all the tasks; each a key of its own, so that
        # a sweep run again at once is not handed the result of a task of the same runs
        # that the scheduler has not yet forgotten.
        futures = client.map(_call_share, [function] * n_tasks, [runs] * n_tasks, [counter] * n_tasks,
                             [topic] * n_tasks, [sweep_id] * n_tasks, [REPORT_SECONDS] * n_tasks,
                             [max_takes] * n_tasks, pure=False,
                             key=[f"{topic}-{sweep_id}-{attempt}-{k}" for k in range(n_tasks)])
        for k, future in enumerate(futures):
            future.add_done_callback(lambda _, k=k: arrivals.put(("ended", k)))
        ended = 0
        while pending and ended < n_tasks:
            try:
                what, item = arrivals.get(timeout=1.0)
            except queue.Empty:
                if alive():
                    continue
                break  # no worker left to run the tasks: they would wait for ever
            if what == "lines":
                if isinstance(item, dict) and item.get("sweep") == sweep_id:
                    for line in item["lines"]:
                        take(line)
            else:
                # A task ended: its own copy of its lines, in case an event is late or
                # lost (or its error, raised here).  Once every run has come, the tasks
                # still running are not waited for: they only have no run left to claim.
                ended += 1
                try:
                    lines = futures[item].result()
                except KilledWorker:
                    # Its retries died one after another (dask allows 3): its runs not
                    # yet sent are missing, as with any lost worker.
                    lines = []
                for line in lines:
                    take(line)
    finally:
        _close_claims(counter)  # tasks still taking runs (an interrupted sweep) stop after their run
    return n_tasks


def _drained(items: queue.SimpleQueue) -> list:
    """What a queue holds now, taken out of it."""
    taken = []
    with contextlib.suppress(queue.Empty):
        while True:
            taken.append(items.get_nowait())
    return taken


def _run_on_dask(function, todo, finished, scheduler, n_workers, progress, warm, name, costs,
                 share_once=False) -> tuple[int, int]:
    """Submit every run to a dask cluster, the costliest first, and record each as it
    completes; returns the number of workers used and of tasks submitted.  With
    ``share_once`` (a short sweep on a local cluster), one task per worker, each taking
    the next run as it gets free (:func:`_run_shared_once`).

    Scheduled as it runs (batches), a task that dask gives up on (``KilledWorker``)
    fails its runs (:data:`KILLED_TASK`) and the others go on, and on a local cluster
    that has lost every worker (:func:`_has_workers`, looked at each second that no
    task ends) the sweep returns, the runs not run failed (:data:`CLUSTER_LOST`),
    instead of waiting for ever."""
    from distributed import Client, KilledWorker

    if scheduler is None:
        entry = _local_client(n_workers)
    else:
        entry = dict(client=Client(scheduler), warmed=set())
        n_workers = len(entry["client"].scheduler_info()["workers"])
    client = entry["client"]
    bar = None
    try:
        if warm is not None:
            _warm_workers(entry, warm)  # once per worker process (an empty sweep warms a cluster up)
        if not todo:
            return n_workers, 0
        bar = _progress_bar(len(todo), progress, name.rsplit(".", 1)[-1])
        if share_once:
            return n_workers, _run_shared_once(client, function, todo, costs, n_workers, finished, bar,
                                               entry["scratch"], alive=lambda: _has_workers(entry))
        waiting, waiting_costs = _longest_first(todo, costs)
        cost_of = dict(zip((key for key, _ in todo), costs))
        rates: list[float] = []  # seconds per unit of cost of the runs finished so far
        futures = {}  # the tasks in flight: their runs, {key: params}
        done: queue.SimpleQueue = queue.SimpleQueue()  # the tasks that ended, as they end
        submitted = [0]
        if scheduler is None:
            alive = functools.partial(_has_workers, entry)
        else:
            alive = lambda: True  # noqa: E731 - a running cluster's workers come and go as its owner decides

        def submit(size):
            batch, waiting[:size], waiting_costs[:size] = waiting[:size], [], []
            keys = [key for key, _ in batch]
            # A key of its own (see _run_shared_once), named after its runs for the dashboard.
            task = f"runs-{hashlib.sha1(''.join(keys).encode()).hexdigest()}-{uuid.uuid4().hex[:8]}"
            future = client.submit(_call_batch, function, [params for _, params in batch], key=task, pure=False)
            futures[future] = dict(batch)
            future.add_done_callback(done.put)  # on the client's thread
            submitted[0] += 1

        def record(future):
            """The runs of a task that ended, recorded; their seconds size the next batches."""
            batch = futures.pop(future)
            try:
                ran = future.result()
            except KilledWorker:
                # dask gave the task up: its retries killed worker after worker (a run
                # that crashes its process, 3 times by default).  Its runs fail, the
                # others go on, as on the path of a short sweep.
                ran = [Run(params, None, KILLED_TASK) for params in batch.values()]
            for key, run in zip(batch, ran):
                if run.error != KILLED_TASK:  # a run that came back
                    rates.append(_work_seconds(run) / cost_of[key])
                finished(key, run, bar)

        # Two tasks per worker in flight: one running, one ready to go.
        for _ in range(min(len(waiting), 2 * n_workers)):
            submit(1)
        while futures:
            try:
                future = done.get(timeout=1.0)
            except queue.Empty:
                if alive():
                    continue
                # No worker left to run the tasks in flight: they would wait for ever.
                # A task that ended between the wait and that look is in `done`: its
                # runs came back and are recorded, not lost.
                for future in _drained(done):
                    if not future.cancelled():
                        record(future)
                break
            record(future)
            if waiting:
                submit(_batch_size(rates, waiting_costs, n_workers))
        # Left only when the cluster has lost every worker (CLUSTER_LOST): the runs in
        # flight and those never sent.
        lost = [item for batch in futures.values() for item in batch.items()] + waiting
        if futures:
            # Their tasks are given up here, on the scheduler too: none runs later, and
            # their done callbacks run now, not at exit after their executor has closed.
            with contextlib.suppress(Exception):
                client.cancel(list(futures))
        for key, params in lost:
            finished(key, Run(params, None, CLUSTER_LOST), bar)
    finally:
        if bar is not None:
            bar.close()
        if scheduler is not None:
            client.close()
    return n_workers, submitted[0]
