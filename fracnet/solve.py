"""Steady incompressible flow on a fracture network.

Mass balance at every node ``i``::

    sum_j C_ij (p_i - p_j) = s_i

is a weighted graph Laplacian ``L p = s`` (``C_ij`` the cubic-law conductance of the
edge joining ``i`` and ``j``, ``s_i`` the rate injected at the node, m^3/s).  Nodes with
a prescribed pressure (Dirichlet) are eliminated, leaving a symmetric positive definite
system for the free nodes that is solved by a sparse direct factorisation or by
smoothed-aggregation AMG as a CG preconditioner.

Before the solve, dead-end trees (no flow in steady state) are peeled off exactly, and
free components that touch no pressure boundary, which would make the matrix singular,
are found (``scipy.sparse.csgraph.connected_components`` on the assembled matrix), left
out and reported on the result.

After it, the global mass balance ``|Q_in - Q_out| / Q_in`` is computed from the edge
fluxes, summed exactly.  Where it misses ``BALANCE_TOLERANCE`` the solution is refined:
the residual of every node is formed from its edge fluxes (pressure *differences*, each
as accurate as the flux itself), a correction is solved for with the same factorisation
or AMG hierarchy, and the corrections are carried as a separate low-order pressure so
that the fluxes resolve pressure differences below the last digit of ``p``.  On a
network whose conductances span so many decades that double precision cannot reach the
tolerance (lognormal apertures with a log-standard deviation of 3 give 1e28), the result
says so: ``converged`` is ``False``, ``balance`` is the figure reached and a
:class:`FlowAccuracyWarning` names it and the conductance contrast.
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from .amg import balance_cg, laplacian_sa_solver, v_cycle
from . import direct as _direct_module
from .direct import factorize
from .laws import WATER, Fluid, cubic_law_conductance
from .memory import small_pages
from .network import Network

__all__ = ["FlowResult", "NoFlowError", "FlowAccuracyWarning", "solve", "BALANCE_TOLERANCE"]


class NoFlowError(ValueError):
    """No flow can occur: no path joins pressure boundaries of different pressure."""


class FlowAccuracyWarning(UserWarning):
    """A solve missed ``BALANCE_TOLERANCE``: the result's ``balance`` is the figure
    reached, ``converged`` is ``False``.  The cause is nearly always the spread of the
    conductances (cubic law: a factor 10 in aperture is 1000 in conductance), which
    double precision cannot resolve beyond a point."""


#: Relative mass-balance error a result must meet to count as converged (checked, not
#: assumed: a result that misses it says so, see ``FlowResult.converged``).
BALANCE_TOLERANCE = 1e-8

#: Iterative-refinement steps after the first solve, at most.  Each step solves for a
#: correction from the residual of the edge fluxes; refinement also stops when
#: ``STALL_STEPS`` steps in a row fail to halve the best imbalance so far (the limit of
#: double precision is reached).
MAX_REFINEMENTS = 12
STALL_STEPS = 3

#: Up to this many free unknowns "auto" uses the direct solver on any network.  Measured
#: with the LDL^T backend (fracnet/direct.py), CPU seconds of the whole solve, direct /
#: AMG, on the networks where the factorisation fills most (benchmarks/solver_settings.py
#: --auto and the sizes below it): Voronoi 1.9e4 unknowns 0.04 / 0.32, 9.5e4 0.32 / 0.70,
#: 1.9e5 0.62 / 0.91, 2.9e5 1.33 / 1.33, 3.8e5 2.02 / 1.09; DFN with 48 crossings per
#: trace 1.0e5 0.42 / 1.11, 2.1e5 1.49 / 2.37, 3.1e5 1.61 / 2.84, 4.2e5 3.64 / 2.36.
AUTO_DIRECT_MAX = 250_000

#: Above ``AUTO_DIRECT_MAX``, "auto" still uses the direct solver on a *chain-rich*
#: network: one where at least this fraction of the solved nodes have exactly two
#: neighbours, up to ``AUTO_CHAIN_DIRECT_MAX`` unknowns.  Why: a sparse factorisation
#: eliminates a node on a chain at no fill, while AMG coarsens long chains slowly.  A
#: sparse DFN near its percolation threshold is such a network (once its dead ends are
#: peeled, its through-going traces keep a node wherever a dead branch left), a Voronoi
#: mesh, a lattice or a dense DFN is not.  Measured on networks of ~4e5 solved unknowns
#: (benchmarks/solver_settings.py --auto, CPU seconds of the whole solve, best of 2,
#: direct / AMG, by chain fraction): DFN, constant lengths, 4 crossings per trace
#: 0.257: 1.20 / 4.85;  6: 0.135: 1.40 / 3.14;  8: 0.079: 1.58 / 3.20;  10: 0.051:
#: 2.00 / 2.88;  16: 0.020: 2.55 / 2.48;  48: 0.003: 3.64 / 2.36;  power-law lengths
#: 0.137: 1.82 / 3.63;  lognormal lengths (2.5e5) 0.114: 0.96 / 1.68;  lattice 0:
#: 4.71 / 0.49;  Voronoi 0.002: 2.02 / 1.09.  The crossing lies between 0.020 and 0.051.
#: Re-measured after qdldl's Morton numbering and the AMG cycle's diagonal-first layout
#: (Dec 2026, the same command with ``--no-cholmod``, load ~1): 0.257: 2.05 / 7.66;
#: 0.135: 2.05 / 2.86;  0.079: 2.69 / 4.33;  0.051: 2.90 / 4.09;  0.020: 3.52 / 3.14;
#: power law 0.137: 2.61 / 4.80;  lognormal 0.114: 1.50 / 2.42;  Voronoi 0.002: 1.65 /
#: 1.61.  The crossing has not moved, so neither has the threshold.  (The 48-crossing
#: DFN, 2.09 / 2.98, and the lattice, 2.36 / 0.74, go direct as regular graphs: see
#: ``AUTO_CHOLMOD_DIRECT_MAX`` below; a uniform lattice is the known exception.)
#: The cap keeps the factorisation's memory below ~1 GB.
AUTO_CHAIN_FRACTION = 0.03
AUTO_CHAIN_DIRECT_MAX = 800_000

#: Where the direct backend is CHOLMOD's supernodal Cholesky (optional, see
#: :mod:`fracnet.direct`), "auto" also factorises networks of up to this many unknowns
#: whose solved nodes have on average at least ``AUTO_CHOLMOD_MIN_DEGREE`` neighbours.
#: Why: a supernodal factorisation runs the dense blocks of a well-filled factor with
#: BLAS-3, so it gains most where fill is highest, and crossing-dominated networks (a
#: DFN's crossings have 4 neighbours) are where AMG needs many iterations.  Measured
#: in one process, CPU seconds of the whole solve, 2 runs each, load 10 (CHOLMOD
#: direct / AMG / qdldl direct): dense DFN, 4.9e5 unknowns, mean degree 3.9: 1.88-1.98
#: / 2.23-2.29 (17 it) / 4.09-5.07;  lattice 700 x 700 with lognormal apertures
#: (s = 1): 1.90-2.12 / 7.96-8.25 (64 it) / 4.65-5.76;  Voronoi, 4.8e5 unknowns,
#: mean degree 3.0: 1.51-1.62 / 1.30-1.36 (10 it) / 3.12-3.50, which is why Voronoi
#: networks stay with AMG.  (A uniform lattice loses, 1.82-1.87 against 0.44-0.47:
#: there the initial plane is the exact solution and AMG stops after one iteration.)
#:
#: Without CHOLMOD the same holds for *regular* graphs (at least
#: ``fracnet.direct.GEOMETRIC_MIN_REGULAR_FRACTION`` of the solved nodes with the same
#: number of neighbours, from ``fracnet.direct.geometric_min_unknowns()`` unknowns
#: on), which the multifrontal backend (SuperLU where numba is missing) factorises in
#: the geometric ordering; irregular ones, which qdldl would order by AMD, stay with
#: AMG.  (The figures below are SuperLU's; the multifrontal backend is faster still:
#: dense DFN 2.56-2.88 against SuperLU's 3.30-3.86 CPU s in fresh CLI processes at
#: load 4, see ``fracnet.direct.MULTIFRONTAL_MIN_UNKNOWNS``.)  Measured on a plain install
#: (benchmarks/solver_settings.py --no-cholmod --regular --lattices 600 700 --files
#: DENSE_DFN, CPU s of the whole solve in one process, best of 2, load 3.5-4, SuperLU
#: geometric / AMG): lattices with lognormal apertures (a = 1e-4 exp(N(0, 1)) m),
#: 3.6e5 unknowns 2.27 / 4.55 (57 it), 4.9e5 2.92 / 7.15 (68 it); dense 1e6-edge
#: DFN, 4.9e5, 1.94 / 2.03 (17 it), and 2.01-2.15 / 2.30-2.47 in fresh CLI processes
#: (2 each, load 4.3).
AUTO_CHOLMOD_DIRECT_MAX = 600_000
AUTO_CHOLMOD_MIN_DEGREE = 3.5

#: Smoothed-aggregation settings, found by measurement on 2D fracture graphs
#: (benchmarks/solver_settings.py; figures in README).  The hierarchy itself is built
#: by :func:`fracnet.amg.laplacian_sa_solver` (all-CSR, no eigenvalue estimate).
#:  * theta = 0.05, a low symmetric strength threshold: very short edges (two
#:    crossings close together on a trace) are aggregated together, while larger
#:    thresholds drop too many links and slow coarsening (theta 0.25: 250 iterations
#:    on a DFN against 32; theta 0: 84 to 108).
#:  * the constant vector as the only near-null candidate (exact for a Laplacian).
#:  * forward Gauss-Seidel before and backward after: the V-cycle stays symmetric (as
#:    CG needs).
#:  * coarsening down to 3000 unknowns, which are factorised.
AMG_SETTINGS = dict(theta=0.05, omega=4.0 / 3.0, max_coarse=3000)

#: Gauss-Seidel sweeps before and after the coarse correction (``AMG_SWEEPS``
#: forward, then as many backward).  Two sweeps cost ~40 % more per V-cycle than one
#: and save more in iterations, because what stops CG is the global mass balance,
#: which converges slower than the residual norm (measured, CPU seconds of the whole
#: solve, one thread, 4 interleaved runs at load 13-16, benchmarks/fracnet_speed.py's
#: files): dense 1e6-edge DFN 31 -> 17 iterations, 3.60-4.01 s -> 2.66-3.12 s;
#: Voronoi 1e6 blocks 17 -> 11 iterations, 7.87-8.04 s -> 7.16-7.58 s (2 runs, load
#: 15-20).  (theta 0.03 with two sweeps on the DFN: 21 iterations, 3.01-3.34 s.)
AMG_SWEEPS = 2


#: From this many edges on, a solve allocates on ordinary 4 KiB pages rather than huge
#: pages (:mod:`fracnet.memory`; measured at 1e6 edges, not at 1e5).
SMALL_PAGES_MIN_EDGES = 300_000


@dataclass(frozen=True, eq=False)
class FlowResult:
    """Solution of a steady flow problem.

    Attributes
    ----------
    pressure : (n,) array
        Node pressures in Pa.  NaN exactly at the ``isolated`` nodes, which have no
        path to a pressure boundary and so no defined pressure.
    flux : (m,) array
        Edge flow rates in m^3/s, positive from ``edges[e, 0]`` to ``edges[e, 1]``
        (per unit thickness when the widths are 1 m); 0 on isolated edges.  After
        iterative refinement they come from the refined pressures before these are
        rounded to ``pressure`` (see :func:`_fluxes`), so on a network of extreme
        contrast ``C (p_i - p_j)`` recomputed from ``pressure`` can differ from them
        in the last digits of ``p``.
    node_inflow : (n,) array
        Net rate entering the network at each node, m^3/s (non-zero at pressure
        boundaries and sources only).
    boundary_inflow : dict
        Net rate entering through each named node set, m^3/s: positive at an inlet,
        negative at an outlet.
    balance : float
        Global mass-balance error of the returned fluxes: |inflow through the pressure
        boundaries + sources| / total inflow, i.e. |Q_in - Q_out| / Q_in, summed
        exactly (``math.fsum``) from the edge fluxes.  The solve refines the solution
        until it is at most ``BALANCE_TOLERANCE`` or double precision gives out; either
        way this is the figure reached, never a figure assumed.
    local_balance : float
        Largest nodal mass-balance residual / total inflow (reported, not enforced).
    converged : bool
        ``balance <= BALANCE_TOLERANCE``.  When ``False`` a
        :class:`FlowAccuracyWarning` was issued naming the balance reached and the
        conductance contrast of the network.
    refinements : int
        Iterative-refinement steps taken after the first solve (0 on most networks).
    isolated : (n,) bool array
        Nodes with no path to a pressure boundary (left out of the solve).
    n_isolated, n_isolated_edges : int
    solver : str
        ``"direct"`` or ``"amg"``; ``iterations`` is 0 for the direct solver.
    seconds : dict
        Wall-clock seconds for ``assemble``, ``setup``, ``solve``, ``check``, ``total``.
    """

    pressure: np.ndarray
    flux: np.ndarray
    node_inflow: np.ndarray
    boundary_inflow: dict
    balance: float
    local_balance: float
    isolated: np.ndarray
    n_isolated: int
    n_isolated_edges: int
    n_unknowns: int
    solver: str
    iterations: int
    seconds: dict = field(default_factory=dict)
    converged: bool = True
    refinements: int = 0

    @property
    def total_inflow(self) -> float:
        """Sum of all positive node inflows, m^3/s."""
        return float(self.node_inflow[self.node_inflow > 0].sum())

    def __str__(self) -> str:
        rows = [("unknowns", f"{self.n_unknowns}"), ("solver", f"{self.solver} ({self.iterations} it)")]
        rows += [(f"inflow {k}", f"{v:.6e} m^3/s") for k, v in self.boundary_inflow.items()]
        rows += [
            ("mass balance", f"{self.balance:.2e} (local {self.local_balance:.2e})"
             + ("" if self.converged else f", NOT converged (tolerance {BALANCE_TOLERANCE:.0e})")),
            ("isolated nodes", f"{self.n_isolated}"),
            ("seconds", ", ".join(f"{k} {v:.3f}" for k, v in self.seconds.items())),
        ]
        width = max(len(r[0]) for r in rows)
        return "FlowResult\n" + "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def _resolve_nodes(network: Network, key, what: str) -> np.ndarray:
    if isinstance(key, str):
        if key not in network.node_sets:
            raise ValueError(
                f"{what} refers to node set {key!r}, but the network has only "
                f"{sorted(network.node_sets)}"
            )
        return network.node_sets[key]
    nodes = np.atleast_1d(np.asarray(key, dtype=np.int64))
    if nodes.size and (nodes.min() < 0 or nodes.max() >= network.n_nodes):
        raise ValueError(f"{what} refers to node indices outside 0..{network.n_nodes - 1}")
    return nodes


def _items(conditions):
    """``(nodes, value)`` pairs from a mapping or a sequence of pairs.

    A sequence lets node index arrays (unhashable) stand as keys.
    """
    return conditions.items() if isinstance(conditions, Mapping) else list(conditions)


def _boundary_arrays(network: Network, pressure: Mapping | None, rate: Mapping | None,
                     require_pressure: bool = True):
    """Dirichlet mask and values, and the source vector, from the user's mappings.
    ``require_pressure=False`` lets a problem with storage go without a prescribed
    pressure (a closed network)."""
    n = network.n_nodes
    fixed = np.zeros(n, dtype=bool)
    value = np.zeros(n)
    if not pressure and require_pressure:
        raise ValueError("pressure must prescribe at least one node set, e.g. {'left': 1e5, 'right': 0}")
    for key, p in _items(pressure or {}):
        nodes = _resolve_nodes(network, key, "pressure")
        if nodes.size == 0:
            raise ValueError(f"pressure boundary {key!r} contains no nodes")
        p = np.broadcast_to(np.asarray(p, dtype=float), nodes.shape)
        if not np.all(np.isfinite(p)):
            raise ValueError(f"pressure on {key!r} must be finite, got {p[~np.isfinite(p)][0]!r}")
        clash = fixed[nodes] & (value[nodes] != p)
        if clash.any():
            raise ValueError(
                f"node {nodes[clash][0]} gets two different pressures (boundary {key!r} "
                "overlaps another one)"
            )
        fixed[nodes] = True
        value[nodes] = p
    source = np.zeros(n)
    for key, q in _items(rate or {}):
        nodes = _resolve_nodes(network, key, "rate")
        q = np.broadcast_to(np.asarray(q, dtype=float), nodes.shape)
        if not np.all(np.isfinite(q)):
            raise ValueError(f"rate on {key!r} must be finite")
        if np.any(fixed[nodes]):
            raise ValueError(f"rate boundary {key!r} overlaps a pressure boundary")
        np.add.at(source, nodes, q)
    return fixed, value, source


def _check_that_flow_occurs(network, fixed, value, source, label, free_nodes, next_to_boundary):
    """Raise :class:`NoFlowError` unless a source or two different boundary pressures
    share a connected piece of the network (otherwise every flux is exactly zero).

    ``label``: the component of each free node; ``next_to_boundary``: the ``(row,
    edge)`` pairs of :func:`_next_to_boundary`, the edges from free nodes to pressure
    nodes.
    """
    if np.any(source != 0):
        return
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    # The pressures around every free component, from its edges to pressure nodes
    # (asked first: the usual answer, from the few edges next to the boundaries).
    if len(free_nodes):
        row, edge = next_to_boundary
        a, b = e0[edge], e1[edge]
        comp, pressure = label[row], value[np.where(fixed[a], a, b)]
        n_comp = label.max() + 1 if len(label) else 0
        low = np.full(n_comp, np.inf)
        high = np.full(n_comp, -np.inf)
        np.minimum.at(low, comp, pressure)
        np.maximum.at(high, comp, pressure)
        if np.any(high > low):
            return
    # Edges joining two pressure nodes directly (a pass over all the edges).
    direct = fixed[e0] & fixed[e1]
    if np.any(value[e0[direct]] != value[e1[direct]]):
        return
    raise NoFlowError(
        "the network has no path between pressure boundaries of different pressure "
        "(and no sources): no flow can occur"
    )


def _dangling_trees(network: Network, keep: np.ndarray, max_rounds: int = 50):
    """Dead-end trees, peeled leaf by leaf: ``[(nodes, parents), ...]`` per round.

    A tree hanging from the network by one node carries no flow in steady state, so its
    nodes share the pressure of the node it hangs from.  Leaving them out of the linear
    system is exact and, in a DFN where a third of the nodes are fracture tips, it
    shrinks the system and improves its conditioning.  ``keep`` marks nodes that must
    stay (prescribed pressure or rate).  Peeling stops after ``max_rounds`` rounds
    (long dangling chains): what is left is solved as usual.

    Returns ``(rounds, degree)``: the rounds, and each node's number of neighbours
    among the nodes left (what :func:`_auto_choice` reads, kept from the peeling).

    Each round drops, at once, the edge of every leaf (a node with one edge left that
    is not kept) whose other end is not a leaf too (a lone edge stays, for the
    components test); in a round the children come in the order of their edges.
    The work of a round is proportional to its leaves, not to the network: each node
    keeps the *sum of the indices of its edges left*, which at a leaf is the index of
    its one edge, so that no round scans the edges.  (Measured on the power-law
    1e6-edge DFN, 11 rounds: 0.22 CPU s when every round passed over all the edges.)
    """
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    n = network.n_nodes
    deg = np.bincount(network.edges.ravel(), minlength=n)
    edge_sum = np.zeros(n, dtype=np.int64)  # sum of the indices of each node's edges left
    index = np.arange(network.n_edges, dtype=np.int64)
    np.add.at(edge_sum, e0, index)
    np.add.at(edge_sum, e1, index)
    leaves = np.flatnonzero((deg == 1) & ~keep)
    rounds = []
    for _ in range(max_rounds):
        edge = edge_sum[leaves]
        other = e0[edge] + e1[edge] - leaves
        drop = (deg[other] != 1) | keep[other]  # not a lone edge between two leaves
        edge = np.sort(edge[drop])  # the edges in order; each leaf has one
        if not edge.size:
            break
        a, b = e0[edge], e1[edge]
        at_a = (deg[a] == 1) & ~keep[a]  # which end is the leaf
        child, parent = np.where(at_a, a, b), np.where(at_a, b, a)
        rounds.append((child, parent))
        deg[child] = 0
        np.subtract.at(deg, parent, 1)
        np.subtract.at(edge_sum, parent, edge)
        # The next leaves: parents left with one edge (a leaf's partner on a lone edge
        # stays a leaf and is never dropped: it is not looked at again).
        leaves = np.unique(parent[(deg[parent] == 1) & ~keep[parent]])  # sorted, a parent once
    return rounds, deg


def _system_nodes(network: Network, keep: np.ndarray, with_degree: bool = False):
    """The dead-end trees (see :func:`_dangling_trees`) and the mask of the nodes left
    in the linear system once they are peeled; with ``with_degree``, also each node's
    number of neighbours in the system (see :func:`_solved_degrees`)."""
    trees, degree = _dangling_trees(network, keep)
    in_system = np.ones(network.n_nodes, dtype=bool)
    for child, _ in trees:
        in_system[child] = False
    return (trees, in_system, degree) if with_degree else (trees, in_system)


def _fill_dead_ends(p: np.ndarray, trees) -> None:
    """No flow in a dead end: every peeled node takes the pressure it hangs from."""
    for child, parent in reversed(trees):
        p[child] = p[parent]


def _node_rows(array: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``array[index]`` of an (n, k) array (the nodes' coordinates) and integer node
    indices: the same rows, gathered by ``np.take``.  Why: numpy's fancy indexing of a
    2-D array by a 1-D index runs through its general index iterator, several times
    slower than ``take``'s copy of whole rows: measured on the dense 1e6-edge DFN's 4.9e5
    free nodes (CPU ms, warm, min of 7, one thread, load 3.3) 9.3 against 1.6 in index
    order, 36 against 5.5 in a random (Morton) order."""
    return np.take(array, index, axis=0)


def assemble(network: Network, fixed, value, source, conductance, active, spatial: bool = False,
             compiled: bool = False):
    """Reduced system ``A p_free = b`` for the active, non-Dirichlet nodes.

    Returns ``A`` (CSR, symmetric positive semi-definite; definite once components with
    no pressure boundary are removed), ``b`` and the free-node indices, row ``k`` of
    ``A`` the node ``free_nodes[k]``.  Edges with an end outside ``active`` play no
    part.  The rows follow the nodes' numbering, or with ``spatial`` the Morton order
    of their coordinates (:func:`fracnet.direct.spatial_order`), so that neighbours in
    the plane get nearby rows (see :func:`_spatial_rows`).

    ``compiled``: assemble by the compiled kernel
    :func:`fracnet.ordering_kernels.reduced_system` (numba; the same system, see
    :mod:`fracnet.ordering_kernels`), for a solve that loads numba anyway
    (:func:`_compiled_assembly`); in numpy where numba does not load.
    """
    free = active & ~fixed
    free_nodes = np.flatnonzero(free)
    if compiled and 2 * network.n_edges + len(free_nodes) < 2**31:  # int32 indices
        system = _assemble_compiled(network, fixed, value, source, conductance, active, free_nodes, spatial)
        if system is not None:
            return system
    if spatial:
        free_nodes = free_nodes[_direct_module.spatial_order(_node_rows(network.nodes, free_nodes))]
    nf = len(free_nodes)
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    itype = np.int32 if network.n_nodes < 2**31 - 1 else np.int64
    # Each node's row, nf for a node that is not free: a spare row that the diagonal's
    # sums below fill and drop, so that they need no filtered copies of the edges.
    index = np.full(network.n_nodes, nf, dtype=itype)
    index[free_nodes] = np.arange(nf, dtype=itype)
    i0, i1 = index[e0], index[e1]
    # f0: edges whose first end is a free node and whose other end is in the system.
    f0, f1 = i0 < nf, i1 < nf
    weight = conductance
    if not active.all():
        # An edge to a peeled node plays no part (masked, rather than copying the edge
        # arrays without it).
        inside = active[e0] & active[e1]
        f0 &= inside
        f1 &= inside
        weight = np.where(inside, conductance, 0.0)
    # Diagonal: the sum of the conductances meeting at each free node.
    diag = (np.bincount(i0, weight, minlength=nf + 1) + np.bincount(i1, weight, minlength=nf + 1))[:nf]
    both = f0 & f1
    j0, j1, c = i0[both], i1[both], -conductance[both]
    diagonal_index = np.arange(nf, dtype=itype)
    A = sp.csr_matrix(
        (np.concatenate([c, c, diag]), (np.concatenate([j0, j1, diagonal_index]), np.concatenate([j1, j0, diagonal_index]))),
        shape=(nf, nf),
    )
    # Known pressures move to the right-hand side.
    b = source[free_nodes].copy()
    to_fixed = f0 & fixed[e1]
    b += np.bincount(i0[to_fixed], conductance[to_fixed] * value[e1[to_fixed]], minlength=nf)
    from_fixed = f1 & fixed[e0]
    b += np.bincount(i1[from_fixed], conductance[from_fixed] * value[e0[from_fixed]], minlength=nf)
    return A, b, free_nodes


def _assemble_compiled(network, fixed, value, source, conductance, active, candidates, spatial):
    """``(A, b, free_nodes)`` of :func:`assemble` by
    :func:`fracnet.ordering_kernels.reduced_system` (loaded from numba's cache through
    :func:`fracnet.numba_start.call`), the Morton order of the rows included, or
    ``None`` where that module does not load (numba missing, or no cache directory).
    ``candidates``: the free nodes in increasing order."""
    try:
        from .ordering_kernels import reduced_system
    except (ImportError, RuntimeError):
        return None
    from .numba_start import call
    from .ordering import compiled_morton_arguments

    nf = len(candidates)
    spatial = bool(spatial and nf)
    # The Morton codes' arguments, or stand-ins of the same types (not read).
    xy = _node_rows(network.nodes, candidates) if spatial else np.zeros((1, 2))
    morton, depth = compiled_morton_arguments(xy)
    free_nodes, indptr, indices, data, b = call(
        reduced_system, network.edges, np.ascontiguousarray(conductance, dtype=float), fixed, value, source,
        active, candidates.astype(np.int64, copy=False), network.n_nodes, spatial, *morton, depth)
    A = sp.csr_matrix((data, indices, indptr), shape=(nf, nf))
    A.has_canonical_format = True  # rows sorted, duplicates summed by the kernel
    return A, b, free_nodes


def _compiled_assembly(network, in_system, fixed, degree, spatial: bool, boundary_edges=None) -> bool:
    """Whether :func:`assemble` runs compiled
    (:func:`fracnet.ordering_kernels.reduced_system`): where the solve is expected to
    go to the multifrontal backend, which loads numba anyway, i.e. where the rows are
    numbered in Morton order (:func:`_spatial_rows`: the direct solver, without
    CHOLMOD), numba is installed, and the system is large enough
    (``MULTIFRONTAL_MIN_UNKNOWNS``) and regular enough for
    :func:`fracnet.direct.geometric_backend` to answer "multifrontal".  Nowhere else:
    a solve that does not use numba (AMG, qdldl, CHOLMOD, small systems) must not pay
    its start (0.3 CPU s or more) for the assembly.

    Regular is asked, before the assembly, of each free node's neighbours among the
    free nodes (``degree``, the dead-end peeling's count of neighbours in the system,
    less its edges to prescribed-pressure nodes, ``boundary_edges``: those are not
    entries of the matrix that ``_direct`` tests with :func:`fracnet.direct.is_regular`).
    "Expected", not exact, for two reasons: parallel edges count once per edge here and
    once in the matrix (counting distinct neighbours would take a sort of the edges,
    0.06-0.11 CPU s on the dense 1e6-edge DFN, a third of the assembly), and the
    components test (:func:`_without_isolated`) may still drop a few unknowns.  With
    many parallel edges the choice is numpy's where the matrix is regular (a missed
    gain, not a wasted start of numba).

    Measured (dense 1e6-edge DFN, 4.9e5 unknowns, CPU s of ``assemble`` after numba's
    import, one thread): see :mod:`fracnet.ordering_kernels`.
    """
    if not spatial:
        return False
    free = in_system & ~fixed
    n = int(np.count_nonzero(free))
    if n < _direct_module.MULTIFRONTAL_MIN_UNKNOWNS or not _direct_module._imports("numba"):
        return False
    # Each free node's edges to prescribed pressures (the inner ends of the boundary
    # edges; a peeled inner end is not free and not read): few, so one bincount.
    _, _, inner = _boundary_edges(network, fixed) if boundary_edges is None else boundary_edges
    free_degree = degree - np.bincount(inner, minlength=network.n_nodes)
    return (_direct_module.common_degree_fraction(free_degree[free])
            >= _direct_module.GEOMETRIC_MIN_REGULAR_FRACTION)


def _boundary_edges(network: Network, fixed):
    """Edges with exactly one prescribed-pressure end, ``(edge, sign, inner)``.

    ``sign`` is +1 where ``edges[edge, 0]`` is the prescribed end (a positive flux then
    enters the network there), -1 where ``edges[edge, 1]`` is; ``inner`` is the other
    end.  Edges joining two prescribed nodes carry a flux that leaves one boundary node
    and enters another: it never crosses the boundary, and is left out.
    """
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    edge = np.flatnonzero(fixed[e0] != fixed[e1])
    at_0 = fixed[e0[edge]]
    return edge, np.where(at_0, 1.0, -1.0), np.where(at_0, e1[edge], e0[edge])


def _next_to_boundary(network: Network, fixed, free_nodes, boundary_edges=None):
    """Edges joining a free node to a prescribed-pressure node: ``(row, edge)``, the
    free node's position in ``free_nodes`` and the edge index, one entry per edge."""
    edge, _, inner = _boundary_edges(network, fixed) if boundary_edges is None else boundary_edges
    index = np.full(network.n_nodes, -1, dtype=np.int64)
    index[free_nodes] = np.arange(len(free_nodes))
    row = index[inner]
    solved = row >= 0  # not a peeled dead end
    return row[solved], edge[solved]


def _boundary_conductance(network: Network, fixed, conductance, free_nodes, boundary_edges=None,
                          next_to_boundary=None) -> np.ndarray:
    """Conductance from each free node straight to the pressure boundaries, m^3/(Pa s).

    Summed from the edges (all terms positive, so exact to rounding), in the order of
    ``free_nodes``.  In exact arithmetic it is the row sum of the reduced matrix.
    ``next_to_boundary``: :func:`_next_to_boundary` for these ``free_nodes``, where known.
    """
    if next_to_boundary is None:
        next_to_boundary = _next_to_boundary(network, fixed, free_nodes, boundary_edges)
    row, edge = next_to_boundary
    return np.bincount(row, conductance[edge], minlength=len(free_nodes))


def _components(A):
    """``(number, label)`` of the connected components of the graph of ``A``.

    Usually the whole graph is one piece: a breadth-first search from node 0 then
    reaches every node, and that is all it takes.  Only where it does not are the
    components labelled one by one.  (Measured on the 1.9e6-unknown Voronoi system:
    the search 0.05 s, ``connected_components`` 0.34 s.  From node 0 because the
    numbering starts in a corner of most networks: from a node on the inlet side, in
    the middle of the numbering, the same search took 0.15 s.)
    """
    n = A.shape[0]
    if n and len(csgraph.breadth_first_order(A, 0, directed=True, return_predecessors=False)) == n:
        return 1, np.zeros(n, dtype=np.int32)
    return csgraph.connected_components(A, directed=False)


def _without_isolated(network, fixed, value, source, A, b, free_nodes, boundary_edges=None,
                      next_to_boundary=None):
    """Drop the free components that touch no pressure boundary (singular blocks), and
    make sure that some flow occurs at all (else :class:`NoFlowError`).

    A component of the free-node graph reaches a pressure boundary exactly when one of
    its nodes is joined by an edge to a prescribed-pressure node.  (Read from the
    edges, not from the row sums of ``A``: a row sum is a difference of large numbers,
    and on a network whose conductances span 1e12 a real but weak link to the boundary
    drowns in its rounding error.)  ``next_to_boundary``: :func:`_next_to_boundary` for
    these ``free_nodes``, where known.
    """
    if next_to_boundary is None:
        next_to_boundary = _next_to_boundary(network, fixed, free_nodes, boundary_edges)
    n_comp, label = _components(A)
    _check_that_flow_occurs(network, fixed, value, source, label, free_nodes, next_to_boundary)
    touches = np.zeros(n_comp, dtype=bool)
    touches[label[next_to_boundary[0]]] = True
    keep = touches[label]
    if keep.all():
        return A, b, free_nodes
    stray = free_nodes[~keep & (source[free_nodes] != 0)]
    if stray.size:
        raise ValueError(
            f"a rate is prescribed at node {stray[0]}, which has no path to any pressure "
            "boundary: no steady state exists"
        )
    return A[keep][:, keep], b[keep], free_nodes[keep]


def _solved_degrees(network: Network, in_system: np.ndarray, free_nodes: np.ndarray) -> np.ndarray:
    """Number of neighbours in the system (dead ends peeled) of each solved node."""
    e = network.edges
    alive = in_system[e[:, 0]] & in_system[e[:, 1]]
    # All edges counted, then the few with an end peeled off taken away: faster than
    # gathering the live ones (dense DFN: 4 % of the edges are dead ends; 35 -> 17 ms).
    degree = np.bincount(e.ravel(), minlength=network.n_nodes)
    degree -= np.bincount(e[~alive].ravel(), minlength=network.n_nodes)
    return degree[free_nodes]


def chain_fraction(network: Network, in_system: np.ndarray, free_nodes: np.ndarray) -> float:
    """Fraction of the solved nodes that have exactly two neighbours in the system
    (links of a chain, as left on a DFN's traces once its dead ends are peeled)."""
    degree = _solved_degrees(network, in_system, free_nodes)
    return float(np.mean(degree == 2)) if len(free_nodes) else 0.0


def _spatial_rows(network, in_system, fixed, degree, solver) -> bool:
    """Whether :func:`assemble` numbers the unknowns in the Morton order of their
    coordinates: on systems of ``fracnet.direct.QDLDL_SPATIAL_MIN_UNKNOWNS`` unknowns
    or more that go to the direct solver ("auto" asked before the assembly, on the
    nodes left once the dead ends are peeled; the components test may still drop a
    few), unless the backend is CHOLMOD (``fracnet.direct.default_backend``), which
    orders by its own AMD or geometrically and factorises by supernodes: the
    renumbering was measured with qdldl only.

    The threshold is compared with the unknowns *before* the elimination of
    low-degree nodes (:func:`_eliminate_sparse_nodes`), which is not done yet here,
    while it was measured, and ``_QDLDL`` applies it, on the system after it: on a
    sparse DFN, which loses a quarter to a third of its unknowns to the elimination,
    systems from about 2.7e4 eliminated unknowns on are renumbered here, which qdldl
    would renumber itself only from 4.0e4 on.  Acceptable: there the renumbering here
    neither gains nor costs, measured (CPU s of ``fracnet.solve(..., solver="direct")``,
    Morton rows off -> on, 8 interleaved pairs in one process, load 4.0-4.1): the
    sparse 1e5-edge DFN (3.9e4 unknowns, 2.7e4 after elimination) 0.110-0.124 ->
    0.111-0.118, the power-law one (3.5e4, 2.4e4) 0.096-0.139 -> 0.100-0.143, a DFN of
    5.1e4 unknowns (4.1e4) 0.208-0.223 -> 0.199-0.220.

    Why: a DFN comes numbered trace by trace, and in that order the
    elimination and the factorisation jump through memory.  Renumbered once here, in
    the assembly's own pass, every step after it reads in order and qdldl needs no
    renumbering of its own (``fracnet.direct._QDLDL``).  Measured, CPU s of
    ``fracnet.solve`` in fresh CLI processes, 2 runs each at load 7-8, with qdldl's own
    renumbering of the eliminated system -> renumbered here: two sets 2.24-2.31 ->
    2.00-2.02, power law 2.00-2.21 -> 1.90-1.96, lognormal 1.13-1.21 -> 1.08-1.14; the
    dense DFN (multifrontal, in the geometric ordering either way) 2.78-2.88 ->
    2.73-2.74.  Not for AMG: on the Voronoi 1e6-block system (numbered locally
    already) the ordering cost 0.6 s and saved 0.2 in CG (7.33-8.03 -> 7.87-7.98).
    Against the code before both renumberings (``benchmarks/fracnet_before_after.py``,
    3 interleaved pairs, load 7-8, with the elimination rewritten too): two sets
    2.24-2.49 -> 1.82-2.08, power law 2.10-2.27 -> 1.71-1.81, lognormal 1.26-1.29 ->
    1.02-1.05, sparse 1e6 edges 1.72-1.78 -> 1.27-1.36.
    """
    if solver == "amg":
        return False
    candidates = np.flatnonzero(in_system & ~fixed)
    if len(candidates) < _direct_module.QDLDL_SPATIAL_MIN_UNKNOWNS:
        return False
    if _direct_module.default_backend(len(candidates)) == "cholmod":
        return False  # orders by its own AMD (or geometrically), supernodal: not measured
    return solver == "direct" or _auto_choice(network, in_system, candidates, degree) == "direct"


def _auto_choice(network, in_system, free_nodes, degree=None) -> str:
    """"direct" or "amg", whichever was measured faster on such a network (see
    ``AUTO_DIRECT_MAX``, ``AUTO_CHAIN_FRACTION`` and ``AUTO_CHOLMOD_DIRECT_MAX``).
    ``degree``: each node's number of neighbours in the system, where known (the
    peeling of the dead ends counts them: :func:`_system_nodes`)."""
    n = len(free_nodes)
    if n <= AUTO_DIRECT_MAX:
        return "direct"
    if n > max(AUTO_CHAIN_DIRECT_MAX, AUTO_CHOLMOD_DIRECT_MAX):
        return "amg"
    degree = _solved_degrees(network, in_system, free_nodes) if degree is None else degree[free_nodes]
    if n <= AUTO_CHAIN_DIRECT_MAX and np.mean(degree == 2) >= AUTO_CHAIN_FRACTION:
        return "direct"
    if n <= AUTO_CHOLMOD_DIRECT_MAX and np.mean(degree) >= AUTO_CHOLMOD_MIN_DEGREE:
        if _direct_module.default_backend(n) == "cholmod":
            return "direct"
        # Without CHOLMOD, a regular graph (a dense DFN, a lattice) is factorised in the
        # geometric ordering, by the multifrontal backend (or SuperLU without numba:
        # fracnet.direct.geometric_backend).
        # The network's degrees count fixed neighbours and parallel edges, which the
        # matrix that `_direct` tests (`fracnet.direct.is_regular`) does not: the same
        # measure on the same nodes, off only at the boundaries.
        if (n >= _direct_module.geometric_min_unknowns()
                and _direct_module.common_degree_fraction(degree) >= _direct_module.GEOMETRIC_MIN_REGULAR_FRACTION):
            return "direct"
    return "amg"


#: The elimination of low-degree nodes before a direct factorisation
#: (:func:`_eliminate_sparse_nodes`) is skipped where fewer than this fraction of the
#: nodes have the low degree it looks for (sparse DFNs: 0.5-0.7; dense DFN: 0.08).
ELIMINATION_MIN_FRACTION = 0.2


def _eliminate_sparse_nodes(A, max_degree: int = 3):
    """One exact step of block Gaussian elimination before the factorisation.

    An independent set ``S`` of nodes with at most ``max_degree`` neighbours (no two
    of them adjacent, so ``A_SS`` is diagonal) is eliminated::

        (A_FF - A_FS D_S^-1 A_SF) x_F = b_F - A_FS D_S^-1 b_S,   x_S = D_S^-1 (b_S - A_SF x_F)

    which is the star-mesh transform of each such node: its conductances to its
    neighbours become direct links among them (a degree-2 node: two resistors in
    series).  The Schur complement is again a graph Laplacian, smaller.  Why: SuperLU's
    time here goes per column more than per fill-in entry, and on a sparse DFN a
    quarter of the unknowns go at almost no cost (measured on the 1e6-edge DFN:
    4.4e5 -> 3.3e5 unknowns, direct solve 1.64-1.90 s -> 1.48-1.77 s in 4 A/B runs).
    The pressures differ from a plain LU's by 4e-10 relative, as much as two
    orderings of the plain LU differ on such a system: its conductances span many
    decades.  The mass balance is checked afterwards either way.

    Written out node by node (each eliminated node's at most ``max_degree`` neighbours
    and conductances in padded arrays, its fill added to ``A_FF`` in one merge of two
    canonical matrices) rather than by sparse products (``A_FS D_S^-1 A_FS^T``, three
    products and transposes): the same Schur complement to rounding (entries within
    1e-14 of the largest; tests/fracnet/test_fixed_costs.py), returned in canonical
    form, so that qdldl's lower triangle is taken in place.  CPU s of elimination and
    lower triangle, one process, 4 interleaved repeats, load 3.2-4.1: two sets (4.0e5
    unknowns) 0.34-0.42 -> 0.29-0.34, power law (4.1e5) 0.34-0.41 -> 0.29-0.35,
    lognormal (2.5e5) 0.20-0.39 -> 0.17-0.22.

    Returns ``(A_F, reduce, back, kept)``: ``reduce(b) -> b_F`` and ``back(x_F, b) ->
    x``, so that one factorisation of ``A_F`` solves for any right-hand side ``b``;
    ``kept`` are the indices of ``A``'s unknowns that ``A_F`` keeps, in its order
    (``None`` where the step is skipped and ``A_F`` is ``A``).
    """
    n = A.shape[0]
    # Canonical first: the degrees are counted from the row lengths, which a duplicate
    # entry would inflate, and the gathers below read each row sorted, once.
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    degree = np.diff(A.indptr) - 1
    if n == 0 or np.mean(degree <= max_degree) < ELIMINATION_MIN_FRACTION:
        # Too few candidates for the step to pay: on the dense 1e6-edge DFN 8 % of the
        # nodes have degree <= 3, 7 % would go, and the step cost 0.25 s (CPU, load 7)
        # while the factorisation of the 93 % left took as long as that of the whole.
        return A, lambda b: b, lambda x_F, b: x_F, None
    # Luby-style selection with a fixed pseudo-random priority per node (reproducible):
    # a candidate is taken when its priority beats every candidate neighbour's.
    priority = ((np.arange(n, dtype=np.uint64) * np.uint64(2654435761)) % np.uint64(2**32)).astype(np.int64)
    priority[degree > max_degree] = -1
    rows = np.repeat(np.arange(n), np.diff(A.indptr))
    neighbour_priority = np.where(A.indices != rows, priority[A.indices], -1)
    best_neighbour = np.maximum.reduceat(neighbour_priority, A.indptr[:-1])
    eliminated = (priority >= 0) & (priority > best_neighbour)
    S, F = np.flatnonzero(eliminated), np.flatnonzero(~eliminated)
    n_F = len(F)
    itype = A.indices.dtype
    position_F = np.full(n, -1, dtype=itype)  # each unknown's index in A_F, -1 for S
    position_F[F] = np.arange(n_F, dtype=itype)
    d_S = A.diagonal()[S]
    # Each eliminated node's neighbours (all in F: S is independent) and conductance
    # entries, padded to max_degree columns with the index n_F (a spare entry, 0) and
    # the value 0, which add nothing.
    in_S_row = eliminated[rows]
    off_diagonal = A.indices != rows
    entry = np.flatnonzero(in_S_row & off_diagonal)  # row by row: grouped by node of S
    count = np.diff(A.indptr)[S] - 1
    first = np.cumsum(count) - count
    which = np.repeat(np.arange(len(S)), count)
    slot = np.arange(len(entry)) - first[which]
    neighbour = np.full((len(S), max_degree), n_F, dtype=itype)
    a_FS = np.zeros((len(S), max_degree))
    neighbour[which, slot] = position_F[A.indices[entry]]
    a_FS[which, slot] = A.data[entry]
    # A_FF: A's entries between kept unknowns, in place (still sorted row by row).
    inside = ~in_S_row & ~eliminated[A.indices]
    indptr = np.zeros(n_F + 1, dtype=A.indptr.dtype)
    np.cumsum(np.bincount(position_F[rows[inside]], minlength=n_F), out=indptr[1:])
    A_FF = sp.csr_matrix((A.data[inside], position_F[A.indices[inside]], indptr), shape=(n_F, n_F))
    A_FF.has_canonical_format = True
    # The star-mesh fill: each eliminated node links its neighbours p, q with
    # -a_ps a_qs / d_s (the diagonal p = q included).
    real = neighbour < n_F
    pair = real[:, :, None] & real[:, None, :]
    fill = sp.csr_matrix(
        (-(a_FS[:, :, None] * a_FS[:, None, :] / d_S[:, None, None])[pair],
         (np.broadcast_to(neighbour[:, :, None], pair.shape)[pair],
          np.broadcast_to(neighbour[:, None, :], pair.shape)[pair])),
        shape=(n_F, n_F),
    )
    A_F = A_FF + fill  # both canonical: one merge, canonical again

    def reduce(b):
        # b_F - A_FS D_S^-1 b_S, each eliminated node's share sent to its neighbours.
        share = a_FS * (b[S] / d_S)[:, None]
        return b[F] - np.bincount(neighbour.ravel(), share.ravel(), minlength=n_F + 1)[:n_F]

    def back(x_F, b):
        x = np.empty(n)
        x[F] = x_F
        x[S] = (b[S] - (a_FS * np.append(x_F, 0.0)[neighbour]).sum(axis=1)) / d_S
        return x

    return A_F, reduce, back, F


def _factorise(A_F, backend=None, coordinates=None, regular=None):
    """Sparse factorisation of the symmetric positive definite ``A_F``; returns
    ``solve(b)``: CHOLMOD's supernodal Cholesky where installed (large systems, ordered
    by geometric nested dissection from the ``coordinates`` of its unknowns), else
    LDL^T with AMD ordering (qdldl), or SuperLU without either (:mod:`fracnet.direct`).
    Everything around it (elimination, refinement) only needs the returned ``solve``."""
    return factorize(A_F, backend, coordinates=coordinates, regular=regular).solve


def _geometric(A, coordinates, backend) -> bool:
    """Whether ``A`` as it stands is factorised in the geometric ordering by
    ``backend`` (the default backend for its size): its unknowns' ``coordinates`` are
    given, its graph is regular (:func:`fracnet.direct.is_regular`) and the backend
    orders geometrically (CHOLMOD, or in qdldl's place on a large system the
    multifrontal backend or SuperLU: :func:`fracnet.direct.geometric_backend`)."""
    # Below that size the qdldl/SuperLU paths keep the elimination first: skipping it
    # was measured only on larger systems.
    if coordinates is None or (backend in ("qdldl", "superlu")
                               and A.shape[0] < _direct_module.geometric_min_unknowns()):
        return False
    if not _direct_module.is_regular(A):
        return False
    return _direct_module.geometric_backend(backend, A, coordinates, True) in (
        "cholmod", "superlu", "multifrontal")


def _direct(A, b, coordinates=None, spatial: bool = False):
    """Direct solve of ``A x = b``.  Returns ``(x, solve, setup_s, solve_s)`` where
    ``solve(rhs)`` reuses the factorisation (for iterative refinement).
    ``coordinates``: the unknowns' positions (n, 2), for the ordering; ``spatial``:
    the unknowns are numbered in Morton order already (:func:`_spatial_rows`), so
    qdldl is not given them to renumber again."""
    t0 = time.perf_counter()
    # No diagonal scaling D^-1/2 A D^-1/2 first: measured on 60 x 60 lattices with
    # lognormal apertures (s = 3, 12 seeds), refinement then reached 1e-8 on 8 seeds
    # against 10 without it, and never on a seed where the plain system failed.
    # The backend for the system's size before the elimination, as "auto" chose on it
    # (a network just above CHOLMOD_MIN_UNKNOWNS may shrink below it).
    backend = _direct_module.default_backend(A.shape[0])
    if _geometric(A, coordinates, backend):
        # A regular graph goes to the geometric ordering whole: the elimination would
        # leave a graph too irregular for it (Voronoi: 96 % of the nodes of degree 3
        # before, 51 % of degree 4 after), ordered by AMD instead.  Measured on the
        # Voronoi 1e6-block system (CHOLMOD, CPU s of elimination + ordering +
        # analysis + factorisation + solve, one run each at load 3): eliminated and
        # AMD 1.47 + 0.05 + 2.21 + 3.16 + 0.21 = 7.1 (what was done), eliminated and
        # geometric 1.15 + 0.81 + 0.39 + 3.02 + 0.20 = 5.6, geometric alone 0.78 +
        # 0.41 + 3.57 + 0.25 = 5.0.
        A_F, reduce, back, kept = A, (lambda b: b), (lambda x_F, b: x_F), None
        regular = True
    else:
        A_F, reduce, back, kept = _eliminate_sparse_nodes(A)
        regular = None
    coordinates_F = coordinates if coordinates is None or kept is None else coordinates[kept]
    # Whether the graph is regular decides both the backend and the ordering: asked once.
    if regular is None and coordinates_F is not None:
        regular = _direct_module.is_regular(A_F)
    # Without CHOLMOD, a large regular system goes to SuperLU in the geometric ordering.
    backend = _direct_module.geometric_backend(backend, A_F, coordinates_F, regular)
    if spatial and backend == "qdldl":
        coordinates_F = None  # only read for qdldl's renumbering, done already
    solve_F = _factorise(A_F, backend, coordinates_F, regular)

    def solve_A(rhs):
        return back(solve_F(reduce(rhs)), rhs)

    t1 = time.perf_counter()
    x = solve_A(b)
    return x, solve_A, t1 - t0, time.perf_counter() - t1


def _local_order(A, b, free_nodes):
    """``A``, ``b`` and ``free_nodes`` renumbered so that neighbours get nearby indices.

    Reverse Cuthill-McKee: a DFN comes numbered trace by trace, and in that order
    Gauss-Seidel jumps through memory.  Measured on a 4.4e5-unknown DFN: AMG-CG 3.0 s
    -> 1.6 s for 0.1 s of reordering (no gain for the direct solver, whose ordering
    does its own).  Only when the numbering is not local already: the median index
    distance between neighbours is ~1e-5 n for a Voronoi network, ~1e-2 n for a DFN,
    ~1e-3 n after RCM.
    """
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))[::16]  # a sample is enough
    if np.median(np.abs(A.indices[::16] - rows)) <= 2e-3 * A.shape[0]:
        return A, b, free_nodes
    order = csgraph.reverse_cuthill_mckee(A, symmetric_mode=True)
    return A[order][:, order], b[order], free_nodes[order]


def _amg(A, b, tol, x0=None, ml=None, boundary_conductance=None, flow=None, maxiter=1000):
    """AMG-preconditioned CG, stopped on the residual and on the mass balance.

    ``boundary_conductance``: conductance from each free node to the pressure
    boundaries (default: the row sums of ``A``, which cancel badly on networks of
    large conductance contrast); ``flow``: see :func:`fracnet.amg.balance_cg`.
    """
    t0 = time.perf_counter()
    if ml is None:
        ml = laplacian_sa_solver(A, **AMG_SETTINGS)
    t1 = time.perf_counter()
    if boundary_conductance is None:
        # The Laplacian's rows sum to zero before the Dirichlet nodes are removed.
        boundary_conductance = np.asarray(A.sum(axis=1)).ravel()
        boundary_conductance[np.abs(boundary_conductance) < 1e-12 * A.diagonal()] = 0.0
    if not hasattr(ml, "fracnet_cycle"):  # made once, reused by the refinement steps
        ml.fracnet_cycle = v_cycle(ml, AMG_SWEEPS)
    x, iterations = balance_cg(
        A, b, ml.fracnet_cycle, boundary_conductance, x0=x0, rtol=tol,
        balance_tol=0.5 * BALANCE_TOLERANCE, maxiter=maxiter, flow=flow,
    )
    return x, ml, iterations, t1 - t0, time.perf_counter() - t1


def _plane_guess(network, fixed, value, free_nodes):
    """Initial guess: the least-squares plane ``p = a + b x + c y`` through the
    prescribed pressures.  Between two opposite sides of a sample it is the solution of
    a homogeneous medium, so CG only has to find the network's deviation from it."""
    xy = network.nodes[fixed]
    basis = np.column_stack([np.ones(len(xy)), xy - xy.mean(axis=0)])
    coefficients, *_ = np.linalg.lstsq(basis, value[fixed], rcond=None)
    free_xy = _node_rows(network.nodes, free_nodes) - xy.mean(axis=0)
    return coefficients[0] + free_xy @ coefficients[1:]


def _fluxes(network, conductance, pressure, active_edges, pressure_low=None):
    """Edge fluxes (m^3/s, from ``edges[:, 0]`` to ``edges[:, 1]``) and the net rate
    leaving each node through its edges.

    ``pressure_low``: optional low-order part of the pressures, the sum of the
    iterative-refinement corrections.  The flux of an edge is then
    ``C ((p_i - p_j) + (low_i - low_j))``: the first difference is exact for nearby
    pressures, so fluxes resolve pressure differences far below the last digit of
    ``p``, which is what a high-conductance edge near a 1e5 Pa boundary needs
    (measured on 60 x 60 lattices, s = 3, direct solver: 10 of 12 seeds reach 1e-8 so,
    6 of 12 when the corrections are added to ``p`` itself).
    """
    n = network.n_nodes
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    every = active_edges.all()  # the usual case: no copies of the edge arrays
    a0, a1 = (e0, e1) if every else (e0[active_edges], e1[active_edges])
    drop = pressure[a0] - pressure[a1]
    if pressure_low is not None:
        drop += pressure_low[a0] - pressure_low[a1]
    if every:
        flux = conductance * drop
    else:  # inactive edges carry nothing
        flux = np.zeros(network.n_edges)
        flux[active_edges] = conductance[active_edges] * drop
    # Net rate leaving each node through its edges = rate injected there.
    return flux, np.bincount(e0, flux, minlength=n) - np.bincount(e1, flux, minlength=n)


def _global_balance(flux, inflow, fixed, active, source, boundary_edges):
    """``(|Q_in - Q_out| / Q_in, Q_in)`` of the edge fluxes, in m^3/s.

    What enters through the pressure boundaries and sources against what leaves.
    (Summing the nodal inflows over *all* nodes would give 0 whatever the pressures
    are: every edge flux leaves one node and enters another.)  The mismatch is a sum
    of large terms of both signs that nearly cancel, so it is summed exactly
    (``math.fsum``) edge by edge over the ``boundary_edges`` (see
    :func:`_boundary_edges`).
    """
    edge, sign = boundary_edges[0], boundary_edges[1]
    terms = np.concatenate([sign * flux[edge], source[source != 0]])
    through_boundary = inflow[fixed & active]
    total_in = through_boundary[through_boundary > 0].sum() + source[source > 0].sum()
    return abs(math.fsum(terms)) / max(total_in, 1e-300), float(total_in)


def _refine(network, conductance, p, active_edges, fixed, active, source, free_nodes, trees,
            boundary_edges, correct, scale, flux, inflow, balance, total_in):
    """Iterative refinement: solve for a correction from the residual of the fluxes.

    The residual of node ``i`` is its injected rate minus the net flux leaving it,
    ``s_i - sum_j C_ij (p_i - p_j)``, formed from pressure *differences* (each edge
    flux to the accuracy of the flux itself, not of ``C_ij p_i``, whose rounding on a
    1e5 Pa boundary next to a conductance 1e10 times the network's is ~1e-6 of the
    flow).  Its sum is exactly the global imbalance.  (Measured on 60 x 60 lattices,
    s = 2: twelve steps of the textbook ``r = b - A x`` leave 3e-8 to 5e-6; this
    residual reaches 2e-10 or better in one step.)  The corrections accumulate in a
    separate low-order pressure (see :func:`_fluxes`).  Stops at the tolerance, after
    ``MAX_REFINEMENTS`` steps, or when ``STALL_STEPS`` steps in a row fail to halve the
    best imbalance; returns the best state seen and the steps taken:
    ``(flux, inflow, balance, total_in, low, steps)``.
    """
    low = np.zeros(network.n_nodes)
    best = (flux, inflow, balance, total_in, low.copy())
    steps = stalled = 0
    for steps in range(1, MAX_REFINEMENTS + 1):
        residual = (source - inflow)[free_nodes] / scale
        low[free_nodes] += correct(residual)
        _fill_dead_ends(low, trees)
        flux, inflow = _fluxes(network, conductance, p, active_edges, low)
        balance, total_in = _global_balance(flux, inflow, fixed, active, source, boundary_edges)
        if not np.isfinite(balance):
            break
        # Progress is not monotone (a step may raise the imbalance before the next
        # lowers it): give up after STALL_STEPS steps without halving the best.
        if balance <= 0.5 * best[2]:
            stalled = 0
        else:
            stalled += 1
        if balance < best[2]:
            best = (flux, inflow, balance, total_in, low.copy())
        if balance <= BALANCE_TOLERANCE or stalled >= STALL_STEPS:
            break
    return (*best, steps)


def _accuracy_message(balance, solver, refinements, conductance, active_edges, network, fixed):
    """The text of a :class:`FlowAccuracyWarning`: what was reached, and why."""
    flowing = active_edges & ~(fixed[network.edges[:, 0]] & fixed[network.edges[:, 1]])
    c = conductance[flowing]
    contrast = c.max() / c.min() if c.size else 1.0
    cause = (
        "more than double precision resolves on this network"
        if solver == "direct"
        else "at which AMG-CG converges slowly (solver='direct' may get further)"
    )
    return (
        f"mass balance {balance:.1e} misses the tolerance {BALANCE_TOLERANCE:.0e} "
        f"({solver} solver, {refinements} refinement steps): the edge conductances span "
        f"a factor C_max/C_min = {contrast:.1e}, {cause} (cubic law: conductance ~ "
        "aperture^3).  FlowResult.balance is the figure reached; converged is False."
    )


def solve(
    network: Network,
    pressure: Mapping,
    rate: Mapping | None = None,
    fluid: Fluid = WATER,
    solver: str = "auto",
    tol: float = 1e-8,
) -> FlowResult:
    """Steady flow with prescribed pressures and injection rates.

    Parameters
    ----------
    network : Network
    pressure : mapping
        Dirichlet conditions, ``{node set name or node indices: pressure in Pa}``;
        e.g. ``{"left": 2e5, "right": 0.0}``.  A value may be one number for the set or
        one per node.  A sequence of ``(nodes, value)`` pairs is accepted too, so that
        node index arrays can stand as keys.
    rate : mapping, optional
        Injection rates, ``{node set or indices: m^3/s}`` applied at each node of the
        set; positive into the network (a well), negative out of it.
    fluid : Fluid
        Supplies the viscosity (Pa s).
    solver : {"auto", "direct", "amg"}
        "auto" picks the direct solver up to ``AUTO_DIRECT_MAX`` unknowns, and up to
        ``AUTO_CHAIN_DIRECT_MAX`` on chain-rich networks (sparse DFNs, see
        ``AUTO_CHAIN_FRACTION``), and up to ``AUTO_CHOLMOD_DIRECT_MAX`` on networks
        whose nodes have on average ``AUTO_CHOLMOD_MIN_DEGREE`` neighbours or more
        (DFNs), where CHOLMOD is installed or, without it, where the graph is regular
        (a dense DFN, a lattice: SuperLU in the geometric ordering); AMG otherwise.
    tol : float
        Relative residual ``||r|| / ||b||`` for AMG-CG.  Whatever the residual,
        iterations continue until the global mass balance holds to half of
        ``BALANCE_TOLERANCE`` (see :func:`fracnet.amg.balance_cg`); the balance is
        computed again from the edge fluxes afterwards, and refined (both solvers) if
        it misses the tolerance.

    Returns
    -------
    FlowResult
        ``converged`` tells whether ``balance <= BALANCE_TOLERANCE``.

    Warns
    -----
    FlowAccuracyWarning
        When the tolerance is not reached after refinement (at most
        ``MAX_REFINEMENTS`` steps): the message gives the balance reached and the
        conductance contrast C_max/C_min of the flowing edges.
    """
    # Large temporaries on ordinary pages: fewer stalls in the kernel (fracnet.memory).
    # Only on large networks, where it was measured to help; on 1e5 edges it was
    # 0-15 % slower in 6 of 8 interleaved pairs of CLI runs (direct solver).
    pages = small_pages() if network.n_edges >= SMALL_PAGES_MIN_EDGES else contextlib.nullcontext()
    with pages:
        return _solve(network, pressure, rate, fluid, solver, tol)


def _solve(network, pressure, rate, fluid, solver, tol):
    """The work of :func:`solve`, which documents it."""
    if solver not in ("auto", "direct", "amg"):
        raise ValueError(f"solver must be 'auto', 'direct' or 'amg', got {solver!r}")
    t_start = time.perf_counter()
    fixed, value, source = _boundary_arrays(network, pressure, rate)
    conductance = cubic_law_conductance(
        network.aperture, network.length, fluid.viscosity, network.width
    )
    trees, in_system, degree = _system_nodes(network, fixed | (source != 0), with_degree=True)
    # "auto"'s choice, asked once on the nodes left once the dead ends are peeled: the
    # numbering of the rows needs it before the assembly, and it holds after it unless
    # the components test drops unknowns (the same nodes, the same degrees: 6 ms of
    # gathers and counts on the dense 1e6-edge DFN).
    expected = solver
    if solver == "auto":
        expected = _auto_choice(network, in_system, np.flatnonzero(in_system & ~fixed), degree)
    spatial = _spatial_rows(network, in_system, fixed, degree, expected)
    boundary_edges = _boundary_edges(network, fixed)
    compiled = _compiled_assembly(network, in_system, fixed, degree, spatial, boundary_edges)
    A, b, free_nodes = assemble(network, fixed, value, source, conductance, in_system, spatial,
                                compiled=compiled)
    # The edges from free nodes to pressure nodes, found once: the components test and
    # (AMG) the boundary conductances read them while the free nodes stay the same.
    next_to_boundary = _next_to_boundary(network, fixed, free_nodes, boundary_edges)
    A, b, kept = _without_isolated(network, fixed, value, source, A, b, free_nodes, boundary_edges,
                                   next_to_boundary)
    if kept is not free_nodes:
        free_nodes, next_to_boundary = kept, None
        expected = _auto_choice(network, in_system, free_nodes, degree) if solver == "auto" else solver
    if len(free_nodes):
        # Conductances are ~1e-12 m^3/(Pa s): scale the system to order one so that no
        # absolute threshold inside the solvers bites.  The solution is unchanged.
        scale = A.diagonal().mean()
        A.data /= scale
        b /= scale
    t_assembled = time.perf_counter()

    chosen = expected
    p = np.where(fixed, value, np.nan)
    iterations, setup_s, solve_s = 0, 0.0, 0.0
    correct = None  # solve(residual) -> correction, for iterative refinement
    if len(free_nodes) == 0:
        chosen = "none"
    elif chosen == "direct":
        x, correct, setup_s, solve_s = _direct(A, b, _node_rows(network.nodes, free_nodes), spatial)
        p[free_nodes] = x
    else:
        t0 = time.perf_counter()
        A, b, ordered = _local_order(A, b, free_nodes)
        if ordered is not free_nodes:
            free_nodes, next_to_boundary = ordered, None
        reorder_s = time.perf_counter() - t0
        to_boundary = _boundary_conductance(network, fixed, conductance, free_nodes, boundary_edges,
                                            next_to_boundary) / scale
        x, ml, iterations, setup_s, solve_s = _amg(
            A, b, tol, x0=_plane_guess(network, fixed, value, free_nodes), boundary_conductance=to_boundary
        )
        setup_s += reorder_s

        def correct(residual):
            nonlocal iterations
            # The correction only has to be good to a few digits (refinement repeats),
            # but its own residuals must sum to well below the tolerance: the test on
            # the balance is against the flow of the whole solution.
            dx, _, more, _, _ = _amg(
                A, residual, 1e-4, ml=ml, boundary_conductance=to_boundary,
                flow=total_in / scale, maxiter=500,
            )
            iterations += more
            return dx

        p[free_nodes] = x

    _fill_dead_ends(p, trees)
    # The nodes that have a pressure: prescribed, solved, or hanging from a solved one.
    # The others have no path to a pressure boundary.
    active = np.where(fixed, 0.0, np.nan)
    active[free_nodes] = 0.0
    _fill_dead_ends(active, trees)
    active = np.isfinite(active)
    if not np.all(np.isfinite(p[active])):
        raise ValueError("the solve produced non-finite pressures; check apertures and lengths")
    if active.all():  # the usual case: no isolated component, no gathers over the edges
        active_edges = np.ones(network.n_edges, dtype=bool)
    else:
        active_edges = active[network.edges[:, 0]] & active[network.edges[:, 1]]
    t_check = time.perf_counter()
    flux, inflow = _fluxes(network, conductance, p, active_edges)
    balance, total_in = _global_balance(flux, inflow, fixed, active, source, boundary_edges)
    refinements = 0
    if balance > BALANCE_TOLERANCE and correct is not None:
        t0 = time.perf_counter()
        flux, inflow, balance, total_in, low, refinements = _refine(
            network, conductance, p, active_edges, fixed, active, source, free_nodes, trees,
            boundary_edges, correct, scale, flux, inflow, balance, total_in,
        )
        # The reported pressures are the refined ones to double precision; the fluxes
        # keep the refinement's extra digits (see _fluxes).
        p[free_nodes] += low[free_nodes]
        _fill_dead_ends(p, trees)
        refine_s = time.perf_counter() - t0
        solve_s += refine_s
        t_check += refine_s  # "check" stays the cost of measuring the balance
    residual = inflow[free_nodes] - source[free_nodes]
    local = float(np.abs(residual).max()) / max(total_in, 1e-300) if len(free_nodes) else 0.0
    converged = bool(balance <= BALANCE_TOLERANCE)
    if not converged:
        warnings.warn(
            _accuracy_message(balance, chosen, refinements, conductance, active_edges, network, fixed),
            FlowAccuracyWarning,
            stacklevel=3,  # the caller of solve()
        )

    boundary = {}
    for name, members in network.node_sets.items():
        boundary[name] = float(inflow[members].sum())
    t_end = time.perf_counter()
    isolated = ~active
    return FlowResult(
        pressure=p,
        flux=flux,
        node_inflow=inflow,
        boundary_inflow=boundary,
        balance=float(balance),
        local_balance=float(local),
        isolated=isolated,
        n_isolated=int(isolated.sum()),
        n_isolated_edges=int((~active_edges).sum()),
        n_unknowns=len(free_nodes),
        solver=chosen,
        iterations=int(iterations),
        converged=converged,
        refinements=int(refinements),
        seconds=dict(
            assemble=t_assembled - t_start,
            setup=setup_s,
            solve=solve_s,
            check=t_end - t_check,
            total=t_end - t_start,
        ),
    )
