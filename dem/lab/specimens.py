"""Bonded specimens of a :class:`~dem.materials.Material` for the virtual lab tests.

Every specimen is made the way PFC users make one:

1. pack the discs in a box to the material's porosity and install the small
   isotropic ``genesis_stress`` (:func:`dem.genesis.rectangular_sample`: scaling the
   packing until every box wall holds it within 5 %), with the material's contact
   stiffness (or its ``packing_modulus``, so that a sweep over moduli can keep one
   packing), frictionless;
2. carve the shape out of the packing (a rectangle is the packing itself; a Brazilian
   disc keeps the discs lying wholly inside the circle, from a packing as high as the
   distance between the disc's two flats);
3. bond every pair in contact (parallel bonds, zero force at creation: the bonds carry
   only what changes afterwards);
4. take the box away and put the test's walls in place just touching the specimen,
   then cycle with local damping until the locked-in contact forces have relaxed
   against the bonds ("stress release"; a platen specimen until it is at rest between
   its platens, :func:`_settle_on_platens`); bonds that break here are reported.

Seeded: the same material and seed give the same specimen.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..contact import LinearContact
from ..genesis import carve, rectangular_sample
from ..materials import Material
from ..simulation import Simulation, Walls

__all__ = ["Specimen", "rectangular_specimen", "brazilian_specimen", "bonded_core"]

#: Pairs closer than this fraction of r_min are bonded too (PFC bonds only touching
#: pairs; a tiny gap catches pairs that touch to round-off).
BOND_GAP = 1e-6

#: Cycles of stress release after bonding.
RELEASE_STEPS = 2000

#: A platen specimen (uniaxial, Brazilian) then goes on releasing, RELEASE_CHUNK steps at
#: a time and at most RELEASE_MAX_STEPS more, until it is at rest between its platens
#: (:func:`_settle_on_platens`): the two platens' forces equal within RELEASE_BALANCE of
#: their mean (the free specimen's vertical balance) and that mean steady within
#: RELEASE_STEADY over the last chunk.  Not the kinetic energy: it keeps a floor of
#: ~2e-3 of its peak on the coal's uniaxial sample (a few loose discs rattle).  Why: a
#: fixed step count stopped some specimens mid-vibration, with the velocities zeroed
#: there (as the hollow cylinder's annulus, see ``dem.lab.hollow._settle``): the granite's
#: Brazilian disc at the paper's radii (11,429 discs) had its platen force at 16,697 N
#: after the 2000 steps, swinging over 15,861-17,168 N after them and at rest at 16,938 N
#: (kinetic energy still 4 % of its peak); the coal's uniaxial sample (3006 discs) held
#: 3210 and 3266 N on its platens (1.7 % apart) against 3238 N on both at rest; the
#: limestone's (1382 discs) 11,810 and 11,712 N against 11,740.  Its effect on the lab
#: figures is below the calibration's tolerances (``DEFAULT_TOLERANCE``): see
#: :func:`_settle_on_platens`.
RELEASE_CHUNK = 250
RELEASE_MAX_STEPS = 40000
RELEASE_BALANCE = 1e-2
RELEASE_STEADY = 1e-3


def bonded_core(position, radius, gap: float, min_bonds: int = 2, block=None, largest: bool = True):
    """Which discs of a packing belong to the rock (bool mask): those with at least
    ``min_bonds`` bonding neighbours (surfaces closer than ``gap``, m), pruned until none
    is left with fewer; with ``largest``, of those only the largest connected piece
    (per block).  ``block`` (labels per disc) counts only bonds within a block: pairs
    across the blocks' common face become joints, not bonds.

    A disc held by too few bonds is not part of the rock: a loose one rolls between two
    faces as a bearing does, and under pore pressure a disc on one bond is shot out of
    the sample or swings on it.
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pairs = cKDTree(position).query_pairs(2 * radius.max() + gap, output_type="ndarray")
    d = np.hypot(*(position[pairs[:, 1]] - position[pairs[:, 0]]).T)
    pairs = pairs[d - radius[pairs[:, 0]] - radius[pairs[:, 1]] <= gap]
    block = np.zeros(len(radius), dtype=int) if block is None else np.asarray(block).astype(int)
    pairs = pairs[block[pairs[:, 0]] == block[pairs[:, 1]]]
    keep = np.ones(len(radius), dtype=bool)
    while True:
        live = keep[pairs[:, 0]] & keep[pairs[:, 1]]
        count = np.bincount(pairs[live].ravel(), minlength=len(radius))
        weak = keep & (count < min_bonds)
        if not weak.any():
            break
        keep &= ~weak
    if not largest:
        return keep
    live = pairs[keep[pairs[:, 0]] & keep[pairs[:, 1]]]
    graph = sp.coo_matrix((np.ones(len(live)), (live[:, 0], live[:, 1])), shape=(len(radius),) * 2)
    _, label = connected_components(graph, directed=False)
    for b in np.unique(block[keep]):
        inside = keep & (block == b)
        sizes = np.bincount(label[inside], minlength=label.max() + 1)
        keep &= (block != b) | (label == np.argmax(sizes))
    return keep


@dataclass(eq=False)
class Specimen:
    """A bonded specimen ready for a test: its simulation and what genesis measured."""

    sim: Simulation
    material: Material
    bonds: int
    broken_at_release: int
    porosity: float
    floating: int
    width: float     # m (the diameter for a Brazilian disc)
    height: float    # m
    loading_angle: float = 0.0  # Brazilian: the arc of the flats, 2 alpha, degrees


def _packing(material: Material, width: float, height: float, seed, thickness: float, layers=None):
    """The packing for ``material`` (kept in memory: a sweep over bond parameters
    reuses it, and its results then differ by the parameters only, not by packing;
    and, in the workers of a sweep's local cluster, in their shared folder, see
    :func:`_shared_packing_path`).  ``layers``: a packing graded in disc size
    (:func:`dem.genesis.rectangular_sample`'s, e.g. :func:`dem.genesis.graded_layers`)."""
    key = material.packing_key() + (width, height, seed, thickness)
    if layers is not None:
        layers = tuple(tuple(float(v) for v in layer) for layer in layers)
        key = key + (layers,)
    if key not in _PACKINGS:
        if len(_PACKINGS) >= 64:
            _PACKINGS.pop(next(iter(_PACKINGS)))
        _PACKINGS[key] = _shared_packing(key, lambda: _make_packing(material, width, height, seed, thickness,
                                                                    layers))
    return _PACKINGS[key]


def _make_packing(material: Material, width: float, height: float, seed, thickness: float, layers=None):
    density, r_min, ratio, porosity, modulus, stress = material.packing_key()
    # Frictionless packing: the discs slide into the densest arrangement the servo
    # walls allow (with friction the assembly locks up loose and a third of the
    # discs float); friction comes on with the bonds.
    frictionless = LinearContact(modulus * thickness, modulus * thickness, friction=0.0, damping_ratio=0.3)
    return rectangular_sample(width, height, r_min, ratio, porosity, contact=frictionless,
                              density=density, confining_stress=stress, seed=seed, steps_per_stage=800,
                              layers=layers)


_PACKINGS: dict = {}

#: The environment variable naming a folder that every worker process of a sweep's
#: local cluster sees (``fracrock.sweep`` sets it, and removes the folder with the
#: cluster).  Why: a worker keeps its packings in memory, but the runs of a sweep go to
#: whichever worker is free, so on two workers each would make every packing once (1-2 s
#: each for the 600-disc samples of tutorial 05, a tenth of a calibration round);
#: packings are deterministic, so one made by either worker is the same to the last bit.
SHARED_FOLDER = "FRACROCK_SWEEP_SCRATCH"  # = fracrock.sweep.SCRATCH_VARIABLE (a test checks)


def _shared_packing_path(key) -> Path | None:
    """Where the packing ``key`` is kept for the other workers, or None outside one."""
    folder = os.environ.get(SHARED_FOLDER)
    if not folder or not os.path.isdir(folder):
        return None
    # repr of the key's floats is exact (the shortest text that reads back the same).
    return Path(folder) / f"packing-{hashlib.sha256(repr(key).encode()).hexdigest()[:32]}.pickle"


def _shared_packing(key, make):
    """The packing from the shared folder if a worker already made it, else ``make()``
    written there (to a temporary name first, so no worker reads half a file)."""
    path = _shared_packing_path(key)
    if path is not None and path.exists():
        with open(path, "rb") as f:
            return pickle.load(f)
    packing = make()
    if path is not None:
        partial = path.with_suffix(f".{os.getpid()}.partial")
        with open(partial, "wb") as f:
            pickle.dump(packing, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(partial, path)
    return packing


def _bond_and_release(position, radius, material, walls, thickness, wall_friction=None):
    """Bond a packing (``BOND_GAP``) and release it for ``RELEASE_STEPS`` steps.
    ``wall_friction``: the disc-wall Coulomb coefficient (default: the material's
    contact friction, rough platens); 0 for walls that stand for a stress boundary."""
    sim = Simulation(position, radius, material.contact(thickness), density=material.density,
                     walls=walls, bond=material.bond(), local_damping=0.7, thickness=thickness,
                     overlap_tolerance=np.inf, wall_friction=wall_friction)
    bonds = sim.bond_contacts(gap=BOND_GAP * material.r_min)
    sim.run(RELEASE_STEPS)
    sim.v[:] = 0.0
    sim.spin[:] = 0.0
    return sim, bonds


def _settle_on_platens(sim) -> int:
    """Run a released specimen between its two platens (walls 0 and 1, bottom and top)
    until it is at rest (:data:`RELEASE_BALANCE`, :data:`RELEASE_STEADY`), at most
    :data:`RELEASE_MAX_STEPS` steps; the velocities are zeroed at the end, as the
    release's.  Returns the steps run.

    Measured against the fixed release alone, same packings, seeds 0, 1, 2 (platens as
    calibrated: limestone 700 discs 10x, granite 1000 discs 5x; coal 600 discs 3x), the
    change of E, nu (absolute), UCS, sigma_t:

    * coal: E +0.08, -0.16, +0.01 %; nu +0.0001, -0.0007, -0.0001; UCS +0.32, +0.52,
      -0.17 %; sigma_t +0.03, -0.06, -0.97 %;
    * granite: E -0.08, +0.05, -0.04 %; nu -0.0002, +0.0001, -0.0004; UCS +1.43, +0.30,
      +0.04 %; sigma_t +0.01, +0.01, +2.54 %;
    * limestone: E +0.02, -0.68, +0.01 %; nu +0.0007, -0.0013, +0.0007; UCS -0.01,
      +6.19, +0.26 %; sigma_t -0.02, -0.13, +0.17 %;

    against the calibration's tolerances of 5 %, 0.02, 5 % and 10 %.  The seed-0 figures
    the presets were calibrated on move within them (the granite's UCS 184.93 -> 187.56
    MPa); the one beyond, the limestone's seed-1 UCS, is on the scale of that sample's
    failure chaos: the fixed release 2250 or 2500 steps long instead of 2000 moves it by
    -0.7 and +3.4 % (E by +0.08 and -0.68 %).
    """
    last = {"mean": None}

    def at_rest():
        bottom, top = -sim.wall_force[0, 1], sim.wall_force[1, 1]  # compression positive
        mean, previous = 0.5 * (bottom + top), last["mean"]
        last.update(mean=mean, bottom=bottom, top=top)
        balanced = abs(top - bottom) <= RELEASE_BALANCE * abs(mean)
        return previous is not None and balanced and abs(mean - previous) <= RELEASE_STEADY * abs(mean)

    steps, settled = run_until_at_rest(sim, at_rest, RELEASE_CHUNK, RELEASE_MAX_STEPS)
    if not settled:
        warnings.warn(f"the specimen did not come to rest between its platens in {RELEASE_MAX_STEPS} release "
                      f"steps (platen forces {last['bottom']:.4g} and {last['top']:.4g} N); it is tested as it is",
                      RuntimeWarning, stacklevel=2)
    return steps


def run_until_at_rest(sim, at_rest, chunk: int, max_steps: int) -> tuple[int, bool]:
    """Run ``sim`` ``chunk`` steps at a time until ``at_rest()`` (asked after each
    chunk) says so, at most ``max_steps`` steps, then zero the velocities and spins (the
    release's end).  Returns ``(steps run, whether it came to rest)``.  The one loop of
    the platen specimens' release (:func:`_settle_on_platens`) and the hollow cylinder's
    (``dem.lab.hollow._settle``), each with its own test of rest."""
    steps, settled = 0, False
    while steps < max_steps and not settled:
        sim.run(chunk)
        steps += chunk
        settled = at_rest()
    sim.v[:] = 0.0
    sim.spin[:] = 0.0
    return steps, settled


def _platens(position, radius):
    from .procedures import platens

    return platens(float(np.min(position[:, 1] - radius)), float(np.max(position[:, 1] + radius)))


def rectangular_specimen(material: Material, seed=0, thickness: float = 1.0, confined: bool = False) -> Specimen:
    """The uniaxial sample (``material.uniaxial_size``) between two platens, or, with
    ``confined=True``, inside four walls (left, right, bottom, top) for a biaxial test."""
    width, height = material.uniaxial_size
    packed = _packing(material, width, height, seed, thickness)
    walls = Walls.box(packed.width, packed.height) if confined else _platens(packed.position, packed.radius)
    sim, bonds = _bond_and_release(packed.position, packed.radius, material, walls, thickness)
    if not confined:
        _settle_on_platens(sim)
    return Specimen(sim, material, bonds, sim.n_cracks, packed.porosity, packed.floating, packed.width, packed.height)


def brazilian_specimen(material: Material, seed=0, thickness: float = 1.0, loading_angle: float = 30.0) -> Specimen:
    """A disc of ``material.brazilian_diameter`` with two flats where the platens bear
    on it, between a bottom and a top platen.

    The flats span the angle ``loading_angle`` (2 alpha, degrees) seen from the centre.
    Why: a flat platen on a round disc of discs bears on one disc, whose bonds carry
    the whole load and crush long before the disc splits; the split then starts at
    the platen (measured on the coal at 1079 discs: a wedge crack from the bottom
    platen at a quarter of the splitting force of coarser discs).  Spreading the load
    over an arc, as the ISRM's curved jaws do, moves the start to the centre; see
    :func:`dem.lab.procedures.brazilian_test` for the tensile strength with alpha.  Measured
    on the coal, 3 seeds each: with 20-degree flats sigma_t 0.81-1.25 MPa at ~1090
    discs, 0.53-0.85 at ~540, cracks starting under the platens (the crushed zone
    there carries ~9 sigma_t, about this model's UCS); with 30 degrees 1.20-1.53 MPa at
    ~1090 discs and 1.18-1.46 at ~350, the first cracks nearer the centre.

    The discs are packed in a box as wide as the disc and as high as the distance
    between the flats, and the disc is carved from it: the flats are then the box's
    top and bottom, along which the discs were packed flat against a wall, and every
    disc on them touches the platen from the start (flats cut from a bigger packing
    are as ragged as a disc radius, and the platen then bears on one or two discs).
    """
    if not 0 < loading_angle < 90:
        raise ValueError(f"loading_angle must be in (0, 90) degrees, got {loading_angle!r}")
    diameter = material.brazilian_diameter
    half_chord = 0.5 * diameter * np.cos(np.radians(loading_angle / 2))
    packed = _packing(material, diameter, 2 * half_chord, seed, thickness)
    position, radius = carve(packed, (packed.width / 2, packed.height / 2), diameter / 2)
    sim, bonds = _bond_and_release(position, radius, material, _platens(position, radius), thickness)
    _settle_on_platens(sim)
    # The porosity is the packing's: the carved rim is ragged on the scale of a disc.
    return Specimen(sim, material, bonds, sim.n_cracks, packed.porosity, packed.floating, diameter, diameter,
                    float(loading_angle))
