"""The one data structure of ``fracnet``: a graph of fracture segments.

Nodes are fracture intersections (or pore "domains"); edges are fracture segments
("pipes") carrying flow by the cubic law.  Everything a flow problem needs is stored as
plain arrays, one entry per node or per edge (structure of arrays, as OpenPNM's pores
and throats, without its object machinery).

Units are SI: coordinates, apertures, lengths and widths in m, normal stiffness in Pa/m.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

__all__ = ["Network"]


def _checked_node_sets(node_sets, n: int) -> dict:
    """Named node sets as int64 index arrays, each checked to lie in ``0..n-1``."""
    checked = {}
    for key, members in dict(node_sets).items():
        members = np.asarray(members, dtype=np.int64).ravel()
        if members.size and (members.min() < 0 or members.max() >= n):
            raise ValueError(f"node set {key!r} refers to nodes outside 0..{n - 1}")
        checked[str(key)] = members
    return checked


def _positive_and_finite(values: np.ndarray) -> bool:
    """Whether every value is positive and finite (none NaN), by two reductions and no
    temporary arrays: a NaN makes the minimum NaN, which is not positive."""
    return values.size == 0 or bool(values.min() > 0 and values.max() < np.inf)


def _as_float_array(name: str, value, shape_len: int, expected: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(shape_len, float(array))
    array = np.ascontiguousarray(array)
    if array.shape != (shape_len,):
        raise ValueError(
            f"{name} must have one value per edge ({expected}), got shape {array.shape}"
        )
    return array


@dataclass(frozen=True, eq=False)
class Network:
    """A 2D fracture network (graph) with per-edge hydraulic properties.

    Parameters
    ----------
    nodes : (n, 2) array of float
        Node coordinates in m.
    edges : (m, 2) array of int
        Node indices of the two ends of each edge.  Edge ``e`` is oriented from
        ``edges[e, 0]`` to ``edges[e, 1]``; a positive edge flux flows that way.
    aperture : (m,) array or float
        Hydraulic aperture ``a`` in m, strictly positive.
    width : (m,) array or float, optional
        Out-of-plane width ``w`` of each fracture in m (1 m: flow per unit thickness).
    length : (m,) array, optional
        Hydraulic length in m.  Computed from the node coordinates when omitted.
    normal_stiffness, residual_aperture, max_aperture : (m,) arrays, optional
        ``k_n`` (Pa/m), ``a_res`` and ``a_max`` (m) for the aperture-stress laws of
        :mod:`fracnet.aperture`.  ``None`` when the network has no stress data.
    set_id : (m,) array of int, optional
        Which fracture set each edge belongs to (0 by default).
    node_sets : mapping of str to int arrays, optional
        Named groups of nodes (``left``, ``right``, ``bottom``, ``top``, wells ...)
        used to prescribe boundary conditions.
    domain : (xmin, xmax, ymin, ymax), optional
        The sample's box in m, when it is more than the nodes' extent (a parallel set
        has no node on its top and bottom sides).  Used for permeability upscaling.

    All arrays are validated on construction; a bad value raises ``ValueError`` naming
    the argument.  The object is immutable: use :meth:`with_aperture` or
    :func:`dataclasses.replace` to derive a changed network.
    """

    nodes: np.ndarray
    edges: np.ndarray
    aperture: np.ndarray
    width: np.ndarray | float = 1.0
    length: np.ndarray | None = None
    normal_stiffness: np.ndarray | None = None
    residual_aperture: np.ndarray | None = None
    max_aperture: np.ndarray | None = None
    set_id: np.ndarray | None = None
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    domain: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        nodes = np.ascontiguousarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 2:
            raise ValueError(f"nodes must be an (n, 2) array of coordinates, got shape {nodes.shape}")
        if not np.all(np.isfinite(nodes)):
            raise ValueError("nodes contain NaN or infinite coordinates")
        n = len(nodes)

        edges = np.asarray(self.edges)
        if edges.size == 0:
            edges = edges.reshape(0, 2)
        if edges.ndim != 2 or edges.shape[1] != 2:
            raise ValueError(f"edges must be an (m, 2) array of node indices, got shape {edges.shape}")
        if not np.issubdtype(edges.dtype, np.integer):
            if not np.all(np.mod(edges, 1) == 0):
                raise ValueError("edges must hold integer node indices")
        edges = np.ascontiguousarray(edges, dtype=np.int64)
        m = len(edges)
        if m and (edges.min() < 0 or edges.max() >= n):
            bad = edges[(edges < 0) | (edges >= n)][0]
            raise ValueError(f"edges refer to node index {bad}, outside 0..{n - 1}")
        if m and np.any(edges[:, 0] == edges[:, 1]):
            e = int(np.flatnonzero(edges[:, 0] == edges[:, 1])[0])
            raise ValueError(f"edge {e} joins node {edges[e, 0]} to itself")

        aperture = _as_float_array("aperture", self.aperture, m, "m")
        if not _positive_and_finite(aperture):
            e = int(np.flatnonzero(~(aperture > 0) | ~np.isfinite(aperture))[0])
            raise ValueError(f"aperture must be positive and finite, edge {e} has {aperture[e]!r} m")

        width = _as_float_array("width", self.width, m, "m")
        if not _positive_and_finite(width):
            raise ValueError("width must be positive and finite for every edge")

        if self.length is None:
            x, y = nodes[:, 0], nodes[:, 1]
            length = np.hypot(x[edges[:, 1]] - x[edges[:, 0]], y[edges[:, 1]] - y[edges[:, 0]])
        else:
            length = _as_float_array("length", self.length, m, "m")
        if not _positive_and_finite(length):
            e = int(np.flatnonzero(~(length > 0) | ~np.isfinite(length))[0])
            raise ValueError(
                f"edge {e} has zero or invalid length {length[e]!r} m (nodes {edges[e].tolist()})"
            )

        optional = {}
        for name in ("normal_stiffness", "residual_aperture", "max_aperture"):
            value = getattr(self, name)
            if value is not None:
                value = _as_float_array(name, value, m, "SI units")
                if np.any(value < 0) or np.any(np.isnan(value)):
                    raise ValueError(f"{name} must be non-negative and not NaN")
                optional[name] = value
        if "normal_stiffness" in optional and np.any(optional["normal_stiffness"] == 0):
            raise ValueError("normal_stiffness must be positive (Pa/m)")

        if self.set_id is None:
            set_id = np.zeros(m, dtype=np.int64)
        else:  # a copy of the caller's array
            set_id = np.asarray(self.set_id)
            if set_id.shape != (m,):
                raise ValueError(f"set_id must have one value per edge, got shape {set_id.shape}")
            set_id = set_id.astype(np.int64)

        node_sets = _checked_node_sets(self.node_sets, n)

        if self.domain is not None:
            domain = tuple(float(v) for v in self.domain)
            if len(domain) != 4 or not (domain[1] > domain[0] and domain[3] > domain[2]):
                raise ValueError(f"domain must be (xmin, xmax, ymin, ymax) with positive size, got {self.domain!r}")
            object.__setattr__(self, "domain", domain)

        set_ = object.__setattr__
        set_(self, "nodes", nodes)
        set_(self, "edges", edges)
        set_(self, "aperture", aperture)
        set_(self, "width", width)
        set_(self, "length", length)
        for name in ("normal_stiffness", "residual_aperture", "max_aperture"):
            set_(self, name, optional.get(name))
        set_(self, "set_id", set_id)
        set_(self, "node_sets", node_sets)

    # ------------------------------------------------------------------ sizes
    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` of the sample, m: ``domain`` if given, else the
        extent of the nodes."""
        if self.domain is not None:
            return self.domain
        # Column by column: a reduction along axis 0 of the (n, 2) array runs an inner
        # loop of length 2 per node, 20x slower (1.9e6 nodes: 0.16 against 0.008 CPU s).
        x, y = self.nodes[:, 0], self.nodes[:, 1]
        return float(x.min()), float(x.max()), float(y.min()), float(y.max())

    @property
    def tangent(self) -> np.ndarray:
        """Unit vector along each edge, from its first to its second node, (m, 2)."""
        d = self.nodes[self.edges[:, 1]] - self.nodes[self.edges[:, 0]]
        return d / np.hypot(d[:, 0], d[:, 1])[:, None]

    def degree(self) -> np.ndarray:
        """Number of edges meeting at each node."""
        return np.bincount(self.edges.ravel(), minlength=self.n_nodes)

    # ---------------------------------------------------------------- changes
    def with_aperture(self, aperture) -> "Network":
        """The same network with new apertures (m), e.g. after loading."""
        return replace(self, aperture=aperture)

    def with_node_sets(self, **sets) -> "Network":
        """The same network with extra or replaced named node sets."""
        merged = dict(self.node_sets)
        merged.update(sets)
        # The arrays were checked when this network was made: check only the sets.
        # (dataclasses.replace would check every array again, 0.15 s on 3e6 edges.)
        changed = copy.copy(self)
        object.__setattr__(changed, "node_sets", _checked_node_sets(merged, self.n_nodes))
        return changed

    def subnetwork(self, keep_edges: np.ndarray) -> "Network":
        """The network restricted to the edges where ``keep_edges`` is true.

        Nodes no longer used by any edge are dropped and node sets renumbered.
        """
        keep_edges = np.asarray(keep_edges, dtype=bool)
        used = np.zeros(self.n_nodes, dtype=bool)
        used[self.edges[keep_edges].ravel()] = True
        new_index = np.cumsum(used) - 1
        pick = lambda a: None if a is None else a[keep_edges]  # noqa: E731
        return Network(
            nodes=self.nodes[used],
            edges=new_index[self.edges[keep_edges]],
            aperture=self.aperture[keep_edges],
            width=self.width[keep_edges],
            length=self.length[keep_edges],
            normal_stiffness=pick(self.normal_stiffness),
            residual_aperture=pick(self.residual_aperture),
            max_aperture=pick(self.max_aperture),
            set_id=self.set_id[keep_edges],
            node_sets={k: new_index[v[used[v]]] for k, v in self.node_sets.items()},
            domain=self.domain,
        )

    def boundary_sets(self, tol: float = 1e-9) -> "Network":
        """Add node sets ``left``, ``right``, ``bottom`` and ``top``.

        A node belongs to a side when it lies within ``tol`` times the extent of
        that side's coordinate (the CLI's rule: 1e-9 of the extent).
        """
        xmin, xmax, ymin, ymax = self.bounds
        x, y = self.nodes[:, 0], self.nodes[:, 1]
        ex = tol * max(xmax - xmin, 1e-300)
        ey = tol * max(ymax - ymin, 1e-300)
        return self.with_node_sets(
            left=np.flatnonzero(x <= xmin + ex),
            right=np.flatnonzero(x >= xmax - ex),
            bottom=np.flatnonzero(y <= ymin + ey),
            top=np.flatnonzero(y >= ymax - ey),
        )

    def __repr__(self) -> str:
        sets = ", ".join(f"{k}:{len(v)}" for k, v in self.node_sets.items())
        return (
            f"Network(n_nodes={self.n_nodes}, n_edges={self.n_edges}, "
            f"aperture=[{self.aperture.min():.3g}, {self.aperture.max():.3g}] m, "
            f"node_sets={{{sets}}})"
        )
