"""Transient compressible flow on a fracture network.

Each node is a fluid "domain" of volume ``V_i`` (m^3).  With fluid bulk modulus ``K_f``
its pressure changes as (paper 1, the UDEC domain update without the deformation term)::

    (V_i / K_f) dp_i/dt = s_i - sum_j C_ij (p_i - p_j)

Implicit Euler in time gives, every step, the same matrix
``(M / dt + L) p_new = M / dt p_old + b`` with ``M = diag(V / K_f)``: it is factorised (or
its AMG hierarchy built) once and reused for every step.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import scipy.sparse as sp

from .laws import WATER, Fluid, cubic_law_conductance
from .network import Network
from .amg import laplacian_sa_solver
from .solve import AMG_SETTINGS, _boundary_arrays, assemble

__all__ = ["TransientFlow", "fracture_volume", "fluid_content", "StorageStep", "compressible_step",
           "explicit_compressible_step", "explicit_time_step"]


def fracture_volume(network: Network) -> np.ndarray:
    """Domain volume of each node: half the open volume ``a w L`` of each edge at it, m^3."""
    v = network.aperture * network.width * network.length
    return 0.5 * (
        np.bincount(network.edges[:, 0], v, minlength=network.n_nodes)
        + np.bincount(network.edges[:, 1], v, minlength=network.n_nodes)
    )


class TransientFlow:
    """Implicit-Euler time stepper for compressible flow on a fixed network.

    Parameters
    ----------
    network : Network
    pressure : mapping
        Dirichlet conditions as for :func:`fracnet.solve` (held for all time), Pa.
    dt : float
        Time step, s.  Implicit Euler is unconditionally stable; accuracy wants
        ``dt`` small against the diffusion time of the region of interest.
    volume : (n,) array, optional
        Domain volumes, m^3 (default :func:`fracture_volume`).
    fluid : Fluid
        Viscosity (Pa s) and bulk modulus (Pa).
    rate : mapping, optional
        Injection rates, m^3/s, as for :func:`fracnet.solve`.
    initial_pressure : float or (n,) array
        Pressure at ``t = 0``, Pa.
    solver : {"auto", "direct", "amg"}
        "auto": a sparse factorisation (:func:`fracnet.direct.factorize`: LDL^T with AMD,
        SuperLU without qdldl), reused by every step, up to 3e6 unknowns; AMG-CG above.
        The factorisation costs time once and memory (measured with SuperLU on a
        Voronoi network of 1.9e6 unknowns: 36 s, 2.45e8 non-zeros, 3.9 GB peak) and then
        makes each step 9x cheaper than AMG-CG (0.20 against 1.8 us/unknown).  On a
        Voronoi network of 9.6e4 nodes the LDL^T factorises in 0.23-0.27 s against
        SuperLU's 0.60-0.63 and solves a step in 8.4 ms against 19 ms (CPU, one run each).

    Nodes with no path to a pressure boundary still store fluid, so they take part
    (their matrix rows hold the storage term and are never singular).
    """

    def __init__(
        self,
        network: Network,
        pressure: Mapping,
        dt: float,
        volume=None,
        fluid: Fluid = WATER,
        rate: Mapping | None = None,
        initial_pressure=0.0,
        solver: str = "auto",
    ) -> None:
        if not (dt > 0 and np.isfinite(dt)):
            raise ValueError(f"dt must be a positive time step in s, got {dt!r}")
        if solver not in ("auto", "direct", "amg"):
            raise ValueError(f"solver must be 'auto', 'direct' or 'amg', got {solver!r}")
        volume = fracture_volume(network) if volume is None else np.asarray(volume, dtype=float)
        if volume.shape != (network.n_nodes,) or np.any(~(volume > 0)):
            raise ValueError("volume must give a positive domain volume (m^3) for every node")
        self.network, self.dt, self.fluid = network, float(dt), fluid
        fixed, value, source = _boundary_arrays(network, pressure, rate)
        conductance = cubic_law_conductance(network.aperture, network.length, fluid.viscosity, network.width)
        t0 = time.perf_counter()
        everything = np.ones(network.n_nodes, dtype=bool)
        A, b, free = assemble(network, fixed, value, source, conductance, everything)
        self._storage = volume[free] / (fluid.bulk_modulus * self.dt)
        self._matrix = (A + sp.diags(self._storage)).tocsr()
        self._b, self._free = b, free
        p = np.empty(network.n_nodes)
        p[:] = initial_pressure
        p[fixed] = value[fixed]
        self.pressure = p
        self.time = 0.0
        self.steps = 0
        self.iterations = 0
        self._previous = None
        self.solver = ("direct" if len(free) <= 3_000_000 else "amg") if solver == "auto" else solver
        if self.solver == "direct":
            from .direct import factorize

            # AMD, not the geometric ordering (no coordinates given): the factor is
            # reused at every step, and AMD's has less fill.  Measured on Voronoi 1e6
            # blocks (1.9e6 unknowns, CHOLMOD, one thread, load 10, CPU s): factorisation
            # 7.7 s with AMD, 6.7 s geometric; step 258 ms against 286 ms (fill 74.7e6
            # and 78.6e6 entries), so AMD is ahead after some 35 steps.
            self._lu = factorize(self._matrix)
        else:
            self._amg = laplacian_sa_solver(self._matrix, **AMG_SETTINGS)
        self.setup_seconds = time.perf_counter() - t0

    def step(self, n: int = 1) -> np.ndarray:
        """Advance ``n`` steps of ``dt``; returns the pressures (Pa) at the new time."""
        free = self._free
        x = self.pressure[free]
        for _ in range(int(n)):
            rhs = self._b + self._storage * x
            if self.solver == "direct":
                x_new = self._lu.solve(rhs)
            else:
                # Start from the linear extrapolation of the last two steps: on a
                # smooth history it is already close, and CG needs fewer iterations.
                guess = x if self._previous is None else 2.0 * x - self._previous
                residuals: list = []
                x_new = self._amg.solve(rhs, x0=guess, tol=1e-9, accel="cg", residuals=residuals)
                self.iterations += len(residuals) - 1
            self._previous, x = x, x_new
            self.steps += 1
            self.time += self.dt
        self.pressure[free] = x
        return self.pressure

    def save(self, path) -> None:
        """Write the time-stepping state (time, step count, pressures) to ``path`` (.npz).

        Together with :meth:`resume` a long run can be interrupted and continued:
        ``N`` steps, save, a new ``TransientFlow`` on the same network and boundary
        conditions, resume, ``N`` steps give the same pressures as ``2 N`` steps.
        """
        previous = np.full(0, np.nan) if self._previous is None else self._previous
        np.savez(path, pressure=self.pressure, previous=previous, time=self.time, steps=self.steps,
                 dt=self.dt, n_nodes=self.network.n_nodes)

    def resume(self, path) -> "TransientFlow":
        """Load a state written by :meth:`save`; returns ``self``."""
        with np.load(path) as state:
            if int(state["n_nodes"]) != self.network.n_nodes or float(state["dt"]) != self.dt:
                raise ValueError(
                    f"checkpoint {str(path)!r} is for {int(state['n_nodes'])} nodes and dt = "
                    f"{float(state['dt'])} s, not {self.network.n_nodes} nodes and dt = {self.dt} s"
                )
            self.pressure = state["pressure"].copy()
            self._previous = state["previous"].copy() if state["previous"].size else None
            self.time = float(state["time"])
            self.steps = int(state["steps"])
        return self

    def run_until(self, t_end: float) -> np.ndarray:
        """Step until ``time >= t_end`` (s); returns the pressures, Pa."""
        n = int(np.ceil((t_end - self.time) / self.dt - 1e-9))
        return self.step(max(n, 0))


# --------------------------------------------------------------------------------------
# One step of compressible flow on a network whose geometry changes between steps
# (the pore network of a deforming disc assembly, dem.fluid).
# --------------------------------------------------------------------------------------


def fluid_content(volume, pressure, fluid: Fluid = WATER) -> np.ndarray:
    """Fluid held by domains of ``volume`` (m^3) at ``pressure`` (Pa), m^3 at zero pressure.

    ``m = V (1 + p / K_f)``: the mass over the density at zero pressure, with the density
    linear in pressure (``rho = rho_0 (1 + p / K_f)``), which is what ``dp = K_f dV / V``
    integrates to at first order.  Its change over a step is what flowed in.
    """
    return np.asarray(volume, dtype=float) * (1.0 + np.asarray(pressure, dtype=float) / fluid.bulk_modulus)


@dataclass(frozen=True, eq=False)
class StorageStep:
    """Result of one compressible-flow step (:func:`compressible_step`,
    :func:`explicit_compressible_step`).

    ``pressure`` (n,) Pa at the end of the step; ``content`` (n,) m^3, the fluid held
    (:func:`fluid_content`) by each node at the end; ``boundary_inflow`` m^3/s, the volume
    rate entering the network through its prescribed-pressure nodes (negative: outflow),
    mean over the step; ``injected`` m^3/s, the sum of the sources; ``substeps`` the
    number of explicit steps taken (1 for the implicit one).
    """

    pressure: np.ndarray
    content: np.ndarray
    boundary_inflow: float
    injected: float
    substeps: int = 1


def _boundary_flux(network, conductance, pressure, fixed) -> float:
    """Volume rate entering the network from its prescribed-pressure nodes, m^3/s."""
    e0, e1 = network.edges[:, 0], network.edges[:, 1]
    into_1 = fixed[e0] & ~fixed[e1]   # fixed node 0 feeds node 1
    into_0 = fixed[e1] & ~fixed[e0]
    q = conductance * (pressure[e0] - pressure[e1])  # along the edge, 0 -> 1
    return math.fsum(q[into_1]) - math.fsum(q[into_0])


def compressible_step(network: Network, content, volume, dt: float, fluid: Fluid = WATER,
                      pressure: Mapping | None = None, rate: Mapping | None = None) -> StorageStep:
    """One implicit-Euler step of compressible flow that conserves fluid exactly.

    Each node ``i`` holds ``content[i]`` m^3 of fluid (:func:`fluid_content`) at the start
    of the step and has the volume ``volume[i]`` at its end (the domains of a deforming
    rock change size).  The step solves, for the pressures ``p`` at its end::

        V_i (1 + p_i / K_f) - m_i = dt (s_i - sum_j C_ij (p_i - p_j))

    i.e. what a node holds at the end minus what it held is what flowed in.  Written as
    ``(V / (K_f dt) + L) p = s + (m - V) / dt`` it is the transient matrix of
    :class:`TransientFlow` with a source ``(m - V) / dt``: a node squeezed smaller than its
    fluid (``V < m``) pushes fluid out and its pressure rises.  Implicit Euler is stable
    for any ``dt``.

    Parameters
    ----------
    network : Network
        Pipes (cubic-law conductance from their apertures, lengths and widths).
    content, volume : (n,) arrays
        Fluid held at the start (m^3) and node volumes at the end of the step (m^3, > 0).
    dt : float
        Step, s.
    pressure, rate : mappings, optional
        Prescribed pressures (Pa) and sources (m^3/s), as for :func:`fracnet.solve`.
        Without a prescribed pressure the network is closed: storage alone keeps the
        system definite.

    The ledger closes to the solver's round-off: ``sum(content_end) - sum(content) =
    dt (injected + boundary_inflow)`` over the free nodes.
    """
    content, volume = _check_storage(network, content, volume, dt)
    fixed, value, source = _boundary_arrays(network, pressure, rate, require_pressure=False)
    conductance = cubic_law_conductance(network.aperture, network.length, fluid.viscosity, network.width)
    everything = np.ones(network.n_nodes, dtype=bool)
    A, b, free = assemble(network, fixed, value, source, conductance, everything)
    storage = volume[free] / (fluid.bulk_modulus * dt)
    b = b + (content[free] - volume[free]) / dt
    p = value.copy()
    if len(free):
        from .direct import factorize

        p[free] = factorize((A + sp.diags(storage)).tocsr(), coordinates=network.nodes[free]).solve(b)
    end = fluid_content(volume, p, fluid)
    end[fixed] = fluid_content(volume[fixed], value[fixed], fluid)
    return StorageStep(p, end, _boundary_flux(network, conductance, p, fixed), math.fsum(source[~fixed]))


def explicit_time_step(network: Network, volume, fluid: Fluid = WATER) -> float:
    """Largest stable step of :func:`explicit_compressible_step`, s.

    Forward Euler on ``(V / K_f) dp/dt = -L p`` is stable while ``dt < 2 / lambda_max``
    of ``K_f V^-1 L``; Gershgorin bounds ``lambda_max`` by ``max_i 2 K_f sum_j C_ij / V_i``,
    so ``dt <= min_i V_i / (K_f sum_j C_ij)`` is always safe.  For a domain with ``N`` pipes
    of aperture ``a`` and length ``R`` this is PFC2D's ``V_d 12 mu R / (N K_f a^3)`` (per
    unit thickness; PFC's own estimate, from a perturbation of one domain, allows twice it).
    """
    volume = np.asarray(volume, dtype=float)
    conductance = cubic_law_conductance(network.aperture, network.length, fluid.viscosity, network.width)
    total = np.bincount(network.edges[:, 0], conductance, minlength=network.n_nodes) + np.bincount(
        network.edges[:, 1], conductance, minlength=network.n_nodes)
    connected = total > 0
    if not connected.any():
        return np.inf
    return float(np.min(volume[connected] / (fluid.bulk_modulus * total[connected])))


def explicit_compressible_step(network: Network, content, volume, dt: float, fluid: Fluid = WATER,
                               pressure: Mapping | None = None, rate: Mapping | None = None,
                               safety: float = 0.8) -> StorageStep:
    """The explicit (PFC2D) scheme over ``dt``, sub-cycled at ``safety`` times
    :func:`explicit_time_step`.

    Each sub-step sums the pipe flows at the current pressures and updates every domain
    from what it holds: ``m += dt_f (s + sum q)``, ``p = K_f (m / V - 1)`` (PFC writes the
    same as ``dp = K_f / V (sum q dt_f - dV)``).  Every sub-step takes the volume at the
    end of the step, as the implicit step does: the volume change enters once, through
    the first pressure.  Cheap per sub-step (a compiled loop over the pipes), but the
    sub-step shrinks with the smallest, best-connected pore: see
    :func:`explicit_time_step`.
    """
    content, volume = _check_storage(network, content, volume, dt)
    if not 0 < safety <= 1:
        raise ValueError(f"safety must be in (0, 1], got {safety!r}")
    fixed, value, source = _boundary_arrays(network, pressure, rate, require_pressure=False)
    conductance = cubic_law_conductance(network.aperture, network.length, fluid.viscosity, network.width)
    limit = safety * explicit_time_step(network, volume, fluid)
    substeps = max(1, int(np.ceil(dt / limit)))
    h = dt / substeps
    m = content.copy()
    p = np.where(fixed, value, fluid.bulk_modulus * (m / volume - 1.0))
    from .transient_kernels import explicit_substeps  # numba, imported late: `import fracnet` stays fast

    inflow = explicit_substeps(network.edges[:, 0], network.edges[:, 1], conductance, source, fixed, m, p, volume,
                                fluid.bulk_modulus, h, substeps)
    m[fixed] = fluid_content(volume[fixed], value[fixed], fluid)
    return StorageStep(p, m, inflow / dt, math.fsum(source[~fixed]), substeps)


def _check_storage(network, content, volume, dt):
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"dt must be a positive time step in s, got {dt!r}")
    content = np.asarray(content, dtype=float)
    volume = np.asarray(volume, dtype=float)
    n = network.n_nodes
    if content.shape != (n,) or not np.all(np.isfinite(content)):
        raise ValueError(f"content must give a finite fluid content (m^3) for each of the {n} nodes")
    if volume.shape != (n,) or np.any(~(volume > 0)):
        raise ValueError(f"volume must give a positive volume (m^3) for each of the {n} nodes")
    return content, volume
