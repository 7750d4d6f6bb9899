"""Neighbour search: a cell list builds a Verlet list with a skin.

Pairs closer than ``r_i + r_j + skin`` are listed (``j > i``, rows stored CSR-like:
``start[i]:start[i+1]`` indexes ``neighbour``).  The list stays valid until some disc has
moved more than half the skin since it was built, so it is rebuilt only then.  When it
is rebuilt, the shear-force history of every pair that is still listed is carried over.

The list is also read the other way round: :func:`incoming_pairs` gives, for each
disc ``j``, the list positions ``k`` of the pairs ``(i, j)`` with ``i < j`` (CSR
again), so that a disc can gather the forces of all its pairs without two threads
ever adding to the same disc (and, on one thread, each pair knows where in that
order its second disc reads it).
"""

from __future__ import annotations

import types

import numpy as np
from numba import njit, prange

__all__ = ["build_verlet_list", "build_verlet_list_threads", "drop_pairs", "pair_rows", "incoming_pairs", "verlet_pairs"]


@njit(cache=True)
def _row(i, x, radius, skin, head, nxt, cx, cy, nx, ny, out, at):
    """The number of listed pairs ``(i, j > i)`` of disc ``i`` (the cells around its
    own); with ``at >= 0`` they are also written to ``out[at:]``, sorted.  Each disc's
    row is found, and written, on its own: the discs can be scanned in any order, on
    any thread, and give the same list."""
    count = 0
    for gy in range(max(cy[i] - 1, 0), min(cy[i] + 2, ny)):
        for gx in range(max(cx[i] - 1, 0), min(cx[i] + 2, nx)):
            j = head[gy * nx + gx]
            while j >= 0:
                if j > i:
                    dx = x[j, 0] - x[i, 0]
                    dy = x[j, 1] - x[i, 1]
                    reach = radius[i] + radius[j] + skin
                    if dx * dx + dy * dy < reach * reach:
                        if at >= 0:
                            out[at + count] = j
                        count += 1
                j = nxt[j]
    if at >= 0:
        # Sorted (makes the carry-over a merge and the order reproducible): an
        # insertion sort in place, as the rows are short (a few pairs); np.sort made a
        # new array per row, a third of the rebuild's time (measured).
        for a in range(at + 1, at + count):
            j = out[a]
            b = a - 1
            while b >= at and out[b] > j:
                out[b + 1] = out[b]
                b -= 1
            out[b + 1] = j
    return count


def _build_verlet_list(x, radius, skin, old_start, old_neighbour, old_shear):
    """Verlet list of discs ``x`` (n, 2) and the shear history carried from the old one.

    Returns ``(start, neighbour, shear)``.  The two loops over the discs (count the rows;
    fill them and carry the history over) are ``prange`` loops, each disc writing
    only its own row: compiled with threads (:data:`build_verlet_list_threads`, for the
    threaded step, whose rebuilds would otherwise run on one thread) or without
    (:func:`build_verlet_list`), the same list.
    """
    n = x.shape[0]
    rmax = 0.0
    xmin, ymin, xmax, ymax = np.inf, np.inf, -np.inf, -np.inf
    for i in range(n):
        rmax = max(rmax, radius[i])
        xmin, xmax = min(xmin, x[i, 0]), max(xmax, x[i, 0])
        ymin, ymax = min(ymin, x[i, 1]), max(ymax, x[i, 1])
    cell = 2.0 * rmax + skin
    nx = int((xmax - xmin) / cell) + 1
    ny = int((ymax - ymin) / cell) + 1
    # Linked cell lists: head of each cell, next disc in the same cell.  Arrays are
    # made empty and filled in plain loops: compiled with threads, numba makes each
    # np.ones or np.zeros a parallel loop of its own (a fork and join of the threads
    # each, measured with parallel_diagnostics), and only the two loops over the
    # discs are worth one.
    head = np.empty(nx * ny, dtype=np.int64)
    for c in range(nx * ny):
        head[c] = -1
    nxt = np.empty(n, dtype=np.int64)
    cx = np.empty(n, dtype=np.int64)
    cy = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx[i] = int((x[i, 0] - xmin) / cell)
        cy[i] = int((x[i, 1] - ymin) / cell)
        c = cy[i] * nx + cx[i]
        nxt[i] = head[c]
        head[c] = i
    # Two passes: count, then fill.
    count = np.empty(n, dtype=np.int64)
    nothing = np.empty(0, dtype=np.int64)
    for i in prange(n):
        count[i] = _row(i, x, radius, skin, head, nxt, cx, cy, nx, ny, nothing, -1)
    start = np.empty(n + 1, dtype=np.int64)
    start[0] = 0
    for i in range(n):
        start[i + 1] = start[i] + count[i]
    neighbour = np.empty(start[n], dtype=np.int64)
    shear = np.empty(start[n])
    carry = old_start.shape[0] == n + 1
    for i in prange(n):  # fill the row, then carry its history over (one parallel loop, not two)
        _row(i, x, radius, skin, head, nxt, cx, cy, nx, ny, neighbour, start[i])
        for k in range(start[i], start[i + 1]):
            shear[k] = 0.0
        if carry:
            a, a_end = old_start[i], old_start[i + 1]
            for k in range(start[i], start[i + 1]):
                j = neighbour[k]
                while a < a_end and old_neighbour[a] < j:
                    a += 1
                if a < a_end and old_neighbour[a] == j:
                    shear[k] = old_shear[a]
    return start, neighbour, shear


def _named(kernel, suffix, **options):
    """``kernel`` compiled by numba under its own name (``kernel_suffix``), so that
    numba's disk cache keeps a threaded and a serial form apart."""
    f = types.FunctionType(kernel.__code__, kernel.__globals__, kernel.__name__ + suffix, kernel.__defaults__,
                           kernel.__closure__)
    f.__qualname__ = kernel.__qualname__ + suffix
    f.__doc__ = kernel.__doc__
    return njit(cache=True, **options)(f)


build_verlet_list = _named(_build_verlet_list, "", parallel=False)
build_verlet_list.__doc__ = _build_verlet_list.__doc__
#: :func:`build_verlet_list` with its loops over the discs on threads.
build_verlet_list_threads = _named(_build_verlet_list, "_threads", parallel=True)


@njit(cache=True)
def drop_pairs(start, neighbour, shear, drop_start, drop_neighbour):
    """The Verlet list without the pairs of ``drop`` (CSR, rows sorted, ``j > i``: the
    pairs whose model replaces the default contact, e.g. smooth joints).  A merge of
    two sorted rows per disc, done only at rebuilds.  Returns ``(start, neighbour,
    shear)``."""
    n = start.shape[0] - 1
    keep = np.ones(neighbour.shape[0], dtype=np.bool_)
    for i in range(n):
        a, a_end = drop_start[i], drop_start[i + 1]
        for k in range(start[i], start[i + 1]):
            while a < a_end and drop_neighbour[a] < neighbour[k]:
                a += 1
            if a < a_end and drop_neighbour[a] == neighbour[k]:
                keep[k] = False
    new_start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        count = 0
        for k in range(start[i], start[i + 1]):
            if keep[k]:
                count += 1
        new_start[i + 1] = new_start[i] + count
    return new_start, neighbour[keep], shear[keep]


def pair_rows(n: int, i: np.ndarray, j: np.ndarray):
    """Pairs ``(i, j)`` (``i < j``) as a CSR of sorted rows: ``(start, neighbour)``."""
    order = np.lexsort((j, i))
    start = np.zeros(n + 1, dtype=np.int64)
    np.add.at(start, np.asarray(i, dtype=np.int64) + 1, 1)
    return np.cumsum(start), np.asarray(j, dtype=np.int64)[order]


@njit(cache=True)
def incoming_pairs(start, neighbour):
    """The transpose of the half list: ``(in_start, in_pair)`` with
    ``in_pair[in_start[j]:in_start[j + 1]]`` the positions ``k`` in ``neighbour`` of
    the pairs whose second disc is ``j``, in increasing ``k`` (a fixed order, so that
    the sums over them are the same bits for any thread count)."""
    n = start.shape[0] - 1
    in_start = np.zeros(n + 1, dtype=np.int64)
    for k in range(neighbour.shape[0]):
        in_start[neighbour[k] + 1] += 1
    for j in range(n):
        in_start[j + 1] += in_start[j]
    fill = in_start[:n].copy()
    in_pair = np.empty(neighbour.shape[0], dtype=np.int64)
    for k in range(neighbour.shape[0]):
        j = neighbour[k]
        in_pair[fill[j]] = k
        fill[j] += 1
    return in_start, in_pair


def verlet_pairs(start: np.ndarray, neighbour: np.ndarray) -> np.ndarray:
    """The listed pairs as an (k, 2) array ``(i, j)``."""
    i = np.repeat(np.arange(len(start) - 1), np.diff(start))
    return np.column_stack([i, neighbour])
