"""numba kernels that build the sparse flow matrix of :mod:`fracnet.solve` and the
prolongators of its AMG hierarchy (:mod:`fracnet.amg`).

The flow matrix is a weighted graph Laplacian: row ``i`` holds the sum of the
conductances meeting at node ``i`` on the diagonal and ``-C_ij`` for every neighbour
``j``.  scipy builds such a matrix from coordinate triplets in three passes (COO ->
CSR, sort the columns of every row, add duplicates), each over the whole matrix; a
graph knows its row lengths beforehand (the node degrees), so one counting pass and
one filling pass suffice, and every row then has only a handful of entries to put in
order (measured, the whole of :func:`fracnet.solve.assemble`, one thread, best of 3
at load 15: dense 1e6-edge DFN of ``benchmarks/fracnet_speed.py`` 0.15 s -> 0.12 s,
Voronoi 1e6 blocks 0.41 s -> 0.37 s; the kernel alone takes 0.06 s on the DFN).  The smoothed prolongator is built the same way, row by
row from the aggregates of a node's neighbours (0.20 s -> 0.13 s on the finest level
of that DFN, strength of connection included).

All kernels keep the column indices of each row sorted and free of duplicates (two
edges joining the same pair of nodes are parallel conductances: they add), which is
what scipy and pyamg expect of a "canonical" CSR matrix.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["laplacian_csr", "smoothed_prolongator", "strong_pattern"]


@njit(cache=True)
def _sort_row(indices, data, start, stop):
    """Insertion sort of one row by column, adding entries with the same column;
    returns the row's new end (rows are short: a node has a few neighbours)."""
    for k in range(start + 1, stop):
        col, val = indices[k], data[k]
        m = k - 1
        while m >= start and indices[m] > col:
            indices[m + 1] = indices[m]
            data[m + 1] = data[m]
            m -= 1
        indices[m + 1] = col
        data[m + 1] = val
    end = start
    for k in range(start, stop):
        if end > start and indices[end - 1] == indices[k]:
            data[end - 1] += data[k]
        else:
            indices[end] = indices[k]
            data[end] = data[k]
            end += 1
    return end


@njit(cache=True)
def _compact(indptr, indices, data, ends):
    """Close the gaps that merged duplicates left between rows (in place)."""
    n = len(indptr) - 1
    write = 0
    for i in range(n):
        start = indptr[i]
        indptr[i] = write
        for k in range(start, ends[i]):
            indices[write] = indices[k]
            data[write] = data[k]
            write += 1
    indptr[n] = write
    return write


@njit(cache=True)
def laplacian_csr(n, j0, j1, conductance, diagonal):
    """CSR arrays of the ``n x n`` Laplacian of the edges ``(j0[e], j1[e])``.

    Parameters
    ----------
    n : int
        Number of unknowns (rows).
    j0, j1 : int arrays, (m,)
        Row indices of the two ends of every edge between two unknowns.
    conductance : float array, (m,)
        Edge conductances, positive; the off-diagonal entries are their negatives.
    diagonal : float array, (n,)
        The diagonal (the sum of the conductances at each node, including those to
        prescribed-pressure nodes, which have no column here).

    Returns
    -------
    indptr, indices, data
        Canonical CSR arrays (sorted columns, no duplicates, diagonal stored).
    """
    indptr = np.empty(n + 1, dtype=j0.dtype)
    count = np.ones(n, dtype=j0.dtype)  # the diagonal
    for e in range(len(j0)):
        count[j0[e]] += 1
        count[j1[e]] += 1
    indptr[0] = 0
    for i in range(n):
        indptr[i + 1] = indptr[i] + count[i]
    nnz = indptr[n]
    indices = np.empty(nnz, dtype=j0.dtype)
    data = np.empty(nnz)
    fill = indptr[:-1].copy()
    for i in range(n):
        indices[fill[i]] = i
        data[fill[i]] = diagonal[i]
        fill[i] += 1
    for e in range(len(j0)):
        a, b, c = j0[e], j1[e], -conductance[e]
        indices[fill[a]] = b
        data[fill[a]] = c
        fill[a] += 1
        indices[fill[b]] = a
        data[fill[b]] = c
        fill[b] += 1
    merged = False
    ends = np.empty(n, dtype=j0.dtype)
    for i in range(n):
        ends[i] = _sort_row(indices, data, indptr[i], indptr[i + 1])
        merged |= ends[i] != indptr[i + 1]
    if merged:
        nnz = _compact(indptr, indices, data, ends)
    return indptr, indices[:nnz], data[:nnz]


@njit(cache=True)
def strong_pattern(indptr, indices, data, theta):
    """Sparsity pattern of the strong connections of a symmetric M-matrix.

    ``j`` is strongly connected to ``i`` when ``|a_ij| >= theta sqrt(a_ii a_jj)``
    (the symmetric strength of Vanek, Mandel and Brezina), the diagonal always.
    Returns CSR ``(indptr, indices)``: aggregation reads the pattern only.
    """
    n = len(indptr) - 1
    diag = np.empty(n)
    for i in range(n):
        diag[i] = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i:
                diag[i] = data[k]
    out_ptr = np.empty(n + 1, dtype=indptr.dtype)
    out_idx = np.empty(len(indices), dtype=indices.dtype)
    write = 0
    out_ptr[0] = 0
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j == i or abs(data[k]) >= theta * np.sqrt(abs(diag[i] * diag[j])):
                out_idx[write] = j
                write += 1
        out_ptr[i + 1] = write
    return out_ptr, out_idx[:write]


@njit(cache=True)
def smoothed_prolongator(indptr, indices, data, aggregate, n_aggregates, candidate, weight):
    """CSR arrays of the smoothed-aggregation prolongator ``P = (I - weight D^-1 A) T``.

    ``T`` is the tentative prolongator of the near-null vector ``candidate`` (``B``,
    the constant on the finest level): ``T[i, J] = B_i / ||B_J||`` when node ``i``
    lies in aggregate ``J`` (``aggregate[i] = J``; -1 leaves the row of ``T`` empty),
    ``B_J`` the part of ``B`` on ``J``: what pyamg's ``fit_candidates`` computes for
    one candidate.  Row ``i`` of ``P`` has an entry for the aggregate of ``i`` and
    for that of every neighbour: one pass over ``A``, where the product ``A @ T`` of
    sparse matrices would go through scipy twice.

    Returns ``(indptr, indices, data, coarse_candidate)``, the last being the
    candidate on the coarse level, ``||B_J||`` (so that ``T`` reproduces ``B``).
    """
    n = len(indptr) - 1
    norm = np.zeros(n_aggregates)
    for i in range(n):
        if aggregate[i] >= 0:
            norm[aggregate[i]] += candidate[i] * candidate[i]
    norm = np.sqrt(norm)
    t = np.zeros(n)
    for i in range(n):
        if aggregate[i] >= 0:
            t[i] = candidate[i] / norm[aggregate[i]]
    p_ptr = np.empty(n + 1, dtype=indptr.dtype)
    p_idx = np.empty(len(indices) + n, dtype=indices.dtype)
    p_data = np.empty(len(indices) + n)
    write = 0
    p_ptr[0] = 0
    for i in range(n):
        start = write
        d = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i:
                d = data[k]
        scale = weight / d
        if aggregate[i] >= 0:
            p_idx[write] = aggregate[i]
            p_data[write] = t[i]
            write += 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if aggregate[j] >= 0:
                p_idx[write] = aggregate[j]
                p_data[write] = -scale * data[k] * t[j]
                write += 1
        write = _sort_row(p_idx, p_data, start, write)
        p_ptr[i + 1] = write
    return p_ptr, p_idx[:write].copy(), p_data[:write].copy(), norm
