"""The O(n) steps around the solvers (dead-end peeling, assembly, elimination,
ordering), each against the straightforward implementation it replaced, or an exact
property, on networks built to have every case (trees, stars, lone edges, long chains,
kept leaves)."""

import sys

import numpy as np
import pytest
import scipy.sparse as sp

import fracnet as fn
from fracnet import Network, gallery

solve_module = sys.modules["fracnet.solve"]


def _dangling_trees_by_full_passes(network, keep, max_rounds=50):
    """The previous peeling: every round passes over all the edges."""
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    alive = np.ones(network.n_edges, dtype=bool)
    deg = np.bincount(network.edges.ravel(), minlength=network.n_nodes)
    rounds = []
    for _ in range(max_rounds):
        leaf = (deg == 1) & ~keep
        drop = alive & (leaf[e0] ^ leaf[e1])
        if not drop.any():
            break
        rounds.append((np.where(leaf[e0[drop]], e0[drop], e1[drop]), np.where(leaf[e0[drop]], e1[drop], e0[drop])))
        alive[drop] = False
        deg -= np.bincount(network.edges[drop].ravel(), minlength=network.n_nodes)
    return rounds, deg


def _forest_network(seed):
    """A random graph with everything the peeling meets: a connected core, trees and
    long chains hanging from it, stars whose every arm is a leaf, lone edges, and
    edges listed in a shuffled order (both orientations)."""
    rng = np.random.default_rng(seed)
    edges = [(i, (i + 1) % 40) for i in range(40)] + [(i, (i + 7) % 40) for i in range(0, 40, 3)]
    n = 40
    for _ in range(60):  # trees: each new node hangs from an earlier one
        edges.append((int(rng.integers(0, n)), n))
        n += 1
    for length in (3, 55, 80):  # chains, two longer than the rounds allowed
        previous = int(rng.integers(0, 40))
        for _ in range(length):
            edges.append((previous, n))
            previous, n = n, n + 1
    for arms in (1, 2, 5):  # stars apart from the rest (1 arm: a lone edge)
        centre = n
        edges += [(centre, centre + 1 + k) for k in range(arms)]
        n += arms + 1
    edges = np.array(edges)
    flip = rng.random(len(edges)) < 0.5
    edges[flip] = edges[flip][:, ::-1]
    edges = edges[rng.permutation(len(edges))]
    nodes = rng.random((n, 2))
    return Network(nodes=nodes, edges=edges, aperture=1e-4, length=np.ones(len(edges)))


@pytest.mark.parametrize("seed", range(4))
def test_dead_end_peeling_matches_the_full_pass_version(seed):
    """Same rounds (children and parents in the same order) and the same degrees left
    as the version that scanned every edge each round, with some leaves kept (as
    pressure nodes are), and with the round limit reached on the long chains."""
    net = _forest_network(seed)
    keep = np.zeros(net.n_nodes, dtype=bool)
    keep[np.random.default_rng(seed).integers(0, net.n_nodes, 12)] = True
    for rounds_allowed in (50, 3):
        new, new_degree = solve_module._dangling_trees(net, keep, rounds_allowed)
        old, old_degree = _dangling_trees_by_full_passes(net, keep, rounds_allowed)
        assert len(new) == len(old) > 2
        for (child, parent), (child_old, parent_old) in zip(new, old):
            np.testing.assert_array_equal(child, child_old)
            np.testing.assert_array_equal(parent, parent_old)
        np.testing.assert_array_equal(new_degree, old_degree)


def test_dead_end_peeling_leaves_no_leaf_but_lone_edges():
    """Once peeling ends below the round limit, every node left with one edge is kept
    or the partner of another such node (a lone edge, left for the components test)."""
    net = _forest_network(7)
    keep = np.zeros(net.n_nodes, dtype=bool)
    rounds, degree = solve_module._dangling_trees(net, keep, max_rounds=1000)
    peeled = np.zeros(net.n_nodes, dtype=bool)
    for child, _ in rounds:
        peeled[child] = True
    leaf = np.flatnonzero((degree == 1) & ~peeled)
    e = net.edges[~(peeled[net.edges[:, 0]] | peeled[net.edges[:, 1]])]
    lone = e[(degree[e[:, 0]] == 1) & (degree[e[:, 1]] == 1)]
    assert len(leaf) == 2 and set(leaf) == set(lone.ravel())


def _lattice_with_holes(nx, ny, seed):
    """A jittered lattice with a tenth of its edges removed, a few nodes on top of
    each other (equal Morton codes: ties in the sort), and its edges shuffled."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
    xy = np.column_stack([x.ravel(), 3.0 * y.ravel()]) + 0.3 * rng.random((nx * ny, 2))
    xy[5] = xy[4]  # duplicates
    xy[17] = xy[4]
    index = np.arange(nx * ny).reshape(nx, ny)
    edges = np.vstack([np.column_stack([index[:-1].ravel(), index[1:].ravel()]),
                       np.column_stack([index[:, :-1].ravel(), index[:, 1:].ravel()])])
    edges = edges[rng.random(len(edges)) > 0.1]
    return xy, edges[rng.permutation(len(edges))]


@pytest.mark.parametrize("shape", [(60, 45), (200, 30), (7, 3), (1, 90)])
@pytest.mark.parametrize("flat", [None, "y", "all"])
def test_compiled_dissection_gives_the_numpy_permutation(shape, flat):
    """The numba kernel orders exactly as the numpy code (the same permutation, ties
    included): on jittered lattices with holes and duplicate nodes, square, elongated
    (cuts along the long side first), small (21 nodes, two cut levels) and one node
    wide; and with one coordinate single-valued (``flat="y"``: every node on one
    line) or both (``"all"``: every node at one point), where that coordinate's
    equalisation map is ``None`` (one cell, the kernel's empty table)."""
    from fracnet.ordering import _equaliser, nested_dissection

    xy, edges = _lattice_with_holes(*shape, seed=sum(shape))
    if flat == "y":
        xy[:, 1] = 2.5
    elif flat == "all":
        xy[:] = (-1.0, 2.5)
    if flat is not None:  # the branch of a single-valued coordinate is taken
        assert _equaliser(xy[:, 1]) is None and (_equaliser(xy[:, 0]) is None) == (flat == "all")
    numpy_perm = nested_dissection(xy, edges)
    assert np.array_equal(np.sort(numpy_perm), np.arange(len(xy)))
    np.testing.assert_array_equal(nested_dissection(xy, edges, compiled=True), numpy_perm)
    _check_matrix_dissection(xy, edges)


def _check_matrix_dissection(xy, edges):
    """``matrix_nested_dissection`` (the kernel that reads the graph from a matrix, what
    the multifrontal backend runs) gives the numpy code's permutation of the matrix's
    upper entries, row by row, the edges listed as ``fracnet.direct._upper_edges``
    lists them (for the graph of a Laplacian with a diagonal, as the backend is given)."""
    from fracnet.direct import _upper_edges
    from fracnet.ordering import matrix_nested_dissection, nested_dissection

    n = len(xy)
    both = np.vstack([edges, edges[:, ::-1]])
    A = sp.csr_matrix((np.ones(len(both)), (both[:, 0], both[:, 1])), shape=(n, n)) + sp.eye(n, format="csr")
    np.testing.assert_array_equal(matrix_nested_dissection(xy, A), nested_dissection(xy, _upper_edges(A)))


def test_compiled_dissection_on_a_dfn_system():
    """The same on a DFN's graph (crossings, tips, T-junctions; traces in any
    direction)."""
    from fracnet.direct import _upper_edges
    from fracnet.ordering import nested_dissection

    net = fn.random_dfn([fn.FractureSet(intensity=60, length=0.15)], (0, 1, 0, 1), seed=3)
    A = sp.csr_matrix((np.ones(2 * net.n_edges), (net.edges.ravel(), net.edges[:, ::-1].ravel())),
                      shape=(net.n_nodes, net.n_nodes))
    edges = _upper_edges(A)
    assert len(edges) > 1000
    perm = nested_dissection(net.nodes, edges)
    np.testing.assert_array_equal(nested_dissection(net.nodes, edges, compiled=True), perm)
    _check_matrix_dissection(net.nodes, edges)


@pytest.mark.parametrize("bad", [0.0, -1e-4, np.nan, np.inf])
def test_network_validation_names_the_first_bad_edge(bad):
    """Apertures, widths and lengths are checked by their minimum and maximum (no
    temporary arrays); a non-positive, NaN or infinite value is still reported, with
    the first edge that has it."""
    nodes = np.column_stack([np.arange(6.0), np.zeros(6)])
    edges = np.column_stack([np.arange(5), np.arange(1, 6)])
    good = np.full(5, 1e-4)
    values = good.copy()
    values[[2, 4]] = bad
    with pytest.raises(ValueError, match=r"aperture must be positive and finite, edge 2 has"):
        Network(nodes=nodes, edges=edges, aperture=values)
    with pytest.raises(ValueError, match="width must be positive and finite"):
        Network(nodes=nodes, edges=edges, aperture=good, width=values)
    with pytest.raises(ValueError, match="edge 2 has zero or invalid length"):
        Network(nodes=nodes, edges=edges, aperture=good, length=values)
    Network(nodes=nodes, edges=edges, aperture=good, width=good, length=good)  # accepted


def test_bounds_and_lengths_as_before():
    """``bounds`` (now column by column) and the lengths computed from the nodes (now
    from the coordinates' columns) are the same numbers as from the (n, 2) array."""
    rng = np.random.default_rng(5)
    nodes = rng.normal(size=(500, 2)) * [3.0, 0.5] + [10.0, -2.0]
    edges = np.column_stack([rng.permutation(500), rng.permutation(500)])
    edges = edges[edges[:, 0] != edges[:, 1]]
    net = Network(nodes=nodes, edges=edges, aperture=1e-4)
    lo, hi = nodes.min(axis=0), nodes.max(axis=0)
    assert net.bounds == (lo[0], hi[0], lo[1], hi[1])
    d = nodes[edges[:, 1]] - nodes[edges[:, 0]]
    np.testing.assert_array_equal(net.length, np.hypot(d[:, 0], d[:, 1]))


def _dense_lower_triangle(A):
    """The lower triangle by way of the dense matrix (duplicates summed by ``toarray``),
    as canonical CSR: independent of scipy's sparse ``tril``."""
    lower = sp.csr_matrix(np.tril(A.toarray()))
    assert lower.has_canonical_format
    return lower


def test_lower_triangle_is_the_dense_lower_triangle():
    """qdldl's input, the lower triangle kept in place, holds the dense matrix's lower
    triangle entry for entry (each row's entries sorted, none twice): on canonical
    matrices with int32 and with int64 indices (empty rows included; the mask's path),
    and on one with unsorted and duplicate entries (scipy's ``tril``'s path)."""
    from fracnet.direct import _lower_triangle

    M = sp.random(300, 300, density=0.02, random_state=9, format="csr")
    keep = sp.diags((np.arange(300) != 7).astype(float))  # row and column 7 emptied
    M = (keep @ (M + M.T + sp.eye(300)) @ keep).tocsr()
    M.eliminate_zeros()
    M.sort_indices()
    assert M.has_canonical_format and M.indptr[8] == M.indptr[7]
    wide = M.copy()  # scipy's constructor would take the indices back to int32
    wide.indices, wide.indptr = M.indices.astype(np.int64), M.indptr.astype(np.int64)
    assert wide.has_canonical_format and wide.indices.dtype == np.int64
    messy = sp.csr_matrix((np.r_[M.data, [1.0, 2.0]], np.r_[M.indices, [3, 0]], np.r_[M.indptr[:-1], [M.nnz + 2]]),
                          shape=M.shape)
    messy.has_sorted_indices = False
    assert not messy.has_canonical_format and messy[299, 0] == 2.0 + M[299, 0]
    for A in (M, wide, messy):
        got = _lower_triangle(A)
        expected = _dense_lower_triangle(A)
        # Entries: the same rows, columns and values (explicit zeros there would be
        # extra entries: none), each row sorted without duplicates.
        assert got.has_canonical_format and got.nnz == expected.nnz
        np.testing.assert_array_equal(got.indptr, expected.indptr)
        np.testing.assert_array_equal(got.indices, expected.indices)
        np.testing.assert_array_equal(got.data, expected.data)


def _eliminate_by_sparse_products(A, S, F):
    """The previous elimination of the independent set ``S`` (scipy's sparse products):
    ``A_FF - A_FS D_S^-1 A_SF``, ``reduce(b)`` and ``back(x_F, b)``."""
    d_S = A.diagonal()[S]
    rows_F = A[F]
    A_FS, A_FF = rows_F[:, S], rows_F[:, F]
    A_F = (A_FF - A_FS @ sp.diags(1.0 / d_S) @ A_FS.T).tocsr()

    def reduce(b):
        return b[F] - A_FS @ (b[S] / d_S)

    def back(x_F, b):
        x = np.empty(A.shape[0])
        x[F] = x_F
        x[S] = (b[S] - A_FS.T @ x_F) / d_S
        return x

    return A_F, reduce, back


def _dfn_system(seed):
    """The reduced, scaled flow system of a sparse DFN with lognormal apertures (degree
    1 to 5 nodes, chains, crossings; conductances over many decades)."""
    net = fn.random_dfn([fn.FractureSet(intensity=80, length=0.1)], (0, 1, 0, 1), seed=seed)
    net = net.boundary_sets(tol=1e-9)
    rng = np.random.default_rng(seed)
    net = Network(nodes=net.nodes, edges=net.edges, aperture=1e-4 * np.exp(1.5 * rng.normal(size=net.n_edges)))
    net = net.boundary_sets(tol=1e-9)
    fixed, value, source = solve_module._boundary_arrays(net, {"left": 1e5, "right": 0.0}, None)
    c = fn.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    _, in_system = solve_module._system_nodes(net, fixed)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, in_system)
    A, b, _ = solve_module._without_isolated(net, fixed, value, source, A, b, free)
    scale = A.diagonal().mean()
    return A / scale, b / scale


@pytest.mark.parametrize("seed", range(3))
def test_star_mesh_elimination_matches_the_sparse_products(seed):
    """The elimination written out node by node (each eliminated node's up to 3
    neighbours and conductances, its star-mesh fill added to A_FF in one merge) gives
    the Schur complement of the sparse-product version to rounding, entry for entry
    and with the same pattern, in canonical form (so qdldl's lower triangle is taken in
    place); ``reduce`` and ``back`` agree to rounding, and together with a solve of
    A_F they solve ``A x = b`` (residual at rounding)."""
    A, b = _dfn_system(seed)
    A_F, reduce, back, F = solve_module._eliminate_sparse_nodes(A)
    assert F is not None and 0.1 * A.shape[0] < A.shape[0] - len(F)
    S = np.setdiff1d(np.arange(A.shape[0]), F)
    ref, ref_reduce, ref_back = _eliminate_by_sparse_products(A, S, F)
    assert A_F.has_canonical_format
    check = A_F.copy()
    check.has_canonical_format = False
    check.sum_duplicates()  # sorting a canonical matrix changes nothing
    np.testing.assert_array_equal(check.indices, A_F.indices)
    assert abs(A_F - ref).max() <= 1e-14 * abs(ref).max()
    assert np.array_equal((A_F != 0).toarray(), (ref != 0).toarray())
    np.testing.assert_allclose(reduce(b), ref_reduce(b), rtol=0, atol=1e-14 * np.abs(b).max())
    x_F = sp.linalg.spsolve(sp.csc_matrix(A_F), reduce(b))
    x = back(x_F, b)
    np.testing.assert_allclose(x, ref_back(x_F, b), rtol=1e-13, atol=0)
    assert np.linalg.norm(A @ x - b) <= 1e-9 * np.linalg.norm(b)


def test_star_mesh_elimination_of_every_unknown_and_of_lone_unknowns():
    """Edge cases of the padded arrays: unknowns whose neighbours are all prescribed
    (no neighbour among the unknowns: a diagonal row), where every unknown goes and
    A_F is 0 x 0, and mixed with a chain; ``back`` then solves ``A x = b`` exactly as
    ``b / diag`` on the lone unknowns."""
    lone = sp.diags([2.0, 3.0, 5.0], format="csr")  # every unknown alone: all eliminated
    A_F, reduce, back, F = solve_module._eliminate_sparse_nodes(lone)
    b = np.array([1.0, 6.0, -10.0])
    assert A_F.shape == (0, 0) and len(F) == 0 and reduce(b).shape == (0,)
    np.testing.assert_array_equal(back(np.zeros(0), b), [0.5, 2.0, -2.0])
    # A chain 0-1-2-3 with two lone unknowns 4 and 5 after it.
    chain = sp.diags([[3.0, 2.0, 2.0, 3.0, 4.0, 1.0], [-1.0, -1.0, -1.0, 0, 0]], [0, 1], format="csr")
    chain = (chain + sp.triu(chain, 1).T).tocsr()
    chain.sort_indices()
    b = np.arange(1.0, 7.0)
    A_F, reduce, back, F = solve_module._eliminate_sparse_nodes(chain)
    assert F is not None and len(F) < 6
    x_F = np.linalg.solve(A_F.toarray(), reduce(b)) if len(F) else np.zeros(0)
    np.testing.assert_allclose(back(x_F, b), np.linalg.solve(chain.toarray(), b), rtol=1e-14)


def test_star_mesh_elimination_of_a_matrix_with_duplicate_entries():
    """A matrix with each conductance stored as two halves (CSR, not canonical) is
    eliminated as its canonical form is: the degrees are counted after the duplicates
    are summed, not from the inflated row lengths (which made every inner node of this
    path look like degree 4 and skipped the step)."""
    n = 12  # a path of unknowns, both ends tied to pressure nodes: diagonal 2
    i = np.arange(n - 1)
    rows = np.concatenate([i, i + 1, i, i + 1, np.arange(n)])
    cols = np.concatenate([i + 1, i, i + 1, i, np.arange(n)])
    vals = np.concatenate([np.full(4 * (n - 1), -0.5), np.full(n, 2.0)])
    order = np.lexsort((cols, rows))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n))])
    doubled = sp.csr_matrix((vals[order], cols[order], indptr), shape=(n, n))
    assert not doubled.has_canonical_format and doubled.nnz == n + 4 * (n - 1)
    canonical = doubled.copy()
    canonical.sum_duplicates()
    A_F, reduce, back, F = solve_module._eliminate_sparse_nodes(doubled)
    ref_F, ref_reduce, ref_back, ref_kept = solve_module._eliminate_sparse_nodes(canonical)
    assert ref_kept is not None and len(ref_kept) < n  # the canonical path is eliminated
    assert F is not None
    np.testing.assert_array_equal(F, ref_kept)
    assert abs(A_F - ref_F).max() == 0.0
    b = np.linspace(1.0, 2.0, n)
    x = back(np.linalg.solve(A_F.toarray(), reduce(b)), b)
    np.testing.assert_allclose(x, np.linalg.solve(canonical.toarray(), b), rtol=1e-13)


def test_spatial_order_and_spatial_assembly_of_no_unknowns():
    """No points: ``spatial_order`` is the empty permutation, and the spatial assembly
    of a network whose nodes are all prescribed is the empty system, as the plain one."""
    import fracnet.direct as direct

    perm = direct.spatial_order(np.zeros((0, 2)))
    assert perm.shape == (0,) and perm.dtype.kind == "i"
    net = fn.random_dfn([fn.FractureSet(intensity=150, length=0.1)], (0, 1, 0, 1), seed=6).boundary_sets(tol=1e-9)
    fixed = np.ones(net.n_nodes, dtype=bool)
    value, source = np.zeros(net.n_nodes), np.zeros(net.n_nodes)
    c = fn.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    active = np.ones(net.n_nodes, dtype=bool)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, active, spatial=True)
    assert A.shape == (0, 0) and b.shape == (0,) and free.shape == (0,)


def test_spatial_rows_are_a_renumbering_of_the_same_system():
    """``assemble(..., spatial=True)`` numbers the same free nodes in their Morton
    order: the matrix and right-hand side are those of the plain assembly permuted,
    entry for entry (the same sums), and neighbours get closer rows."""
    net = fn.random_dfn([fn.FractureSet(intensity=150, length=0.1)], (0, 1, 0, 1), seed=6).boundary_sets(tol=1e-9)
    fixed, value, source = solve_module._boundary_arrays(net, {"left": 1e5, "right": 0.0}, None)
    c = fn.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    _, in_system = solve_module._system_nodes(net, fixed)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, in_system)
    A_s, b_s, free_s = solve_module.assemble(net, fixed, value, source, c, in_system, spatial=True)
    assert not np.array_equal(free_s, free) and np.array_equal(np.sort(free_s), free)
    order = np.searchsorted(free, free_s)  # row k of A_s is row order[k] of A
    np.testing.assert_array_equal(A_s.toarray(), A[order][:, order].toarray())
    np.testing.assert_array_equal(b_s, b[order])

    def spread(M):
        rows = np.repeat(np.arange(M.shape[0]), np.diff(M.indptr))
        return np.median(np.abs(M.indices - rows))

    assert spread(A_s) < 0.1 * spread(A)


def _network_with_every_edge_case(seed):
    """:func:`_forest_network` (trees peeled off, lone edges, stars) with lognormal
    apertures, two, three and four parallel edges between the same nodes, listed both ways,
    pressure nodes joined to each other, a node with no edge (last), and its prescribed
    pressures and rates; and conductances, m^3/(Pa s), among them zeros and 1e300 (sums
    that still fit a float, 1e305 with a pressure in the right-hand side)."""
    net = _forest_network(seed)
    rng = np.random.default_rng(seed)
    # The ring's edges 3-4, 5-6, 8-9 and 0-1 (both pressure nodes) get 2, 3, 1, 2 more.
    edges = np.concatenate([net.edges, [[3, 4], [4, 3], [5, 6], [6, 5], [5, 6], [9, 8], [0, 1], [1, 0]]])
    nodes = np.concatenate([net.nodes, [[0.5, 0.5]]])  # a node that no edge reaches
    net = Network(nodes=nodes, edges=edges, aperture=1e-4 * np.exp(1.5 * rng.normal(size=len(edges))),
                  length=rng.uniform(0.5, 2.0, len(edges)))
    fixed = np.zeros(net.n_nodes, dtype=bool)
    fixed[[0, 1, 2, 20]] = True  # 0-1 (twice) and 1-2 join two pressure nodes
    value = np.where(fixed, rng.uniform(0.0, 1e5, net.n_nodes), 0.0)
    source = np.zeros(net.n_nodes)
    source[[7, 30]] = [1e-6, -3e-7]
    c = fn.cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    c[::7] = 0.0  # a closed fracture
    c[::11] = 1e300  # as good as a short circuit
    return net, fixed, value, source, c


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("spatial", [False, True])
def test_compiled_assembly_is_the_numpy_assembly(seed, spatial):
    """``assemble(..., compiled=True)`` (numba,
    :func:`fracnet.ordering_kernels.reduced_system`) gives the numpy assembly's system:
    the same rows, the same canonical CSR structure, the diagonal, the right-hand side
    and the off-diagonal entries of one or two edges to the bit (the same sums in the
    same order), those of three or four parallel edges to rounding (scipy sums
    duplicates in an order of its own), with dead ends peeled (edges to inactive nodes
    play no part), edges between pressure nodes, sources, zero and 1e300 conductances
    (explicit zero entries kept, no overflow), a node with no edge (a row with only its
    zero diagonal), and with every node active; and, with every node at a prescribed
    pressure, the same empty system."""
    net, fixed, value, source, c = _network_with_every_edge_case(seed)
    _, in_system = solve_module._system_nodes(net, fixed | (source != 0))
    assert not in_system.all()
    lone = net.n_nodes - 1  # the node with no edge: a free row of its own, all zero
    assert in_system[lone] and not (net.edges == lone).any()
    assert (c == 0).any() and (c == 1e300).any()
    # Nothing to solve: every node at a prescribed pressure (no rows, an empty system).
    every = np.ones(net.n_nodes, dtype=bool)
    for active in (in_system, every):
        A, b, free = solve_module.assemble(net, every, value, source, c, active, spatial)
        A_c, b_c, free_c = solve_module.assemble(net, every, value, source, c, active, spatial, compiled=True)
        assert A.shape == A_c.shape == (0, 0) and len(b) == len(b_c) == len(free) == len(free_c) == 0
        assert A_c.has_canonical_format and A_c.indices.dtype == A.indices.dtype
    for active in (in_system, every):
        A, b, free = solve_module.assemble(net, fixed, value, source, c, active, spatial)
        A_c, b_c, free_c = solve_module.assemble(net, fixed, value, source, c, active, spatial, compiled=True)
        assert np.isfinite(A.data).all() and (A.data == 0).any() and (np.abs(A.data) >= 1e300).any()
        lone_row = int(np.flatnonzero(free == lone)[0])
        assert A_c[lone_row].nnz == 1 and A_c[lone_row, lone_row] == 0.0 and b_c[lone_row] == 0.0
        assert A.has_canonical_format and A_c.has_canonical_format
        assert A_c.indices.dtype == A.indices.dtype
        np.testing.assert_array_equal(free_c, free)
        np.testing.assert_array_equal(A_c.indptr, A.indptr)
        np.testing.assert_array_equal(A_c.indices, A.indices)
        np.testing.assert_array_equal(b_c, b)
        # Entries of three or more parallel edges (3-4, 5-6): summed in scipy's order.
        many = np.zeros(A.nnz, dtype=bool)
        for i, j in ((3, 4), (4, 3), (5, 6), (6, 5)):
            r, col = int(np.flatnonzero(free == i)[0]), int(np.flatnonzero(free == j)[0])
            many[A.indptr[r] + np.flatnonzero(A.indices[A.indptr[r]:A.indptr[r + 1]] == col)] = True
        assert many.sum() == 4
        np.testing.assert_array_equal(A_c.data[~many], A.data[~many])
        np.testing.assert_allclose(A_c.data[many], A.data[many], rtol=1e-15, atol=0)


def test_compiled_assembly_only_where_the_multifrontal_backend_loads_numba(monkeypatch):
    """``_compiled_assembly`` asks for the compiled kernel only on the path that loads
    numba anyway: Morton rows (the direct solver without CHOLMOD), a regular system of
    ``MULTIFRONTAL_MIN_UNKNOWNS`` unknowns or more, numba installed.  A solve there
    (thresholds lowered so that a lattice stands for the dense DFN) assembles compiled,
    factorises by the multifrontal backend and gives the numpy-assembled solve's
    pressures to the bit; an irregular DFN of the same size, AMG and a plain solve of a
    small network assemble in numpy.  The choice counts a free node's neighbours among
    the free nodes, as the matrix does: with 20 % of the lattice's interior nodes at a
    prescribed pressure (the lattice still regular, its free nodes' matrix not) it is
    numpy's, and the factorisation qdldl's; with 40 % of the edges doubled (parallel
    edges, counted per edge by the choice, once in the matrix) it is numpy's, the
    documented missed gain, while the matrix goes to the multifrontal backend."""
    import fracnet.direct as direct

    lattice = gallery.lattice(30, 30)
    lattice = lattice.with_aperture(1e-4 * np.exp(np.random.default_rng(0).standard_normal(lattice.n_edges)))
    dfn = fn.random_dfn([fn.FractureSet(intensity=150, length=0.1)], (0, 1, 0, 1), seed=6).boundary_sets(tol=1e-9)

    def chosen(net, solver="direct"):
        fixed = np.zeros(net.n_nodes, dtype=bool)
        fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
        _, in_system, degree = solve_module._system_nodes(net, fixed, with_degree=True)
        spatial = solve_module._spatial_rows(net, in_system, fixed, degree, solver)
        return solve_module._compiled_assembly(net, in_system, fixed, degree, spatial)

    assert not chosen(lattice) and not chosen(dfn)  # too small for the multifrontal backend
    monkeypatch.setattr(direct, "QDLDL_SPATIAL_MIN_UNKNOWNS", 100)
    monkeypatch.setattr(direct, "MULTIFRONTAL_MIN_UNKNOWNS", 100)
    monkeypatch.setattr(direct, "SUPERLU_GEOMETRIC_MIN_UNKNOWNS", 100)
    assert chosen(lattice) and not chosen(lattice, "amg")
    assert not chosen(dfn)  # irregular: qdldl with AMD, no numba
    with monkeypatch.context() as patch:
        patch.setitem(sys.modules, "numba", None)  # as where numba is missing
        assert not chosen(lattice)
    with monkeypatch.context() as patch:
        patch.setattr(direct, "MULTIFRONTAL_MIN_UNKNOWNS", lattice.n_nodes)
        assert not chosen(lattice)
    calls, backends = [], []
    assemble, factorize = solve_module.assemble, solve_module.factorize
    compiled_assembly = solve_module._compiled_assembly
    monkeypatch.setattr(solve_module, "assemble", lambda *a, **k: calls.append(k["compiled"]) or assemble(*a, **k))

    def recording_factorize(*args, **kwargs):
        factor = factorize(*args, **kwargs)
        backends.append(factor.backend)
        return factor

    monkeypatch.setattr(solve_module, "factorize", recording_factorize)
    compiled = fn.solve(lattice, {"left": 1e5, "right": 0.0}, solver="direct")
    assert calls == [True] and backends == ["multifrontal"] and compiled.converged
    monkeypatch.setattr(solve_module, "_compiled_assembly", lambda *a: False)
    plain = fn.solve(lattice, {"left": 1e5, "right": 0.0}, solver="direct")
    assert calls == [True, False] and backends == ["multifrontal"] * 2
    np.testing.assert_array_equal(compiled.pressure, plain.pressure)
    np.testing.assert_array_equal(compiled.flux, plain.flux)
    monkeypatch.setattr(solve_module, "_compiled_assembly", compiled_assembly)

    # The reviewer's two cases, where the lattice's degrees (fixed neighbours and
    # parallel edges counted) are not the matrix's (neither counted).
    rng = np.random.default_rng(1)
    interior = np.setdiff1d(np.arange(lattice.n_nodes),
                            np.concatenate([lattice.node_sets["left"], lattice.node_sets["right"]]))
    inner = rng.choice(interior, size=len(interior) // 5, replace=False)  # 20 % fixed
    fixed_inside = lattice.with_node_sets(inner=inner)
    calls.clear()
    backends.clear()
    fn.solve(fixed_inside, {"left": 1e5, "right": 0.0, "inner": 5e4}, solver="direct")
    # The matrix of the free nodes is irregular: qdldl, and no numba for the assembly.
    assert backends == ["qdldl"] and calls == [False]
    doubled = rng.random(lattice.n_edges) < 0.4
    edges = np.concatenate([lattice.edges, lattice.edges[doubled]])
    aperture = np.concatenate([lattice.aperture, lattice.aperture[doubled]])
    parallel = Network(nodes=lattice.nodes, edges=edges, aperture=aperture,
                       length=np.concatenate([lattice.length, lattice.length[doubled]]),
                       node_sets=lattice.node_sets)
    calls.clear()
    backends.clear()
    fn.solve(parallel, {"left": 1e5, "right": 0.0}, solver="direct")
    # Expected, not exact: the parallel edges count in the choice (distinct neighbours
    # would take a sort of the edges), so the assembly is numpy's, and the regular
    # matrix goes to the multifrontal backend; the costly way round (numba started for
    # an assembly whose system then goes to qdldl) is what the choice must not do.
    assert backends == ["multifrontal"] and calls == [False]


def test_solve_with_spatial_rows_gives_the_same_flow(monkeypatch):
    """The direct solve with the unknowns in Morton order (``_spatial_rows``, forced
    on a small network) gives the pressures and fluxes of the solve as numbered to
    round-off, the same balance guarantee; AMG, CHOLMOD and small systems keep the
    numbering.  qdldl is then given no coordinates, so that it does not renumber the
    system a second time, while the solve as numbered gives them to it (which it
    would renumber by, the threshold being lowered)."""
    import fracnet.direct as direct

    net = fn.random_dfn([fn.FractureSet(intensity=150, length=0.1)], (0, 1, 0, 1), seed=6).boundary_sets(tol=1e-9)
    plain = fn.solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
    factorised = []  # (backend, coordinates) of each factorisation
    factorize = solve_module.factorize

    def recording_factorize(A, backend=None, coordinates=None, regular=None):
        factorised.append((backend, coordinates))
        return factorize(A, backend, coordinates=coordinates, regular=regular)

    monkeypatch.setattr(solve_module, "factorize", recording_factorize)
    fixed = np.zeros(net.n_nodes, dtype=bool)
    fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
    _, in_system, degree = solve_module._system_nodes(net, fixed, with_degree=True)
    assert not solve_module._spatial_rows(net, in_system, fixed, degree, "direct")  # too small
    monkeypatch.setattr(direct, "QDLDL_SPATIAL_MIN_UNKNOWNS", 100)
    assert solve_module._spatial_rows(net, in_system, fixed, degree, "direct")
    assert solve_module._spatial_rows(net, in_system, fixed, degree, "auto")  # direct at this size
    assert not solve_module._spatial_rows(net, in_system, fixed, degree, "amg")
    with monkeypatch.context() as patch:  # CHOLMOD orders by itself: not renumbered
        patch.setattr(direct, "default_backend", lambda n=None: "cholmod")
        assert not solve_module._spatial_rows(net, in_system, fixed, degree, "direct")
        assert not solve_module._spatial_rows(net, in_system, fixed, degree, "auto")
    # As numbered (Morton rows off), qdldl is given the coordinates to renumber by.
    with monkeypatch.context() as patch:
        patch.setattr(solve_module, "_spatial_rows", lambda *a: False)
        factorised.clear()
        fn.solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
        assert [b for b, _ in factorised] == ["qdldl"] and factorised[0][1] is not None
    calls = []
    original = solve_module.assemble
    monkeypatch.setattr(solve_module, "assemble", lambda *a, **k: calls.append(a[-1]) or original(*a, **k))
    factorised.clear()
    spatial = fn.solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
    assert calls == [True]
    assert [b for b, _ in factorised] == ["qdldl"] and factorised[0][1] is None  # not renumbered twice
    assert spatial.converged and spatial.balance <= fn.solve.__globals__["BALANCE_TOLERANCE"]
    ok = ~plain.isolated
    np.testing.assert_array_equal(spatial.isolated, plain.isolated)
    scale = np.abs(plain.pressure[ok]).max()
    assert np.abs(spatial.pressure[ok] - plain.pressure[ok]).max() <= 1e-10 * scale
    assert np.abs(spatial.flux - plain.flux).max() <= 1e-8 * np.abs(plain.flux).max()


def test_reused_freed_memory_is_not_paged_in_again():
    """After ``fracnet.memory.reuse_freed_memory`` a freed array below the mmap
    threshold it set (200 MB under 1 GiB; 16 MB under glibc 2.34's 32 MiB) is served
    again from the process's own memory: allocating and filling it a second time takes
    far fewer page faults than the first time (one per 4 KiB page), where without the
    setting a 200 MB array (above glibc's adaptive threshold, at most 32 MiB) is mapped
    afresh and faults as often.  In a fresh process, since the setting is process-wide;
    transparent huge pages are switched off there (``prctl(PR_SET_THP_DISABLE)``), as
    with THP ``[always]`` the kernel would fault once per 2 MiB.  Off glibc the
    function changes nothing and says so (0)."""
    import os
    import platform
    import subprocess

    from fracnet.memory import reuse_freed_memory

    if platform.libc_ver()[0] != "glibc":
        assert reuse_freed_memory() == 0  # does nothing here, so safe in this process
        return
    child = r"""
import ctypes, resource, sys
import numpy as np
from fracnet.memory import reuse_freed_memory
PR_SET_THP_DISABLE = 41  # linux/prctl.h; since Linux 3.15
assert ctypes.CDLL(None).prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0) == 0
size = 200_000_000
if sys.argv[1] == "reuse":
    threshold = reuse_freed_memory()
    assert threshold in (2**30, 2**25), threshold
    size = min(size, threshold // 2)
faults = []
for _ in range(2):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    a = np.ones(size // 8)  # written: every page touched
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
    del a
print(size // 4096, faults[0], faults[1])
"""
    counts = {}
    for mode in ("plain", "reuse"):
        out = subprocess.run([sys.executable, "-c", child, mode], capture_output=True, text=True, check=True,
                             env={**os.environ, "NUMPY_MADVISE_HUGEPAGE": "0"})
        counts[mode] = [int(v) for v in out.stdout.split()]
    pages, first, again = counts["plain"]
    assert first > 0.9 * pages and again > 0.5 * first  # mapped afresh each time
    pages, first, again = counts["reuse"]
    assert first > 0.9 * pages and again < 0.05 * first  # the freed memory, reused


def _fake_glibc(monkeypatch, mmap_limit):
    """``ctypes.CDLL(None)`` replaced by a C library whose ``mallopt`` refuses mmap
    thresholds above ``mmap_limit`` bytes (glibc 2.34 and older: 32 MiB) and accepts
    the rest; returns the calls asked for and those applied, as (param, value) with
    malloc.h's M_TRIM_THRESHOLD = -1, M_MMAP_THRESHOLD = -3."""
    import ctypes
    import types

    asked, applied, real = [], [], ctypes.CDLL

    def mallopt(param, value):
        asked.append((param, value))
        if param == -3 and value > mmap_limit:
            return 0  # refused: glibc changes nothing
        applied.append((param, value))
        return 1

    libc = types.SimpleNamespace(mallopt=mallopt)
    # Only the process's own symbols are faked: numba's llvmlite loads its library too.
    monkeypatch.setattr(ctypes, "CDLL", lambda name, *a, **k: libc if name is None else real(name, *a, **k))
    monkeypatch.setattr(sys, "platform", "linux")
    return asked, applied


def test_reuse_freed_memory_sets_the_mmap_threshold_first():
    """The mmap threshold goes first, at 1 GiB or, where glibc refuses that (2.34 and
    older), at 32 MiB; the trim threshold only after one of them took, since setting
    either switches off glibc's adaptive thresholds.  Where every mmap threshold is
    refused nothing at all is applied and the function says so (0)."""
    from fracnet.memory import reuse_freed_memory

    trim = (-1, 2**31 - 1)
    for limit, expected in ((2**31, 2**30), (2**25, 2**25), (2**20, 0)):
        with pytest.MonkeyPatch.context() as monkeypatch:
            asked, applied = _fake_glibc(monkeypatch, limit)
            assert reuse_freed_memory() == expected
        assert applied == ([(-3, expected), trim] if expected else [])
        assert asked[0] == (-3, 2**30)


def test_reuse_freed_memory_does_nothing_off_linux():
    """Off Linux ``reuse_freed_memory`` returns 0 without touching ctypes (on Windows
    ``ctypes.CDLL(None)`` raises TypeError), and a TypeError from it on Linux is
    caught too: ``fracnet solve`` never tracebacks there."""
    import ctypes

    from fracnet.memory import reuse_freed_memory

    calls = []

    def windows_cdll(name):
        calls.append(sys.platform)
        raise TypeError("expected str, bytes or os.PathLike object, not NoneType")

    with pytest.MonkeyPatch.context() as monkeypatch:
        monkeypatch.setattr(ctypes, "CDLL", windows_cdll)
        for platform in ("win32", "darwin", "linux"):
            monkeypatch.setattr(sys, "platform", platform)
            assert reuse_freed_memory() == 0
    assert calls == ["linux"]


def test_node_rows_are_the_rows_fancy_indexing_gives():
    """``_node_rows`` (``np.take`` along the rows, faster than fancy indexing of a 2-D
    array) gives ``array[index]`` exactly: shuffled, sorted, repeated and no indices."""
    rng = np.random.default_rng(3)
    nodes = rng.random((50, 2))
    for index in (rng.permutation(50), np.sort(rng.choice(50, 20, replace=False)), np.array([7, 7, 3]),
                  np.zeros(0, dtype=np.int64)):
        got = solve_module._node_rows(nodes, index)
        assert got.shape == (len(index), 2)
        np.testing.assert_array_equal(got, nodes[index])


def test_auto_choice_is_asked_again_only_where_the_components_test_drops_unknowns(monkeypatch):
    """"auto" asks ``_auto_choice`` once, on the nodes left once the dead ends are
    peeled (the rows' numbering needs it before the assembly), and keeps it where the
    components test keeps every unknown; where it drops an isolated component, the
    choice is asked again on the unknowns kept.  A solve that never asked again, or
    asked on the wrong nodes, fails the counts."""
    asked = []
    choose = solve_module._auto_choice

    def recording(network, in_system, free_nodes, degree=None):
        asked.append(len(free_nodes))
        # a second question answers "amg", so a solve that asked again but kept the
        # first answer shows in the solver it used
        return "amg" if len(asked) == 2 else choose(network, in_system, free_nodes, degree)

    monkeypatch.setattr(solve_module, "_auto_choice", recording)
    net = gallery.lattice(8, 8)
    connected = fn.solve(net, {"left": 1.0, "right": 0.0})
    assert connected.n_isolated == 0 and asked == [connected.n_unknowns]
    # The same lattice and a square of 4 nodes inside it, joined to nothing else.
    square = np.array([[0.031, 0.031], [0.039, 0.031], [0.039, 0.039], [0.031, 0.039]])
    ring = np.array([[0, 1], [1, 2], [2, 3], [3, 0]]) + net.n_nodes
    apart = Network(nodes=np.vstack([net.nodes, square]), edges=np.vstack([net.edges, ring]),
                    aperture=1e-4).boundary_sets(tol=1e-9)
    asked.clear()
    dropped = fn.solve(apart, {"left": 1.0, "right": 0.0})
    assert dropped.n_isolated == 4
    assert asked == [dropped.n_unknowns + 4, dropped.n_unknowns]
    np.testing.assert_allclose(dropped.pressure[: net.n_nodes], connected.pressure, rtol=1e-8, atol=1e-8)
    assert connected.solver == "direct" and dropped.solver == "amg"
