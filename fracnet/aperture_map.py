"""Flow through a fracture's aperture map: the fracture plane as a lattice of pipes.

A rough fracture's aperture sampled on a grid over its plane, ``a[j, i]`` at
``(x[i], z[j])`` (``x`` the flow direction, ``z`` across the fracture), becomes a
:class:`~fracnet.network.Network`: one node per sample, joined to its neighbours along
x and along z.  A pressure ``dp`` on the nodes of the first column (``x[0]``) and 0 on
the last drives the flow; the sides ``z[0]`` and ``z[-1]`` are closed (no edge leaves
the lattice there).  :func:`fracnet.solve` solves it with its mass-balance check.  With
one row (``len(z) == 1``) it is the chain of :func:`fracnet.trace.trace_network`.

Each node stands for a cell of the plane: ``dx`` long (half of it at the two ends,
whose nodes sit on the ends) and ``dz`` wide (the row spacing; ``width`` in all with
one row).  An edge along x carries the flow of its row's strip, width ``dz``; an edge
along z the flow of its column's cell, width ``dx``.

The conductance of an edge
--------------------------
An edge is the strip of fracture between two sampled apertures ``a_0`` and ``a_1``.
Between them the gap is taken linear (the simplest interpolant, and the one
:func:`fracnet.trace.trace_network` uses along a trace), raised to the residual
aperture ``a_res`` where it falls below, and the local cubic law integrated exactly
along it: the edge's hydraulic aperture ``a_e`` has ``a_e^-3 = (1/L) int ds / a(s)^3``
(for ``a_0, a_1 >= a_res``, ``a_e^3 = 2 a_0^2 a_1^2 / (a_0 + a_1)``).  Why not a mean
of the two ``a^3``: the harmonic mean ``2 / (a_0^-3 + a_1^-3)`` is the exact rule for
an aperture constant over each half of the edge (steps at the mid-point), the geometric
mean ``(a_0 a_1)^(3/2)`` a rule of thumb for random fields with no exact case; the
linear gap lies between the two (with one end closed, ``a_0 = a_res``, and ``a_1 = 20
a_res``, they give 2.0, 38 and 89 ``a_res^3``: harmonic, linear, geometric; with
``a_0 = 0`` the linear gap, at ``a_res`` over the first 1/20 of the edge, gives 13), it makes a
uniform aperture exact whatever the grid, and with one row it *is* the trace's chain,
so the map and the chain differ only by the flow across z.

Closed spots
------------
Where the faces touch the aperture is 0; every aperture below ``a_res`` (1 um by
default, as for a trace) is raised to it, so the lattice never disconnects.  On a
chain that floor is the only way past a closed bin; on a map the flow goes round it
through the neighbouring rows, and ``a_res`` matters only where the closed spots cut
the plane from side to side.

What is returned
----------------
The total flow rate ``Q`` through the width ``W = n_z dz`` (the sum of the rows'
strips) over the length ``L = x[-1] - x[0]`` defines the hydraulic aperture::

    Q = W a_h^3 dp / (12 mu L)

and from it the fracture's permeability ``a_h^2 / 12`` (m^2) and a core's
``a_h^3 / (12 D)`` (:func:`fracnet.trace.core_permeability`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .laws import WATER, Fluid
from .network import Network
from .solve import solve
from .trace import DEFAULT_RESIDUAL_APERTURE, FractureFlow, _flow_fields, _linear_gap_aperture, closed_share, core_permeability

__all__ = ["CONDUCTANCE_RULES", "closed_share", "map_network", "MapPermeability", "map_permeability"]



def _check_grid(x, z, aperture, y, width):
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    aperture = np.asarray(aperture, dtype=float)
    if x.ndim != 1 or len(x) < 2 or not np.all(np.isfinite(x)):
        raise ValueError(f"x must be a finite 1D array of at least 2 positions (m), got shape {x.shape}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must increase strictly (the flow direction)")
    if z.ndim != 1 or len(z) < 1 or not np.all(np.isfinite(z)):
        raise ValueError(f"z must be a finite 1D array of at least 1 position (m), got shape {z.shape}")
    if np.any(np.diff(z) <= 0):
        raise ValueError("z must increase strictly (across the fracture)")
    if aperture.shape != (len(z), len(x)):
        raise ValueError(f"aperture must have shape (len(z), len(x)) = {(len(z), len(x))}, got {aperture.shape}")
    bad = ~np.isfinite(aperture) | (aperture < 0)
    if bad.any():
        j, i = np.argwhere(bad)[0]
        raise ValueError(f"aperture must be finite and >= 0 (m; 0 where the faces touch), "
                         f"aperture[{j}, {i}] = {aperture[j, i]!r}")
    if y is not None:
        y = np.asarray(y, dtype=float)
        if y.shape != aperture.shape or not np.all(np.isfinite(y)):
            raise ValueError(f"y must be finite with the shape of aperture {aperture.shape}, got {y.shape}")
    if len(z) == 1:
        if width is None or not (float(width) > 0 and np.isfinite(width)):
            raise ValueError(f"with one row, give its width (m, > 0), got width = {width!r}")
        dz = float(width)
    else:
        spacing = np.diff(z)
        if not np.allclose(spacing, spacing[0], rtol=1e-9):
            raise ValueError("z must be evenly spaced (each row stands for a strip of one width)")
        dz = float(spacing[0])
        if width is not None and not np.isclose(float(width), dz * len(z), rtol=1e-9):
            raise ValueError(f"width = {width!r} m differs from the rows' {len(z)} x {dz!r} m; leave it out")
    return x, z, aperture, y, dz


#: The rules for an edge's aperture from its two nodes' (see the module): ``linear`` (the
#: gap linear between them, the cubic law integrated: the default, the trace's rule),
#: ``harmonic`` (the harmonic mean of ``a^3``: each half of the edge at its node's
#: aperture), ``geometric`` (the geometric mean of ``a^3``).
CONDUCTANCE_RULES = ("linear", "harmonic", "geometric")


def _edge_apertures(a0: np.ndarray, a1: np.ndarray, a_res: float, rule: str) -> np.ndarray:
    """Hydraulic aperture (m) of edges between nodes of apertures ``a0`` and ``a1`` (m)
    by ``rule`` (:data:`CONDUCTANCE_RULES`), every aperture at least ``a_res``."""
    if rule == "linear":
        return _linear_gap_aperture(a0, a1, a_res)
    a0, a1 = np.maximum(a0, a_res), np.maximum(a1, a_res)
    if rule == "harmonic":
        return np.cbrt(2.0 / (a0**-3.0 + a1**-3.0))
    return np.sqrt(a0 * a1)  # geometric mean of a^3: (a0^3 a1^3)^(1/2) = (a0 a1)^(3/2)


def map_network(x, z, aperture, y=None, residual_aperture: float = DEFAULT_RESIDUAL_APERTURE,
                width: float | None = None, conductance: str = "linear") -> Network:
    """A lattice :class:`Network` over the fracture plane (see the module).

    Parameters
    ----------
    x : (nx,) array
        Positions along the flow direction, m, strictly increasing.
    z : (nz,) array
        Positions of the rows across the fracture, m, evenly spaced (``dz``).
    aperture : (nz, nx) array
        Mechanical aperture at the nodes, m (>= 0; 0 where the faces touch).
    y : (nz, nx) array, optional
        Height of the fracture's mid-plane at the nodes, m: given, an edge along x has
        the length of its trace's chord (as :func:`fracnet.trace.trace_network`); edges
        along z are ``dz`` long.
    residual_aperture : float
        ``a_res``, m (> 0): apertures below it are raised to it.
    width : float, optional
        With one row, its width ``w`` (m; the chain's out-of-plane width).  With several,
        ``dz`` each, ``n_z dz`` in all.
    conductance : {"linear", "harmonic", "geometric"}
        The edge's aperture from its nodes' (see the module; "linear" is the trace's
        rule, the others for a measure of how much the choice matters).

    Returns
    -------
    Network
        Node ``j * nx + i`` at ``(x[i], z[j])``; edges along x first (row by row), then
        along z; node sets ``inlet`` (column 0) and ``outlet`` (column nx - 1).
    """
    x, z, aperture, y, dz = _check_grid(x, z, aperture, y, width)
    if conductance not in CONDUCTANCE_RULES:
        raise ValueError(f"conductance must be one of {CONDUCTANCE_RULES}, got {conductance!r}")
    a_res = float(residual_aperture)
    if not (a_res > 0 and np.isfinite(a_res)):
        raise ValueError(f"residual_aperture must be positive (m), got {residual_aperture!r}")
    nz, nx = aperture.shape
    node = np.arange(nz * nx).reshape(nz, nx)
    # Along x: each row's chain, as a trace (linear gap, cubic law integrated).
    along_x = np.column_stack([node[:, :-1].ravel(), node[:, 1:].ravel()])
    a_x = np.concatenate([_edge_apertures(row[:-1], row[1:], a_res, conductance) for row in aperture])
    dx = np.diff(x)
    if y is None:
        length_x = np.tile(dx, nz)
    else:
        length_x = np.hypot(np.tile(dx, nz), np.diff(y, axis=1).ravel())
    width_x = np.full(len(along_x), dz)
    # Along z: between neighbouring rows, the same rule across; each column's cell wide.
    along_z = np.column_stack([node[:-1, :].ravel(), node[1:, :].ravel()])
    a_z = _edge_apertures(aperture[:-1], aperture[1:], a_res, conductance).ravel()
    cell = np.empty(nx)
    cell[1:-1] = 0.5 * (x[2:] - x[:-2])
    cell[0], cell[-1] = 0.5 * dx[0], 0.5 * dx[-1]
    width_z = np.tile(cell, max(nz - 1, 0))
    return Network(
        nodes=np.column_stack([np.tile(x, nz), np.repeat(z, nx)]),
        edges=np.vstack([along_x, along_z]).astype(np.int64),
        aperture=np.concatenate([a_x, a_z]),
        width=np.concatenate([width_x, width_z]),
        length=np.concatenate([length_x, np.full(len(along_z), dz)]),
        residual_aperture=np.full(len(along_x) + len(along_z), a_res),
        node_sets={"inlet": node[:, 0], "outlet": node[:, -1]},
    )


@dataclass(frozen=True, eq=False)
class MapPermeability(FractureFlow):
    """Flow through an aperture map: the fields of
    :class:`fracnet.trace.FractureFlow` (``flow_rate`` through the whole width, the
    residual share over the map's nodes, the lattice as ``network``), and

    Attributes
    ----------
    width : float
        ``W`` (``n_z dz``), m.
    cross_flow : float
        Share of the flow that crosses between rows: the sum of ``|q|`` over the
        edges along z over the sum over the edges along x (0 for one row or a map
        uniform across z).
    """

    width: float
    cross_flow: float

    def core_permeability(self, core_width: float) -> float:
        """A core's permeability ``a_h^3 / (12 D)`` (m^2) for a core ``D`` m across the
        fracture (:func:`fracnet.trace.core_permeability`)."""
        return core_permeability(self.hydraulic_aperture, core_width)


def map_permeability(x, z, aperture, y=None, residual_aperture: float = DEFAULT_RESIDUAL_APERTURE,
                     width: float | None = None, dp: float = 1.0e5, fluid: Fluid = WATER,
                     conductance: str = "linear") -> MapPermeability:
    """Hydraulic aperture and permeability of an aperture map along x.

    Builds :func:`map_network` (same arguments), prescribes ``dp`` (Pa, > 0) on the
    first column and 0 on the last, solves it (:func:`fracnet.solve`, direct) and reads
    ``a_h`` from the total inflow: ``a_h = (12 mu L Q / (W dp))^(1/3)``.  Independent of
    ``dp`` and ``fluid`` (linear flow).

    Checks (tests/fracnet/test_aperture_map.py): a uniform aperture gives the cubic law
    exactly; one row is :func:`fracnet.trace.trace_permeability`; a closed row carries
    nothing and the others carry the flow; closed spots the rows cannot pass alone are
    passed round.
    """
    dp = float(dp)
    if not (dp > 0 and np.isfinite(dp)):
        raise ValueError(f"dp must be a positive pressure difference (Pa), got {dp!r}")
    network = map_network(x, z, aperture, y=y, residual_aperture=residual_aperture, width=width,
                          conductance=conductance)
    nz, nx = np.shape(aperture)
    flow = solve(network, {"inlet": dp, "outlet": 0.0}, fluid=fluid, solver="direct")
    q = float(flow.boundary_inflow["inlet"])
    total_width = float(network.width[0] * nz)  # the rows' strips, dz each
    n_x = nz * (nx - 1)
    flux = np.abs(np.asarray(flow.flux))
    cross = float(flux[n_x:].sum() / flux[:n_x].sum()) if nz > 1 and flux[:n_x].sum() > 0 else 0.0
    return MapPermeability(
        **_flow_fields(q, float(x[-1] - x[0]), total_width, dp, fluid), width=total_width,
        residual_fraction=closed_share(aperture, residual_aperture),
        cross_flow=cross, network=network, flow=flow,
    )
