"""Measurements on a disc assembly: stress tensor, porosity, coordination number.

Stress (tension positive, Pa), from the contact forces (Love-Weber)::

    sigma = -(1 / V) sum_c f_c (x) l_c

with ``f_c`` the force that disc ``i`` exerts on disc ``j`` through contact ``c`` (linear
spring and parallel bond), ``l_c = x_j - x_i`` the branch vector and ``V`` the volume
(area times thickness) of the region.  In a measurement circle each contact counts half
for each of its discs centred inside, and ``V`` is their volume over ``1 - porosity``.  Normal contact forces are the elastic part ``k_n delta`` (the dashpots
vanish at rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["contact_forces", "stress_tensor", "disc_stress", "Circle", "porosity", "coordination_number"]


@dataclass(frozen=True)
class Circle:
    """Measurement circle: centre ``(x, y)`` and radius, m."""

    centre: tuple
    radius: float

    def contains(self, points: np.ndarray) -> np.ndarray:
        return np.hypot(*(np.asarray(points) - np.asarray(self.centre)).T) <= self.radius

    @property
    def area(self) -> float:
        return float(np.pi * self.radius**2)


def contact_forces(sim):
    """Touching pairs ``(k, 2)``, force on ``j`` from ``i`` ``(k, 2)`` N, contact points
    ``(k, 2)`` m: every model's (:meth:`Simulation.pair_forces`): default contacts,
    parallel bonds (a bonded pair adds its bond's normal and shear force) and smooth
    joints (their force on the joint plane)."""
    pairs, forces, points, _ = sim.pair_forces()
    return pairs, forces, points


def stress_tensor(sim, region: Circle | None = None) -> np.ndarray:
    """Average stress (2 x 2, Pa, tension positive) in ``region`` (default: the box
    spanned by the walls, or by the discs when there are none)."""
    pairs, forces, points = contact_forces(sim)
    branch = sim.x[pairs[:, 1]] - sim.x[pairs[:, 0]]
    if region is None:
        inside = np.ones(len(pairs), dtype=bool)
        if len(sim.wall_point):
            extent = np.ptp(sim.wall_point, axis=0)
        else:
            extent = np.ptp(np.vstack([sim.x - sim.radius[:, None], sim.x + sim.radius[:, None]]), axis=0)
        area = float(extent[0] * extent[1])
        return -np.einsum("ka,kb->ab", forces[inside], branch[inside]) / (area * sim.thickness)
    # Measurement circle, as PFC: each contact counts half for each of its discs centred
    # inside, and the volume is those discs' own, divided by (1 - porosity).
    members = region.contains(sim.x)
    weight = 0.5 * (members[pairs[:, 0]].astype(float) + members[pairs[:, 1]])
    volume = np.pi * np.sum(sim.radius[members] ** 2) * sim.thickness / (1.0 - porosity(sim, region))
    return -np.einsum("k,ka,kb->ab", weight, forces, branch) / volume


def disc_stress(sim) -> np.ndarray:
    """Stress in every disc (n, 2, 2), Pa, tension positive: the Love-Weber sum over its
    own contacts, each counting half, over the disc's volume ``pi r^2 t``.  Summed with
    the volumes as weights it gives the same total as :func:`stress_tensor` (whose
    region volume then includes the pores)."""
    pairs, forces, _ = contact_forces(sim)
    branch = sim.x[pairs[:, 1]] - sim.x[pairs[:, 0]]
    moment = -0.5 * np.einsum("ka,kb->kab", forces, branch)
    total = np.zeros((len(sim.x), 2, 2))
    np.add.at(total, pairs[:, 0], moment)
    np.add.at(total, pairs[:, 1], moment)
    return total / (np.pi * sim.radius**2 * sim.thickness)[:, None, None]


def _lens_area(d, r1, r2):
    """Area of the intersection of circles of radii ``r1``, ``r2`` whose centres are ``d``
    apart (arrays broadcast together)."""
    d, r1, r2 = np.broadcast_arrays(np.asarray(d, float), np.asarray(r1, float), np.asarray(r2, float))
    out = np.zeros(d.shape)
    nested = d <= np.abs(r1 - r2)
    out[nested] = np.pi * np.minimum(r1, r2)[nested] ** 2
    cut = (d < r1 + r2) & ~nested
    dc, a, b = d[cut], r1[cut], r2[cut]
    alpha = np.arccos(np.clip((dc**2 + a**2 - b**2) / (2 * dc * a), -1, 1))  # half-angles of the lens
    beta = np.arccos(np.clip((dc**2 + b**2 - a**2) / (2 * dc * b), -1, 1))
    out[cut] = a**2 * (alpha - np.sin(2 * alpha) / 2) + b**2 * (beta - np.sin(2 * beta) / 2)
    return out


def porosity(sim, region: Circle) -> float:
    """Void fraction of ``region``: 1 - (area of the discs inside it) / its area (exact
    circle-circle intersections, overlaps of touching discs neglected)."""
    d = np.hypot(*(sim.x - np.asarray(region.centre)).T)
    solid = _lens_area(d, sim.radius, region.radius).sum()
    return float(1.0 - solid / region.area)


def coordination_number(sim, region: Circle | None = None) -> float:
    """Mean number of contacts per disc (bonded or touching) for discs centred in ``region``."""
    pairs, _, _ = contact_forces(sim)
    pairs = np.unique(np.sort(pairs, axis=1), axis=0)  # a bonded contact counts once
    count = np.bincount(pairs.ravel(), minlength=len(sim.x))
    members = np.ones(len(sim.x), dtype=bool) if region is None else region.contains(sim.x)
    return float(count[members].mean())
