"""Virtual lab tests on bonded samples: uniaxial, biaxial and Brazilian.

Uniaxial: the sample sits between a bottom and a top platen (rigid walls); its sides
are free (unconfined).  The platens close at a constant speed; the axial stress is the mean
platen force over the sample width (compression positive, Pa).  Strains are measured
on the discs, as strain gauges would be, so that the platen contacts' compliance does
not enter: axial from the mean heights of the top and bottom 5 % of the discs, lateral
from the width between the outermost 5 % on each side.  The test stops when the stress has fallen
below ``stop_fraction`` of its peak.  Derived: Young's modulus and Poisson's ratio
from a straight-line fit between 10 % and 50 % of the peak stress (the linear part),
UCS at the peak, and crack counts against strain.

Biaxial: the same between platens, with the sides held at a confining stress by servo
walls (:class:`dem.servo.ServoWall`); the deviatoric stress ``sigma_1 - sigma_3``
against axial strain gives E, nu and the peak strength at that confinement.

Brazilian: a disc squeezed across a diameter between two platens; the peak force ``F``
gives the tensile strength, the tension at the centre of an elastic disc loaded over
two opposite arcs of angle ``2 alpha`` (Hondros 1959)::

    sigma_t = 2 F / (pi D t) * (sin 2 alpha - alpha) / sin alpha

which is ``2 F / (pi D t)`` for line loads (alpha -> 0), 0.964 of it at
2 alpha = 20 degrees and 0.920 at 30.  (Sum, over the loaded arcs, of the centre stresses of diametral
point-load pairs: ``2 dF / (pi D t)`` across each pair's diameter, ``-6 dF / (pi D t)``
along it.)  The cracks should gather along the loaded diameter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..simulation import Simulation, Walls

__all__ = ["UniaxialResult", "uniaxial_compression", "BrazilianResult", "brazilian_test", "biaxial_compression",
           "platens"]


@dataclass(frozen=True, eq=False)
class UniaxialResult:
    """Curves (arrays, one entry per record) and derived properties (SI)."""

    axial_strain: np.ndarray
    lateral_strain: np.ndarray
    axial_stress: np.ndarray  # Pa, compression positive
    cracks: np.ndarray        # cumulative count
    youngs_modulus: float
    poisson_ratio: float
    ucs: float                # peak (deviatoric, in a biaxial test) stress, Pa
    peak_strain: float
    confining_stress: float = 0.0  # Pa; > 0 for a biaxial test
    side_stress: np.ndarray | None = None  # biaxial: the servo walls' stress per record, Pa

    def __str__(self) -> str:
        peak = "UCS" if self.confining_stress == 0 else f"peak deviator at {self.confining_stress / 1e6:.3g} MPa confinement"
        return (f"UniaxialResult: E {self.youngs_modulus / 1e9:.3f} GPa, nu {self.poisson_ratio:.3f}, "
                f"{peak} {self.ucs / 1e6:.3f} MPa at strain {self.peak_strain:.2e}, {int(self.cracks[-1])} cracks")


def _width(sim, side):
    """Sample width from the mean extent of the discs on each side (m)."""
    left = sim.x[side[0], 0] - sim.radius[side[0]]
    right = sim.x[side[1], 0] + sim.radius[side[1]]
    return float(right.mean() - left.mean())


def _require_platens(sim):
    if len(sim.wall_point) != 2 or not np.allclose(sim.wall_normal, [[0, 1], [0, -1]]):
        raise ValueError("the simulation needs exactly two platens: bottom (normal +y) then top (normal -y)")


def _load_to_failure(sim, total_steps, records, measure, stop_fraction, servos=(), failed=None):
    """Advance in ``records`` chunks, calling ``measure()`` (returns a tuple whose first
    entry is the load) after each, until the load falls below ``stop_fraction`` of its
    peak or the steps run out.  Servo walls are updated every 5 steps.  Returns the
    records as arrays, one per entry of the tuple, with the cumulative crack count last.

    A drop counts as failure only once at least 1 % of the bonds have broken, and
    ``failed(new_cracks)`` (if given) agrees: a drop with fewer cracks is a disc at a
    platen crushed or squeezed out (measured on a granite Brazilian disc: the force
    fell by 60 % after 2 cracks, then rose to 8x that peak before the disc split).
    """
    from ..servo import run_with_servos

    per_record = max(total_steps // records, 1)
    cracks0 = sim.n_cracks
    min_cracks = max(1, int(0.01 * len(sim.bond_pairs)))
    rows = [measure() + (sim.n_cracks,)]
    peak = 0.0
    for _ in range(records):
        if servos:
            run_with_servos(sim, per_record, servos, every=5)
        else:
            sim.run(per_record)
        rows.append(measure() + (sim.n_cracks,))
        load = rows[-1][0]
        peak = max(peak, load)
        if peak > 0 and load < stop_fraction * peak and sim.n_cracks - cracks0 >= min_cracks:
            if failed is None or failed(sim.cracks()["position"][cracks0:]):
                break
    return [np.array(column) for column in zip(*rows)]


def _linear_fit(strain, stress, other, fit_range):
    """Slopes of ``stress`` and ``other`` against ``strain`` over the pre-peak part
    between ``fit_range`` fractions of the peak."""
    k_peak = int(np.argmax(stress))
    pre = np.arange(k_peak + 1)
    lo, hi = fit_range
    linear = pre[(stress[pre] >= lo * stress[k_peak]) & (stress[pre] <= hi * stress[k_peak])]
    if len(linear) < 3:
        linear = pre[1:max(k_peak, 3)]
    return float(np.polyfit(strain[linear], stress[linear], 1)[0]), float(np.polyfit(strain[linear], other[linear], 1)[0]), k_peak


def _gauges(sim):
    """Strain gauges on the discs: the mean heights of the top and bottom 5 % of the
    discs (axial) and the mean edges of the outermost 5 % on each side (lateral)."""
    x, y = sim.x[:, 0], sim.x[:, 1]
    band_x, band_y = 0.05 * np.ptp(x), 0.05 * np.ptp(y)
    side = (np.flatnonzero(x < x.min() + band_x), np.flatnonzero(x > x.max() - band_x))
    ends = (np.flatnonzero(y < y.min() + band_y), np.flatnonzero(y > y.max() - band_y))
    return (lambda: float(sim.x[ends[1], 1].mean() - sim.x[ends[0], 1].mean())), (lambda: _width(sim, side))


def uniaxial_compression(sim: Simulation, platen_speed: float, max_strain: float, records: int = 200,
                         stop_fraction: float = 0.5, fit_range=(0.1, 0.5)) -> UniaxialResult:
    """Compress ``sim`` between its bottom (wall 0) and top (wall 1) platens.

    ``sim`` must have exactly two straight walls, bottom then top, with normals +y and
    -y (see :func:`platens`), and is advanced in place.  ``platen_speed`` (m/s) is the
    closing speed of the two together; the test runs to ``max_strain`` or until the
    stress falls below ``stop_fraction`` of its peak.
    """
    _require_platens(sim)
    if not (platen_speed > 0 and max_strain > 0):
        raise ValueError("platen_speed and max_strain must be positive")
    height0 = float(sim.wall_point[1, 1] - sim.wall_point[0, 1])
    gauge, width = _gauges(sim)
    gauge0, width0 = gauge(), width()
    sim.wall_velocity[0] = [0.0, 0.5 * platen_speed]
    sim.wall_velocity[1] = [0.0, -0.5 * platen_speed]

    def measure():
        force = 0.5 * (-sim.wall_force[0, 1] + sim.wall_force[1, 1])  # pushing the platens apart
        return force / (width0 * sim.thickness), (gauge0 - gauge()) / gauge0, (width() - width0) / width0

    total_steps = int(np.ceil(max_strain * height0 / (platen_speed * sim.dt)))
    stress, strain, lateral, cracks = _load_to_failure(sim, total_steps, records, measure, stop_fraction)
    youngs, poisson, k_peak = _linear_fit(strain, stress, lateral, fit_range)  # lateral expansion is positive
    return UniaxialResult(strain, lateral, stress, cracks, youngs, poisson, float(stress[k_peak]), float(strain[k_peak]))


def biaxial_compression(sim: Simulation, confining_stress: float, platen_speed: float, max_strain: float,
                        records: int = 200, stop_fraction: float = 0.5, fit_range=(0.1, 0.5),
                        settle_steps: int = 4000) -> UniaxialResult:
    """Biaxial test of a sample in a box of four walls (left, right, bottom, top, as
    :meth:`dem.simulation.Walls.box`): all four are first servo-controlled to
    ``confining_stress`` (Pa), then the bottom and top close at ``platen_speed`` while
    the sides hold the confinement.

    The result's ``axial_stress`` is the deviatoric stress ``sigma_1 - sigma_3`` (Pa),
    its ``ucs`` the peak deviatoric stress; E and nu come from its linear part.
    """
    from ..servo import ServoWall, run_with_servos

    expected = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]])
    if len(sim.wall_point) != 4 or not np.allclose(sim.wall_normal, expected):
        raise ValueError("the simulation needs the four walls of Walls.box: left, right, bottom, top")
    if not (confining_stress > 0 and platen_speed > 0 and max_strain > 0):
        raise ValueError("confining_stress, platen_speed and max_strain must be positive")
    box_width = lambda: float(sim.wall_point[1, 0] - sim.wall_point[0, 0])  # noqa: E731
    box_height = lambda: float(sim.wall_point[3, 1] - sim.wall_point[2, 1])  # noqa: E731
    sides = [ServoWall(0, confining_stress, box_height()), ServoWall(1, confining_stress, box_height())]
    ends = [ServoWall(2, confining_stress, box_width()), ServoWall(3, confining_stress, box_width())]
    run_with_servos(sim, settle_steps, sides + ends, every=5)
    height0, width0 = box_height(), box_width()
    sim.wall_velocity[2] = [0.0, 0.5 * platen_speed]
    sim.wall_velocity[3] = [0.0, -0.5 * platen_speed]

    def measure():
        for servo in sides:  # the sides shorten with the sample
            servo.length = box_height()
        # Wall forces are what the discs push on the walls with (outwards: compression).
        axial = 0.5 * (-sim.wall_force[2, 1] + sim.wall_force[3, 1]) / (box_width() * sim.thickness)
        lateral = 0.5 * (-sim.wall_force[0, 0] + sim.wall_force[1, 0]) / (box_height() * sim.thickness)
        return axial - lateral, (height0 - box_height()) / height0, (box_width() - width0) / width0, lateral

    total_steps = int(np.ceil(max_strain * height0 / (platen_speed * sim.dt)))
    deviator, strain, lateral, side_stress, cracks = _load_to_failure(sim, total_steps, records, measure,
                                                                      stop_fraction, sides)
    deviator = deviator - deviator[0]
    youngs, poisson, k_peak = _linear_fit(strain, deviator, lateral, fit_range)
    return UniaxialResult(strain, lateral, deviator, cracks, youngs, poisson, float(deviator[k_peak]),
                          float(strain[k_peak]), float(confining_stress), side_stress)


@dataclass(frozen=True, eq=False)
class BrazilianResult:
    """Force against platen displacement, the tensile strength and the crack pattern."""

    displacement: np.ndarray   # m, platens' approach
    force: np.ndarray          # N, compression positive
    cracks: np.ndarray         # cumulative count
    peak_force: float
    tensile_strength: float    # 2 F / (pi D t), Pa
    crack_position: np.ndarray  # (k, 2), m, disc centre at the origin
    loading_angle: float       # 2 alpha, degrees
    central_fraction: float    # of the cracks within D/6 of the loaded diameter (0.42 if uniform)
    spread_ratio: float        # std(x) / std(y) of the crack positions (1 if uniform, 0 on the diameter)

    def __str__(self) -> str:
        return (f"BrazilianResult: peak force {self.peak_force:.4g} N at 2 alpha = {self.loading_angle:g} deg, sigma_t {self.tensile_strength / 1e6:.3f} MPa, "
                f"{int(self.cracks[-1])} cracks, {100 * self.central_fraction:.0f} % within D/6 of the loaded diameter, "
                f"spread x/y {self.spread_ratio:.2f}")


def brazilian_test(sim: Simulation, diameter: float, platen_speed: float, max_displacement: float | None = None,
                   records: int = 200, stop_fraction: float = 0.5, loading_angle: float = 0.0) -> BrazilianResult:
    """Squeeze a disc of ``diameter`` (m), centred at x = 0, between its bottom and top
    platens (:func:`platens`) closing at ``platen_speed`` (m/s, together), until the
    force falls below ``stop_fraction`` of its peak (or the platens have approached by
    ``max_displacement``, default 5 % of the diameter).  ``loading_angle`` (2 alpha,
    degrees) is the arc the platens bear on (the flats of
    :func:`dem.lab.specimens.brazilian_specimen`; 0 for line loads)."""
    _require_platens(sim)
    if not (diameter > 0 and platen_speed > 0):
        raise ValueError("diameter and platen_speed must be positive")
    max_displacement = 0.05 * diameter if max_displacement is None else max_displacement
    gap0 = float(sim.wall_point[1, 1] - sim.wall_point[0, 1])
    sim.wall_velocity[0] = [0.0, 0.5 * platen_speed]
    sim.wall_velocity[1] = [0.0, -0.5 * platen_speed]

    def measure():
        gap = float(sim.wall_point[1, 1] - sim.wall_point[0, 1])
        return 0.5 * (-sim.wall_force[0, 1] + sim.wall_force[1, 1]), gap0 - gap

    def split(new_cracks):
        # The disc has split when cracks have reached its centre, where the tension
        # across the loaded diameter is largest (not only the crushed zones at the
        # platens).
        return bool(np.any(np.hypot(*new_cracks.T) < diameter / 6))

    total_steps = int(np.ceil(max_displacement / (platen_speed * sim.dt)))
    force, displacement, cracks = _load_to_failure(sim, total_steps, records, measure, stop_fraction, failed=split)
    peak = float(force.max())
    where = sim.cracks()["position"]
    central = float(np.mean(np.abs(where[:, 0]) < diameter / 6)) if len(where) else 0.0
    spread = float(where[:, 0].std() / where[:, 1].std()) if len(where) > 1 and where[:, 1].std() > 0 else np.nan
    alpha = np.radians(loading_angle / 2)
    arc_factor = (np.sin(2 * alpha) - alpha) / np.sin(alpha) if alpha > 0 else 1.0
    sigma_t = 2 * peak / (np.pi * diameter * sim.thickness) * arc_factor
    return BrazilianResult(displacement, force, cracks, peak, float(sigma_t), where, loading_angle, central, spread)


def platens(bottom: float, top: float) -> Walls:
    """Two platens: ``y = bottom`` (normal +y) and ``y = top`` (normal -y)."""
    return Walls(np.array([[0.0, bottom], [0.0, top]]), np.array([[0.0, 1.0], [0.0, -1.0]]))
