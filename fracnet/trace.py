"""Flow along one rough fracture: its aperture along the trace as a chain of pipes.

The fracture is sampled at points ``x_0 < x_1 < ... < x_n`` along its trace (the shear
direction).  Each segment ``[x_i, x_{i+1}]`` becomes one pipe of a
:class:`~fracnet.network.Network` with the local hydraulic aperture (the local cubic
law), and the pressures ``dp`` and 0 at the two ends drive the flow, solved by
:func:`fracnet.solve` with its mass-balance check.

Residual aperture
-----------------
Where the faces touch, the local aperture is 0 and a 2D chain would be cut.  In the
rock, fluid passes around the contact spots through the third dimension, so every
aperture below ``residual_aperture`` (1 um by default) is raised to it: the chain never
disconnects.  Where contact dominates, the result depends on this value (a chain mostly
in contact has ``a_h`` of the order of ``a_res``, and in series even one contact point
costs a resistance of about ``1.5 L / (a a_res^2)`` for a gap opening linearly to ``a``
over ``L`` beside it): state ``a_res`` with any figure.

What is returned
----------------
The flow rate through a fracture of width ``w`` (out of plane) over a length ``L``
(end to end along x) under ``dp`` defines its *hydraulic aperture* ``a_h``::

    Q = w a_h^3 dp / (12 mu L)

and from it the fracture's

* transmissivity per unit width ``T = a_h^3 / 12`` (m^3): ``Q / w = T dp / (mu L)``;
* permeability ``k = a_h^2 / 12`` (m^2): Darcy's law through the opening,
  ``Q = k (w a_h) dp / (mu L)``.

This ``k`` is the permeability of the fracture itself (of its void), not of a rock
sample that contains it: a sample of height ``D`` (normal to the fracture) crossed by it
has the equivalent permeability ``T / D = a_h^3 / (12 D)`` (:func:`core_permeability`,
:meth:`TracePermeability.sample_permeability`; the rock matrix, some 1e-18 m^2 for
granite, neglected).  A laboratory flow test on a split core reports the latter: Darcy's
law over the core's whole cross-section.  The two differ by ``a_h / D``: for a 38 mm core,
``a_h^2 / 12`` = 1e-12 m^2 is ``a_h`` = 3.5 um, ``a_h^3 / (12 D)`` = 1e-12 m^2 is 77 um.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .laws import WATER, Fluid
from .network import Network
from .solve import FlowResult, solve

__all__ = ["DEFAULT_RESIDUAL_APERTURE", "closed_share", "hydraulic_aperture", "trace_network", "FractureFlow", "TracePermeability", "trace_permeability",
           "core_permeability"]

#: Aperture (m) given to closed parts of the trace, so that flow passes around contacts
#: (1 um: small beside the tens of um of a sheared trace of discs of 0.1-0.2 mm radius).
DEFAULT_RESIDUAL_APERTURE = 1.0e-6


def core_permeability(hydraulic_aperture, core_width: float):
    """Permeability (m^2) of a core of width ``D`` that a fracture of hydraulic aperture
    ``a_h`` crosses from end to end: ``k = a_h^3 / (12 D)``.

    This is what a laboratory flow test on a split core reports: the flow rate ``Q``
    under ``dp`` over the length ``L`` read through Darcy's law on the core's whole
    section, ``Q = k A dp / (mu L)``, with the fracture carrying all of it, ``Q = w a_h^3
    dp / (12 mu L)``, and ``A = w D`` (a square section, or a 2D specimen of height
    ``D`` per unit thickness ``w``).  The rock matrix is taken as impermeable (granite:
    some 1e-18 m^2).  A round core of diameter ``D`` (``A = pi D^2 / 4``, ``w = D``)
    gives ``a_h^3 / (3 pi D)``, 4/pi times this.

    Compare :attr:`TracePermeability.permeability`, ``a_h^2 / 12``, the fracture's own
    permeability (Darcy's law through its opening only): larger by ``D / a_h``, some
    1e4 for micrometre apertures in a 38 mm core.

    Parameters
    ----------
    hydraulic_aperture : float or array
        ``a_h``, m (>= 0).
    core_width : float
        ``D``, m (> 0): the core's extent normal to the fracture (paper 3: 38 mm).

    Returns
    -------
    float or ndarray
        ``k``, m^2.
    """
    core_width = float(core_width)
    if not (core_width > 0 and np.isfinite(core_width)):
        raise ValueError(f"core_width must be positive (m), got {core_width!r}")
    a_h = np.asarray(hydraulic_aperture, dtype=float)
    if not np.all(np.isfinite(a_h) & (a_h >= 0)):
        raise ValueError(f"hydraulic_aperture must be finite and >= 0 (m), got {hydraulic_aperture!r}")
    k = a_h**3 / (12.0 * core_width)
    return float(k) if k.ndim == 0 else k


def _linear_resistance(a0: np.ndarray, a1: np.ndarray) -> np.ndarray:
    """``(1/L) int_0^L ds / a(s)^3`` for ``a`` linear from ``a0`` to ``a1`` (both > 0),
    1/m^3: ``(a0 + a1) / (2 a0^2 a1^2)``."""
    return (a0 + a1) / (2.0 * a0**2 * a1**2)


def _segment_apertures(aperture: np.ndarray, n_points: int, a_res: float) -> np.ndarray:
    """One hydraulic aperture per segment (m), at least ``a_res``.

    Given one value per segment, each is raised to ``a_res`` if below it.  Given one
    value per point, the gap is taken linear along each segment, raised to ``a_res``
    wherever it is below, and the local cubic law integrated exactly over the segment:
    its resistance per length ``r = (1/L) int ds / max(a, a_res)^3`` gives the aperture
    ``r^(-1/3)``.  A segment from ``a_0`` to ``a_1``, both above ``a_res``, has
    ``r = (a_0 + a_1) / (2 a_0^2 a_1^2)``; one that dips below ``a_res`` over a fraction
    ``f`` of its length adds ``f / a_res^3`` for that part.
    """
    if len(aperture) == n_points - 1:
        return np.maximum(aperture, a_res)
    return _linear_gap_aperture(aperture[:-1], aperture[1:], a_res)


def _linear_gap_aperture(a0: np.ndarray, a1: np.ndarray, a_res: float) -> np.ndarray:
    """Hydraulic aperture (m) of pipes whose gap runs linearly from ``a0`` to ``a1`` (m,
    elementwise), raised to ``a_res`` wherever below it, the cubic law integrated
    exactly along each (see :func:`_segment_apertures`)."""
    low, high = np.minimum(a0, a1), np.maximum(a0, a1)
    # Fraction of the segment where the linear gap is below a_res (0 if nowhere).
    with np.errstate(divide="ignore", invalid="ignore"):
        below = np.where(high > low, (a_res - low) / (high - low), 0.0)
    below = np.where(high <= a_res, 1.0, np.clip(below, 0.0, 1.0))
    resistance = below / a_res**3 + (1.0 - below) * _linear_resistance(np.maximum(low, a_res), np.maximum(high, a_res))
    return np.cbrt(1.0 / resistance)


def hydraulic_aperture(flow_rate: float, length: float, width: float, dp: float, fluid: Fluid = WATER) -> float:
    """The hydraulic aperture ``a_h`` (m) of a fracture that passes ``flow_rate`` ``Q``
    (m^3/s) through a width ``W`` (m) over a length ``L`` (m) under ``dp`` (Pa): the
    cubic law ``Q = W a_h^3 dp / (12 mu L)`` read backwards,
    ``a_h = (12 mu L Q / (W dp))^(1/3)``."""
    transmissivity = fluid.viscosity * float(length) * float(flow_rate) / (float(width) * float(dp))
    return float(np.cbrt(12.0 * transmissivity))


def _flow_fields(flow_rate: float, length: float, width: float, dp: float, fluid: Fluid) -> dict:
    """The fields a trace's and a map's results share, from their solved flow rate:
    ``hydraulic_aperture`` (:func:`hydraulic_aperture`), ``transmissivity`` ``a_h^3 / 12``
    (m^3), ``permeability`` ``a_h^2 / 12`` (m^2), ``flow_rate``, ``length``, ``dp``."""
    a_h = hydraulic_aperture(flow_rate, length, width, dp, fluid)
    return dict(hydraulic_aperture=a_h, transmissivity=fluid.viscosity * float(length) * float(flow_rate)
                / (float(width) * float(dp)), permeability=a_h**2 / 12.0, flow_rate=float(flow_rate),
                length=float(length), dp=float(dp))


def closed_share(aperture, residual_aperture: float = DEFAULT_RESIDUAL_APERTURE) -> float:
    """Share of the apertures (m) that count as closed: at or below ``residual_aperture``
    (m), those a chain or lattice carries at the floor ``a_res`` (the faces touch, or nearly).
    The one definition of "closed" for a trace, a map and its slices."""
    return float(np.mean(np.asarray(aperture, dtype=float) <= float(residual_aperture)))


def trace_network(x, aperture, y=None, residual_aperture: float = DEFAULT_RESIDUAL_APERTURE,
                  width: float = 1.0) -> Network:
    """A :class:`Network` chain along a fracture trace, one pipe per segment.

    Parameters
    ----------
    x : (n,) array
        Positions along the trace (the flow and shear direction), m, strictly increasing.
    aperture : (n,) or (n - 1,) array
        Mechanical aperture (gap between the faces, >= 0), m: at the points (then linear
        along each segment, raised to ``residual_aperture`` where below it, and the
        cubic law integrated exactly along it) or one per segment.
    y : (n,) array, optional
        Height of the fracture's mid-line at the points, m.  Given, the pipes follow the
        trace and have its arc length (a tortuous trace conducts less); omitted, the
        chain is straight along x.
    residual_aperture : float
        ``a_res`` (m, > 0): apertures below it are raised to it, so the chain never
        disconnects where the faces touch (see the module docstring).
    width : float
        Out-of-plane width ``w``, m (1 m: flow per unit width).

    Returns
    -------
    Network
        Nodes at the points, edge ``i`` from point ``i`` to ``i + 1``, node sets
        ``inlet`` (point 0) and ``outlet`` (point n - 1); ``residual_aperture`` stored
        per edge.
    """
    x = np.asarray(x, dtype=float)
    aperture = np.asarray(aperture, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise ValueError(f"x must be a 1D array of at least 2 points (m), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("x must be finite (no NaN or inf)")
    if np.any(np.diff(x) <= 0):
        i = int(np.flatnonzero(np.diff(x) <= 0)[0])
        raise ValueError(f"x must increase strictly along the trace, but x[{i + 1}] = {x[i + 1]!r} m follows {x[i]!r} m")
    n = len(x)
    if aperture.ndim != 1 or len(aperture) not in (n, n - 1):
        raise ValueError(
            f"aperture must have one value per point ({n}) or per segment ({n - 1}), got shape {aperture.shape}"
        )
    bad = ~np.isfinite(aperture) | (aperture < 0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"aperture must be finite and >= 0 (m; 0 where the faces touch), aperture[{i}] = {aperture[i]!r}")
    a_res = float(residual_aperture)
    if not (a_res > 0 and np.isfinite(a_res)):
        raise ValueError(f"residual_aperture must be positive (m), got {residual_aperture!r}")
    if y is None:
        y = np.zeros(n)
    else:
        y = np.asarray(y, dtype=float)
        if y.shape != x.shape or not np.all(np.isfinite(y)):
            raise ValueError(f"y must be finite with one value per point ({n}), got shape {y.shape}")
    hydraulic = _segment_apertures(aperture, n, a_res)
    return Network(
        nodes=np.column_stack([x, y]),
        edges=np.column_stack([np.arange(n - 1), np.arange(1, n)]),
        aperture=hydraulic,
        width=width,
        residual_aperture=np.full(n - 1, a_res),
        node_sets={"inlet": [0], "outlet": [n - 1]},
    )


@dataclass(frozen=True, eq=False)
class FractureFlow:
    """What a steady flow along a fracture gives, from a trace
    (:class:`TracePermeability`) or an aperture map
    (:class:`fracnet.aperture_map.MapPermeability`); see the module docstring for the
    definitions.

    Attributes
    ----------
    hydraulic_aperture : float
        ``a_h``, m.
    transmissivity : float
        ``a_h^3 / 12``, m^3 (per unit width).
    permeability : float
        ``a_h^2 / 12``, m^2: the fracture's own.
    flow_rate : float
        ``Q`` through the fracture's width, m^3/s, under ``dp`` over ``length``.
    length : float
        ``L``, end to end along x, m.
    dp : float
        Pressure difference between the ends (first and last column), Pa.
    residual_fraction : float
        Share of the apertures given (points, segments or map nodes) at or below the
        residual aperture (:func:`closed_share`: closed or nearly so, carried at the
        floor).
    network, flow :
        The chain or lattice and its :class:`~fracnet.solve.FlowResult` (mass balance
        in ``flow.balance``).
    """

    hydraulic_aperture: float
    transmissivity: float
    permeability: float
    flow_rate: float
    length: float
    dp: float
    residual_fraction: float
    network: Network = field(repr=False)
    flow: FlowResult = field(repr=False)

    @property
    def balance(self) -> float:
        """The solve's relative mass balance."""
        return float(self.flow.balance)


@dataclass(frozen=True, eq=False)
class TracePermeability(FractureFlow):
    """Flow along a fracture trace: the fields of :class:`FractureFlow`, ``flow_rate``
    through the chain's width ``w``."""

    def sample_permeability(self, height: float) -> float:
        """Equivalent permeability (m^2) of a sample of ``height`` D (m, normal to the
        fracture) that the fracture crosses: ``T / D``, so that ``Q = k_s (w D) dp /
        (mu L)``; the matrix is taken as impermeable."""
        height = float(height)
        if not (height > 0 and np.isfinite(height)):
            raise ValueError(f"height must be positive (m), got {height!r}")
        return self.transmissivity / height  # = core_permeability(a_h, height)

    def __str__(self) -> str:
        rows = [
            ("hydraulic aperture", f"{self.hydraulic_aperture:.6e} m"),
            ("transmissivity a_h^3/12", f"{self.transmissivity:.6e} m^3"),
            ("permeability a_h^2/12", f"{self.permeability:.6e} m^2"),
            ("flow rate", f"{self.flow_rate:.6e} m^3/s over {self.length:.6g} m, dp {self.dp:.6g} Pa"),
            ("at residual aperture", f"{100 * self.residual_fraction:.1f} %"),
            ("mass balance", f"{self.flow.balance:.2e}"),
        ]
        width = max(len(r[0]) for r in rows)
        return "TracePermeability\n" + "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def trace_permeability(x, aperture, y=None, residual_aperture: float = DEFAULT_RESIDUAL_APERTURE,
                       width: float = 1.0, dp: float = 1.0e5, fluid: Fluid = WATER) -> TracePermeability:
    """Hydraulic aperture, transmissivity and permeability along a fracture trace.

    Builds the chain of :func:`trace_network` (same arguments), prescribes ``dp`` (Pa,
    > 0) at the first point and 0 at the last, solves with :func:`fracnet.solve` and
    reads ``a_h`` from the flow rate: ``a_h = (12 mu L Q / (w dp))^(1/3)``.  The result
    does not depend on ``dp`` or ``fluid`` (linear flow); they are there to give
    ``flow_rate`` a meaning.

    Checks (tests/fracnet/test_trace.py): a constant aperture ``a`` gives ``a_h = a``
    and ``T = a^3/12``; pieces in series give ``a_h^3 = L / sum(L_i / a_i^3)``.
    """
    dp = float(dp)
    if not (dp > 0 and np.isfinite(dp)):
        raise ValueError(f"dp must be a positive pressure difference (Pa), got {dp!r}")
    network = trace_network(x, aperture, y=y, residual_aperture=residual_aperture, width=width)
    flow = solve(network, {"inlet": dp, "outlet": 0.0}, fluid=fluid, solver="direct")
    q = flow.boundary_inflow["inlet"]
    length = float(network.nodes[-1, 0] - network.nodes[0, 0])
    return TracePermeability(
        **_flow_fields(q, length, network.width[0], dp, fluid),  # Q / w = T dp / (mu L)
        residual_fraction=closed_share(aperture, residual_aperture),
        network=network,
        flow=flow,
    )
