"""Sample genesis in a rectangle, as PFC does it: radius expansion, then servo walls.

1. Radii uniform between ``r_min`` and ``ratio * r_min`` are drawn until the discs would
   fill ``(1 - porosity)`` of the box.
2. They are placed at random with their radii shrunk (a dilute gas, few overlaps) and
   grown back in stages; frictionless, heavily damped cycling between stages pushes the
   overlaps apart.
3. The stress is *installed* by scaling (:func:`install_stress`): the disc centres and
   the box are scaled together about the box's corner, along x and y by the strains
   that the contacts' own stiffness says bring both normal stresses to the target, and the
   assembly is cycled for one wave transit between scalings.  Why not walls alone: a
   stiff material at a small stress (limestone, sigma / E_c = 1.3e-5) needs the box to
   move by a disc radius or more after growth, and a servo wall moves a stiff, loose
   packing only as fast as the stress it feels lets it (measured on 1382 limestone
   discs: 40 stages of 800 steps with the walls at 0.07-0.98 of the target, one wall
   moving 1e-5 radii per step).  Scaling moves every disc at once: no wall has to push
   the packing across the box.
4. The sample is installed when every wall holds the target within 5 %
   (:data:`INSTALL_TOLERANCE`; :attr:`Sample.installed`).  Frictionless by default:
   the discs slide into the densest arrangement the walls allow (with friction 0.5 the assembly locks up loose: measured on 800 coal discs,
   porosity 0.19 and a third of the discs floating, against 0.18 and a tenth).
5. Discs with fewer than two contacts ("floaters") are counted and reported.

A disc or an annulus (a Brazilian disc, a hollow cylinder) is carved out of a packed
rectangle with :func:`carve`.

Seeded: the same seed gives the same sample.  Units SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import LinearContact
from .measure import coordination_number
from .servo import ServoWall
from .simulation import Simulation, Walls

__all__ = ["Sample", "rectangular_sample", "carve", "install_stress", "INSTALL_TOLERANCE", "mass_scaled_density",
           "graded_layers"]

#: The walls hold the target stress within this fraction when a sample is installed.
INSTALL_TOLERANCE = 0.05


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
    installed: bool = True  # every wall within INSTALL_TOLERANCE of the target at the end
    steps: int = 0          # steps of the stress installation (after the radii's growth)


def _radii(rng, width, height, porosity, r_min, ratio):
    target = (1.0 - porosity) * width * height
    mean_area = np.pi * r_min**2 * (1 + ratio + ratio**2) / 3  # E[r^2] of a uniform law
    r = rng.uniform(r_min, ratio * r_min, int(1.2 * target / mean_area) + 10)
    area = np.cumsum(np.pi * r**2)
    return r[: int(np.searchsorted(area, target)) + 1]


def mass_scaled_density(radius, density: float, reference_radius: float) -> np.ndarray:
    """Density (n,) kg/m^3 of each disc under density (mass) scaling: discs smaller than
    ``reference_radius`` (m) get ``density (reference_radius / r)^2``, so that their mass
    ``rho pi r^2 t`` (and with it their critical step ``sqrt(m / k)``, ``k = E_c t`` the
    same for every size) is that of a disc of ``reference_radius``; larger discs keep
    ``density``.  Their moment of inertia ``m r^2 / 2`` scales with the mass.

    Why it is allowed: a static state (forces in balance, every velocity zero) does not
    depend on the masses, and a quasi-static test is a sequence of such states; PFC
    users scale the masses of quasi-static tests for the same reason.  What it changes:
    the wave speed in the scaled discs falls by ``r / reference_radius``, so a test
    must stay slow enough for the scaled part too (the quasi-static check of
    :mod:`dem.lab.rough_shear`: results move by less than 5 % when the speed halves)."""
    radius = np.asarray(radius, dtype=float)
    if not (reference_radius > 0 and np.isfinite(reference_radius)):
        raise ValueError(f"reference_radius must be a positive radius (m), got {reference_radius!r}")
    if not (density > 0 and np.isfinite(density)):
        raise ValueError(f"density must be positive (kg/m^3), got {density!r}")
    if radius.ndim != 1 or not np.all(np.isfinite(radius) & (radius > 0)):
        raise ValueError("radius must be a 1D array of positive, finite radii (m)")
    return float(density) * np.maximum(1.0, (reference_radius / radius) ** 2)


def graded_layers(height: float, band: tuple, fine_r_min: float, coarse_r_min: float, ratio: float,
                  max_grade: float = 2.0, diameters: float = 2.0) -> list:
    """Horizontal layers ``[(y_low, y_high, r_min), ...]`` (m) covering ``[0, height]``:
    discs of ``fine_r_min`` in the band ``band = (y_low, y_high)``, of ``coarse_r_min``
    far from it, and between them, on each side, the fewest layers whose ``r_min`` grows
    in equal factors of at most ``max_grade`` from the fine size to the coarse one,
    each ``diameters`` of its largest discs (``2 ratio r_min``) thick.  So no disc meets
    one of a neighbouring layer more than ``max_grade * ratio`` times its radius (2.9
    for 0.12 -> 0.63 mm discs, ``ratio`` 1.66).  Raises ``ValueError`` if the band and
    its transition do not fit in the height."""
    low, high = (float(b) for b in band)
    if not (0 < low < high < height):
        raise ValueError(f"band must lie inside the height [0, {height!r}] m, got {band!r}")
    if not (0 < fine_r_min < coarse_r_min):
        raise ValueError(f"need 0 < fine_r_min < coarse_r_min, got {fine_r_min!r}, {coarse_r_min!r}")
    if not max_grade > 1:
        raise ValueError(f"max_grade must be > 1, got {max_grade!r}")
    count = int(np.ceil(np.log(coarse_r_min / fine_r_min) / np.log(max_grade) - 1e-9))  # steps fine -> coarse
    grade = (coarse_r_min / fine_r_min) ** (1.0 / count)
    layers_below, layers_above = [], []
    y_low, y_high = low, high
    for k in range(1, count):
        r = fine_r_min * grade**k
        thick = diameters * 2 * ratio * r
        layers_below.append((y_low - thick, y_low, r))
        layers_above.append((y_high, y_high + thick, r))
        y_low, y_high = y_low - thick, y_high + thick
    if y_low <= 0 or y_high >= height:
        raise ValueError(f"the band [{low:.4g}, {high:.4g}] m and its graded transition reach "
                         f"[{y_low:.4g}, {y_high:.4g}] m, beyond the height {height!r} m")
    return ([(0.0, y_low, float(coarse_r_min))] + layers_below[::-1] + [(low, high, float(fine_r_min))]
            + layers_above + [(y_high, float(height), float(coarse_r_min))])


def transit_steps(sim, width: float, height: float) -> int:
    """Steps a compression wave takes to cross the longer side of a ``width x height``
    box of ``sim``'s discs: ``max(w, h) / (c dt)`` with ``c = sqrt(E_c / rho)``,
    ``E_c = k_n / t`` (the 2D modulus of a dense assembly is about the contacts')."""
    # The densest disc's wave speed (with density scaling, :func:`mass_scaled_density`,
    # the slowest): every disc has felt the step after this many steps.
    densities = sim.mass / (np.pi * sim.radius**2 * sim.thickness)
    density = sim.mass[0] / (np.pi * sim.radius[0] ** 2 * sim.thickness)
    if densities.max() > density * (1 + 1e-9):
        density = densities.max()
    c = np.sqrt(sim.contact.normal_stiffness / (sim.thickness * density))
    return int(np.ceil(max(width, height) / (c * sim.dt)))


def _box_stress(sim, width: float, height: float):
    """Normal stresses in the box and their affine stiffness (Pa, compression positive).

    Love-Weber over the box's area ``A`` (linear frictionless contacts, normal force
    ``k_n delta`` along the unit normal ``n``): ``sigma_aa = sum k_n delta l n_a^2 /
    (A t)`` over the disc-disc pairs (``l`` the branch length) and the disc-wall
    contacts (``l`` the distance from the disc's centre to the wall, ``n`` the wall's
    normal).  With the wall contacts the sum is exact in equilibrium: ``sigma_xx`` is
    then the side walls' stress and ``sigma_yy`` the bottom and top walls' (without
    them a 10 x 10 square lattice reads 10 % low).  The stiffness ``K_ab = d sigma_aa /
    d eps_b = sum k_n l^2 n_a^2 n_b^2 / (A t)`` is the change per unit contraction
    ``eps_b`` along axis ``b`` if every branch shortened affinely with the same contacts.

    Returns ``(sigma (2,), K (2, 2))``.
    """
    i, j, overlap = sim.listed_pairs()
    touching = overlap > 0
    i, j, overlap = i[touching], j[touching], overlap[touching]
    d = sim.x[j] - sim.x[i]
    branch = np.hypot(d[:, 0], d[:, 1])
    normal = d / branch[:, None]
    gap = np.einsum("wk,nk->nw", sim.wall_normal, sim.x) - np.einsum("wk,wk->w", sim.wall_normal, sim.wall_point)
    disc, wall = np.nonzero(gap < sim.radius[:, None])
    overlap = np.concatenate([overlap, sim.radius[disc] - gap[disc, wall]])
    branch = np.concatenate([branch, gap[disc, wall]])
    normal = np.vstack([normal, sim.wall_normal[wall]])
    squared = normal**2
    scale = sim.contact.normal_stiffness / (width * height * sim.thickness)
    sigma = scale * (overlap * branch) @ squared
    stiffness = scale * np.einsum("k,ka,kb->ab", branch**2, squared, squared)
    return sigma, stiffness


def install_stress(position, radius, width: float, height: float, contact: LinearContact, stress: float,
                   density=2650.0, tolerance: float = 0.04, max_strain: float = 1e-3,
                   relaxation: float = 0.7, max_rounds: int = 300, settling_rounds: int = 150):
    """Bring discs in a ``width x height`` box to the isotropic stress ``stress`` (Pa,
    compression positive) by scaling, as PFC's radius-multiplier step.  ``density``
    (kg/m^3) is one value or one per disc (a mass-scaled packing,
    :func:`mass_scaled_density`).

    Each round cycles the discs (local damping 0.7) for one wave transit of the box
    (:func:`transit_steps`: the steps scale with the box's size in discs, so that every
    disc has felt the last scaling), measures the normal stresses ``sigma_xx``,
    ``sigma_yy`` and their affine stiffness ``K`` (:func:`_box_stress`), and scales the
    centres and the box about the box's corner by the contractions
    ``eps = relaxation K^-1 (stress - sigma)`` along x and y, each capped at
    ``max_strain`` (a loose packing has ``K ~ 0``: it is compressed by the cap per
    round until its contacts close).  Two axes, not one factor: a frictionless packing
    near jamming has almost no shear stiffness, and an isotropic scaling leaves the
    difference ``sigma_xx - sigma_yy`` it started with (measured on 983 coal discs: the
    side walls at 1.01, the top and bottom at 0.92, for 20 servo stages).  The
    non-affine relaxation of each round takes back part of the step, so the error falls
    by ~0.5 per round near the target; where it does not (near jamming the discs
    rearrange and take back most of a step), the axis's gain doubles, and halves where
    the error changed sign.  Stops when both stresses and each of the four walls'
    (:meth:`dem.servo.ServoWall.stress`) are within ``tolerance * stress``, or after
    ``max_rounds`` (300: measured on 400-disc granite and limestone boxes of 70 x 38 mm,
    seeds 0-3, 100 rounds left 4 of 8 packings at 0.74-1.12 of the target, oscillating
    near jamming; 300 installs 7 of 8).

    Where ``max_rounds`` were not enough, up to ``settling_rounds`` more follow, each
    four transits long, and an axis's gain may no longer climb back to a value at which
    it overshot (each overshoot sets its ceiling to half the gain that overshot).  The doubling and halving can
    lock into a cycle: a limestone box (389 discs, seed 0, 1500 growth steps a stage)
    repeated the gains 8, 4, 2, 4, 4 on x from round ~140 to 300, its stresses swinging
    between 0.86 and 1.28 of the target, because the stress a round measures one transit
    after a step has not yet relaxed, so a gain too large looks too small.  With the
    settling rounds it installs after 41 of them.  Packings that install within
    ``max_rounds`` are the same bits as without them.  If no round reaches the
    tolerance, the state of the round that came closest is returned (its box and walls
    as that round measured them; ``Sample.installed`` then tells whether it is within
    :data:`INSTALL_TOLERANCE`).

    Returns ``(position, width, height, steps)``: the scaled centres (m), the box's new
    sides (m) and the steps cycled.
    """
    if not (stress > 0 and np.isfinite(stress)):
        raise ValueError(f"stress must be positive (Pa, compression positive), got {stress!r}")
    for name, value in (("max_rounds", max_rounds), ("settling_rounds", settling_rounds)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ValueError(f"{name} must be a whole number >= 0 of rounds, got {value!r}")
    position = np.array(position, dtype=float)
    steps = 0
    gain = np.ones(2)     # per axis: follows the packing's measured response (see below)
    ceiling = np.full(2, 64.0)
    error_before, capped = None, True
    closest = None        # (worst error, centres, width, height) of the best round measured
    for round_ in range(max_rounds + settling_rounds):
        settling = round_ >= max_rounds
        sim = Simulation(position, radius, contact, density=density, walls=Walls.box(width, height),
                         local_damping=0.7, overlap_tolerance=np.inf)
        cycle = transit_steps(sim, width, height) * (4 if settling else 1)
        sim.run(cycle)
        steps += cycle
        position = sim.x.copy()
        sigma, stiffness = _box_stress(sim, width, height)
        error = (stress - sigma) / stress
        # Done when each wall holds the target: the box average can be right while a
        # wave still runs between the bottom and the top (measured on 288 limestone
        # discs: sigma_yy 0.99 of the target, the bottom wall 0.92 and the top 1.09).
        walls = [ServoWall(k, stress, (height, height, width, width)[k]).stress(sim) for k in range(4)]
        worst = max(np.max(np.abs(error)), np.max(np.abs(np.array(walls) / stress - 1)))
        if worst <= tolerance:
            break
        if closest is None or worst < closest[0]:
            closest = (worst, position.copy(), width, height)
        if error_before is not None and not capped:
            # The affine stiffness is an upper bound: near jamming the discs rearrange
            # and take back most of a step (measured on 983 coal discs: the stresses
            # stuck at 0.98 and 0.92 of the target for 50 rounds at gain 1).  Where an
            # axis's error did not fall by a quarter, double its gain; where it changed
            # sign, halve it: the steps follow the packing's measured stiffness.
            slow = np.abs(error) > 0.75 * np.abs(error_before)
            overshot = np.sign(error) != np.sign(error_before)
            if settling:  # a gain that overshot is not tried again
                ceiling = np.where(overshot, np.maximum(1.0, 0.5 * gain), ceiling)
            gain = np.clip(np.where(overshot, 0.5 * gain, np.where(slow, 2.0 * gain, gain)), 1.0, ceiling)
        error_before = error
        if np.linalg.det(stiffness) > 1e-12 * np.trace(stiffness) ** 2:
            strain = relaxation * gain * np.linalg.solve(stiffness, stress - sigma)
        else:  # no contacts yet (or along one axis only): close the box
            strain = np.full(2, max_strain)
        # Capped as a vector, keeping the ratio of the two strains.
        capped = np.max(np.abs(strain)) > max_strain
        strain *= min(1.0, max_strain / np.max(np.abs(strain)))
        scale = 1.0 - strain
        position *= scale
        width, height = width * scale[0], height * scale[1]
    else:
        # No round reached the tolerance: hand back the closest state measured, not the
        # last scaling, which nobody measured (a 653-disc limestone disc, seed 0, was at
        # 0.98 and 1.00 of the target in round 290 and 0.92-0.97 after its 450th).
        if closest is not None:
            _, position, width, height = closest
    return position, float(width), float(height), steps


def rectangular_sample(width: float, height: float, r_min: float, ratio: float = 1.66, porosity: float = 0.15,
                       contact: LinearContact | None = None, density: float = 2650.0,
                       confining_stress: float = 1e5, seed=None, stages: int = 6, steps_per_stage: int = 1500,
                       layers=None) -> Sample:
    """Pack a ``width x height`` box to ``porosity`` and bring it to ``confining_stress``.

    ``contact`` sets the stiffness and friction used while packing (default
    ``k_n = k_s = 1e8`` N/m, frictionless, damping ratio 0.3).

    ``layers`` (optional, e.g. :func:`graded_layers`): horizontal strips ``[(y_low,
    y_high, r_min), ...]`` (m) covering ``[0, height]``, each filled with discs of its
    own ``r_min`` (radii uniform up to ``ratio r_min``; ``r_min`` the argument is then
    unused) placed at random in it and grown, stress installed, with the rest of the
    packing in one box: a packing graded in disc size.  While the discs grow, each
    centre is put back in its layer every eighth of a stage (in the dilute first
    stages the frictionless fine discs flow round a coarse one like a liquid, and it
    would sink into the fine band); not while the stress is installed, when they still
    move by up to a disc or so (measured on the 7145-disc band of
    ``benchmarks/shear_band.py``: coarser discs up to 0.95 mm inside the band's edge,
    none within 2.1 mm of the trace).  The discs are packed with their masses scaled
    (:func:`mass_scaled_density`, to the largest layer's ``r_min``), so that the fine
    discs' critical step is the coarse discs'; the packing's static state does not
    depend on the masses.
    """
    if layers is not None:
        layers = [tuple(float(v) for v in layer) for layer in layers]
        _check_layers(layers, height)
        r_min = min(layer[2] for layer in layers)
    if not (width > 0 and height > 0 and r_min > 0 and ratio >= 1 and 0 < porosity < 1):
        raise ValueError("need width, height, r_min > 0, ratio >= 1 and 0 < porosity < 1")
    contact = contact or LinearContact(1e8, 1e8, friction=0.0, damping_ratio=0.3)
    rng = np.random.default_rng(seed)
    if layers is None:
        radius = _radii(rng, width, height, porosity, r_min, ratio)
        n = len(radius)
        position = rng.random((n, 2)) * [width, height]
    else:
        radius, position = [], []
        for y_low, y_high, r_layer in layers:
            r = _radii(rng, width, y_high - y_low, porosity, r_layer, ratio)
            radius.append(r)
            position.append(rng.random((len(r), 2)) * [width, y_high - y_low] + [0.0, y_low])
        sizes = [len(r) for r in radius]
        layer_low = np.repeat([layer[0] for layer in layers], sizes)  # each disc's layer, m
        layer_high = np.repeat([layer[1] for layer in layers], sizes)
        radius, position = np.concatenate(radius), np.vstack(position)
        n = len(radius)
        density = mass_scaled_density(radius, density, max(layer[2] for layer in layers))
    frictionless = LinearContact(contact.normal_stiffness, contact.shear_stiffness, 0.0, contact.damping_ratio)
    # Grow the radii from half size in equal factors; relax overlaps at every stage.
    for stage in range(stages + 1):
        scale = 0.5 ** (1.0 - stage / stages)
        r = radius * scale
        position = np.clip(position, r[:, None], [width, height] - r[:, None])
        if layers is not None:
            # Each disc's centre back in its own layer: in the dilute first stages the
            # coarse discs would wander into the fine band.  Only the centre: a disc
            # may reach across the layer's edge, so the layers interlock.
            position[:, 1] = np.clip(position[:, 1], layer_low, layer_high)
        sim = Simulation(position, r, frictionless, density=density, walls=Walls.box(width, height),
                         local_damping=0.7, overlap_tolerance=np.inf)
        if layers is None:
            sim.run(steps_per_stage)
        else:  # in chunks, each disc's centre put back in its layer after each
            for chunk in np.diff(np.linspace(0, steps_per_stage, 9).astype(int)):
                sim.run(int(chunk))
                sim.x[:, 1] = np.clip(sim.x[:, 1], layer_low, layer_high)
        position = sim.x.copy()
    position, width, height, install_steps = install_stress(position, radius, width, height, frictionless,
                                                            confining_stress, density=density)
    # No servo walls after it: near jamming the frictionless packing creeps, and a servo
    # chasing the creep walked the walls of 983 coal discs from 0.95-0.99 of the target
    # to 0.77-0.98 in 14 stages.  The box's walls hold the installed state as it is.
    sim = Simulation(position, radius, contact, density=density, walls=Walls.box(width, height),
                     local_damping=0.7, overlap_tolerance=np.inf)
    servos = [ServoWall(0, confining_stress, height), ServoWall(1, confining_stress, height),
              ServoWall(2, confining_stress, width), ServoWall(3, confining_stress, width)]
    installed = all(abs(s.stress(sim) - confining_stress) <= INSTALL_TOLERANCE * confining_stress for s in servos)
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
        installed=bool(installed),
        steps=int(install_steps),
    )


def _check_layers(layers, height):
    """``layers`` must tile ``[0, height]`` in order, with positive radii."""
    if len(layers) == 0 or any(len(layer) != 3 for layer in layers):
        raise ValueError(f"layers must be a non-empty list of (y_low, y_high, r_min), got {layers!r}")
    edges = [layers[0][0]] + [layer[1] for layer in layers]
    ok = abs(edges[0]) <= 1e-12 * height and abs(edges[-1] - height) <= 1e-9 * height
    ok &= all(a[1] == b[0] for a, b in zip(layers[:-1], layers[1:]))
    ok &= all(layer[1] > layer[0] and layer[2] > 0 for layer in layers)
    if not ok:
        raise ValueError(f"layers must tile [0, {height!r}] m in order as (y_low, y_high, r_min > 0), got {layers!r}")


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
