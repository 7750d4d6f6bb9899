"""Transient compressible flow on a fracture network.

Each node is a fluid "domain" of volume ``V_i`` (m^3).  With fluid bulk modulus ``K_f``
its pressure changes as (paper 1, the UDEC domain update without the deformation term)::

    (V_i / K_f) dp_i/dt = s_i - sum_j C_ij (p_i - p_j)

Implicit Euler in time gives, every step, the same matrix
``(M / dt + L) p_new = M / dt p_old + b`` with ``M = diag(V / K_f)``: it is factorised (or
its AMG hierarchy built) once and reused for every step.
"""

from __future__ import annotations

import time
from typing import Mapping

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .laws import WATER, Fluid, cubic_law_conductance
from .network import Network
from .amg import laplacian_sa_solver
from .solve import AMG_SETTINGS, _boundary_arrays, assemble

__all__ = ["TransientFlow", "fracture_volume"]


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
        "auto": a sparse LU factorisation, reused by every step, up to 3e6 unknowns;
        AMG-CG above.  The factorisation costs time once and memory (measured on a
        Voronoi network of 1.9e6 unknowns: 36 s, 2.45e8 non-zeros, 3.9 GB peak) and
        then makes each step 9x cheaper than AMG-CG (0.20 against 1.8 us/unknown).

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
            self._lu = spla.splu(self._matrix.tocsc(), permc_spec="COLAMD")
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
