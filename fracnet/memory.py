"""Memory pages for the large temporary arrays of a solve.

NumPy asks Linux for transparent huge pages (2 MiB) for every array of 4 MiB or more
(``madvise(MADV_HUGEPAGE)``).  Where the kernel's THP ``defrag`` setting is ``madvise``
(the default of most distributions), each first touch of such a page may stall while
the kernel compacts memory to find 2 MiB of contiguous RAM, and on a machine that has
run for a while that compaction costs more than the pages save.  A steady solve
allocates and frees its big arrays (edge lists, sparse matrices, AMG levels) once or a
few times each, so it pays that price in full.  Measured with ``python -m fracnet solve``
in fresh processes (``/usr/bin/time``, one thread, load 12-14; huge pages on -> off):
dense 1e6-edge DFN, system CPU 0.84-1.06 s -> 0.32-0.37 s, user 3.46-3.70 s ->
3.39-3.57 s; Voronoi 1e6 blocks, system 3.79-3.88 s -> 0.73-0.78 s, user 7.35 s ->
7.47-8.19 s.  Results are bit for bit the same: only the page size changes.

A second cost of the same kind: glibc's ``malloc`` serves every block above its mmap
threshold (at most 32 MiB by default) with a fresh ``mmap`` and gives it back to the
kernel when freed, so each large temporary is paged in (zero-filled by the kernel, one
fault per 4 KiB page) however many times a block of that size was freed before.  A
process that runs one solve and exits can keep freed memory for reuse instead
(:func:`reuse_freed_memory`), which ``fracnet solve`` does when run as a program.
"""

from __future__ import annotations

import contextlib
import sys

__all__ = ["small_pages", "reuse_freed_memory"]


def _madvise_switch():
    """NumPy's switch for its huge-page request, or ``None`` where it has none.

    It is the function behind the ``NUMPY_MADVISE_HUGEPAGE`` environment variable
    (which numpy reads only once, at import); it returns the previous setting.
    """
    try:
        from numpy._core import multiarray
    except ImportError:  # numpy < 2
        from numpy.core import multiarray
    return getattr(multiarray, "_set_madvise_hugepage", None)


@contextlib.contextmanager
def small_pages():
    """Within the block, numpy allocates large arrays on ordinary 4 KiB pages (see the
    module's docstring); the previous setting is restored afterwards."""
    switch = _madvise_switch()
    if switch is None:
        yield
        return
    previous = switch(False)
    try:
        yield
    finally:
        switch(previous)


#: glibc's ``mallopt`` parameters (malloc.h).
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3

#: The mmap thresholds asked for, bytes, in order: 1 GiB, and where glibc refuses it
#: the largest that glibc 2.34 and older accept on 64-bit systems (``HEAP_MAX_SIZE / 2``,
#: 32 MiB; the check is gone from glibc 2.35).
_MMAP_THRESHOLDS = (2**30, 32 * 2**20)


def _mallopt():
    """glibc's ``mallopt`` through ctypes, or ``None`` off Linux or where the process
    has no such symbol (another C library)."""
    import ctypes

    if not sys.platform.startswith("linux"):
        return None
    try:
        # The process's own symbols, which hold libc's (no search for the library).
        # TypeError: ctypes.CDLL(None) on Windows, should the platform test above miss.
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, TypeError):
        return None
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return mallopt


def reuse_freed_memory() -> int:
    """Make glibc's ``malloc`` keep freed memory and serve large blocks from it, for
    the rest of the process; returns the mmap threshold set, bytes (1 GiB; 32 MiB on
    glibc 2.34 and older), or 0 where nothing was changed (off Linux, off glibc, or
    both thresholds refused).

    Blocks up to the threshold come from the heap rather than from their own ``mmap``,
    and the heap is not trimmed, so an array freed by one step of a solve is reused by
    the next without new page faults.  For processes that do one job and exit (the CLI
    run as a program, not :func:`fracnet.cli.main` called from Python): the memory
    freed stays with the process until it ends, which raises its peak by what
    fragmentation leaves unreused, and the setting is process-wide and not undone
    (glibc offers no way to read the previous one).  Measured with ``python -m fracnet
    solve`` on the Voronoi 1e6-block network (one thread, 3 interleaved pairs of fresh
    processes, load 1.6-2.1): page faults 4.5e5 -> 2.8e5, system CPU 0.88-0.94 ->
    0.56-0.61 s, CPU of ``fracnet.solve`` 5.99-6.18 -> 5.72-5.83 s, peak memory 970 ->
    1076-1084 MB.

    The mmap threshold is set first: either setting switches off glibc's adaptive
    thresholds, so the trim threshold is set only once a mmap threshold has taken
    (a refused ``mallopt`` changes nothing).
    """
    mallopt = _mallopt()
    if mallopt is None:
        return 0
    for threshold in _MMAP_THRESHOLDS:
        if mallopt(_M_MMAP_THRESHOLD, threshold):
            break
    else:
        return 0
    # A heap that may grow must not shrink at every free.  glibc accepts any value here.
    mallopt(_M_TRIM_THRESHOLD, 2**31 - 1)
    return threshold
