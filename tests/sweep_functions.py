"""Run functions for tests/test_sweep.py (module level, so dask workers import them)."""

import time

import numpy as np

from fracrock.sweep import seed_for


def noisy_mean(n: int, scale: float, seed: int | None = None) -> dict:
    """A run with random numbers seeded from its own parameters."""
    rng = np.random.default_rng(seed if seed is not None else seed_for(dict(n=n, scale=scale)))
    sample = scale * rng.standard_normal(n)
    return dict(mean=sample.mean(), std=sample.std(), first=sample[:3])


def fails_for_negative(n: int, scale: float) -> dict:
    if scale < 0:
        raise ValueError(f"scale must be >= 0, got {scale}")
    return noisy_mean(n, scale)


def slow_square(x: int, delay: float) -> dict:
    time.sleep(delay)
    return dict(square=x * x)


def environment_variable(name: str) -> dict:
    """The value of an environment variable in the process that runs this (None if unset)."""
    import os

    return dict(value=os.environ.get(name))


def busy(n: int) -> dict:
    """A run that keeps the CPU busy for a few milliseconds (pure Python)."""
    total = 0
    for i in range(n):
        total += i * i
    return dict(total=total)


def blas_threads() -> dict:
    """The threads OpenBLAS runs in the process that runs this, asked of the OpenBLAS
    library numpy has loaded (None if numpy uses another BLAS), and the environment
    variables that set it."""
    import ctypes
    import os

    threads = None
    with open("/proc/self/maps") as f:
        paths = sorted({line.split()[-1] for line in f if "openblas" in line.split()[-1].lower()})
    for path in paths:
        library = ctypes.CDLL(path)
        for name in ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads64_", "openblas_get_num_threads"):
            if hasattr(library, name):
                threads = int(getattr(library, name)())
                break
    return dict(threads=threads, variables={name: os.environ.get(name) for name in
                                            ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "NUMBA_NUM_THREADS")})


def dask_setting(key: str) -> dict:
    """A dask configuration value in the process that runs this."""
    import dask

    return dict(value=dask.config.get(key))


def frozen_objects(i: int = 0, delay: float = 0.0) -> dict:
    """How many objects the garbage collector has been told to leave alone (gc.freeze)
    in the process that runs this, and its pid (``i`` only tells runs apart; ``delay``
    seconds of sleep first, so that a worker taking runs as it gets free leaves the
    next one to another).  Sleeps first: the pid is that of the process that sleeps."""
    import gc
    import os

    time.sleep(delay)
    return dict(frozen=gc.get_freeze_count(), pid=os.getpid())


def dies_once(x: int, marker: str) -> dict:
    """``x * x``, but the first call (no file at ``marker`` yet) creates the file and
    kills its process at once, as a crash in compiled code would: the sweep must run
    it again elsewhere."""
    import os

    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return dict(square=x * x, pid=os.getpid())


def logged_square(x: int, delay: float, log: str) -> dict:
    """``x * x`` after ``delay`` seconds of sleep, and a line ``x`` appended to the file
    ``log`` when done: which runs the workers really ran, whatever came back."""
    time.sleep(delay)
    with open(log, "a") as f:
        f.write(f"{x}\n")
    return dict(square=x * x)


def square_or_die(x: int, delay: float = 0.0, die: bool = False) -> dict:
    """``x * x`` after ``delay`` seconds of sleep, or, with ``die``, its process killed
    every time, as a crash in compiled code would, after 0.2 s: a run that kills at once
    the worker just started again for it can beat the worker's report to its nanny,
    and dask then closes that nanny for good (the sweep then reports CLUSTER_LOST)."""
    import os

    if die:
        time.sleep(0.2)
        os._exit(1)
    time.sleep(delay)
    return dict(square=x * x)


def tagged_square(x: int, delay: float, log: str, tag_file: str) -> dict:
    """``x * x`` and the text of the file ``tag_file`` read as the run starts, after
    ``delay`` seconds of sleep; a line ``tag x`` appended to ``log`` when done.  The tag
    tells apart two sweeps of the same parameters that ran with different files."""
    with open(tag_file) as f:
        tag = f.read()
    time.sleep(delay)
    with open(log, "a") as f:
        f.write(f"{tag} {x}\n")
    return dict(square=x * x, tag=tag)


def logged_warm() -> None:
    """A sweep's warm-up that appends the pid of the process that runs it to the file
    named by $FRACROCK_TEST_WARM_LOG (set before the workers start): how many times
    each worker was warmed."""
    import os

    with open(os.environ["FRACROCK_TEST_WARM_LOG"], "a") as f:
        f.write(f"{os.getpid()}\n")


#: :func:`logged_warm` by another name, as a package re-exports a function of one of its
#: modules (``dem.lab.warm_kernels`` is ``dem.lab.run.warm_kernels``).
reexported_logged_warm = logged_warm
