"""The geometric nested dissection of :mod:`fracnet.ordering` and the assembly of
:func:`fracnet.solve.assemble`, compiled (numba).

A module of its own so that :mod:`fracnet.ordering` and :mod:`fracnet.solve` do not
import numba: the multifrontal backend (:mod:`fracnet.direct`), which loads numba
anyway, orders by this module's kernels and its solves assemble by
:func:`reduced_system` (``fracnet.solve._compiled_assembly`` says when); the other
backends (CHOLMOD, SuperLU, qdldl, AMG) and small systems, which do not, by the numpy
code, and never start numba for it (a fresh start costs 0.3 CPU s or more).  The two
kernels share :func:`morton_codes`, and live in one file for that reason: numba's cache
does not track a compiled function defined in another module, so a cached caller
elsewhere would keep running the old Morton codes after an edit here.

**The dissection.**  Both give the same permutation (tests/fracnet/test_fixed_costs.py
checks it): the same Morton codes, bit for bit, the same separators, the same sort keys.

Why: the numpy code makes ~30 passes over the nodes and edges, several per cut level,
each a temporary array.  Here they are a handful of loops.  Measured on the dense
1e6-edge DFN's reduced system (4.9e5 unknowns, CPU s, one thread; the figures of
:mod:`fracnet.ordering`): the whole :func:`fracnet.ordering.nested_dissection` 0.20-0.23
in numpy, 0.13-0.16 with this kernel (load 3.7; at load 5, 0.08 of 0.14 was the kernel,
numpy's sort of the keys 0.04, the equalisation maps 0.01), plus 0.02 the first time in
a process from numba's cache, 6.5 s once where the cache is empty.  The loops are bound
by memory latency (the nodes of a cell lie anywhere in memory), which is why the
per-node scratch arrays have small types.

**The assembly.**  :func:`reduced_system` and the numpy assembly give the same system,
entry for entry: the same row order, the same diagonal and right-hand side to the bit
(each sum taken in the same order as numpy's two ``bincount`` passes: over the edges'
first ends, over their second ends, then added), off-diagonal entries to the bit too
except where three or more parallel edges join the same two nodes (scipy sums
duplicates in an unspecified order; two summands commute).
``tests/fracnet/test_fixed_costs.py`` checks it.

Why: in numpy the assembly is a dozen passes over the edges and a conversion from
coordinates to CSR, which sorts 2.9e6 entries and sums duplicates, and the Morton order
of the rows two more sorts.  Here it is one pass over the nodes' coordinates for their
Morton codes, a radix sort of them, three passes over the edges (their rows gathered,
the sums, the entries) and a sort of each row's few entries in place.  Measured on the
dense 1e6-edge DFN (4.9e5 unknowns, CPU s of ``assemble``, numba imported and the kernel
loaded, one thread, 3 alternating repeats in one process, load 2-3): numpy 0.36-0.38,
compiled 0.27-0.28; of the kernel's 0.19-0.26 s the Morton codes take 0.02, their sort
0.03 (numpy's stable argsort of the same codes 0.04-0.06).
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


# Every cached kernel calling morton_codes must live in this file (numba's cache misses edits elsewhere).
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


# The assembly of fracnet.solve.assemble (see the module's docstring).

#: Bits of the Morton codes sorted per pass of :func:`_stable_order`: 2**8 buckets,
#: whose counts and write positions stay in the processor's first-level cache.
#: Measured on 4.9e5 Morton codes of 40 bits (CPU s, one thread, load ~2): 8 bits
#: 0.027-0.031, 10 0.050-0.053, 11 0.044-0.048, 14 0.049-0.055; numpy's stable
#: argsort 0.062.
RADIX_BITS = 8

#: :func:`reduced_system`'s row of a prescribed-pressure node, and of a node outside
#: the system (a peeled dead end).
FIXED = -1
OUT = -2


@njit(cache=True)
def _stable_order(code, depth):
    """``np.argsort(code, kind="stable")`` of codes below ``2**depth``: a least
    significant digit radix sort, ``RADIX_BITS`` bits per pass (5 passes for the
    40-bit codes of a square domain).  Stable, as each pass is."""
    n = code.shape[0]
    key, key_next = code.copy(), np.empty(n, np.uint64)
    order, order_next = np.arange(n), np.empty(n, np.int64)
    buckets = 1 << RADIX_BITS
    mask = np.uint64(buckets - 1)
    start = np.empty(buckets, np.int64)
    shift = 0
    while shift < depth:
        start[:] = 0
        for i in range(n):
            start[(key[i] >> np.uint64(shift)) & mask] += 1
        total = 0
        for d in range(buckets):
            count = start[d]
            start[d] = total
            total += count
        for i in range(n):
            d = (key[i] >> np.uint64(shift)) & mask
            key_next[start[d]] = key[i]
            order_next[start[d]] = order[i]
            start[d] += 1
        key, key_next = key_next, key
        order, order_next = order_next, order
        shift += RADIX_BITS
    return order


@njit(cache=True)
def reduced_system(edges, conductance, fixed, value, source, active, candidates, n_nodes, spatial,
                   along_x, along_map, across_x, across_map, lead, bits, table_size, spread_table,
                   spread_bits, depth):
    """``(free_nodes, indptr, indices, data, b)``: the free nodes in row order, and
    :func:`fracnet.solve.assemble`'s ``A`` (CSR, canonical: each row's columns
    sorted, duplicates summed; int32 indices) and ``b``, row ``k`` the node
    ``free_nodes[k]``.

    ``edges`` (m, 2) int64; ``conductance`` (m,), m^3/(Pa s); ``fixed``, ``active``
    (n,) bool: prescribed pressure, in the system (dead ends peeled); ``value``
    (n,) Pa; ``source`` (n,) m^3/s; ``candidates``: the free nodes, in increasing
    order (int64).  With ``spatial`` the rows follow the Morton order of the free
    nodes (:func:`fracnet.direct.spatial_order`, the same permutation), whose
    coordinates and equalisation maps ``along_x ... spread_bits`` are the arguments of
    :func:`fracnet.ordering_kernels.morton_codes` (their first node at ``candidates[0]``,
    as :func:`fracnet.ordering.compiled_morton_arguments` gives them), ``depth`` the
    codes' bits; else the rows follow ``candidates``.  The caller keeps the number of
    stored entries below 2**31 (int32 indices)."""
    free_nodes = candidates
    if spatial:
        code = morton_codes(along_x, along_map, across_x, across_map, lead, bits, table_size,
                            spread_table, spread_bits)
        free_nodes = candidates[_stable_order(code, depth)]
    nf = free_nodes.shape[0]
    m = edges.shape[0]
    # Each node's row, FIXED for a prescribed pressure in the system, OUT for a node
    # outside it (a peeled dead end); then each edge's two rows, gathered in one pass.
    # Why: the accumulations below then find their addresses in a sequential array,
    # not behind a second random read (node -> row -> sum), which stalls on memory:
    # 0.19-0.20 CPU s against 0.26-0.29 for the kernel on the dense 1e6-edge DFN.
    row = np.full(n_nodes, OUT, np.int32)
    for i in range(n_nodes):
        if fixed[i] and active[i]:
            row[i] = FIXED
    for k in range(nf):
        row[free_nodes[k]] = k
    row_0 = np.empty(m, np.int32)
    row_1 = np.empty(m, np.int32)
    for e in range(m):
        row_0[e] = row[edges[e, 0]]
        row_1[e] = row[edges[e, 1]]
    # The diagonal, the right-hand side and the length of each row, each sum over the
    # first ends in edge order, then over the second ends (as numpy's bincounts, so
    # that the bits agree).
    diagonal_0 = np.zeros(nf)
    diagonal_1 = np.zeros(nf)
    b_0 = np.zeros(nf)
    b_1 = np.zeros(nf)
    length = np.ones(nf, np.int64)  # the diagonal entry
    for e in range(m):
        ri, rj = row_0[e], row_1[e]
        if ri == OUT or rj == OUT:  # an edge to a peeled dead end: no part
            continue
        c = conductance[e]
        if ri >= 0:
            diagonal_0[ri] += c
            if rj >= 0:
                length[ri] += 1
                length[rj] += 1
            else:  # a known pressure moves to the right-hand side
                b_0[ri] += c * value[edges[e, 1]]
        if rj >= 0:
            diagonal_1[rj] += c
            if ri < 0:
                b_1[rj] += c * value[edges[e, 0]]
    indptr = np.zeros(nf + 1, np.int64)
    for k in range(nf):
        indptr[k + 1] = indptr[k] + length[k]
    # Each row's entries: the off-diagonal ones in edge order, then its diagonal.
    indices = np.empty(indptr[nf], np.int32)
    data = np.empty(indptr[nf])
    fill = indptr[:nf].copy()
    for e in range(m):
        ri, rj = row_0[e], row_1[e]
        if ri >= 0 and rj >= 0:
            c = -conductance[e]
            p = fill[ri]
            indices[p] = rj
            data[p] = c
            fill[ri] = p + 1
            q = fill[rj]
            indices[q] = ri
            data[q] = c
            fill[rj] = q + 1
    b = np.empty(nf)
    for k in range(nf):
        indices[fill[k]] = k
        data[fill[k]] = diagonal_0[k] + diagonal_1[k]
        b[k] = (source[free_nodes[k]] + b_0[k]) + b_1[k]
    # Each row sorted by column (a few entries: insertion sort) and its duplicates
    # (parallel edges) summed, the rows moved down over the space the merges free.
    out = 0
    start = 0
    for k in range(nf):
        end = indptr[k + 1]
        for p in range(start + 1, end):
            column, entry = indices[p], data[p]
            q = p - 1
            while q >= start and indices[q] > column:
                indices[q + 1] = indices[q]
                data[q + 1] = data[q]
                q -= 1
            indices[q + 1] = column
            data[q + 1] = entry
        indptr[k] = out
        for p in range(start, end):
            if out > indptr[k] and indices[out - 1] == indices[p]:
                data[out - 1] += data[p]
            else:
                indices[out] = indices[p]
                data[out] = data[p]
                out += 1
        start = end
    indptr[nf] = out
    # Where parallel edges were merged, the entries' leading part, as views: copies
    # would page in 35 MB afresh on the dense 1e6-edge DFN (2 parallel edges) for the
    # few entries they leave out.
    return free_nodes, indptr, indices[:out], data[:out], b
