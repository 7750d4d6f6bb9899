"""Canonical networks with known answers, shared by tests, verification and tutorials.

In the spirit of ``pyamg.gallery``: each function returns a ready :class:`Network`
(SI units, node sets ``left``/``right``/``bottom``/``top`` where they make sense).
"""

from __future__ import annotations

import numpy as np

from .network import Network

__all__ = ["single_fracture", "parallel_set", "series_fractures", "rotated_parallel_set", "lattice"]


def single_fracture(length: float = 1.0, aperture: float = 1e-4, segments: int = 1, width: float = 1.0) -> Network:
    """One straight fracture along x from 0 to ``length``, cut into ``segments`` edges."""
    x = np.linspace(0.0, length, segments + 1)
    nodes = np.column_stack([x, np.zeros_like(x)])
    edges = np.column_stack([np.arange(segments), np.arange(1, segments + 1)])
    return Network(
        nodes=nodes, edges=edges, aperture=aperture, width=width,
        node_sets=dict(left=[0], right=[segments]),
    )


def parallel_set(size: float = 1.0, spacing: float = 0.1, aperture: float = 1e-4) -> Network:
    """Parallel fractures along x in a ``size x size`` square, ``spacing`` apart.

    The fractures sit at the centres of ``size / spacing`` strips, so that the set's
    intensity inside the square is exactly ``1 / spacing``: Snow's ``k = a^3 / (12 s)``.
    """
    count = int(round(size / spacing))
    if not np.isclose(count * spacing, size):
        raise ValueError(f"size / spacing must be a whole number, got {size}/{spacing}")
    y = (np.arange(count) + 0.5) * spacing
    nodes = np.vstack([np.column_stack([np.zeros(count), y]), np.column_stack([np.full(count, size), y])])
    edges = np.column_stack([np.arange(count), count + np.arange(count)])
    # Nodes on y = 0 and y = size do not exist: bottom and top are empty sides.
    return Network(
        nodes=nodes, edges=edges, aperture=aperture,
        node_sets=dict(left=np.arange(count), right=count + np.arange(count)),
        domain=(0.0, size, 0.0, size),
    )


def series_fractures(lengths, apertures) -> Network:
    """Fractures of given lengths (m) and apertures (m) joined end to end along x."""
    lengths = np.asarray(lengths, dtype=float)
    x = np.r_[0.0, np.cumsum(lengths)]
    nodes = np.column_stack([x, np.zeros_like(x)])
    k = len(lengths)
    edges = np.column_stack([np.arange(k), np.arange(1, k + 1)])
    return Network(nodes=nodes, edges=edges, aperture=apertures, node_sets=dict(left=[0], right=[k]))


def rotated_parallel_set(angle_degrees: float, size: float = 1.0, spacing: float = 0.05, aperture: float = 1e-4) -> Network:
    """Straight parallel fractures at ``angle`` from x, clipped to the square.

    Each trace runs from side to side without crossing another, so under a linear
    boundary pressure ``p = -g . x`` its flow is exact: the permeability tensor is
    ``a^3/12 * (sum of trace lengths / area) * t t^T`` with ``t`` the trace direction.
    """
    from .generators import _clip_to_box
    from .segments import segments_to_network

    theta = np.radians(angle_degrees)
    t = np.array([np.cos(theta), np.sin(theta)])
    n = np.array([-t[1], t[0]])
    centre = np.array([size / 2, size / 2])
    reach = size  # half-length that certainly crosses the square
    offsets = np.arange(-size, size + spacing / 2, spacing) + spacing / 2
    mid = centre + offsets[:, None] * n
    a, b, keep = _clip_to_box(mid - reach * t, mid + reach * t, (0.0, size, 0.0, size))
    length = np.hypot(*(b - a).T)
    keep &= length > 1e-3 * size
    return segments_to_network(a[keep], b[keep], aperture, domain=(0.0, size, 0.0, size))


def lattice(nx: int = 10, ny: int = 10, spacing: float = 0.01, aperture: float = 1e-4) -> Network:
    """A square lattice of ``nx x ny`` nodes joined to their 4 neighbours."""
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    nodes = np.column_stack([ix.ravel(), iy.ravel()]) * spacing
    idx = np.arange(nx * ny).reshape(nx, ny)
    horizontal = np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()])
    vertical = np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])
    return Network(
        nodes=nodes,
        edges=np.vstack([horizontal, vertical]),
        aperture=aperture,
        node_sets=dict(left=idx[0], right=idx[-1], bottom=idx[:, 0], top=idx[:, -1]),
    )
