"""Geometric nested dissection (fracnet/ordering.py) and its use by the CHOLMOD backend."""

import sys
import types

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

import fracnet as fn
from fracnet import direct
from fracnet.direct import available_backends, factorize
from fracnet.ordering import LEAF_NODES, dissection_tree, nested_dissection

INSTALLED = available_backends()


def shuffled_grid(nx, ny, seed=0):
    """An ``nx`` x ``ny`` grid graph, nodes numbered at random: ``(xy, edges)``."""
    index = np.arange(nx * ny).reshape(nx, ny)
    edges = np.concatenate([
        np.column_stack([index[:, :-1].ravel(), index[:, 1:].ravel()]),
        np.column_stack([index[:-1].ravel(), index[1:].ravel()]),
    ])
    xy = np.column_stack([np.repeat(np.arange(nx), ny), np.tile(np.arange(ny), nx)]).astype(float)
    new_name = np.random.default_rng(seed).permutation(nx * ny)
    moved = np.empty_like(xy)
    moved[new_name] = xy
    return moved, new_name[edges]


def laplacian(n, edges, shift=1.0):
    """Graph Laplacian plus ``shift`` on the diagonal (definite), CSR."""
    A = sp.coo_matrix((-np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    A = (A + A.T).tocsr()
    return (A + sp.diags(shift - np.asarray(A.sum(axis=1)).ravel())).tocsr()


def fill(A, perm=None, spec="NATURAL"):
    """Entries of the Cholesky factor of ``A[perm][:, perm]``: SuperLU without pivoting
    in symmetric mode computes the same ``L`` (up to the diagonal scaling), so its
    entry count is the fill of the ordering (``perm`` None: SuperLU's own ``spec``)."""
    B = A if perm is None else A[perm][:, perm]
    lu = spla.splu(sp.csc_matrix(B), permc_spec=spec, diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))
    return lu.L.nnz


def is_permutation(p, n):
    return p.shape == (n,) and np.array_equal(np.sort(p), np.arange(n))


def test_dissection_tree_nests_every_edge_and_is_post_ordered():
    """``dissection_tree`` returns ``nested_dissection``'s permutation and a tree in
    which every edge joins a cell's front to itself or to an ancestor's separator (the
    definition of a separator), and every cell comes after its whole subtree in the
    permutation (a post-order).  A separator that missed a cut edge, or separator nodes
    named as nodes of a leaf cell (tried: an edge then joins two sibling cells), break
    the first; an ordering that put a separator before its cell's nodes, the second."""
    xy, edges = shuffled_grid(60, 45, seed=3)
    perm, front = dissection_tree(xy, edges)
    assert np.array_equal(perm, nested_dissection(xy, edges))
    level = np.frexp(front.astype(float))[1] - 1
    assert level.max() >= 6  # several levels of cuts, not one cell
    a, b = edges[:, 0], edges[:, 1]
    outer, inner = np.where(level[a] <= level[b], a, b), np.where(level[a] <= level[b], b, a)
    shift = level[inner] - level[outer]
    assert np.all(front[inner] >> shift == front[outer])
    # Post-order: each node comes after every node of a descendant cell.
    position = np.empty(len(perm), dtype=np.int64)
    position[perm] = np.arange(len(perm))
    strictly_outer = shift > 0
    assert np.all(position[outer[strictly_outer]] > position[inner[strictly_outer]])


def test_orders_a_grid_with_nested_dissection_fill():
    """On a k x k grid a band ordering (reverse Cuthill-McKee) fills ~k^3 = n^1.5
    entries, nested dissection ~n log n (George 1973): at k = 80 the dissection
    measured 0.44 of RCM's fill and 1.23 of minimum degree's (SuperLU's MMD).  The
    bounds leave room for either without letting a band-like ordering pass."""
    xy, edges = shuffled_grid(80, 80)
    A = laplacian(80 * 80, edges)
    perm = nested_dissection(xy, edges)
    assert is_permutation(perm, 80 * 80)
    nd = fill(A, perm)
    assert nd < 0.6 * fill(A, csgraph.reverse_cuthill_mckee(A, symmetric_mode=True))
    assert nd < 1.4 * fill(A, spec="MMD_AT_PLUS_A")


def test_long_domain_is_cut_across_its_length_first():
    """A 160 x 40 grid: cut first across x, twice, then alternately, the cells stay
    square; measured 1.35x minimum degree's fill (1.63x with strictly alternating
    cuts).  The transposed grid gets the same fill: the rule picks the long axis."""
    xy, edges = shuffled_grid(160, 40)
    A = laplacian(160 * 40, edges)
    along_x = fill(A, nested_dissection(xy, edges))
    along_y = fill(A, nested_dissection(xy[:, ::-1], edges))
    assert along_x < 1.5 * fill(A, spec="MMD_AT_PLUS_A")
    assert along_y == pytest.approx(along_x, rel=0.02)


@pytest.mark.parametrize("case", ["equal points", "on a line", "tiny", "no edges", "loops and repeats"])
def test_degenerate_inputs_give_a_permutation(case):
    rng = np.random.default_rng(1)
    n = 200
    xy = rng.random((n, 2))
    edges = rng.integers(0, n, (600, 2))
    if case == "equal points":
        xy[:] = 0.5
    elif case == "on a line":
        xy[:, 1] = 3.0
    elif case == "tiny":
        n, xy, edges = LEAF_NODES, xy[:LEAF_NODES], edges[:0]
    elif case == "no edges":
        edges = edges[:0]
    else:
        edges = np.concatenate([edges, edges[:, ::-1], np.column_stack([np.arange(n), np.arange(n)])])
    assert is_permutation(nested_dissection(xy, edges), n)


@pytest.mark.parametrize("compiled", [False, True])
def test_nodes_with_equal_keys_keep_their_order(compiled):
    """The post-order keys are sorted stably (``fracnet.ordering.KEY_SORT``): nodes at
    the same point with no cut edge between them have equal keys, and keep their
    order.  600 nodes at 4 points of the unit square, numbered at random, no edges (no
    separators: each node's key is its point's code): the permutation lists the points'
    nodes point by point, each point's in increasing index order.  numpy's default
    quicksort leaves ties in an order of its own on arrays this long (it fails here)."""
    rng = np.random.default_rng(5)
    points = np.array([[0.1, 0.1], [0.9, 0.1], [0.1, 0.9], [0.9, 0.9]])
    at = rng.integers(0, 4, 600)
    perm = nested_dissection(points[at], np.zeros((0, 2), dtype=np.int64), compiled=compiled)
    assert is_permutation(perm, 600)
    starts = np.flatnonzero(np.diff(at[perm])) + 1
    assert len(starts) == 3  # four runs: one per point
    for run in np.split(perm, starts):
        assert len(set(at[run])) == 1
        assert np.all(np.diff(run) > 0)


def test_a_ladder_numbered_at_random_is_ordered_along_its_length():
    """A 400 x 3 ladder: a band ordering along it is the best there is (RCM finds it,
    fill 4792, as minimum degree); the random numbering fills 5x that.  The
    dissection follows the geometry: measured 1.69x (separators of 3 nodes at every
    level, where a band needs none)."""
    xy, edges = shuffled_grid(400, 3)
    A = laplacian(400 * 3, edges)
    band = fill(A, csgraph.reverse_cuthill_mckee(A, symmetric_mode=True))
    assert fill(A) > 4 * band
    assert fill(A, nested_dissection(xy, edges)) < 2 * band


def test_bad_input():
    with pytest.raises(ValueError, match="xy"):
        nested_dissection(np.zeros((5, 3)), np.zeros((0, 2), dtype=int))
    with pytest.raises(ValueError, match="edges"):
        nested_dissection(np.zeros((5, 2)), np.zeros((4, 3), dtype=int))
    with pytest.raises(ValueError, match="outside"):
        nested_dissection(np.zeros((5, 2)), np.array([[0, 5]]))
    with pytest.raises(ValueError, match="finite"):
        nested_dissection(np.full((20, 2), np.nan), np.array([[0, 1]]))
    with pytest.raises(ValueError, match="coordinates"):
        factorize(laplacian(4, np.array([[0, 1], [1, 2], [2, 3]])), "superlu", coordinates=np.zeros((3, 2)))


def _grid_matrix(nx=30, ny=30):
    """A grid's Laplacian-like CSR matrix (both triangles and the diagonal) and its
    nodes' coordinates: large enough to reach the compiled kernel."""
    xy = np.stack(np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij"), -1).reshape(-1, 2)
    idx = np.arange(nx * ny).reshape(nx, ny)
    edges = np.vstack([np.c_[idx[:-1].ravel(), idx[1:].ravel()], np.c_[idx[:, :-1].ravel(), idx[:, 1:].ravel()]])
    return xy, laplacian(nx * ny, edges).tocsr()


@pytest.mark.parametrize("column", [10**7, 900, -1])
def test_matrix_dissection_refuses_a_column_index_outside_the_matrix(column):
    """``matrix_nested_dissection`` gives its compiled kernel (which reads the matrix
    without bounds checks) only a structure inside its arrays: a column index far
    outside (it crashed the process), one past the end (read beyond the node tables) or
    negative (silently dropped) is refused as ``nested_dissection`` refuses such edges."""
    from fracnet.ordering import matrix_nested_dissection

    xy, A = _grid_matrix()
    assert np.array_equal(np.sort(matrix_nested_dissection(xy, A)), np.arange(len(xy)))
    A.indices[A.indices.argmax()] = column
    with pytest.raises(ValueError, match=r"outside 0\.\.899"):
        matrix_nested_dissection(xy, A)


def test_matrix_dissection_refuses_row_pointers_that_fall():
    """A row pointer beyond the stored entries in the middle of ``indptr`` (scipy checks
    only its first and last; the kernel would read past ``indices``) is refused too."""
    from fracnet.ordering import matrix_nested_dissection

    xy, A = _grid_matrix()
    A.indptr[1] = 10**9
    with pytest.raises(ValueError, match="indptr"):
        matrix_nested_dissection(xy, A)


solve_module = sys.modules["fracnet.solve"]


def network_system(net):
    """The reduced flow matrix of ``net`` between its left and right sides (dead ends
    peeled, as ``fracnet.solve`` does), its right-hand side and its unknowns'
    coordinates."""
    fixed, value, source = solve_module._boundary_arrays(net, {"left": 1.0, "right": 0.0}, None)
    _, active = solve_module._system_nodes(net, fixed)
    c = fn.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, active)
    return A / A.diagonal().mean(), b / A.diagonal().mean(), net.nodes[free]


def lattice_system(k=30):
    """The reduced flow matrix of a k x k lattice between its left and right sides,
    its right-hand side and its unknowns' coordinates."""
    return network_system(fn.gallery.lattice(k, k))


@pytest.mark.parametrize("backend", INSTALLED)
def test_coordinates_change_the_ordering_not_the_solution(backend):
    A, b, xy = lattice_system()
    plain = factorize(A, backend).solve(b)
    factor = factorize(A, backend, coordinates=xy)
    assert np.allclose(factor.solve(b), plain, rtol=0, atol=1e-12 * np.abs(plain).max())
    # qdldl orders by AMD whatever it is given; the lattice is regular.
    assert factor.ordering == ("amd" if backend == "qdldl" else "geometric")
    assert factorize(A, backend).ordering == {"cholmod": "amd", "qdldl": "amd", "superlu": "colamd",
                                              "multifrontal": "rcm"}[backend]


def test_large_regular_systems_go_to_the_geometric_backends_without_cholmod(monkeypatch):
    """Without CHOLMOD, on regular graphs, the multifrontal backend (where numba is
    installed, from direct.MULTIFRONTAL_MIN_UNKNOWNS on) or SuperLU (without numba,
    from direct.SUPERLU_GEOMETRIC_MIN_UNKNOWNS on), both in the geometric ordering,
    beat qdldl's AMD; below, and on irregular graphs, qdldl stays."""
    A, b, xy = lattice_system()
    n = A.shape[0]
    for hidden, threshold, expected in ((False, "MULTIFRONTAL_MIN_UNKNOWNS", "multifrontal"),
                                        (True, "SUPERLU_GEOMETRIC_MIN_UNKNOWNS", "superlu")):
        if hidden:
            monkeypatch.setitem(sys.modules, "numba", None)  # as where numba is missing
        monkeypatch.setattr(direct, threshold, n)
        assert direct.geometric_backend("qdldl", A, xy) == expected
        assert direct.geometric_backend("superlu", A, xy) == expected
        assert direct.geometric_backend("qdldl", A) == "qdldl"  # no coordinates
        assert direct.geometric_backend("cholmod", A, xy) == "cholmod"
        monkeypatch.setattr(direct, threshold, n + 1)
        assert direct.geometric_backend("qdldl", A, xy) == "qdldl"
        net = fn.random_dfn([fn.FractureSet(intensity=60, length=0.1)], (0, 1, 0, 1), seed=3)
        monkeypatch.setattr(direct, threshold, 1)
        assert direct.geometric_backend("qdldl", laplacian(net.n_nodes, net.edges), net.nodes) == "qdldl"


def fake_cholmod(monkeypatch, calls):
    """A stand-in for scikit-sparse whose ``cholesky`` records its arguments and solves
    with SuperLU, so that the geometric path (permute, factorise, permute back) is
    tested whether or not scikit-sparse is installed."""

    class CholmodNotPositiveDefiniteError(Exception):
        pass

    def cholesky(A, mode="supernodal", ordering_method="amd"):
        calls.append((A.copy(), ordering_method))
        lu = spla.splu(sp.csc_matrix(A), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                       options=dict(SymmetricMode=True))
        return lu.solve

    fake = types.ModuleType("sksparse.cholmod")
    fake.cholesky, fake.CholmodNotPositiveDefiniteError = cholesky, CholmodNotPositiveDefiniteError
    monkeypatch.setitem(sys.modules, "sksparse", types.ModuleType("sksparse"))
    monkeypatch.setitem(sys.modules, "sksparse.cholmod", fake)


def test_cholmod_path_factorises_the_permuted_matrix_and_permutes_back(monkeypatch):
    calls = []
    fake_cholmod(monkeypatch, calls)
    A, b, xy = lattice_system()
    factor = factorize(A, "cholmod", coordinates=xy)
    (passed, ordering), = calls
    perm = factor._perm
    assert ordering == "natural" and factor.ordering == "geometric" and is_permutation(perm, A.shape[0])
    assert abs(passed - A[perm][:, perm]).max() == 0  # exactly P A P^T, by a gather
    # Its fill is that of nested dissection, well below the lattice's numbering's.
    assert fill(sp.csr_matrix(passed)) < 0.7 * fill(A)
    x = factor.solve(b)
    assert np.linalg.norm(A @ x - b) <= 1e-12 * np.linalg.norm(b)


def test_irregular_graphs_keep_amd(monkeypatch):
    """A DFN (tips, T-junctions, chains) is far from regular: CHOLMOD orders it by AMD
    even with coordinates (GEOMETRIC_MIN_REGULAR_FRACTION)."""
    calls = []
    fake_cholmod(monkeypatch, calls)
    net = fn.random_dfn([fn.FractureSet(intensity=60, length=0.1)], (0, 1, 0, 1), seed=3)
    A = laplacian(net.n_nodes, net.edges)
    assert direct.regular_fraction(A) < direct.GEOMETRIC_MIN_REGULAR_FRACTION
    assert factorize(A, "cholmod", coordinates=net.nodes).ordering == "amd"
    assert calls[0][1] == "amd"


def test_separator_is_a_vertex_cover_smaller_than_either_side():
    """One cell, cut into a low and a high side by cut edges forming two stars: high
    node 10 joined to low nodes 0-4, low node 5 joined to high nodes 11-15.  Each side
    holds 6 distinct ends, so taking a whole side costs 6 separator nodes; the two
    centres cover all ten edges.  Whatever is taken must cover every cut edge."""
    from fracnet.ordering import _cover

    ends_low = np.array([0, 1, 2, 3, 4, 5, 5, 5, 5, 5])
    ends_high = np.array([10, 10, 10, 10, 10, 11, 12, 13, 14, 15])
    low_nodes, high_nodes = np.unique(ends_low), np.unique(ends_high)
    zero = np.zeros  # one cell, number 0
    take_low, take_high = _cover(ends_low, ends_high, low_nodes, high_nodes,
                                 zero(len(low_nodes), dtype=np.int64), zero(len(high_nodes), dtype=np.int64),
                                 1, np.zeros(16, dtype=np.int64))
    separator = set(low_nodes[take_low]) | set(high_nodes[take_high])
    assert all(a in separator or b in separator for a, b in zip(ends_low, ends_high))
    assert separator == {5, 10}


def test_separator_covers_every_cut_edge_on_a_random_graph():
    """Random bipartite cut edges in several cells: the separator covers them all and
    is never larger, per cell, than the smaller side's distinct ends."""
    from fracnet.ordering import _cover

    rng = np.random.default_rng(3)
    cells, per_cell = 5, 40
    cell_of = np.repeat(np.arange(cells), per_cell)  # nodes 0..199 low, 200..399 high
    edges_cell = rng.integers(0, cells, 300)
    ends_low = edges_cell * per_cell + rng.integers(0, per_cell, 300)
    ends_high = cells * per_cell + edges_cell * per_cell + rng.integers(0, per_cell, 300)
    low_nodes, high_nodes = np.unique(ends_low), np.unique(ends_high)
    cell_low, cell_high = cell_of[low_nodes], cell_of[high_nodes - cells * per_cell]
    take_low, take_high = _cover(ends_low, ends_high, low_nodes, high_nodes, cell_low, cell_high,
                                 cells, np.zeros(2 * cells * per_cell, dtype=np.int64))
    separator = set(low_nodes[take_low]) | set(high_nodes[take_high])
    assert all(a in separator or b in separator for a, b in zip(ends_low, ends_high))
    for c in range(cells):
        size = np.sum(take_low[cell_low == c]) + np.sum(take_high[cell_high == c])
        assert size <= min(np.sum(cell_low == c), np.sum(cell_high == c))


def test_regular_voronoi_system_is_ordered_whole_not_eliminated_first(monkeypatch):
    """A Voronoi network (96 % of its nodes of degree 3) is regular; the star-mesh
    elimination of its degree-3 nodes would leave a graph of mixed degrees that the
    geometric ordering no longer takes.  Where the backend orders geometrically, the
    direct solve skips the elimination: the factorised system is the whole one, in
    the geometric ordering, and its pressures are those of the eliminated system's
    solve (both exact up to rounding: the same linear system)."""
    calls = []
    fake_cholmod(monkeypatch, calls)
    monkeypatch.setattr(direct, "CHOLMOD_MIN_UNKNOWNS", 1)
    net = fn.voronoi_joints(1.0, 1.0, blocks=1500, seed=2)
    A, b, xy = network_system(net)
    assert direct.is_regular(A) and solve_module._geometric(A, xy, "cholmod")
    x, _, _, _ = solve_module._direct(A, b, xy)
    (passed, ordering), = calls
    assert passed.shape == A.shape and ordering == "natural"
    # The eliminated system (what a backend without the geometric ordering gets).
    A_F, reduce, back, kept = solve_module._eliminate_sparse_nodes(A)
    assert kept is not None and not direct.is_regular(A_F)
    x_eliminated = back(spla.spsolve(sp.csc_matrix(A_F), reduce(b)), b)
    assert np.abs(x - x_eliminated).max() <= 1e-10 * np.abs(x).max()
    # qdldl below SuperLU's threshold keeps the elimination.
    assert not solve_module._geometric(A, xy, "qdldl")


def test_spread_bits_by_table_equals_shift_and_mask():
    """The table look-up moves bit i of every value below 2**BITS to bit 2 i, exactly
    as the shift-and-mask steps do (and bit by bit as defined)."""
    from fracnet.ordering import BITS, _spread_bits, _spread_bits_by_shifts

    v = np.concatenate([np.random.default_rng(5).integers(0, 1 << BITS, 10_000), [0, 1, (1 << BITS) - 1]])
    spread = _spread_bits(v)
    assert spread.dtype == np.uint64
    assert np.array_equal(spread, _spread_bits_by_shifts(v))
    bits = (v[:, None] >> np.arange(BITS)) & 1
    assert np.array_equal(spread, (bits.astype(np.uint64) << (2 * np.arange(BITS, dtype=np.uint64))).sum(axis=1))
