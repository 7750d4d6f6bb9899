"""Compiled loops of the coupling step between flow steps (:meth:`PoreFluid.relax`):
domain volumes at today's positions, their undrained pressures and the pressure forces
on the discs.  The same formulas as the numpy of :mod:`dem.fluid.domains` and
:meth:`dem.fluid.coupling.PoreFluid.pressure_forces`, in one pass over the triangles."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def triangle_pore_volumes(x, radius, tri, thickness, out):
    """Pore volume (m^3) of each triangle: its area minus the three disc sectors at its
    corners, at least 0, times the thickness."""
    for t in range(tri.shape[0]):
        a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
        area = 0.5 * ((x[b, 0] - x[a, 0]) * (x[c, 1] - x[a, 1]) - (x[b, 1] - x[a, 1]) * (x[c, 0] - x[a, 0]))
        sectors = 0.0
        for k in range(3):
            o, u, v = tri[t, k], tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
            ux, uy = x[u, 0] - x[o, 0], x[u, 1] - x[o, 1]
            vx, vy = x[v, 0] - x[o, 0], x[v, 1] - x[o, 1]
            angle = np.arctan2(abs(ux * vy - uy * vx), ux * vx + uy * vy)
            sectors += 0.5 * angle * radius[o] * radius[o]
        out[t] = max(area - sectors, 0.0) * thickness


@njit(cache=True)
def undrained_step(x, radius, tri, tri_domain, content, fixed, fixed_value, bulk_modulus, min_volume, thickness,
                   far_field, outline, volume, pressure, force, triangle_volume):
    """Volumes, undrained pressures ``K_f (m / V - 1)`` of the free domains and the
    pressure forces (written into ``force``, N)."""
    triangle_pore_volumes(x, radius, tri, thickness, triangle_volume)
    volume[:] = 0.0
    for t in range(tri.shape[0]):
        d = tri_domain[t]
        if d >= 0:
            volume[d] += triangle_volume[t]
    for d in range(volume.shape[0]):
        volume[d] = max(volume[d], min_volume)
        pressure[d] = fixed_value[d] if fixed[d] else bulk_modulus * (content[d] / volume[d] - 1.0)
    pressure_forces(x, tri, tri_domain, pressure, thickness, far_field, outline, force)


@njit(cache=True)
def pressure_forces(x, tri, tri_domain, pressure, thickness, far_field, outline, force):
    """Pressure forces on the discs (written into ``force``, N): each triangle of a
    domain pushes its corner discs on their two half-edges, the far field pushes on the
    half-edges of the outline (see :meth:`dem.fluid.coupling.PoreFluid.pressure_forces`)."""
    force[:, :] = 0.0
    for t in range(tri.shape[0]):
        d = tri_domain[t]
        if d < 0:
            continue
        scale = 0.5 * pressure[d] * thickness
        for k in range(3):
            a, b, c = tri[t, k], tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
            force[a, 0] += scale * (x[b, 1] - x[c, 1])
            force[a, 1] += scale * (x[c, 0] - x[b, 0])
    half = 0.5 * far_field * thickness
    for e in range(outline.shape[0]):
        u, v = outline[e, 0], outline[e, 1]
        fx, fy = -half * (x[v, 1] - x[u, 1]), half * (x[v, 0] - x[u, 0])
        force[u, 0] += fx
        force[u, 1] += fy
        force[v, 0] += fx
        force[v, 1] += fy
