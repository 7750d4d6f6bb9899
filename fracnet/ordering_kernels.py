"""The geometric nested dissection of :mod:`fracnet.ordering`, compiled (numba).

A module of its own so that :mod:`fracnet.ordering` does not import numba: the
multifrontal backend (:mod:`fracnet.direct`), which loads numba anyway, orders by this
kernel; the other backends (CHOLMOD, SuperLU), which do not, by the numpy code.  Both
give the same permutation (tests/fracnet/test_fixed_costs.py checks it): the same
Morton codes, bit for bit, the same separators, the same sort keys.

Why: the numpy code makes ~30 passes over the nodes and edges, several per cut level,
each a temporary array.  Here they are a handful of loops.  Measured on the dense
1e6-edge DFN's reduced system (4.9e5 unknowns, CPU s, one thread; the figures of
:mod:`fracnet.ordering`): the whole :func:`fracnet.ordering.nested_dissection` 0.20-0.23
in numpy, 0.13-0.16 with this kernel (load 3.7; at load 5, 0.08 of 0.14 was the kernel,
numpy's sort of the keys 0.04, the equalisation maps 0.01), plus 0.02 the first time in
a process from numba's cache, 6.5 s once where the cache is empty.  The loops are bound
by memory latency (the nodes of a cell lie anywhere in memory), which is why the
per-node scratch arrays have small types.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _quantised(x, lo, scale, table, slope, size, bits):
    """One value of :func:`fracnet.ordering._equalised`, the same arithmetic."""
    t = (x - lo) * scale
    t = min(max(t, 0.0), size - 1e-9)
    i = np.int64(t)
    u = table[i] + (t - i) * slope[i]
    q = np.int64(u * (1 << bits))
    return min(q, (1 << bits) - 1)


@njit(cache=True, inline="always")
def _spread(v, spread_table, spread_bits, parts):
    """:func:`fracnet.ordering._spread_bits` of one value."""
    low = (1 << spread_bits) - 1
    out = spread_table[v & low]
    for part in range(1, parts):
        out |= spread_table[(v >> (part * spread_bits)) & low] << np.uint64(2 * part * spread_bits)
    return out


@njit(cache=True)
def dissection_keys(along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
                    spread_bits, a, b, cuts, depth):
    """The sort keys of :func:`fracnet.ordering._dissect` (its steps 1-4; ``argsort``
    of them is the permutation) for the graph of the edges ``a[e]``-``b[e]``: see
    :func:`_keys`."""
    return _keys(along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
                 spread_bits, a, b, cuts, depth)


@njit(cache=True)
def matrix_dissection_keys(along_x, along_map, across_x, across_map, lead, bits, table_size,
                           spread_table, spread_bits, indptr, indices, cuts, depth):
    """:func:`dissection_keys` for the graph of a symmetric matrix in CSR form
    (``indptr``, ``indices``), its edges read from the entries above the diagonal, row by
    row: the edges that ``fracnet.direct._upper_edges`` lists, in its order, so the same
    keys.  Why a kernel of its own: listing them in numpy (five passes over the entries
    and two copies) took 0.04-0.07 CPU s on the dense 1e6-edge DFN's system, this loop
    a few ms, and one compiled call is loaded from numba's cache, not two."""
    n = indptr.shape[0] - 1
    m = 0
    for i in range(n):
        for p in range(indptr[i], indptr[i + 1]):
            if indices[p] > i:
                m += 1
    a = np.empty(m, np.int64)
    b = np.empty(m, np.int64)
    e = 0
    for i in range(n):
        for p in range(indptr[i], indptr[i + 1]):
            if indices[p] > i:
                a[e] = i
                b[e] = indices[p]
                e += 1
    return _keys(along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
                 spread_bits, a, b, cuts, depth)


@njit(cache=True)
def morton_codes(along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
                 spread_bits):
    """Each node's Morton code, :func:`fracnet.ordering._morton_codes` with the same
    arithmetic (the same codes, bit for bit), from the arguments that :func:`_keys`
    takes (see there)."""
    n = along_x.shape[0]
    lo_a, scale_a, table_a, slope_a = along_map
    lo_c, scale_c, table_c, slope_c = across_map
    rest = bits - lead
    parts = -(-bits // spread_bits)
    code = np.empty(n, np.uint64)
    for i in range(n):
        along = _quantised(along_x[i], lo_a, scale_a, table_a, slope_a, table_size, bits) if table_a.size else 0
        across = _quantised(across_x[i], lo_c, scale_c, table_c, slope_c, table_size, bits) if table_c.size else 0
        across >>= lead
        low_along = along & ((1 << rest) - 1)
        code[i] = ((np.uint64(along >> rest) << np.uint64(2 * rest))
                   | (_spread(low_along, spread_table, spread_bits, parts) << np.uint64(1))
                   | _spread(across, spread_table, spread_bits, parts))
    return code


@njit(cache=True)
def _keys(along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
          spread_bits, a, b, cuts, depth):
    """The sort keys of :func:`fracnet.ordering._dissect` (its steps 1-4; ``argsort``
    of them is the permutation).

    ``along_x``, ``across_x``: the coordinates along the long and the short side;
    ``*_map``: ``(lo, scale, table, slope)`` of :func:`fracnet.ordering._equaliser`
    (``table`` empty: all values equal); ``a``, ``b``: the edges' ends; ``cuts``,
    ``depth``: as there.  Cells of up to ``2**(cuts - 1)`` per level are counted in
    tables (the caller keeps ``cuts - 1`` within ``MAX_COUNTED_LEVEL``)."""
    n = along_x.shape[0]
    code = morton_codes(along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
                        spread_bits)

    # The cut edges by level (counting sort, edges in their order within a level),
    # each as its low and its high end.
    m = a.shape[0]
    level = np.full(m, -1, np.int64)
    per_level = np.zeros(cuts + 1, np.int64)
    above = np.uint64(depth - cuts)
    for e in range(m):
        differ = code[a[e]] ^ code[b[e]]
        if (differ >> above) != 0:
            high = math.frexp(float(differ))[1] - 1
            level[e] = depth - 1 - high
            per_level[level[e] + 1] += 1
    start = np.cumsum(per_level)
    low = np.empty(start[cuts], np.int64)
    high_side = np.empty(start[cuts], np.int64)
    cell = np.empty(start[cuts], np.int64)  # the edge's cell at its level
    fill = start[:cuts].copy()
    for e in range(m):
        k = level[e]
        if k < 0:
            continue
        high = np.uint64(depth - 1 - k)
        if (code[a[e]] >> high) & np.uint64(1) == 0:
            low[fill[k]], high_side[fill[k]] = a[e], b[e]
        else:
            low[fill[k]], high_side[fill[k]] = b[e], a[e]
        cell[fill[k]] = np.int64(code[a[e]] >> (high + np.uint64(1)))
        fill[k] += 1

    # Per level, the separator: as fracnet.ordering._cover.  A node lies on one side of
    # its cell's cut, so one scratch entry per node serves both sides.
    # Small types: these are read at random, and fit in the caches so.
    separator = np.full(n, depth, np.int8)
    degree = np.zeros(n, np.int32)  # cut edges at the node
    greedy = np.zeros(n, np.bool_)
    needed = np.zeros(n, np.bool_)
    cells = 1 << max(cuts - 1, 0)
    count_low = np.zeros(cells, np.int64)
    count_high = np.zeros(cells, np.int64)
    count_greedy = np.zeros(cells, np.int64)
    ends = np.empty(n, np.int64)  # the distinct low ends, then the high ends, of a level
    end_cell = np.empty(n, np.int64)
    keep = np.empty(start[cuts], np.bool_)
    for k in range(cuts):
        n_low = 0
        for q in range(start[k], start[k + 1]):
            i, j = low[q], high_side[q]
            keep[q] = separator[i] == depth and separator[j] == depth
            if keep[q]:
                if degree[i] == 0:
                    ends[n_low] = i
                    end_cell[n_low] = cell[q]
                    n_low += 1
                    count_low[cell[q]] += 1
                degree[i] += 1
        n_ends = n_low
        for q in range(start[k], start[k + 1]):
            if keep[q]:
                j = high_side[q]
                if degree[j] == 0:
                    ends[n_ends] = j
                    end_cell[n_ends] = cell[q]
                    n_ends += 1
                    count_high[cell[q]] += 1
                degree[j] += 1
        # Greedy cover: each edge to the end with more cut edges (ties: the side with
        # fewer ends), then the ends not needed dropped, low side first.
        for q in range(start[k], start[k + 1]):
            if keep[q]:
                i, j = low[q], high_side[q]
                c = cell[q]
                low_gives = count_low[c] <= count_high[c]
                if degree[j] > degree[i] or (degree[j] == degree[i] and not low_gives):
                    greedy[j] = True
                else:
                    greedy[i] = True
        for q in range(start[k], start[k + 1]):
            if keep[q] and not greedy[high_side[q]]:
                needed[low[q]] = True
        for t in range(n_low):
            i = ends[t]
            greedy[i] = greedy[i] and needed[i]
        for q in range(start[k], start[k + 1]):
            if keep[q] and not greedy[low[q]]:
                needed[high_side[q]] = True
        for t in range(n_low, n_ends):
            j = ends[t]
            greedy[j] = greedy[j] and needed[j]
        for t in range(n_ends):
            if greedy[ends[t]]:
                count_greedy[end_cell[t]] += 1
        # Per cell the smallest of the greedy cover, the low side and the high side.
        for t in range(n_ends):
            i = ends[t]
            c = end_cell[t]
            low_gives = count_low[c] <= count_high[c]
            if count_greedy[c] < min(count_low[c], count_high[c]):
                take = greedy[i]
            else:
                take = low_gives if t < n_low else not low_gives
            if take:
                separator[i] = k
        for t in range(n_ends):  # scratch cleared for the next level
            i = ends[t]
            c = end_cell[t]
            count_low[c] = count_high[c] = count_greedy[c] = 0
            degree[i] = 0
            greedy[i] = needed[i] = False

    # Post-order keys: a separator node of level k takes the last code of its cell's
    # subtree, ties deepest first (six bits of 63 - level below).
    key = np.empty(n, np.uint64)
    for i in range(n):
        r = np.uint64(depth - separator[i])
        kk = ((code[i] >> r) << r) | ((np.uint64(1) << r) - np.uint64(1))
        key[i] = (kk << np.uint64(6)) | (np.uint64(63) - np.uint64(separator[i]))
    return key
