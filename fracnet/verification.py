"""fracnet's verification cases: each model against an analytic solution.

A *case* is a function returning a list of :class:`fracrock.verification.Check` rows;
:func:`cases` is the entry point registered in the group ``fracrock.verification``
(setup.cfg), so ``fracrock verify`` runs them with every other package's, and
``python -m fracnet verify`` runs fracnet's own.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from fracrock.verification import Check, report
from scipy.special import erfc

from . import gallery
from .laws import Fluid
from .solve import solve
from .transient import TransientFlow, fracture_volume
from .upscale import directional_permeability, permeability_tensor

__all__ = ["cases"]


# ------------------------------------------------------------------------- the cases
def case_single_fracture() -> list[Check]:
    """Cubic law on one fracture cut into 50 edges: ``Q = w a^3 dP / (12 mu L)``."""
    a, length, dp, mu = 1e-4, 2.0, 1e5, 1e-3
    net = gallery.single_fracture(length=length, aperture=a, segments=50)
    r = solve(net, {"left": dp, "right": 0.0}, fluid=Fluid(viscosity=mu))
    expected = a**3 * dp / (12 * mu * length)
    return [
        Check("single fracture", "Q (m^2/s)", expected, r.boundary_inflow["left"], 1e-10),
        Check("single fracture", "p at mid-length (Pa)", dp / 2, float(r.pressure[25]), 1e-10),
    ]


def case_series() -> list[Check]:
    """Fractures in series: the conductances add as resistors, ``1/C = sum 1/C_i``."""
    lengths, apertures = np.array([0.3, 0.5, 0.2]), np.array([1e-4, 5e-5, 2e-4])
    net = gallery.series_fractures(lengths, apertures)
    r = solve(net, {"left": 1e5, "right": 0.0})
    resistance = np.sum(12 * 1e-3 * lengths / apertures**3)
    return [Check("fractures in series", "Q (m^2/s)", 1e5 / resistance, r.boundary_inflow["left"], 1e-10)]


def case_snow() -> list[Check]:
    """A parallel set of spacing s: Snow's ``k = a^3 / (12 s)``."""
    a, s = 1e-4, 0.05
    k, _ = directional_permeability(gallery.parallel_set(size=1.0, spacing=s, aperture=a))
    return [Check("parallel set (Snow)", "k_x (m^2)", a**3 / (12 * s), k, 1e-10)]


def case_tensor() -> list[Check]:
    """A parallel set at 30 degrees: ``K = a^3/12 * P21 * t t^T``, principal axis 30 deg."""
    a, angle = 1e-4, 30.0
    net = gallery.rotated_parallel_set(angle, aperture=a)
    tensor = permeability_tensor(net)
    t = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    exact = a**3 / 12 * net.length.sum() * np.outer(t, t)
    return [
        Check("rotated parallel set", "k_xx (m^2)", exact[0, 0], tensor.k[0, 0], 1e-9),
        Check("rotated parallel set", "k_xy (m^2)", exact[0, 1], tensor.k[0, 1], 1e-9),
        Check("rotated parallel set", "principal angle (deg)", angle, np.degrees(tensor.angle_max), 1e-9),
    ]


def case_lattice_amg() -> list[Check]:
    """Square lattice, AMG against the direct solver, and the mass balance it must hold."""
    net = gallery.lattice(60, 60)
    direct = solve(net, {"left": 1e5, "right": 0.0}, solver="direct")
    amg = solve(net, {"left": 1e5, "right": 0.0}, solver="amg")
    # A uniform lattice between two sides carries Q = ny * C * dP / (nx - 1) exactly.
    c = (1e-4) ** 3 / (12 * 1e-3 * 0.01)
    expected = 60 * c * 1e5 / 59
    return [
        Check("lattice 60x60", "Q direct (m^2/s)", expected, direct.boundary_inflow["left"], 1e-10),
        Check("lattice 60x60", "Q amg (m^2/s)", expected, amg.boundary_inflow["left"], 1e-8),
        Check("lattice 60x60", "amg mass balance", 0.0, amg.balance, 0.0, absolute=1e-8),
    ]


def case_transient_erfc() -> list[Check]:
    """Pressure diffusing into a long fracture: ``p = p0 erfc(x / (2 sqrt(D t)))``.

    ``D = a^2 K_f / (12 mu)`` (cubic-law conductance over the storage ``a w / K_f``).
    The fracture is long enough that the far end does not feel the front.
    """
    a, mu, kf, p0 = 1e-4, 1e-3, 2.2e9, 1e6
    length, n = 10.0, 2000
    net = gallery.single_fracture(length=length, aperture=a, segments=n)
    fluid = Fluid(viscosity=mu, bulk_modulus=kf)
    diffusivity = a**2 * kf / (12 * mu)
    t_end = (1.0 / 4.0) ** 2 / diffusivity  # front (x = 2 sqrt(Dt)) at 0.5 m
    dx = length / n
    volume = fracture_volume(net)
    volume[0] = a * dx  # the boundary node is fixed anyway
    stepper = TransientFlow(net, {"left": p0}, dt=t_end / 400, volume=volume, fluid=fluid)
    p = stepper.run_until(t_end)
    x = net.nodes[:, 0]
    exact = p0 * erfc(x / (2 * np.sqrt(diffusivity * t_end)))
    probe = int(round(0.25 / dx))
    error = np.abs(p - exact).max() / p0
    return [
        Check("transient 1D diffusion", "p(0.25 m) / p0", exact[probe] / p0, p[probe] / p0, 5e-3),
        Check("transient 1D diffusion", "max |p - exact| / p0", 0.0, error, 0.0, absolute=5e-3),
    ]


def case_rough_trace() -> list[Check]:
    """Flow along a fracture trace (:mod:`fracnet.trace`): a 70 mm chain, 20 mm closed
    (residual aperture 2 um) in series with 50 mm open at 80 um, has
    ``a_h^3 = L / (L_1 / a_res^3 + L_2 / a^3)``; a constant aperture is its own ``a_h``."""
    from .trace import trace_permeability

    x = np.linspace(0.0, 0.07, 141)
    a, a_res = 80e-6, 2e-6
    segment = np.where(0.5 * (x[1:] + x[:-1]) < 0.02, 0.0, a)
    r = trace_permeability(x, segment, residual_aperture=a_res)
    a_h = (0.07 / (0.02 / a_res**3 + 0.05 / a**3)) ** (1 / 3)
    constant = trace_permeability(x, np.full(141, a))
    return [
        Check("rough trace, closed + open in series", "a_h (m)", a_h, r.hydraulic_aperture, 1e-10),
        Check("rough trace, closed + open in series", "mass balance", 0.0, r.flow.balance, 0.0, absolute=1e-8),
        Check("rough trace, constant aperture", "k = a^2/12 (m^2)", a**2 / 12, constant.permeability, 1e-10),
    ]


def cases() -> list[Callable[[], list[Check]]]:
    """fracnet's verification cases (the entry point registered in setup.cfg)."""
    return [case_single_fracture, case_series, case_snow, case_tensor, case_lattice_amg, case_transient_erfc,
            case_rough_trace]


def main(argv=None) -> int:
    """``python -m fracnet verify``: fracnet's own cases, with fracrock's report."""
    return report(cases(), "--json" in (argv or []))
