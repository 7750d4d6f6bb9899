"""The assembly of :func:`fracnet.solve.assemble`, compiled (numba).

A module of its own so that :mod:`fracnet.solve` does not import numba: only a solve
that goes to the multifrontal backend (:mod:`fracnet.direct`), which loads numba
anyway, assembles with this kernel (``fracnet.solve._compiled_assembly`` says when);
every other solve (AMG, qdldl, CHOLMOD, small systems) assembles in numpy and never
starts numba for it (a fresh start costs 0.3 CPU s or more).

Both give the same system, entry for entry: the same row order, the same diagonal and
right-hand side to the bit (each sum taken in the same order as numpy's two
``bincount`` passes: over the edges' first ends, over their second ends, then added),
off-diagonal entries to the bit too except where three or more parallel edges join the
same two nodes (scipy sums duplicates in an unspecified order; two summands commute).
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

import numpy as np
from numba import njit

from .ordering_kernels import morton_codes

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
    if out < indices.shape[0]:
        indices = indices[:out].copy()
        data = data[:out].copy()
    return free_nodes, indptr, indices, data, b
