"""A fill-reducing ordering from the nodes' coordinates: geometric nested dissection.

A sparse Cholesky factorisation ``P A P^T = L L^T`` creates fill in ``L`` wherever a
node is eliminated while two of its neighbours are still there.  *Nested dissection*
(George 1973) orders a graph so that little fill arises: cut the graph in two with a
small set of nodes (a *separator*), order the two halves first, each by the same rule
recursively, and the separator last.  No entry of ``L`` then joins the two halves, and
the dense blocks are confined to the separators.  For a planar graph of ``n`` nodes
it gives ``O(n log n)`` fill (Lipton, Rose, Tarjan 1979), within a constant factor of
the best any ordering achieves on a grid.

A 2D fracture network with its crossings as nodes *is* planar, and its nodes have
coordinates, so a separator can be read off the geometry instead of searched for in
the graph (which is what METIS does, at several times the cost of the factorisation
here): cut the domain by a line, and take one end of each edge that the line cuts.

This module does that for every level at once, with array operations only:

1. Each coordinate is mapped to ``[0, 1)`` by a piecewise-linear fit to its quantiles,
   so that a cut at 1/2 splits the nodes about evenly even where the density varies,
   and quantised to ``BITS`` bits.
2. The bits of the two quantised coordinates are interleaved into one *Morton code*
   per node (the first bit of x, the first of y, the second of x ..., x being the
   longer side of the box).  The first bit says on which side of the cut across x
   through the median the node lies, the second on which side of the cut across y
   through its half, and so on: the first ``k`` bits name the node's cell after ``k``
   cuts, the tree of the dissection.
3. An edge is cut at the level of the highest bit in which its two ends' codes differ.
   One end of it joins that level's separator, unless an end is in a separator of a
   higher level already.  Per cell, the separator is the smallest of three vertex
   covers of the cut edges: all the low side's ends, all the high side's, or a greedy
   cover that prefers ends with several cut edges (:func:`_cover`).  The cuts stop at the depth at which the cells hold
   ``LEAF_NODES`` nodes on average (the coordinates being equalised, about that many
   each); a cell's nodes then keep their Morton order, which keeps neighbours close
   together as more cuts would.
4. The ordering is the post-order of the tree: a cell's nodes, then its separator
   after everything below it.  A node of a separator at level ``k`` gets the key of the
   last cell of its cell's subtree and the depth ``k`` (deeper separators first); nodes
   are sorted by key, stably: a separator's nodes (one key) keep their index order.

The cost is a handful of sorts and passes over nodes and edges, ``O((n + m) log n)``.
Measured on the reduced system of the dense 1e6-edge DFN of ``benchmarks/`` (4.9e5
unknowns, one thread, CPU seconds, 6 interleaved runs at load 3.7, the edges listed
beforehand; ``benchmarks/direct_backends.py FILE --backends production --repeat 6
--ordering``): this ordering 0.20-0.23 s in numpy, 0.13-0.16 s compiled
(``compiled=True``), listing the edges 0.02-0.04 s more (both rise together under
memory contention: 0.26-0.38 and 0.18-0.31 with other tests running, load 2-3).
With CHOLMOD supernodal (figures in :mod:`fracnet.direct`, measured when this code took
0.13-0.16 s, before its separators became vertex covers): CHOLMOD's analysis of the
permuted matrix 0.10 s, against 0.55-0.75 s for CHOLMOD's AMD analysis, for 7 % more
fill than AMD (18.4e6 entries in ``L`` against 17.2e6; 20.2e6 with the side with fewer
ends as the separator, before the greedy cover) and the same factorisation time.
(Stopping the cuts by counting each cell's nodes instead of at a fixed depth cost 0.08 s
more for 1 % less fill; taking the low side of every cut instead of the side with fewer
ends, 0.05 s less for 4 % more fill and a factorisation 0.05 s slower.)
"""

from __future__ import annotations

import numpy as np

__all__ = ["nested_dissection", "matrix_nested_dissection"]

#: Bits per coordinate: 2**20 cells along each axis, far finer than the cells at which
#: the cuts stop (``LEAF_NODES``) on any network of fewer than ~1e12 nodes.
BITS = 20

#: The cuts stop where the cells hold this many nodes on average; their nodes keep
#: their Morton order.  (Measured on the dense DFN, CHOLMOD: 4, 8, 16 and 32 gave the
#: same factorisation time within the scatter of the machine, 128 5 % more fill.)
LEAF_NODES = 8

#: Up to this cut level the ends of a level's cut edges are counted per cell in a table
#: of all ``2**level`` cells (``np.bincount``, no sort); deeper, only the cells that
#: occur are numbered (``np.unique``).  2**22 cells: a 32 MiB table, levels that only
#: networks of more than ~3e7 nodes reach.
MAX_COUNTED_LEVEL = 22

#: How the post-order keys are sorted into the permutation: stably, so that nodes with
#: equal keys keep their index order: every separator node of a cell shares one key
#: (most ties), as do a leaf cell's nodes of equal code.  Why: where the unknowns come numbered
#: in Morton order already (``fracnet.solve`` numbers them so), the keys are sorted
#: runs broken by the separators, which numpy's stable sort (a merge of runs) takes in
#: fewer steps than its default quicksort: 0.022-0.023 against 0.029 CPU s on the dense
#: 1e6-edge DFN's 4.9e5 keys (2 repeats each in one process, load 2.5).
KEY_SORT = "stable"

#: Quantiles of each coordinate that the mapping to [0, 1) interpolates between, and
#: the bins of the uniform grid on which that map is tabulated.
QUANTILES = 256
TABLE = 4096


def _spread_bits_by_shifts(v: np.ndarray) -> np.ndarray:
    """The bits of ``v`` (non-negative, below 2**32) moved to the even positions of a
    uint64 (bit ``i`` to bit ``2 i``), by the usual shift-and-mask steps."""
    v = v.astype(np.uint64)
    for shift, mask in ((16, 0x0000FFFF0000FFFF), (8, 0x00FF00FF00FF00FF), (4, 0x0F0F0F0F0F0F0F0F),
                        (2, 0x3333333333333333), (1, 0x5555555555555555)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


#: Bits spread by one look-up in :func:`_spread_bits`, and the table of all their values.
_SPREAD_BITS = 10
_SPREAD_TABLE = _spread_bits_by_shifts(np.arange(1 << _SPREAD_BITS))


def _spread_bits(v: np.ndarray) -> np.ndarray:
    """The bits of ``v`` (non-negative, below ``2**BITS``) moved to the even positions
    of a uint64 (bit ``i`` to bit ``2 i``): ten bits at a time from a table of 1024
    entries, the same numbers as the shift-and-mask steps of
    :func:`_spread_bits_by_shifts` in fewer passes over the nodes."""
    v = np.asarray(v, dtype=np.int64)
    low = (1 << _SPREAD_BITS) - 1
    spread = _SPREAD_TABLE[v & low]
    for part in range(1, -(-BITS // _SPREAD_BITS)):
        spread |= _SPREAD_TABLE[(v >> (part * _SPREAD_BITS)) & low] << np.uint64(2 * part * _SPREAD_BITS)
    return spread


def _bit_length(v: np.ndarray) -> np.ndarray:
    """Number of significant bits of each uint64 ``v`` below 2**53 (0 for 0)."""
    return np.frexp(v.astype(np.float64))[1].astype(np.int64)


def _equaliser(x: np.ndarray):
    """The map of :func:`_equalised` for the values ``x``: ``(lo, scale, table,
    slope)``, or ``None`` where all values are equal (one cell)."""
    # A random sample (fixed seed: the same ordering every run), not a strided one: the
    # nodes of a lattice numbered row by row would, at a stride that divides the row
    # length, all be sampled from one column.
    if len(x) > 1 << 16:
        x_sample = x[np.random.default_rng(0).integers(0, len(x), 1 << 16)]
    else:
        x_sample = x
    sample = np.sort(x_sample)
    at = np.linspace(0.0, len(sample) - 1, QUANTILES + 1)
    knots = sample[np.round(at).astype(np.int64)]
    # Repeated knots (many equal coordinates) would make np.interp's map a step: keep
    # the first of each, so that the map stays a function of x.
    first = np.concatenate([[True], np.diff(knots) > 0])
    levels = np.linspace(0.0, 1.0, QUANTILES + 1)[first]
    if first.sum() < 2:  # all values equal: one cell
        return None
    knots = knots[first]
    # np.interp would search the knots for every value; on a uniform grid of TABLE
    # bins over [lo, hi], the map tabulated at the bins' edges, the bin of a value is
    # found by arithmetic (the same map to 1/TABLE, 3x faster).
    lo, hi = knots[0], knots[-1]
    table = np.interp(np.linspace(lo, hi, TABLE + 1), knots, levels)
    return float(lo), float(TABLE / (hi - lo)), table, np.diff(table)


def _equalised(x: np.ndarray, bits: int) -> np.ndarray:
    """``x`` mapped monotonically onto the integers ``0 .. 2**bits - 1`` so that equal
    ranges hold about equal numbers of values: linear between ``QUANTILES`` quantiles
    (taken from a sample of at most 2**16 values, enough for quantiles of 1/256)."""
    equaliser = _equaliser(x)
    if equaliser is None:
        return np.zeros(len(x), dtype=np.int64)
    lo, scale, table, slope = equaliser
    t = np.clip((x - lo) * scale, 0.0, TABLE - 1e-9)
    i = t.astype(np.int64)
    u = table[i] + (t - i) * slope[i]
    return np.minimum((u * (1 << bits)).astype(np.int64), (1 << bits) - 1)


def _morton_layout(xy: np.ndarray):
    """``(columns, long_axis, lead)``: the coordinates as contiguous columns, the
    longer side of the box and the number of cuts across it before the cuts alternate
    (see :func:`_morton_codes`)."""
    # Contiguous columns: reductions along axis 0 of an (n, 2) array are slow.
    columns = [np.ascontiguousarray(xy[:, k]) for k in (0, 1)]
    extent = [c.max() - c.min() for c in columns]
    long_axis = 0 if extent[0] >= extent[1] else 1
    long_side, short_side = extent[long_axis], extent[1 - long_axis]
    if short_side > 0:
        lead = int(np.clip(np.round(np.log2(long_side / short_side)), 0, BITS // 2))
    else:  # the nodes lie on a line: the other coordinate gives no cut anyway
        lead = BITS // 2
    return columns, long_axis, lead


def _morton_codes(xy: np.ndarray):
    """``(code, depth)``: each node's Morton code (``depth`` bits) from its equalised
    coordinates, the first cut across the longer side of the box.  A box longer than
    wide by a factor 2**j takes j cuts across its length before the cuts alternate, so
    that the cells stay about square: its codes start with j bits of the long
    coordinate alone."""
    columns, long_axis, lead = _morton_layout(xy)
    along = _equalised(columns[long_axis], BITS)
    across = _equalised(columns[1 - long_axis], BITS) >> lead  # its last `lead` bits dropped
    rest = BITS - lead
    low_along = along & ((1 << rest) - 1)
    code = (
        ((along >> rest).astype(np.uint64) << np.uint64(2 * rest))
        | (_spread_bits(low_along) << np.uint64(1))
        | _spread_bits(across)
    )
    return code, 2 * BITS - lead


def _cover(ends_low, ends_high, low_nodes, high_nodes, cell_low, cell_high, cells, slot):
    """The separator of one level: which of its cut edges' ends join it.

    ``ends_low[e]``, ``ends_high[e]``: the two ends of cut edge ``e``, on the low and the
    high side of its cell's cut; ``low_nodes``, ``high_nodes``: the distinct ends of
    each side, ``cell_low``, ``cell_high`` their cells (``0 .. cells - 1``); ``slot``:
    scratch of one integer per node.  Returns ``(take_low, take_high)``, masks over
    ``low_nodes`` and ``high_nodes``.

    Every cut edge must keep one end in the separator (a *vertex cover* of the cut
    edges).  Per cell, the smallest of three covers is taken: all the low side's ends,
    all the high side's, or a greedy cover that takes, edge by edge, the end with more
    cut edges (ties: the side with fewer ends), then drops the ends whose every cut edge
    is covered by its other end already (first on the low side, then on the high side,
    so that each drop leaves the edges covered).  Where a cut runs along a fracture that
    is crossed by many others, one node of it covers several cut edges, which a whole
    side does not exploit.  Measured on the dense 1e6-edge DFN (CHOLMOD): 20.2e6 -> 18.4e6
    entries in ``L`` (AMD: 17.2e6), 3.3e9 -> 2.5e9 flops (the sum of the squared column
    counts).
    """
    count_low = np.bincount(cell_low, minlength=cells)
    count_high = np.bincount(cell_high, minlength=cells)
    low_gives = count_low <= count_high
    # Each edge's ends as places in low_nodes / high_nodes, and their cut-edge counts.
    slot[low_nodes] = np.arange(len(low_nodes))
    at_low = slot[ends_low]
    slot[high_nodes] = np.arange(len(high_nodes))
    at_high = slot[ends_high]
    degree_low = np.bincount(at_low, minlength=len(low_nodes))[at_low]
    degree_high = np.bincount(at_high, minlength=len(high_nodes))[at_high]
    to_high = (degree_high > degree_low) | ((degree_high == degree_low) & ~low_gives[cell_low[at_low]])
    greedy_low = np.zeros(len(low_nodes), dtype=bool)
    greedy_low[at_low[~to_high]] = True
    greedy_high = np.zeros(len(high_nodes), dtype=bool)
    greedy_high[at_high[to_high]] = True
    # A low end is needed only where one of its edges has its high end out of the cover.
    greedy_low &= np.bincount(at_low, ~greedy_high[at_high], minlength=len(low_nodes)) > 0
    greedy_high &= np.bincount(at_high, ~greedy_low[at_low], minlength=len(high_nodes)) > 0
    count_greedy = (np.bincount(cell_low, greedy_low, minlength=cells)
                    + np.bincount(cell_high, greedy_high, minlength=cells))
    greedy = count_greedy < np.minimum(count_low, count_high)
    take_low = np.where(greedy[cell_low], greedy_low, low_gives[cell_low])
    take_high = np.where(greedy[cell_high], greedy_high, ~low_gives[cell_high])
    return take_low, take_high


def nested_dissection(xy, edges, compiled: bool = False) -> np.ndarray:
    """A nested-dissection ordering of a graph drawn in the plane.

    Parameters
    ----------
    xy : (n, 2) array of float
        Node coordinates (any unit; only their order along each axis matters).
    edges : (m, 2) array of int
        The graph's edges, each once or twice (``(i, j)`` and ``(j, i)``), node
        indices in ``0..n-1``.  Loops ``(i, i)`` are ignored.
    compiled : bool
        Order by the compiled kernel of :mod:`fracnet.ordering_kernels` (numba; the
        same permutation, 0.13-0.16 against 0.20-0.23 CPU s on the dense 1e6-edge
        DFN's system), for callers that have numba loaded anyway.

    Returns
    -------
    perm : (n,) int64 array
        A permutation of ``0..n-1``: ``perm[k]`` is the node eliminated ``k``-th, so
        ``A[perm][:, perm]`` is the matrix to factorise in its natural order.

    Any graph gets a valid permutation; the fill is small where the graph is nearly
    planar and its edges short against the domain (fracture networks, meshes).
    """
    return _dissect(xy, edges, tree=False, compiled=compiled)


def matrix_nested_dissection(xy, A) -> np.ndarray:
    """:func:`nested_dissection` of the graph of the symmetric sparse matrix ``A`` (its
    off-diagonal entries, CSR with both triangles stored; the unknowns at ``xy``), by
    the compiled kernel (:func:`fracnet.ordering_kernels.matrix_dissection_keys`), which
    reads the edges from the matrix itself: the same permutation as
    ``nested_dissection(xy, fracnet.direct._upper_edges(A), compiled=True)``."""
    import scipy.sparse as sp

    A = sp.csr_matrix(A)
    xy = np.asarray(xy, dtype=float)
    n = A.shape[0]
    if A.shape != (n, n) or xy.shape != (n, 2):
        raise ValueError(f"A must be square and xy (n, 2) for its n unknowns, got {A.shape} and {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise ValueError("xy must be finite")
    _check_csr_structure(A)
    if n <= LEAF_NODES:
        return np.arange(n, dtype=np.int64)
    from .ordering_kernels import matrix_dissection_keys

    from .numba_start import kernel_indices

    perm = _compiled(xy, matrix_dissection_keys, *kernel_indices(n, A.indptr, A.indices))
    if perm is None:  # too many cells for the kernel's tables: the numpy code
        from .direct import _upper_edges

        perm = _dissect(xy, _upper_edges(A), tree=False)
    return perm


def _check_csr_structure(A) -> None:
    """Refuse a CSR matrix whose structure the compiled kernel would read outside its
    arrays (it does not check bounds): row pointers that fall somewhere (scipy checks
    only the first and the last), so that a row's entries run past the stored ones, or
    a column index outside ``0..n-1`` (as :func:`nested_dissection` refuses such edges)."""
    n = A.shape[0]
    indptr, indices = A.indptr, A.indices
    if np.any(np.diff(indptr) < 0):
        raise ValueError("A's row pointers (indptr) must not decrease")
    columns = indices[: indptr[-1]]
    if columns.size and (columns.min() < 0 or columns.max() >= n):
        raise ValueError(f"edges refer to nodes outside 0..{n - 1}")


def compiled_morton_arguments(xy):
    """``(arguments, depth)``: the first arguments of the compiled kernels of
    :mod:`fracnet.ordering_kernels` (``morton_codes`` and the dissections) for the
    nodes at ``xy`` (n, 2), n >= 1, i.e. the layout and the equalisation maps of
    :func:`_morton_codes`, and the codes' number of bits."""
    columns, long_axis, lead = _morton_layout(xy)
    empty = (0.0, 1.0, np.zeros(0), np.zeros(0))  # all values equal: one cell
    maps = [_equaliser(columns[k]) or empty for k in (long_axis, 1 - long_axis)]
    arguments = (columns[long_axis], maps[0], columns[1 - long_axis], maps[1], lead, BITS, TABLE,
                 _SPREAD_TABLE, _SPREAD_BITS)
    return arguments, 2 * BITS - lead


def _compiled(xy, kernel, *graph):
    """The permutation of :func:`_dissect` (steps 1-4) by the compiled ``kernel``
    (:mod:`fracnet.ordering_kernels`) given the ``graph`` arrays it reads, or ``None``
    where the cut levels exceed what its tables hold (``MAX_COUNTED_LEVEL``)."""
    arguments, depth = compiled_morton_arguments(xy)
    cuts = min(depth, int(np.ceil(np.log2(max(len(xy) / LEAF_NODES, 1.0)))))
    if cuts - 1 > MAX_COUNTED_LEVEL:
        return None
    from .numba_start import call

    key = call(kernel, *arguments, *graph, cuts, depth)
    # numpy's sort of the same keys as _dissect's: the same permutation, ties included.
    return np.argsort(key, kind=KEY_SORT).astype(np.int64, copy=False)


def dissection_tree(xy, edges):
    """:func:`nested_dissection` with the tree of the dissection: ``(perm, front)``.

    ``front[i]`` names the cell of the tree to which node ``i`` belongs, in heap
    numbering: 1 is the whole domain (its separator is the first cut's), the cells of
    ``c`` are ``2 c`` and ``2 c + 1``, so that ``front >> 1`` is the parent and
    ``bit_length(front) - 1`` the level.  A node of the separator of level ``k`` belongs
    to the cell of level ``k`` it separates; the other nodes to their leaf cell.  Every
    edge joins two nodes of one cell or a node to a node of one of its cell's ancestors
    (what a separator means), which the multifrontal factorisation of
    ``benchmarks/multifrontal_numpy.py`` relies on (and checks).
    """
    return _dissect(xy, edges, tree=True)


def _dissect(xy, edges, tree: bool, compiled: bool = False):
    """The work of :func:`nested_dissection` (``tree`` False: the permutation) and
    :func:`dissection_tree` (True: ``(perm, front)``); ``compiled``: steps 1-4 by
    :func:`fracnet.ordering_kernels.dissection_keys`."""
    xy = np.asarray(xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"xy must have shape (n, 2), got {xy.shape}")
    n = len(xy)
    edges = np.asarray(edges)
    if edges.ndim != 2 or edges.shape[1] != 2:
        raise ValueError(f"edges must have shape (m, 2), got {edges.shape}")
    edges = edges.astype(np.int64, copy=False)
    if edges.size and (edges.min() < 0 or edges.max() >= n):
        raise ValueError(f"edges refer to nodes outside 0..{n - 1}")
    if not np.all(np.isfinite(xy)):
        raise ValueError("xy must be finite")
    if n <= LEAF_NODES:
        perm = np.arange(n, dtype=np.int64)
        return (perm, np.ones(n, dtype=np.int64)) if tree else perm

    if compiled and not tree:
        from .ordering_kernels import dissection_keys

        perm = _compiled(xy, dissection_keys, edges[:, 0].copy(), edges[:, 1].copy())
        if perm is not None:
            return perm

    # 1-2. Morton codes; `depth` cut levels, the bits of a code, level 0 cuts first.
    code, depth = _morton_codes(xy)

    # 3. The level of each cut edge: its ends' codes first differ at bit `high`.
    a, b = edges[:, 0], edges[:, 1]
    differ = code[a] ^ code[b]
    # Cuts stop at the depth where cells hold LEAF_NODES nodes on average: an edge is
    # cut above that depth when its ends' codes differ in one of the first `cuts` bits
    # (one filter for both tests: "cut at all" and "cut above the depth").
    cuts = min(depth, int(np.ceil(np.log2(max(n / LEAF_NODES, 1.0)))))
    deep = np.flatnonzero((differ >> np.uint64(depth - cuts)) != 0)  # once, for three gathers
    a, b, differ = a[deep], b[deep], differ[deep]
    high = _bit_length(differ) - 1
    level = depth - 1 - high
    a_low = ((code[a] >> high.astype(np.uint64)) & np.uint64(1)) == 0
    low, high_side = np.where(a_low, a, b), np.where(a_low, b, a)

    separator = np.full(n, depth, dtype=np.int64)  # depth: in no separator
    by_level = np.argsort(level.astype(np.uint8), kind="stable")  # a radix sort
    level, low, high_side = level[by_level], low[by_level], high_side[by_level]
    bounds = np.searchsorted(level, np.arange(cuts + 1))
    chosen = np.zeros(n, dtype=bool)  # scratch: the distinct ends of one level
    slot = np.zeros(n, dtype=np.int64)  # scratch: each end's place among them
    for k in range(cuts):
        lo, hi = bounds[k], bounds[k + 1]
        if lo == hi:
            continue
        ends_low, ends_high = low[lo:hi], high_side[lo:hi]
        # An edge with an end in a separator already is separated already.
        still = (separator[ends_low] == depth) & (separator[ends_high] == depth)
        ends_low, ends_high = ends_low[still], ends_high[still]
        # The distinct ends on each side, and their cells.
        shift = np.uint64(depth - k)
        chosen[ends_low] = True
        low_nodes = np.flatnonzero(chosen)
        chosen[low_nodes] = False
        chosen[ends_high] = True
        high_nodes = np.flatnonzero(chosen)
        chosen[high_nodes] = False
        cell_low = (code[low_nodes] >> shift).astype(np.int64)
        cell_high = (code[high_nodes] >> shift).astype(np.int64)
        if k <= MAX_COUNTED_LEVEL:
            # The 2**k cells of level k numbered by their prefix: counted directly.
            cells = 1 << k
        else:  # too many cells for a table: number the ones that occur
            cells, index = np.unique(np.concatenate([cell_low, cell_high]), return_inverse=True)
            cells, cell_low, cell_high = len(cells), index[: len(low_nodes)], index[len(low_nodes):]
        take_low, take_high = _cover(ends_low, ends_high, low_nodes, high_nodes, cell_low, cell_high,
                                     cells, slot)
        separator[low_nodes[take_low]] = k
        separator[high_nodes[take_high]] = k

    # 4. Post-order: a separator node of level k takes the last code of its cell's
    # subtree (its cell's prefix followed by ones); ties go deepest first.
    rest = (depth - separator).astype(np.uint64)
    key = ((code >> rest) << rest) | ((np.uint64(1) << rest) - np.uint64(1))
    # depth <= 40 < 64: six bits hold (63 - level) below the key's bits.
    key = (key << np.uint64(6)) | (np.uint64(63) - separator.astype(np.uint64))
    perm = np.argsort(key, kind=KEY_SORT).astype(np.int64, copy=False)
    if not tree:
        return perm
    # The tree: a separator node of level k in the cell of its first k bits, the others
    # in their leaf cell (level `cuts`), numbered 2**level + the cell's bits.
    level = np.minimum(separator, cuts)
    front = (code >> (depth - level).astype(np.uint64)).astype(np.int64) | (np.int64(1) << level)
    return perm, front
