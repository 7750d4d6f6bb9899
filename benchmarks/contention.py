"""What two cores of this machine give: one process alone against two side by side.

Run:  python benchmarks/contention.py [--repeats 3] [--seconds 1.5]

A sweep on 2 workers can at best run twice as fast as on one, and only if two runs
side by side each go as fast as one run alone.  They do not when the two cores share
something the runs need: one physical core (the two vCPUs of a VM may be hyperthreads
of one core), a cache, memory bandwidth, or a host busy with other machines (the
hypervisor then "steals" time, counted in /proc/stat).  Four kernels measure it:

* ``compute``: a numba loop of dependent floating-point operations on registers
  (nothing shared but the core itself);
* ``spmv, in cache``: scipy's CSR product with the 5-point Laplacian of a 140 x 140
  grid (19,600 rows, the size of paper 1's largest Voronoi networks; 1.4 MB, fits in
  the 4 MB L2 of one core);
* ``stream``: the triad ``a = b + s c`` on arrays of 20 M doubles (480 MB, far beyond
  every cache: memory bandwidth);
* ``voronoi solve``: paper 1's own run, a 10212-block network generated and solved
  (``fracnet.papers.voronoi_flow``).

Each kernel is repeated for about ``--seconds`` in one process alone, then in two
processes started together (a barrier), alone again, and so on ``--repeats`` times
(interleaved, so that a change of the machine's load hits both).  Printed per kernel:
CPU seconds of one repetition (``time.thread_time``: this thread's own, whatever else
runs) alone and side by side, and the throughput of two processes over one, by CPU
seconds (``2 x alone / side by side``: what a sweep can gain if nothing else runs) and
by wall seconds (meaningful on a quiet machine only).  Also the load and the steal
time of the run.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

import numpy as np

KERNELS = ("compute", "spmv, in cache", "stream", "voronoi solve")


def _steal_ticks() -> int:
    """Clock ticks the hypervisor gave to other machines (all CPUs), from /proc/stat."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
        return int(fields[8])
    except (OSError, IndexError, ValueError):
        return 0


def _make_kernel(name: str):
    """The kernel ``name`` as a function of no arguments, warmed up (compiled, arrays
    allocated), so that only the work is timed."""
    if name == "compute":
        from numba import njit

        @njit(cache=False)
        def chain(n):
            # A dependent chain of multiply-adds and a division: the core's latency,
            # no memory traffic.
            x = 1.0
            for i in range(n):
                x = x * 1.0000001 + 1e-9
                x = x / 1.00000005
            return x

        chain(10)
        return lambda: chain(20_000_000)
    if name == "spmv, in cache":
        import scipy.sparse as sp

        m = 140
        one_d = sp.diags([-np.ones(m - 1), 2 * np.ones(m), -np.ones(m - 1)], [-1, 0, 1])
        A = (sp.kron(sp.eye(m), one_d) + sp.kron(one_d, sp.eye(m))).tocsr()
        x = np.random.default_rng(0).random(A.shape[0])

        def spmv():
            y = x
            for _ in range(400):
                y = A @ x
            return y

        spmv()
        return spmv
    if name == "stream":
        n = 20_000_000
        a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)

        def triad():
            for _ in range(4):
                np.multiply(c, 3.0, out=a)
                np.add(a, b, out=a)
            return a

        triad()
        return triad
    if name == "voronoi solve":
        from fracnet.papers import voronoi_flow, warm_kernels

        warm_kernels()
        return lambda: voronoi_flow(0.1, 0.1, 10212, "x", seed=0)
    raise ValueError(f"unknown kernel {name!r}; expected one of {KERNELS}")


def _repeat(name: str, seconds: float, barrier, queue) -> None:
    """In a fresh process: repeat the kernel for about ``seconds`` after the barrier;
    put (CPU seconds per repetition, wall seconds per repetition) on the queue."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    kernel = _make_kernel(name)
    if barrier is not None:
        barrier.wait()
    reps, c0, w0 = 0, time.thread_time(), time.perf_counter()
    while time.perf_counter() - w0 < seconds:
        kernel()
        reps += 1
    queue.put(((time.thread_time() - c0) / reps, (time.perf_counter() - w0) / reps))


def measure(name: str, processes: int, seconds: float) -> list[tuple[float, float]]:
    """Per-repetition (CPU, wall) seconds of each of ``processes`` processes running
    the kernel at the same time."""
    context = mp.get_context("spawn")
    queue = context.Queue()
    barrier = context.Barrier(processes) if processes > 1 else None
    workers = [context.Process(target=_repeat, args=(name, seconds, barrier, queue)) for _ in range(processes)]
    for w in workers:
        w.start()
    out = [queue.get() for _ in workers]
    for w in workers:
        w.join()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=1.5, help="length of one measurement per process")
    parser.add_argument("--kernels", nargs="+", default=list(KERNELS), choices=KERNELS)
    args = parser.parse_args()
    os.environ.update(NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    print(f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f} at the start")
    ticks = os.sysconf("SC_CLK_TCK")
    for name in args.kernels:
        alone, pair, t0, steal0 = [], [], time.perf_counter(), _steal_ticks()
        for _ in range(args.repeats):
            alone += measure(name, 1, args.seconds)
            pair += measure(name, 2, args.seconds)
        elapsed = time.perf_counter() - t0
        steal = (_steal_ticks() - steal0) / ticks / (os.cpu_count() or 1) / elapsed
        cpu_alone = np.array([c for c, _ in alone])
        cpu_pair = np.array([c for c, _ in pair])
        wall_alone = np.array([w for _, w in alone])
        wall_pair = np.array([w for _, w in pair])
        # Throughput of two processes over one: each of the two does one repetition per
        # `pair` seconds, one alone per `alone` seconds.
        by_cpu = 2 * np.median(cpu_alone) / np.median(cpu_pair)
        by_wall = 2 * np.median(wall_alone) / np.median(wall_pair)
        unit, scale = ("ms", 1e3)
        print(f"{name:15s} CPU per repetition: alone {scale * cpu_alone.min():.1f}-{scale * cpu_alone.max():.1f} {unit}, "
              f"side by side {scale * cpu_pair.min():.1f}-{scale * cpu_pair.max():.1f} {unit}; "
              f"2 processes / 1: {by_cpu:.2f}x by CPU, {by_wall:.2f}x by wall; "
              f"steal {100 * steal:.0f} %, load {os.getloadavg()[0]:.2f}", flush=True)


if __name__ == "__main__":
    main()
