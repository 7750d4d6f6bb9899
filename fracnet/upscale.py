"""Equivalent permeability of a network sample, by Darcy's law on the computed flow.

A permeameter test: pressure ``dp`` on one side, 0 on the opposite one, the two other
sides sealed; ``k = Q mu l / (A dp)`` with ``l`` the flow length and ``A`` the section
(width of the sample times its thickness).

The full 2D tensor needs flow in directions other than the sample axes: a linear
pressure ``p = -g . x`` is prescribed on all four sides for two independent ``g``, and
the mean Darcy velocity ``u = sum_e Q_e L_e t_e / V`` (exact for divergence-free flow:
the volume integral of a flux equals the boundary integral of ``x (q . n)``) gives the
columns of ``K / mu``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .laws import WATER, Fluid
from .network import Network
from .solve import NoFlowError, solve

__all__ = [
    "MILLIDARCY",
    "to_millidarcy",
    "from_millidarcy",
    "directional_permeability",
    "PermeabilityTensor",
    "permeability_tensor",
]

#: 1 millidarcy in m^2 (the exact SI value).  Paper 1 rounds it to 1e-15 m^2.
MILLIDARCY = 9.869233e-16


def to_millidarcy(k, millidarcy: float = MILLIDARCY):
    """Permeability in m^2 to md (pass ``millidarcy=1e-15`` to mirror paper 1)."""
    return np.asarray(k) / millidarcy


def from_millidarcy(k_md, millidarcy: float = MILLIDARCY):
    """Permeability in md to m^2."""
    return np.asarray(k_md) * millidarcy


_SIDES = {"x": ("left", "right"), "y": ("bottom", "top")}


def directional_permeability(
    network: Network,
    direction: str = "x",
    dp: float = 1.0e5,
    fluid: Fluid = WATER,
    thickness: float = 1.0,
    solver: str = "auto",
):
    """Permeability (m^2) along ``direction`` from a permeameter test on the sample.

    Returns ``(k, result)`` with the :class:`~fracnet.solve.FlowResult`.  The sample's
    extent is the bounding box of the nodes; ``thickness`` is its out-of-plane size (m),
    matching the networks' edge width (1 m for flow per unit thickness).
    """
    if direction not in _SIDES:
        raise ValueError(f"direction must be 'x' or 'y', got {direction!r}")
    inlet, outlet = _SIDES[direction]
    result = solve(network, {inlet: dp, outlet: 0.0}, fluid=fluid, solver=solver)
    xmin, xmax, ymin, ymax = network.bounds
    length, section = (xmax - xmin, ymax - ymin) if direction == "x" else (ymax - ymin, xmax - xmin)
    q = result.boundary_inflow[inlet]
    return q * fluid.viscosity * length / (section * thickness * dp), result


@dataclass(frozen=True)
class PermeabilityTensor:
    """2D permeability tensor (m^2) with its principal values and direction."""

    k: np.ndarray
    k_max: float
    k_min: float
    angle_max: float  # radians from the x axis to the direction of k_max
    asymmetry: float  # |k_xy - k_yx| / trace: 0 for an ideal symmetric result

    def __str__(self) -> str:
        return (
            f"PermeabilityTensor (m^2)\n  [[{self.k[0, 0]:.4e}, {self.k[0, 1]:.4e}],\n"
            f"   [{self.k[1, 0]:.4e}, {self.k[1, 1]:.4e}]]\n"
            f"  k_max {self.k_max:.4e} at {np.degrees(self.angle_max):.1f} deg, k_min {self.k_min:.4e}"
        )


def permeability_tensor(
    network: Network,
    fluid: Fluid = WATER,
    thickness: float = 1.0,
    gradient: float | None = None,
    solver: str = "auto",
) -> PermeabilityTensor:
    """Full 2D permeability tensor from linear boundary pressures in x and in y.

    ``gradient`` is the imposed pressure gradient (Pa/m); by default 1e5 Pa across the
    sample.  All four node sets ``left``, ``right``, ``bottom``, ``top`` carry the
    linear pressure.
    """
    xmin, xmax, ymin, ymax = network.bounds
    if gradient is None:
        gradient = 1e5 / max(xmax - xmin, ymax - ymin)
    sides = np.unique(np.concatenate([network.node_sets[s] for s in ("left", "right", "bottom", "top")]))
    volume = (xmax - xmin) * (ymax - ymin) * thickness
    centre = network.nodes.mean(axis=0)
    k = np.zeros((2, 2))
    for column, g in enumerate(np.eye(2) * gradient):
        p = -(network.nodes[sides] - centre) @ g  # pressure falls along g
        try:
            result = solve(network, [(sides, p)], fluid=fluid, solver=solver)
        except NoFlowError:
            continue  # e.g. a set parallel to x under a gradient along y: that column is 0
        mean_velocity = (result.flux * network.length) @ network.tangent / volume
        # u = -(K / mu) grad p with grad p = -g
        k[:, column] = fluid.viscosity * mean_velocity / gradient
    sym = 0.5 * (k + k.T)
    values, vectors = np.linalg.eigh(sym)
    return PermeabilityTensor(
        k=k,
        k_max=float(values[1]),
        k_min=float(values[0]),
        angle_max=float(np.arctan2(vectors[1, 1], vectors[0, 1]) % np.pi),
        asymmetry=float(abs(k[0, 1] - k[1, 0]) / max(np.trace(k), 1e-300)),
    )
