"""What it costs a worker to take the next run of a short sweep, by the way it is taken.

Run:  python benchmarks/sweep_takes.py [--takes 400] [--repeats 3]

A short sweep on a local cluster (``fracrock.sweep.SHARE_ONCE_SECONDS``) is sent as one
task per worker, and each worker takes the next waiting run, longest first, when it has
finished one: no worker idles while runs wait.  The workers must agree on who takes
which run.  This script times each way of agreeing on a 2-worker local cluster started
as ``fracrock.sweep`` starts it: two tasks, one a worker, that take ``--takes`` runs in
all, competing (each take is a run of no work):

* ``list`` (the reference): each task walks a list of its own, no agreement at all;
* ``claim files``: a run is a worker's once it has created the file named by the run's
  index in a folder of the sweep (``os.open(..., O_CREAT | O_EXCL)``: exactly one
  creator succeeds); a worker walks the runs in order and skips those already claimed;
* ``flock counter`` (what ``fracrock.sweep`` does, ``_claimed``): a file holding the
  next index, read and written under ``fcntl.flock``;
* ``dask Queue``: ``distributed.Queue`` on the scheduler, filled by the client, each
  take a ``get`` (a round trip worker -> scheduler -> worker);
* ``dask Lock + Variable``: a counter in a ``distributed.Variable`` read and written
  under a ``distributed.Lock`` (four round trips a take).

Printed for each: the wall microseconds a take waits (median and 90th percentile), the
taking thread's CPU microseconds a take, and the CPU of every process (client,
scheduler, workers) per take beyond the ``list`` reference's.  A scheduler's
``Semaphore`` is left out: it counts leases but hands out no index, so it would need a
``Variable`` as well (the Lock + Variable case).

What it found here (2 cores, load 2.3-2.8 with other jobs, two runs of ``--takes 400
--repeats 3``): a take waits 5-7 us by the flock counter (6-9 us of the thread's CPU),
24-38 us by claim files (34-51 us, plus removing the files), 1.6-3.4 ms by the Queue
(1.1-1.7 ms of all processes' CPU a take) and 7-14 ms by Lock + Variable (4.8-6.1 ms).
Table 3's 25 runs of 4-200 ms so spend under 0.2 ms on their takes by the counter, and
would spend about 30-40 ms of CPU and 40-85 ms of waiting by the Queue.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time
import uuid

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from sweep_speed import tree_cpu  # noqa: E402  (this folder is on sys.path when run as a script)


def _takes(take) -> dict:
    """Call ``take()`` until it returns None; the wall and thread-CPU seconds of each call."""
    walls, cpus, taken = [], [], []
    while True:
        t0, c0 = time.perf_counter(), time.thread_time()
        index = take()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.thread_time() - c0)
        if index is None:
            return dict(walls=walls, cpus=cpus, taken=taken)
        taken.append(index)


def by_list(n: int, worker: int, folder: str, name: str) -> dict:
    mine = iter(range(worker, n, 2))
    return _takes(lambda: next(mine, None))


def by_claim_files(n: int, worker: int, folder: str, name: str) -> dict:
    def claimed():
        for i in range(n):
            try:
                os.close(os.open(os.path.join(folder, str(i)), os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            except FileExistsError:
                continue  # the other worker's
            yield i

    runs = claimed()
    return _takes(lambda: next(runs, None))


def by_flock_counter(n: int, worker: int, folder: str, name: str) -> dict:
    from fracrock.sweep import _claimed

    runs = _claimed(list(range(n)), os.path.join(folder, "counter"))
    return _takes(lambda: next(runs, None))


def by_queue(n: int, worker: int, folder: str, name: str) -> dict:
    from distributed import Queue

    queue = Queue(name)
    queue.qsize()  # the worker's client made and connected before the takes are timed

    def take():
        i = queue.get()
        return None if i < 0 else i

    return _takes(take)


def by_lock_and_variable(n: int, worker: int, folder: str, name: str) -> dict:
    from distributed import Lock, Variable

    lock, counter = Lock(name), Variable(name)
    counter.get()  # the worker's client made before the takes are timed

    def take():
        with lock:
            i = counter.get()
            if i >= n:
                return None
            counter.set(i + 1)
            return i

    return _takes(take)


WAYS = {"list": by_list, "claim files": by_claim_files, "flock counter": by_flock_counter,
        "dask Queue": by_queue, "dask Lock + Variable": by_lock_and_variable}


def measure(client, scratch: str, way: str, n: int) -> dict:
    name = f"takes-{uuid.uuid4().hex}"
    folder = os.path.join(scratch, name)
    os.mkdir(folder)
    from fracrock.sweep import _open_claims

    _open_claims(os.path.join(folder, "counter"))
    if way == "dask Queue":
        from distributed import Queue

        queue = Queue(name, client=client)
        for i in range(n):
            queue.put(i)
        for _ in range(2):
            queue.put(-1)  # one end mark for each worker
    elif way == "dask Lock + Variable":
        from distributed import Variable

        Variable(name, client=client).set(0)
    c0 = tree_cpu()
    futures = client.map(WAYS[way], [n, n], [0, 1], [folder, folder], [name, name], pure=False)
    found = client.gather(futures)
    shutil.rmtree(folder)  # the claim files' removal is this way's cost too
    cpu = tree_cpu() - c0
    taken = sorted(i for f in found for i in f["taken"])
    assert taken == list(range(n)), f"{way}: runs taken {len(taken)} times for {n} runs"
    walls = [w for f in found for w in f["walls"]]
    cpus = [c for f in found for c in f["cpus"]]
    return dict(wall=statistics.median(walls), wall90=statistics.quantiles(walls, n=10)[-1],
                cpu=sum(cpus) / len(cpus), all_cpu=cpu, per_worker=[len(f["taken"]) for f in found])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--takes", type=int, default=400)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    from fracrock.sweep import _local_client, close_local_clusters

    entry = _local_client(2)
    client, scratch = entry["client"], entry["scratch"]
    print(f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f}; {args.takes} takes by 2 workers; "
          f"scratch on {tempfile.gettempdir()}")
    measure(client, scratch, "dask Queue", 10)  # the workers' own clients made before any timing
    measure(client, scratch, "dask Lock + Variable", 10)
    results: dict = {}
    for repeat in range(args.repeats):
        for way in WAYS:
            results.setdefault(way, []).append(measure(client, scratch, way, args.takes))
    reference = [r["all_cpu"] for r in results["list"]]
    for way, rs in results.items():
        extra = [1e6 * (r["all_cpu"] - statistics.median(reference)) / args.takes for r in rs]
        waits = [1e6 * r["wall"] for r in rs]
        print(f"{way:22s} a take waits {min(waits):7.1f}-{max(waits):.1f} us "
              f"(median; 90th percentile {max(r['wall90'] for r in rs) * 1e6:.0f} us), its thread's CPU "
              f"{min(r['cpu'] for r in rs) * 1e6:.1f}-{max(r['cpu'] for r in rs) * 1e6:.1f} us, all processes' CPU "
              f"beyond the list's {min(extra):.0f}-{max(extra):.0f} us a take; runs per worker "
              + ", ".join("/".join(map(str, r["per_worker"])) for r in rs)
              + f"  load {os.getloadavg()[0]:.1f}", flush=True)
    close_local_clusters()


if __name__ == "__main__":
    main()
