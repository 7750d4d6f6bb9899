"""Sample genesis in a rectangle, as PFC does it: radius expansion, then servo walls.

1. Radii uniform between ``r_min`` and ``ratio * r_min`` are drawn until the discs would
   fill ``(1 - porosity)`` of the box.
2. They are placed at random with their radii shrunk (a dilute gas, few overlaps) and
   grown back in stages; frictionless, heavily damped cycling between stages pushes the
   overlaps apart.
3. The four walls are servo-controlled to a small isotropic stress.  Frictionless by
   default: the discs then slide into the densest arrangement the walls allow (with
   friction 0.5 the assembly locks up loose: measured on 800 coal discs, porosity 0.19
   and a third of the discs floating, against 0.18 and a tenth).
4. Discs with fewer than two contacts ("floaters") are counted and reported.

A disc or an annulus (a Brazilian disc, a hollow cylinder) is carved out of a packed
rectangle with :func:`carve`.

Seeded: the same seed gives the same sample.  Units SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import LinearContact
from .measure import coordination_number
from .servo import ServoWall, run_with_servos
from .simulation import Simulation, Walls

__all__ = ["Sample", "rectangular_sample", "carve"]


@dataclass(frozen=True, eq=False)
class Sample:
    """A packed sample: disc centres (n, 2) and radii (n,), m; the box; its state."""

    position: np.ndarray
    radius: np.ndarray
    width: float
    height: float
    porosity: float       # of the box, discs' area over the box's
    wall_stress: float    # mean servo stress on the four walls at the end, Pa
    floating: int         # discs with fewer than 2 contacts
    coordination: float   # mean contacts per disc


def _radii(rng, width, height, porosity, r_min, ratio):
    target = (1.0 - porosity) * width * height
    mean_area = np.pi * r_min**2 * (1 + ratio + ratio**2) / 3  # E[r^2] of a uniform law
    r = rng.uniform(r_min, ratio * r_min, int(1.2 * target / mean_area) + 10)
    area = np.cumsum(np.pi * r**2)
    return r[: int(np.searchsorted(area, target)) + 1]


def rectangular_sample(width: float, height: float, r_min: float, ratio: float = 1.66, porosity: float = 0.15,
                       contact: LinearContact | None = None, density: float = 2650.0,
                       confining_stress: float = 1e5, seed=None, stages: int = 6, steps_per_stage: int = 1500) -> Sample:
    """Pack a ``width x height`` box to ``porosity`` and bring it to ``confining_stress``.

    ``contact`` sets the stiffness and friction used while packing (default
    ``k_n = k_s = 1e8`` N/m, frictionless, damping ratio 0.3).
    """
    if not (width > 0 and height > 0 and r_min > 0 and ratio >= 1 and 0 < porosity < 1):
        raise ValueError("need width, height, r_min > 0, ratio >= 1 and 0 < porosity < 1")
    contact = contact or LinearContact(1e8, 1e8, friction=0.0, damping_ratio=0.3)
    rng = np.random.default_rng(seed)
    radius = _radii(rng, width, height, porosity, r_min, ratio)
    n = len(radius)
    position = rng.random((n, 2)) * [width, height]
    frictionless = LinearContact(contact.normal_stiffness, contact.shear_stiffness, 0.0, contact.damping_ratio)
    # Grow the radii from half size in equal factors; relax overlaps at every stage.
    for stage in range(stages + 1):
        scale = 0.5 ** (1.0 - stage / stages)
        r = radius * scale
        position = np.clip(position, r[:, None], [width, height] - r[:, None])
        sim = Simulation(position, r, frictionless, density=density, walls=Walls.box(width, height),
                         local_damping=0.7, overlap_tolerance=np.inf)
        sim.run(steps_per_stage)
        position = sim.x.copy()
    # Servo all four walls to the confining stress, with friction.
    sim = Simulation(position, radius, contact, density=density, walls=Walls.box(width, height),
                     local_damping=0.7, overlap_tolerance=np.inf)
    servos = [ServoWall(0, confining_stress, height), ServoWall(1, confining_stress, height),
              ServoWall(2, confining_stress, width), ServoWall(3, confining_stress, width)]
    # Cycle until every wall holds the target within 5 % (PFC's "cycle until the stress
    # is installed"), at least 6 and at most 40 stages' worth of steps.  A stiff material
    # at a small stress needs the most: the servo approaches a loose packing at a speed
    # ~ alpha (sigma / E) r per step (limestone, sigma / E = 1.3e-5: 3x coal's steps).
    run_with_servos(sim, 6 * steps_per_stage, servos, every=5)
    for _ in range(34):
        if all(abs(s.stress(sim) - confining_stress) <= 0.05 * confining_stress for s in servos):
            break
        run_with_servos(sim, steps_per_stage, servos, every=5)
    i, j, overlap = sim.listed_pairs()
    touching = overlap > 0
    counts = np.bincount(np.concatenate([i[touching], j[touching]]), minlength=n)
    w = sim.wall_point[1, 0] - sim.wall_point[0, 0]
    h = sim.wall_point[3, 1] - sim.wall_point[2, 1]
    return Sample(
        position=sim.x.copy() - sim.wall_point[[0, 2], [0, 1]],
        radius=radius,
        width=float(w),
        height=float(h),
        porosity=float(1.0 - np.pi * np.sum(radius**2) / (w * h)),
        wall_stress=float(np.mean([s.stress(sim) for s in servos])),
        floating=int(np.sum(counts < 2)),
        coordination=coordination_number(sim),
    )


def carve(sample: Sample, centre, outer_radius: float, inner_radius: float = 0.0, half_height: float | None = None):
    """The discs of ``sample`` lying wholly inside the ring ``inner_radius <= |x - centre|
    <= outer_radius`` (m; ``inner_radius = 0``: a full disc), and, if ``half_height``
    is given, within ``|y - centre_y| <= half_height`` (flats, as for a Brazilian disc).

    Returns ``(position (k, 2), radius (k,))`` with positions relative to ``centre``.
    """
    if not (outer_radius > inner_radius >= 0):
        raise ValueError(f"need outer_radius > inner_radius >= 0, got {outer_radius!r}, {inner_radius!r}")
    relative = sample.position - np.asarray(centre, dtype=float)
    distance = np.hypot(relative[:, 0], relative[:, 1])
    keep = (distance + sample.radius <= outer_radius) & (distance - sample.radius >= inner_radius)
    if half_height is not None:
        keep &= np.abs(relative[:, 1]) + sample.radius <= half_height
    return relative[keep], sample.radius[keep]
