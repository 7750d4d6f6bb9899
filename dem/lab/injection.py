"""Injection into a borehole and hydraulic fracturing of a bonded-disc rock (paper 2).

The test, as PFC2D users run it (Wang et al., "Simulation of hydraulic fracturing using
particle flow method and application in a coal mine", Int. J. Coal Geology, 2014):

1. a bonded sample (a square of side ``size``, or ``size = (width, height)``) inside four
   walls;
2. the initial pore pressure ``P0`` in every domain and round the sample;
3. the in-situ stresses ``s1`` (x) and ``s2`` (y), compression positive, held by servo
   walls.  They are total stresses: the fluid round the sample carries ``P0`` of them
   (it presses on the sample's outline, :meth:`~dem.fluid.coupling.PoreFluid.pressure_forces`),
   so the walls are servoed to the effective stresses ``s - P0`` (not below zero: a wall
   cannot pull);
4. injection at a constant rate into the borehole at the centre for the injection
   time.  The borehole is drilled: the discs whose centres lie within ``well_radius``
   (default two mean radii) are taken out before bonding, and the well is the face of
   the contact graph round the hole.  ``well_radius`` 0 is a point well: no disc is
   taken out, and the well is the one pore that holds the centre.

Records: well pressure, injected volume and cracks against time.  The breakdown pressure
is the peak before the first drop of the well pressure (by more than
:data:`BREAKDOWN_DROP`) once cracks have appeared at the well (within :data:`NEAR_WELL`
well radii), watched after every coupling step (:class:`BreakdownWatch`): it does not
depend on how many records are asked for, and the flow step's length moves it by 1-3 %
(below).  Between flow steps the well's domain takes the injected fluid undrained, so the
pressure it shows is a small sawtooth whose tops stand up to ~0.5 % above the pressures
of the flow steps (600 discs); the peak can be one of those tops: Pb is known to about
that.  Nor does it depend on the injection time: every advance of the run is one flow
step's ``flow_every`` steps whatever the time and the record count, so a shorter run
is the longer one's first steps, and ``stop_after_breakdown`` ends a run that long
after the drop with the Pb of the run that goes on, to the bit (an ensemble over
seeds costs the first seconds of each run, ``benchmarks/injection_field_seeds.py``).

The propagation pressure is the highest well pressure after breakdown while the
fracture grows (:class:`PropagationWatch`): from the drop until the fracture first
reaches the sample's outline or the well drains, watched likewise.  Breakdown is the
wall's first bond breaking and its pore joining the well's (an initiation pressure);
after the drop the pressure often climbs again as the cracks grow, to the curve's
second peak (base run at the paper's radii: Pb 11.89 MPa at 9.9 s, propagation
14.20 MPa at 15.4 s), and falls for good once they take the fluid faster than it comes.
A PFC2D user reading "the peak" off the curve reads the higher of the two.

Time scaling.  A 50 m sample of coal discs has a mechanical step of ~8e-5 s: the paper's
400 s of injection would be 5e6 steps.  Two exact rescalings of the fluid equations
(``(V / K_f) dp/dt = sum C dp + s``, ``C ~ 1 / mu``) make it affordable:

* ``time_scale`` S: run ``S`` times faster — rate ``S q``, viscosity ``mu / S``, time
  ``t / S``.  The pressures at each scaled time are those of the field at ``S`` times
  it; the discs, quasi-static, only see their loads change ``S`` times faster.  At the
  paper's radii (2127 discs, ``benchmarks/injection_breakdown.py``, procedure 6) the
  breakdown pressure moves -1.8 % from the default S 100 to 33 and +4.0 % to 300 (seed
  1: -3.2 %, +3.3 %), and -1.2 % with flow steps 3.3x shorter (``flow_every`` 15).
  Until procedure 5 it moved -17 % to S 33: the watch saw the well's pressure only after
  each flow step, and when the first bond at the well breaks and its pore joins the
  well's domain the pressure drops by 1.7 % (11.89 -> 11.69 MPa) within one flow step; at the
  default's flow step, 50 dt S = 0.40 s of field time, the well pressurises by 0.30 MPa
  (2.6 %) per flow step, so the drop never showed and the watch froze on the later peak
  of the pressure curve (14.0 MPa against 11.9).  Now the watch sees every coupling step,
  and a bond that breaks gets a flow step at once (``flow_on_crack`` of
  :meth:`~dem.fluid.coupling.PoreFluid.advance`), not up to ``flow_every`` steps later.
  The curve's later peak, when the fracture runs and the pressure falls for good, is the
  propagation pressure (:class:`PropagationWatch`), and it is converged only at S 33:
  12.98, 13.30, 14.20, 15.82 MPa at S 11, 33, 100, 300 (seed 1: 13.49, 13.75, 14.79,
  16.73), +2.5 % from S 11 to 33 but +7 % to 100 and +12 % to 300, whatever the flow
  step (``benchmarks/injection_breakdown.py``).  Its timing depends on how fast the
  discs let the cracks grow: the next bonds wait for the discs round the first cracks
  to move, a few hundred mechanical steps, over which the well pressurises S times
  further in field time.  ``propagation_time_scale`` S' slows the run only while the
  fracture grows (from breakdown until the propagation watch closes): S 100 with S'
  33 gives 13.34 and 13.99 MPa (seeds 0, 1; S 33 throughout 13.30, 13.75), S' 11
  12.97 and 13.68 (+2.9 %, +2.3 % to S' 33), at about the CPU of S 100 throughout
  (0.75-1.0x; S 33 throughout: 1.6-1.8x; ``benchmarks/injection_adaptive_scale.py``).
  It is not the default: Pb, which has converged at S 100, is S's either way (the
  switch waits for the drop), and every recorded figure of runs at S stays as it was.
* ``fluid_stiffness_scale`` beta: the pore fluid is an undrained spring on the discs of
  stiffness ``K_f |g|^2 / V`` (:meth:`~dem.fluid.coupling.PoreFluid.fluid_stiffness`),
  30x a coal contact's; coupled every few steps it must stay below ``m / (n dt)^2`` or
  the coupling goes unstable.  ``K_f / beta`` with rate ``beta q`` and viscosity
  ``mu / beta`` keeps injection and flow exactly; what it scales down is the pressure
  change from the rock's own volume change, by ``beta`` (PFC users scale ``K_f`` for the
  same reason).  By default ``beta`` is the smallest that keeps the coupling stable
  (37-42 on paper 2's coal; the breakdown pressure moves -5 % for beta x 3).

Units SI (pressures and stresses Pa, rates m^3/s per model thickness, times s); the
command line takes the paper's m^3/h.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from fracnet import WATER, Fluid

from ..fluid.coupling import PoreFluid, Well
from ..fluid.domains import PipeAperture
from ..materials import COAL, Material, preset
from ..servo import ServoWall

__all__ = ["InjectionResult", "injection_test", "BreakdownWatch", "COAL_PIPES", "coal_injection_material", "BREAKDOWN_DROP",
           "NEAR_WELL", "NEAR_OUTLINE", "DRAINED", "drained_level", "fracture_cluster_radii", "cracks_made_by",
           "CHECKPOINT_FIELDS", "PropagationWatch", "propagation_peak", "reached_outline",
           "FieldClock", "MEASURED_TENSILE_STRENGTH", "PAPER_R_MIN", "sample_size", "bond_strength_scale",
           "fracture_geometry", "fracture_cluster", "fracture_tips"]

#: A drop of the well pressure by this fraction of its peak marks breakdown.
BREAKDOWN_DROP = 0.01

#: Cracks within this many well radii of the well are "at the well".
NEAR_WELL = 3.0

#: A crack of the fracture within this many mean disc radii of the sample's outline (the
#: box walls) has reached the outline: it is a bond of the outer two layers of discs, whose
#: pores drain to the far field.
NEAR_OUTLINE = 3.0

#: The well is drained when its pressure falls back to ``P0`` plus this fraction of
#: ``Pb - P0``: the fracture has opened onto the drained outline (through parted contacts,
#: not only through cracks: on coarse discs the cluster stops short of the outline).
DRAINED = 0.1


def drained_level(breakdown_pressure: float, pore_pressure: float) -> float:
    """The well pressure (Pa) at or below which the well counts as drained:
    ``P0 + DRAINED (Pb - P0)``, from the breakdown pressure ``Pb`` and the initial pore
    pressure ``P0`` (Pa)."""
    return pore_pressure + DRAINED * (breakdown_pressure - pore_pressure)

#: Pipe apertures of coal.  Assumed (paper 2 does not give them): a0 = 20 um at zero force,
#: halved at F0 = 1e7 N (10 MPa over a 1 m contact of a 0.5 m disc and unit thickness), at
#: most 2 mm.  With these the intact network of paper 2's discs (r_min 0.42 m, 2127 on
#: 50 m) has a permeability of 3.2-4.8e-16 m^2 (0.3-0.5 mD) under paper 2's base loads
#: with s2 from 9.2 down to 5.2 MPa (measured at the start of injection by
#: ``benchmarks/injection_regime.py``).  An intact bond in tension keeps a0 until
#: it breaks (``bonded_tension="closed"``, the default; why: :class:`PipeAperture`).
COAL_PIPES = PipeAperture(a0=2e-5, half_force=1e7, a_max=2e-3, bonded_tension="closed",
                          source="assumed: a0 20 um, F0 1e7 N, a_max 2 mm (network permeability 3-5e-16 m^2, measured); "
                                 "intact bonds in tension closed (Yade DFNFlow's rule)")

#: Tensile (Brazilian) strength the COAL preset's bonds give in this code, Pa: the middle
#: of the 1.20-1.53 MPa measured over three seeds on ~1090-disc Brazilian discs with
#: 30-degree flats (``python -m dem lab brazilian --preset coal --seed S``, see
#: :func:`dem.lab.specimens.brazilian_specimen`).
MEASURED_TENSILE_STRENGTH = 1.37e6


def bond_strength_scale(tensile_strength: float) -> float:
    """Factor on both bond strengths that gives the coal the macroscopic tensile
    strength ``tensile_strength`` (Pa): the strengths of a bonded-disc rock scale with its
    bond strengths at a fixed ratio ``tau_b / sigma_b`` (paper 2's regressions, and this
    code's in tutorial 05), so the factor is the target over
    :data:`MEASURED_TENSILE_STRENGTH`."""
    if not (tensile_strength > 0 and np.isfinite(tensile_strength)):
        raise ValueError(f"tensile_strength must be positive (Pa), got {tensile_strength!r}")
    return float(tensile_strength / MEASURED_TENSILE_STRENGTH)


#: Paper 2's disc size: r_min 0.42 m (ratio 1.66) in both its models, 2346 discs on the
#: 50 m x 50 m base model and 10,588 on the 150 m x 75 m field model.
PAPER_R_MIN = 0.42


def sample_size(size) -> tuple[float, float]:
    """``(width, height)`` in m of a sample given as one side (a square) or as
    ``(width, height)`` (x along s1, y along s2); ``ValueError`` unless both are positive
    and finite."""
    sides = np.atleast_1d(np.asarray(size, dtype=float)) if not isinstance(size, str) else np.array([np.nan])
    if sides.shape == (1,):
        sides = np.repeat(sides, 2)
    if sides.shape != (2,) or not np.all((sides > 0) & np.isfinite(sides)):
        raise ValueError(f"size must be a positive side or a (width, height) pair (m), got {size!r}")
    return float(sides[0]), float(sides[1])


def coal_injection_material(size: float | tuple = 50.0, n: int | None = None, tensile_strength: float | None = None,
                            base: Material = COAL) -> Material:
    """Paper 2's injection model: a sample of ``size`` (one side of a square, or
    ``(width, height)``, m) of coal discs at the paper's radii (r_min
    :data:`PAPER_R_MIN`: ~2100 discs on 50 m x 50 m here, 2346 in the paper), or radii
    scaled to about ``n`` discs."""
    width, height = sample_size(size)
    material = replace(base, r_min=PAPER_R_MIN, uniaxial_size=(width, height), genesis_stress=1e6)
    if n is not None:
        if not n >= 50:
            raise ValueError(f"discs must be at least 50, got {n!r}")
        material = replace(material, r_min=float(material.r_min * np.sqrt(material.uniaxial_discs / n)))
    if tensile_strength is not None:
        k = bond_strength_scale(tensile_strength)
        material = replace(material, tensile_strength=material.tensile_strength * k, cohesion=material.cohesion * k)
    return material


@dataclass(eq=False)
class InjectionResult:
    """Histories (one entry per record; times are field times, s) and derived figures:
    the breakdown pressure (:class:`BreakdownWatch`) and the propagation pressure
    (:class:`PropagationWatch`), both watched after every coupling step, not read from
    the records."""

    time: np.ndarray
    well_pressure: np.ndarray     # Pa
    injected: np.ndarray          # m^3 (field volume, per model thickness)
    cracks: np.ndarray            # cumulative count
    breakdown_pressure: float     # Pa
    breakdown_time: float         # s; nan if the well never broke down
    broke_down: bool
    fracture_half_length: float   # m
    fracture_angle: float         # degrees from the s1 (x) axis, in (-90, 90]
    n_cracks: int
    n_tensile: int
    n_shear: int
    crack_xy: np.ndarray
    crack_type: np.ndarray
    crack_time: np.ndarray        # field time, s
    counts: dict                  # discs, contacts, components, domains, pipes at breakdown
    fluid_mass_error: float
    time_scale: float
    fluid_stiffness_scale: float
    seconds: dict
    fluid: PoreFluid | None = field(default=None, repr=False)
    network_at_breakdown: dict | None = field(default=None, repr=False)
    half_length: np.ndarray | None = None  # m, the fracture's half-length at every record
    propagation_pressure: float = float("nan")  # Pa, the highest well pressure after breakdown (PropagationWatch)
    propagation_time: float = float("nan")      # s, when it was seen
    outline_time: float = float("nan")          # s, when the watch closed (window_end says why); nan if never
    window_end: str | None = None               # "outline" (the fracture reached it), "drained" (the well), None: open to the end (or to the stop, with stop_after_breakdown)
    propagation_time_scale: float | None = None  # S' while the fracture grew (injection_test), None: S throughout
    well_radius: float = float("nan")             # m, the borehole drilled (0: a point well, the pore at the centre)
    stop_after_breakdown: float | None = None     # s, the stop asked for: the run ended this long after the drop if it broke down (None: no stop)
    breakdown_drop_time: float = float("nan")     # s, when the well pressure dropped after its peak (BreakdownWatch.drop_time); nan if it never broke down


class BreakdownWatch:
    """The breakdown pressure, watched as the well's pressure comes in (after every
    coupling step of :func:`injection_test`, undrained or flow, not only at its records).

    Breakdown is the peak of the well pressure before its first drop (by more than
    :data:`BREAKDOWN_DROP` of the peak) that comes once cracks have appeared at the well:
    the running maximum of the pressure, frozen at the first drop seen after the first
    crack at the well.  (The fluid that reaches the pores round the well can break bonds
    there while the pressure still rises; the peak comes when the opening cracks take in
    the fluid faster than it is injected.)  Read from records instead, the peak depends
    on where the records fall: on paper 2's base model at ~300 discs, 12.09 MPa from 5
    records over 400 s, 14.18 MPa from 200; read only after each flow step, on where the
    flow steps fall (the module docstring's "Time scaling").

    Attributes
    ----------
    peak_pressure : float
        Pa: the breakdown pressure once :attr:`broke_down`, else the highest pressure seen.
    peak_time : float
        s, when it was seen.
    peak_index : int
        Which call to :meth:`see` (from 0) brought it.
    cracked : bool
        Whether cracks have appeared at the well.
    broke_down : bool
        Whether the drop has come (the peak is then final).
    drop_time : float
        s, when the drop was seen (the first pressure below ``(1 - BREAKDOWN_DROP)``
        of the peak once cracks are at the well); nan before.
    """

    drop_time = float("nan")  # also for a watch pickled (checkpoint) before it had one

    def __init__(self):
        self.peak_pressure, self.peak_time, self.peak_index = -np.inf, float("nan"), -1
        self.cracked = self.broke_down = False
        self.seen = 0

    def see(self, time: float, pressure: float, cracks_at_well: bool) -> bool:
        """Take the well pressure ``pressure`` (Pa) at ``time`` (s), with
        ``cracks_at_well`` whether any crack is at the well by then.  Returns True when
        this pressure is a new peak (before breakdown)."""
        index, self.seen = self.seen, self.seen + 1
        if self.broke_down:
            return False
        self.cracked = self.cracked or bool(cracks_at_well)
        if pressure > self.peak_pressure:
            self.peak_pressure, self.peak_time, self.peak_index = float(pressure), float(time), index
            return True
        if self.cracked and pressure < (1 - BREAKDOWN_DROP) * self.peak_pressure:
            self.broke_down, self.drop_time = True, float(time)
        return False


class PropagationWatch:
    """The propagation pressure: the highest well pressure after breakdown while the
    fracture grows, as a PFC user reads it off the pressure curve (watched, like
    :class:`BreakdownWatch`, after every coupling step of :func:`injection_test`).

    Breakdown (the peak before the first drop, :class:`BreakdownWatch`) is when the wall's
    first bond breaks and its pore joins the well's: an *initiation* pressure.  After the
    drop the pressure usually climbs again while the cracks grow, to the curve's second
    peak, and falls for good once they take the fluid faster than it comes; that peak is
    the pressure that drives the fracture.  It is watched from the first pressure after
    the drop until the fracture (the crack cluster connected to the well,
    :func:`fracture_cluster`) first reaches the sample's outline (:data:`NEAR_OUTLINE`)
    or the well is drained (its pressure back within :data:`DRAINED` of ``P0``), or the
    run's end: once the fracture opens onto the drained outline the well's pressure
    swings between ``P0`` and what re-opens the cracks, and those peaks drive no
    fracture.  On a curve that only falls after breakdown, it is the first pressure
    after the drop (below Pb).

    Attributes
    ----------
    pressure : float
        Pa, the highest pressure seen while watching; nan before breakdown.
    time : float
        s, when it was seen.
    outline_time : float
        s, when the watch closed: the fracture reached the outline or the well
        drained (:attr:`window_end` says which); nan while open.
    window_end : str or None
        ``"outline"`` or ``"drained"``: what closed the watch; None while open.
    watching : bool
        False before :meth:`start` and after :meth:`close`.
    """

    window_end = None  # also for a watch pickled (checkpoint) before it had one

    def __init__(self):
        self.pressure, self.time, self.outline_time = float("nan"), float("nan"), float("nan")
        self.watching = self.closed = False
        self.cracks_checked = 0  # cracks looked at for the outline (injection_test's bookkeeping)

    def start(self):
        """Breakdown has come: watch from the pressure that showed the drop on (the
        first one below ``(1 - BREAKDOWN_DROP) Pb``, as :func:`propagation_peak`
        reads records), once."""
        if not self.closed:
            self.watching = True

    def see(self, time: float, pressure: float) -> bool:
        """Take the well pressure (Pa) at ``time`` (s); True when it is a new maximum."""
        if not self.watching:
            return False
        if not pressure <= self.pressure:  # also the first (nan)
            self.pressure, self.time = float(pressure), float(time)
            return True
        return False

    def close(self, time: float, why: str = "outline"):
        """The window closes at ``time`` (s), ``why`` ``"outline"`` (the fracture has
        reached the outline) or ``"drained"`` (the well): the record is final."""
        if why not in ("outline", "drained"):
            raise ValueError(f"why must be 'outline' or 'drained', got {why!r}")
        if not self.closed:
            self.watching, self.closed, self.outline_time, self.window_end = False, True, float(time), why

    def follow(self, time: float, pressure: float, breakdown_pressure: float, pore_pressure: float,
               at_outline) -> None:
        """One well pressure ``pressure`` (Pa) at ``time`` (s) once breakdown has come
        (:meth:`start`): seen, then the window closes if the fracture is at the outline
        (``at_outline()``, called only while watching) or the well is drained
        (:func:`drained_level` of ``breakdown_pressure`` and ``pore_pressure``, Pa)."""
        if not self.watching:
            return
        self.see(time, pressure)
        if at_outline():
            self.close(time, "outline")
        elif pressure <= drained_level(breakdown_pressure, pore_pressure):
            self.close(time, "drained")


def propagation_peak(time, pressure, breakdown_time: float, breakdown_pressure: float,
                     until: float = np.inf) -> tuple[float, float]:
    """The propagation pressure read off a recorded pressure curve: the highest
    ``pressure`` (Pa) at the times ``time`` (s) from the first record after
    ``breakdown_time`` that must come after the drop (where :class:`PropagationWatch`
    starts) to ``until`` (the time the watch closed, default the curve's end).  Between
    the peak and the drop the pressure stays within ``[(1 - BREAKDOWN_DROP) Pb, Pb]``
    (any higher would have been a new peak), so the window opens at the first record
    below it (the drop) or above it (a record that missed the drop, the climb after it).
    Returns ``(pressure, time)``, nan for a run that never broke down or has no record
    in the window.  From records it can only be lower than the watch's (the records
    sample the curve)."""
    time, pressure = np.asarray(time, dtype=float), np.asarray(pressure, dtype=float)
    if time.shape != pressure.shape or time.ndim != 1:
        raise ValueError(f"time and pressure must be 1-D of one length, got {time.shape} and {pressure.shape}")
    if not (np.isfinite(breakdown_time) and np.isfinite(breakdown_pressure)):
        return float("nan"), float("nan")
    until = np.inf if np.isnan(until) else until
    dropped = (time > breakdown_time) & ((pressure < (1 - BREAKDOWN_DROP) * breakdown_pressure)
                                         | (pressure > breakdown_pressure))
    if not dropped.any():
        return float("nan"), float("nan")
    window = (time >= time[np.argmax(dropped)]) & (time <= until)
    if not window.any():
        return float("nan"), float("nan")
    k = np.flatnonzero(window)[np.argmax(pressure[window])]
    return float(pressure[k]), float(time[k])


def fracture_cluster_radii(r_mean: float, well_radius: float) -> tuple[float, float]:
    """``(link, start_radius)`` (m) of :func:`fracture_cluster` as :func:`injection_test`
    uses them: cracks within 4 mean disc radii ``r_mean`` are linked (why:
    :func:`fracture_geometry`), and the cluster is the one holding the cracks within
    :data:`NEAR_WELL` well radii of the well (a well narrower than ``r_mean``, a point
    well among them, counts as ``r_mean`` wide)."""
    # A well narrower than a disc (a point well, ``well_radius`` 0: one pore) counts as
    # one mean radius wide: its pore's bonds lie about a mean radius from its centre.
    return 4.0 * r_mean, NEAR_WELL * max(well_radius, r_mean)


def cracks_made_by(crack_time, time: float) -> np.ndarray:
    """Which cracks (bool mask) were made by field time ``time`` (s), their field times
    ``crack_time`` (s): with a tolerance of a part in 10^12 (and 1 ns), since a record's
    time and a crack's come from the same simulation time through different sums."""
    return np.asarray(crack_time, dtype=float) <= time * (1 + 1e-12) + 1e-9


def reached_outline(crack_xy, cluster, wall_point, distance: float) -> bool:
    """Whether any crack of ``cluster`` (mask) lies within ``distance`` (m) of the box's
    outline (``wall_point``: points of the left, right, bottom and top walls)."""
    xy = np.asarray(crack_xy, dtype=float).reshape(-1, 2)[np.asarray(cluster, dtype=bool)]
    if len(xy) == 0:
        return False
    walls = np.asarray(wall_point, dtype=float)
    gap = np.minimum.reduce([xy[:, 0] - walls[0, 0], walls[1, 0] - xy[:, 0], xy[:, 1] - walls[2, 1],
                             walls[3, 1] - xy[:, 1]])
    return bool(np.any(gap <= distance))


def fracture_cluster(crack_xy, well_centre, link: float, start_radius: float, crack_pairs=None) -> np.ndarray:
    """Which cracks (bool mask) form the cluster connected to the well.

    Two cracks are connected when they are closer than ``link`` or, given
    ``crack_pairs`` (the two discs of each broken bond), when their bonds share a disc.
    The cluster is the one holding the cracks within ``start_radius`` of the well."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    crack_xy = np.asarray(crack_xy, dtype=float).reshape(-1, 2)
    centre = np.asarray(well_centre, dtype=float)
    k = len(crack_xy)
    if k == 0:
        return np.zeros(0, dtype=bool)
    pairs = cKDTree(crack_xy).query_pairs(link, output_type="ndarray").reshape(-1, 2)
    if crack_pairs is not None:
        discs = np.asarray(crack_pairs, dtype=np.int64).reshape(-1, 2)
        if len(discs) != k:
            raise ValueError(f"crack_pairs must give two discs for each of the {k} cracks")
        # Cracks meeting at a disc: group the (disc, crack) incidences by disc.
        disc = discs.ravel()
        crack = np.repeat(np.arange(k), 2)
        order = np.argsort(disc, kind="stable")
        disc, crack = disc[order], crack[order]
        same = disc[1:] == disc[:-1]
        pairs = np.vstack([pairs, np.column_stack([crack[:-1][same], crack[1:][same]])])
    graph = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(k, k))
    _, label = connected_components(graph, directed=False)
    seeds = np.flatnonzero(np.hypot(*(crack_xy - centre).T) <= start_radius)
    return np.isin(label, np.unique(label[seeds])) if len(seeds) else np.zeros(k, dtype=bool)


def fracture_tips(crack_xy, well_centre, cluster) -> tuple[np.ndarray, np.ndarray]:
    """The two tips of a crack cluster (mask ``cluster``): its extremes along its
    principal axis about the well.  Returns ``(tips (2, 2) m, axis (2,))``; a tip on the
    side where the cluster does not reach past the well is the well's centre."""
    centre = np.asarray(well_centre, dtype=float)
    rel = np.asarray(crack_xy, dtype=float).reshape(-1, 2)[cluster] - centre
    _, _, vt = np.linalg.svd(rel, full_matrices=False)
    axis = vt[0]
    along = rel @ axis
    tips = np.array([centre + rel[np.argmax(along)] if along.max() > 0 else centre,
                     centre + rel[np.argmin(along)] if along.min() < 0 else centre])
    return tips, axis


def fracture_geometry(crack_xy, well_centre, link: float, start_radius: float, crack_pairs=None):
    """Half-length (m) and angle (degrees from x, in (-90, 90]) of the crack cluster
    connected to the well (:func:`fracture_cluster`).

    Consecutive broken bonds along a fracture stand 1-3 mean radii apart (measured on
    paper 2's base run: the fracture crosses the pores it opens), so
    :func:`injection_test` links within 4 mean radii.  The tips are the cluster's
    extremes along its principal axis, one on each side of the well; the half-length is
    their mean distance from the well (along the axis), half the tip-to-tip length.  A
    wing that has not grown yet has its tip at the well (distance 0): a fracture of one
    wing 44 m long has a half-length of 22 m.  (Until procedure 7 the missing wing was
    left out of the mean, so that one wing counted whole: on the field model's
    procedure-6 run the half-length read 43.4 m at 39.3 s and fell to 23.1 m at 40.5 s
    when the other wing's first crack came, near the well; the fracture had not healed.)  The cluster
    only grows (cracks do not heal, and links are never lost), so each wing's extreme,
    and the half-length, only grow while the axis stays put."""
    crack_xy = np.asarray(crack_xy, dtype=float).reshape(-1, 2)
    centre = np.asarray(well_centre, dtype=float)
    if len(crack_xy) == 0:
        return 0.0, float("nan")
    cluster = fracture_cluster(crack_xy, centre, link, start_radius, crack_pairs)
    if not cluster.any():
        return 0.0, float("nan")
    if cluster.sum() < 2:
        # One crack: one wing from the well to it, the other not grown.
        return 0.5 * float(np.hypot(*(crack_xy[cluster][0] - centre))), float("nan")
    tips, axis = fracture_tips(crack_xy, centre, cluster)
    along = (tips - centre) @ axis
    half_length = 0.5 * float(np.sum(np.abs(along)))  # a missing wing's tip is the well: 0
    angle = float(np.degrees(np.arctan2(axis[1], axis[0])))
    angle = (angle + 90.0) % 180.0 - 90.0
    if angle == -90.0:
        angle = 90.0
    return half_length, angle


def _drilled_specimen(material: Material, seed, well_radius):
    """The bonded square in its box walls with a borehole at the centre: the discs whose
    centres lie within ``well_radius`` (default two mean radii) are taken out of the
    packing before bonding, as if drilled; ``well_radius`` 0 takes none out (a point
    well).  Returns (sim, centre, well_radius)."""
    from .specimens import _bond_and_release, _packing
    from ..simulation import Walls

    width, height = material.uniaxial_size
    packed = _packing(material, width, height, seed, 1.0)
    centre = (packed.width / 2, packed.height / 2)
    r_mean = float(packed.radius.mean())
    well_radius = 2.0 * r_mean if well_radius is None else float(well_radius)
    if not (well_radius >= 0 and 4 * well_radius < min(packed.width, packed.height)):
        raise ValueError(f"well_radius must be zero (a point well) or positive and under a quarter of the sample (m), "
                         f"got {well_radius!r}")
    keep = np.hypot(*(packed.position - np.asarray(centre)).T) > well_radius
    # The box walls stand for the far field's stresses s1 and s2, not for platens: they
    # are frictionless.  With the coal's friction (0.71) on them, the walls' shear held
    # the sample like a silo's: inside, the effective stresses were 0.73 and 0.72 of
    # s1 - P0 and s2 - P0 (1000 discs), though each wall read its target; frictionless,
    # 0.88 and 0.86 (the centres' arm to the walls, the fluid's push on the outer discs).
    sim, _ = _bond_and_release(packed.position[keep], packed.radius[keep], material,
                               Walls.box(packed.width, packed.height), 1.0, wall_friction=0.0)
    return sim, centre, well_radius


class FieldClock:
    """Field time (s) of the simulation's time when the time scale S changes during a run
    (``propagation_time_scale`` of :func:`injection_test`): piecewise linear, each piece
    ``field = field_0 + (t - t_0) S``.  With one piece it is ``(t - t_0) S``, to the bit."""

    def __init__(self, t0: float, time_scale: float):
        self.start, self.field, self.scale = [float(t0)], [0.0], [float(time_scale)]

    def change(self, t: float, time_scale: float):
        """From simulation time ``t`` on, S is ``time_scale``."""
        self.field.append(self(t))
        self.start.append(float(t))
        self.scale.append(float(time_scale))

    def __call__(self, t):
        """Field time of the simulation time(s) ``t``."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.start, t, side="right") - 1, 0, None)
        out = np.asarray(self.field)[k] + (t - np.asarray(self.start)[k]) * np.asarray(self.scale)[k]
        return float(out) if out.ndim == 0 else out


def stable_fluid_stiffness_scale(fluid: PoreFluid, couple_every: int, safety: float = 0.25) -> float:
    """Smallest ``beta`` with ``(K_f / beta) |g|^2 / V (n dt)^2 / m <= safety`` at every
    disc (see the module docstring); 1 when the real fluid is already stable."""
    sim = fluid.sim
    k_f = fluid.fluid_stiffness()
    ratio = k_f * (couple_every * sim.dt) ** 2 / sim.mass
    return float(max(1.0, ratio.max() / safety))


def injection_test(material: Material | str = "coal", size: float | tuple = 50.0, n: int | None = None,
                   s1: float = 9.36e6, s2: float = 7.2e6, pore_pressure: float = 4e6,
                   tensile_strength: float | None = None, rate: float = 8.676 / 3600, injection_time: float = 400.0,
                   seed: int = 0, well_radius: float | None = None, pipes: PipeAperture = COAL_PIPES,
                   fluid: Fluid = WATER, time_scale: float = 100.0, fluid_stiffness_scale: float | None = None,
                   scheme: str = "implicit", records: int = 200, couple_every: int = 5, flow_every: int = 50,
                   keep: bool = False, progress: bool = False, monitor=None, checkpoint=None,
                   checkpoint_every: int = 10, propagation_time_scale: float | None = None,
                   fluid_lag: bool = False, stop_after_breakdown: float | None = None) -> InjectionResult:
    """Hydraulic fracturing by injection at a constant rate (see the module docstring).

    Parameters
    ----------
    material : Material or preset name
        The rock (paper 2's coal by default), laid out by :func:`coal_injection_material`.
    size : float or (float, float)
        Side of a square sample, or its ``(width, height)`` (x, y), m: paper 2's base
        model is 50 (m), its field model ``(150.0, 75.0)``.
    n : int, optional
        About this many discs (radii scaled); default the paper's radii.
    s1, s2 : float
        In-situ total stresses along x and y, Pa, compression positive.
    pore_pressure : float
        Initial pore pressure P0, Pa (also held round the sample).
    tensile_strength : float, optional
        Macroscopic tensile strength, Pa (bond strengths scaled, :func:`bond_strength_scale`).
    rate : float
        Injection rate, m^3/s per model thickness (paper 2: 8.676 m^3/h = 2.41e-3 m^3/s).
    injection_time : float
        Field time of injection, s.
    well_radius : float, optional
        m; the discs whose centres lie within it are taken out before bonding (a drilled
        borehole); default two mean disc radii.  0 is a point well: no disc is taken
        out and the well is the pore (domain) that holds the centre, as PFC2D users
        inject into one domain.  Its breakdown pressure depends on that one pore's
        shape, so it scatters from seed to seed far more than a drilled hole's
        (``benchmarks/injection_breakdown.py``'s "point well" variants).
    time_scale, fluid_stiffness_scale : float
        S and beta of the module docstring; beta None picks the smallest stable one.
    couple_every, flow_every : int
        Mechanical steps per undrained coupling step and per flow step.
    progress : bool
        Print one line per record on stderr (time, well pressure, cracks, seconds).
    monitor : callable, optional
        Called as ``monitor(state)`` at the start of injection and after every record,
        with ``state`` a dict: ``time`` (field time, s), ``fluid`` (the
        :class:`~dem.fluid.coupling.PoreFluid`), ``servos``, ``centre``, ``well_radius``,
        ``cracks_before`` (cracks made while the stresses were installed),
        ``fluid_stiffness_scale`` and ``time_scale``.  For measurements beyond the
        records (``benchmarks/injection_arrest.py``); it must not change the run.
    checkpoint : path, optional
        A file (pickle) the injection's whole state is written to every
        ``checkpoint_every`` records; if it exists when the run starts and was written
        by a run of the same arguments, the run continues from it (bit-identically:
        a run cut short loses at most ``checkpoint_every`` records).  A checkpoint of
        other arguments is refused.  Only load checkpoints you wrote: unpickling runs code.
    propagation_time_scale : float, optional
        A smaller time scale S' used only while the fracture grows: from breakdown (the
        drop after the peak, so the breakdown pressure is S's) until the fracture
        reaches the outline or the well drains
        (:class:`PropagationWatch`), rate ``S' q`` and viscosity ``mu / S'`` (the fluid
        exactly as at S), ``time_scale`` before and after.  The propagation pressure
        converges only at S 33 (module docstring); this buys it for the fracture's
        growth alone.  The steps per record stay those of S, so the records in the
        window are S / S' times closer in field time and the run writes more than
        ``records`` of them.  Default None: ``time_scale`` throughout.
    fluid_lag : bool
        A broken bond's pipe opens by its opening since it broke, not by the stretch it
        broke at (:class:`~dem.fluid.coupling.PoreFluid`'s ``fluid_lag``).  Default
        False; measured in ``benchmarks/injection_lag.py``.
    stop_after_breakdown : float, optional
        Field seconds: stop the injection this long after the breakdown drop (at the
        end of the first flow step past it), not at ``injection_time``; if the well has
        not broken down by ``injection_time`` the run ends there as usual.  Every step
        before the stop is the step of the run that goes on (the loop only ends
        sooner), so the breakdown pressure and time, fixed at the drop, are that run's
        to the bit; the histories are its records up to the stop, plus a record at
        the stop.  What is read at the end (half-length, angle, cracks, the
        propagation pressure) is then the fracture's at the stop, not at
        ``injection_time``.  For ensembles of breakdown pressures (a point well's
        over seeds, ``benchmarks/injection_field_seeds.py``), whose breakdown comes in
        the first seconds of the injection.  Default None: run to ``injection_time``.
    """
    t_start = _time.perf_counter()
    for name, value in (("s1", s1), ("s2", s2), ("pore_pressure", pore_pressure)):
        if not (value >= 0 and np.isfinite(value)):
            raise ValueError(f"{name} must be a non-negative stress (Pa, compression positive), got {value!r}")
    for name, value in (("rate", rate), ("injection_time", injection_time), ("time_scale", time_scale)):
        if not (value > 0 and np.isfinite(value)):
            raise ValueError(f"{name} must be positive, got {value!r}")
    if fluid_stiffness_scale is not None and not fluid_stiffness_scale >= 1:
        raise ValueError(f"fluid_stiffness_scale must be >= 1, got {fluid_stiffness_scale!r}")
    if propagation_time_scale is not None and not (0 < propagation_time_scale <= time_scale):
        raise ValueError(f"propagation_time_scale must be in (0, time_scale], got {propagation_time_scale!r}")
    if not (couple_every >= 1 and flow_every >= couple_every and records >= 2):
        raise ValueError("need couple_every >= 1, flow_every >= couple_every and records >= 2")
    if stop_after_breakdown is not None and not (stop_after_breakdown >= 0 and np.isfinite(stop_after_breakdown)):
        raise ValueError(f"stop_after_breakdown must be a non-negative time (s) or None, got {stop_after_breakdown!r}")
    if isinstance(material, str):
        material = preset(material)
    # The procedure's version too: a checkpoint of an older procedure (e.g. 3's walls with
    # friction, pickled with the simulation) must not resume under this one.
    key = repr((PROCEDURE_VERSION, material, size, n, s1, s2, pore_pressure, tensile_strength, rate, injection_time,
                seed, well_radius, pipes, fluid, time_scale, fluid_stiffness_scale, scheme, records, couple_every,
                flow_every, propagation_time_scale) + ((True,) if fluid_lag else ())
               # A pipe law's opening_factor is out of its repr: in the key only where set.
               + ((("opening_factor", pipes.opening_factor),) if pipes.opening_factor != 1 else ())  # (older keys unchanged)
               + ((("stop_after_breakdown", float(stop_after_breakdown)),) if stop_after_breakdown is not None else ()))
    resumed = _load_checkpoint(checkpoint, key) if checkpoint is not None else None
    if resumed is None:
        material = coal_injection_material(size, n, tensile_strength, base=material)
        sim, centre, well_radius = _drilled_specimen(material, seed, well_radius)
        t_specimen = _time.perf_counter()
        width = sim.wall_point[1, 0] - sim.wall_point[0, 0]
        height = sim.wall_point[3, 1] - sim.wall_point[2, 1]
        r_mean = float(sim.radius.mean())
        # In-situ stresses: walls 0, 1 (left, right) carry s1, walls 2, 3 (bottom, top) s2,
        # as effective stresses (the fluid round the sample carries P0).
        e1, e2 = max(s1 - pore_pressure, 0.0), max(s2 - pore_pressure, 0.0)
        servos = [ServoWall(0, e1, height), ServoWall(1, e1, height), ServoWall(2, e2, width), ServoWall(3, e2, width)]
        for servo in servos:
            servo.length = height if servo.wall < 2 else width
        # The fluid: a well at the centre; first at rest at P0 while the walls load the
        # sample, then injecting.
        # The well: the face round the borehole (the merge radius, half the hole's, joins
        # only faces that reach into the hole).
        merge = 0.5 * well_radius
        at_rest = PoreFluid(sim, pipes, fluid, far_field_pressure=pore_pressure,
                            well=Well(centre, merge, rate=0.0), scheme=scheme, fluid_lag=fluid_lag)
        beta = stable_fluid_stiffness_scale(at_rest, couple_every) if fluid_stiffness_scale is None \
            else float(fluid_stiffness_scale)
        sim.external -= at_rest._force  # it only measured: its forces go again with the scaled fluid
        scaled = Fluid(viscosity=fluid.viscosity / (time_scale * beta), bulk_modulus=fluid.bulk_modulus / beta)
        pore = PoreFluid(sim, pipes, scaled, far_field_pressure=pore_pressure,
                         well=Well(centre, merge, rate=rate * time_scale * beta), scheme=scheme, fluid_lag=fluid_lag)
        # Install the in-situ stresses (with the well shut), until every wall is within 5 %.
        pore.well = Well(centre, merge, rate=0.0)
        for _ in range(40):
            pore.advance(1000, servos, couple_every, flow_every)
            if all(abs(s.stress(sim) - s.target_stress) <= 0.05 * max(s.target_stress, 1e5) for s in servos):
                break
        pore.well = Well(centre, merge, rate=rate * time_scale * beta)
        cracks_before = sim.n_cracks
        t_install = _time.perf_counter()
        # Inject.
        scaled_time = injection_time / time_scale
        total = int(np.ceil(scaled_time / sim.dt))
        per_record = max(flow_every, int(np.ceil(total / records / flow_every)) * flow_every)
        t0, injected0 = sim.time, pore.injected
        history = dict(time=[0.0], pressure=[pore.well_pressure], injected=[0.0], cracks=[0], near=[0])
        snapshot = None
        done = 0
        t_before = 0.0
        # The breakdown pressure, watched after every coupling step (the records only sample it).
        watch = BreakdownWatch()
        watch.see(0.0, pore.well_pressure, False)
        # The propagation pressure, from breakdown until the fracture reaches the outline.
        propagation = PropagationWatch()
        clock = FieldClock(t0, time_scale)
    else:
        (sim, pore, servos, centre, well_radius, r_mean, beta, cracks_before, total, per_record, t0, injected0,
         history, snapshot, done, watch, propagation, clock, t_before) = resumed
        t_specimen = t_install = t_start
        if progress:
            import sys

            print(f"resumed from {checkpoint} at t {history['time'][-1]:.1f} s", file=sys.stderr, flush=True)

    def report():
        if monitor is not None:
            monitor(dict(time=history["time"][-1], fluid=pore, servos=servos, centre=centre, well_radius=well_radius,
                         cracks_before=cracks_before, fluid_stiffness_scale=beta, time_scale=clock.scale[-1]))

    if resumed is None:
        report()
    link, at_well = fracture_cluster_radii(r_mean, well_radius)

    def cracks_at_well():
        """Whether any crack made since the stresses were installed is at the well."""
        if watch.cracked or sim.n_cracks == cracks_before:
            return watch.cracked
        xy = sim.cracks()["position"][cracks_before:]
        return bool(np.any(np.hypot(*(xy - np.asarray(centre)).T) <= at_well))

    def fracture_at_outline():
        """Whether the fracture (the cluster connected to the well) has reached the
        outline; looked at again only when new cracks have come."""
        if sim.n_cracks == propagation.cracks_checked:
            return False
        propagation.cracks_checked = sim.n_cracks
        cracks = sim.cracks()
        xy, pair = cracks["position"][cracks_before:], cracks["pair"][cracks_before:]
        if len(xy) == 0:
            return False
        cluster = fracture_cluster(xy, centre, link, at_well, pair)
        return reached_outline(xy, cluster, sim.wall_point, NEAR_OUTLINE * r_mean)

    def see():
        """Show the watches the well's pressure after every coupling step (undrained or
        flow): the first crack's drop lasts less than a flow step (module docstring)."""
        nonlocal snapshot
        now = clock(sim.time)
        if not watch.broke_down:
            # The network at breakdown: kept at every new peak until the well breaks down.
            if watch.see(now, pore.well_pressure, cracks_at_well()):
                snapshot = _network_state(pore)
            if not watch.broke_down:
                return
            propagation.start()  # the pressure that showed the drop is the first it sees
        propagation.follow(now, pore.well_pressure, watch.peak_pressure, pore_pressure, fracture_at_outline)

    def remaining() -> int:
        """Mechanical steps left: counted at the one time scale, or, with
        ``propagation_time_scale``, from the field time left at the current one."""
        if propagation_time_scale is None:
            return total - done
        left = injection_time - clock(sim.time)
        return max(0, int(np.ceil(left / (sim.dt * clock.scale[-1]) - 1e-9)))

    def pace():
        """With ``propagation_time_scale``: S' while the fracture grows (from breakdown
        until the propagation watch closes), S before and after; the rate and the
        viscosity follow, so the fluid is the field's at either.  The switch waits for
        breakdown (not the first crack at the well) so that Pb is S's."""
        if propagation_time_scale is None:
            return
        wanted = propagation_time_scale if watch.broke_down and not propagation.closed else time_scale
        if wanted != clock.scale[-1]:
            clock.change(sim.time, wanted)
            pore.fluid = Fluid(viscosity=fluid.viscosity / (wanted * beta), bulk_modulus=fluid.bulk_modulus / beta)
            pore.well = Well(centre, 0.5 * well_radius, rate=rate * wanted * beta)

    def stopped() -> bool:
        """With ``stop_after_breakdown``: whether the run is that long past the drop.
        Asked before every flow step (also the first after a resume), so a run resumed
        from a checkpoint stops where the uninterrupted one did."""
        return (stop_after_breakdown is not None and watch.broke_down
                and clock(sim.time) >= watch.drop_time + stop_after_breakdown)

    while remaining() > 0 and not stopped():
        steps = min(per_record, remaining())
        # One flow step at a time (per_record is a multiple of flow_every, so the steps,
        # and the records, are those of one advance over the record: the same bits).
        # That is also why the run does not depend on injection_time or records before
        # its last flow step: every advance is one flow step's flow_every steps.
        taken = 0
        while taken < steps and not stopped():
            chunk = min(flow_every, steps - taken, remaining())
            if chunk <= 0:
                break
            pore.advance(chunk, servos, couple_every, flow_every, on_step=see, flow_on_crack=True)
            taken += chunk
            pace()
        done += taken
        cracks = sim.cracks()
        new = slice(cracks_before, sim.n_cracks)
        near = int(np.sum(np.hypot(*(cracks["position"][new] - np.asarray(centre)).T) <= at_well)) \
            if sim.n_cracks > cracks_before else 0
        history["time"].append(clock(sim.time))
        history["pressure"].append(pore.well_pressure)
        history["injected"].append((pore.injected - injected0) / beta)  # the field's volume
        history["cracks"].append(sim.n_cracks - cracks_before)
        history["near"].append(near)
        report()
        if checkpoint is not None and (len(history["time"]) % checkpoint_every == 0 or remaining() <= 0
                                       or stopped()):
            state = (sim, pore, servos, centre, well_radius, r_mean, beta, cracks_before, total, per_record, t0,
                     injected0, history, snapshot, done, watch, propagation, clock)
            assert len(state) == len(CHECKPOINT_FIELDS)
            _save_checkpoint(checkpoint, key, state, t_before + _time.perf_counter() - t_install)
        if progress:
            import sys

            # The half-length too, so that a run cut short still shows the fracture's growth.
            half = fracture_geometry(cracks["position"][new], centre, link=link, start_radius=at_well,
                                     crack_pairs=cracks["pair"][new])[0]
            print(f"t {history['time'][-1]:7.1f} s  well {pore.well_pressure / 1e6:7.3f} MPa  cracks "
                  f"{history['cracks'][-1]:4d}  half-length {half:5.1f} m  ({_time.perf_counter() - t_install:.0f} s)",
                  file=sys.stderr, flush=True)
    pressure = np.array(history["pressure"])
    cracks = sim.cracks()
    new = slice(cracks_before, sim.n_cracks)
    xy, kind = cracks["position"][new], cracks["type"][new]
    half_length, angle = fracture_geometry(xy, centre, link=link, start_radius=at_well,
                                           crack_pairs=cracks["pair"][new])
    # The half-length at every record, from the cracks made by then.
    crack_time = np.atleast_1d(clock(cracks["time"][new]))
    half_lengths = np.array([fracture_geometry(xy[made], centre, link=link, start_radius=at_well,
                                               crack_pairs=cracks["pair"][new][made])[0]
                             for made in (cracks_made_by(crack_time, t) for t in history["time"])])
    ledger = pore.ledger()
    counts = snapshot["counts"] if snapshot is not None else _network_state(pore)["counts"]
    t_end = _time.perf_counter()
    return InjectionResult(
        time=np.array(history["time"]), well_pressure=pressure, injected=np.array(history["injected"]),
        cracks=np.array(history["cracks"]), breakdown_pressure=watch.peak_pressure,
        breakdown_time=watch.peak_time if watch.broke_down else float("nan"), broke_down=watch.broke_down,
        fracture_half_length=half_length, fracture_angle=angle, n_cracks=int(len(kind)),
        n_tensile=int(np.sum(kind == 0)), n_shear=int(np.sum(kind == 1)), crack_xy=xy, crack_type=kind,
        crack_time=crack_time, counts=counts, half_length=half_lengths,
        propagation_pressure=propagation.pressure, propagation_time=propagation.time,
        outline_time=propagation.outline_time, window_end=propagation.window_end, propagation_time_scale=propagation_time_scale,
        well_radius=float(well_radius), stop_after_breakdown=stop_after_breakdown,
        breakdown_drop_time=watch.drop_time if watch.broke_down else float("nan"),
        fluid_mass_error=float(ledger["relative_error"]), time_scale=float(time_scale),
        fluid_stiffness_scale=beta,
        seconds=dict(specimen=t_specimen - t_start, install=t_install - t_specimen, injection=t_before + t_end - t_install,
                     fluid=pore.rebuild_seconds, total=t_end - t_start),
        fluid=pore if keep else None, network_at_breakdown=snapshot)


#: The fields of a checkpoint's ``state`` tuple, in order (:func:`injection_test` writes
#: and reads it; ``benchmarks/injection_propagation.py`` reads a field run's).
CHECKPOINT_FIELDS = ("sim", "pore", "servos", "centre", "well_radius", "r_mean", "beta", "cracks_before", "total",
                     "per_record", "t0", "injected0", "history", "snapshot", "done", "watch", "propagation", "clock")


def _save_checkpoint(path, key, state, seconds) -> None:
    """Write the injection's state (see :func:`injection_test`'s ``checkpoint``)
    atomically: a run killed while writing keeps the previous checkpoint."""
    import os
    import pickle

    path = str(path)
    with open(path + ".tmp", "wb") as f:
        pickle.dump(dict(key=key, state=state, seconds=seconds), f, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(path + ".tmp", path)


def _load_checkpoint(path, key):
    """``(state..., seconds)`` from the checkpoint at ``path``, or None when there is
    none; ``ValueError`` when it was written by a run of other arguments."""
    import os
    import pickle

    if not os.path.exists(str(path)):
        return None
    with open(str(path), "rb") as f:
        saved = pickle.load(f)
    if saved.get("key") != key:
        raise ValueError(f"checkpoint {str(path)!r} was written by a run of other arguments; remove it to start afresh")
    return (*saved["state"], saved["seconds"])


def _network_state(pore: PoreFluid) -> dict:
    """The domain network as it is (for --save): nodes, edges, apertures, volumes,
    pressures, and the counts."""
    pores = pore.pores
    net = pores.network
    return dict(nodes=net.nodes.copy(), edges=net.edges.copy(), aperture=net.aperture.copy(),
                volume=pores.volume.copy(), pressure=pore.pressure.copy(), pipe_pair=pores.pipe_pair.copy(),
                counts=dict(n_discs=pores.n_discs, n_contacts=pores.n_contacts, n_components=pores.n_components,
                            n_domains=pores.n_faces, n_boundary_domains=pores.n_wall_domains,
                            n_pipes=pores.n_pipes, n_well_domains=pores.n_faces - pores.n_domains + 1))


def well_pore(pore: PoreFluid) -> dict:
    """The domain the well injects into, as it is now: ``triangles`` (of the Delaunay
    triangulation of the disc centres merged into it), ``discs`` (round it: the
    triangles' distinct corners) and ``area`` (m^2: its pore volume per unit thickness,
    the polygon less the disc sectors inside it, as the fluid sees it; where that is
    under the pore network's volume floor, :data:`dem.fluid.domains.MIN_VOLUME_FRACTION`
    (0.05) of the mean domain volume at the last full rebuild (m^3), the area is that
    floor over the thickness).
    For a point well (``well_radius`` 0) this is the one pore whose shape sets the
    breakdown pressure (``benchmarks/injection_field_seeds.py``).  Zeros when the well
    is open to the far field (no domain of its own); ``ValueError`` for a pore fluid
    with no well."""
    if pore.well is None:
        raise ValueError("well_pore needs a PoreFluid with a well")
    if pore.well_open:
        return dict(triangles=0, discs=0, area=0.0)
    pores = pore.pores
    triangles = np.flatnonzero(pores.triangle_domain == pore.well_domain)
    return dict(triangles=int(len(triangles)), discs=int(len(np.unique(pores.triangles[triangles]))),
                area=float(pores.volume[pore.well_domain] / pores.thickness))


#: ``--fast``: about this many discs, well under 30 s on one core.
FAST_DISCS = 300


def save_injection(result: InjectionResult, path) -> list:
    """Write the domain network at breakdown to ``path`` (.npz: ``nodes``, ``edges``,
    ``aperture``, ``volume``, ``pressure``) and, beside it, VTU files of the discs, the
    cracks and the pipes (for ParaView).  Needs a result run with ``keep=True``.
    Returns the paths written."""
    import meshio

    from ..export import write_cracks_vtu, write_discs_vtu

    if result.fluid is None or result.network_at_breakdown is None:
        raise ValueError("save_injection needs a result of injection_test(..., keep=True)")
    path = str(path)
    if not path.endswith(".npz"):
        raise ValueError(f"the network is saved as .npz, got {path!r}")
    import os

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    state = result.network_at_breakdown
    np.savez(path, **{k: state[k] for k in ("nodes", "edges", "aperture", "volume", "pressure")})
    stem = path[:-4]
    sim = result.fluid.sim
    written = [path, stem + "_discs.vtu", stem + "_cracks.vtu", stem + "_pipes.vtu"]
    write_discs_vtu(sim, written[1])
    write_cracks_vtu(sim, written[2])
    points = np.column_stack([state["nodes"], np.zeros(len(state["nodes"]))])
    meshio.write(written[3], meshio.Mesh(points, [("line", state["edges"].astype(np.int64))],
                                         point_data=dict(pressure=state["pressure"], volume=state["volume"]),
                                         cell_data=dict(aperture=[state["aperture"]])))
    return written


def injection_summary(result: InjectionResult) -> dict:
    """The command line's JSON (see ``python -m dem injection --help``): the issue's keys
    and ``broke_down``, ``breakdown_time`` (s), ``propagation_pressure`` (Pa),
    ``propagation_time`` (s), ``outline_time`` (s: when the fracture reached the outline
    or the well drained; NaN if never), ``window_end`` (which: ``"outline"``,
    ``"drained"``, None if neither), ``time_scale``, ``propagation_time_scale`` (S'
    while the fracture grew, None: S throughout), ``fluid_stiffness_scale``,
    ``well_radius`` (m; 0: a point well), ``stop_after_breakdown`` (s, None if the run
    was not to stop) and ``breakdown_drop_time`` (s).  Where a run stopped after its
    breakdown, the half-length, angle, cracks, propagation pressure and simulated time
    are those at the stop, not at the end of injection."""
    return dict(breakdown_pressure=result.breakdown_pressure, broke_down=result.broke_down,
                breakdown_time=result.breakdown_time, propagation_pressure=result.propagation_pressure,
                propagation_time=result.propagation_time, outline_time=result.outline_time,
                window_end=result.window_end, fracture_half_length=result.fracture_half_length,
                fracture_angle=result.fracture_angle, n_cracks=result.n_cracks, n_tensile=result.n_tensile,
                n_shear=result.n_shear, **result.counts, fluid_mass_error=result.fluid_mass_error,
                simulated_time=float(result.time[-1]), time_scale=result.time_scale,
                propagation_time_scale=result.propagation_time_scale, fluid_stiffness_scale=result.fluid_stiffness_scale,
                well_radius=result.well_radius, stop_after_breakdown=result.stop_after_breakdown,
                breakdown_drop_time=result.breakdown_drop_time, seconds=result.seconds["total"])


#: Version of the injection procedure; part of every sweep run's parameters, so that a
#: record file never hands back figures of an older procedure.
PROCEDURE_VERSION = 7  # 2: cracks within 4 mean radii, or sharing a disc, are one fracture;
#                        3: an intact bond in tension keeps a0 (PipeAperture.bonded_tension "closed");
#                        4: frictionless box walls (the in-situ stresses reach the rock);
#                        5: the breakdown pressure watched every flow step, not read from the records;
#                        6: watched every coupling step, and a flow step at once after a bond breaks;
#                        7: the propagation pressure recorded (PropagationWatch), and a wing not grown
#                           yet counts 0 in the half-length (it counted whole, fracture_geometry)


def injection_run(s1: float, s2: float, pore_pressure: float, tensile_strength: float | None = None,
                  rate_m3_per_h: float = 8.676, time: float = 400.0, n: int | None = None, size: float | list = 50.0,
                  seed: int = 0, time_scale: float = 100.0, procedure: int = PROCEDURE_VERSION,
                  propagation_time_scale: float | None = None, fluid_lag: bool = False,
                  well_radius: float | None = None, stop_after_breakdown: float | None = None) -> dict:
    """:func:`injection_test` of the coal with JSON-like inputs and result (the run
    function of :func:`injection_sweep`); rate in m^3/h as the paper.  ``well_radius``
    (m; 0 a point well) as :func:`injection_test`'s; a job that does not name it runs
    the default hole, and resumes the runs recorded before the option; likewise
    ``stop_after_breakdown`` (s, :func:`injection_test`'s)."""
    if procedure != PROCEDURE_VERSION:
        raise ValueError(f"procedure version {procedure} asked for, this code runs {PROCEDURE_VERSION}")
    result = injection_test("coal", size=size, n=n, s1=s1, s2=s2, pore_pressure=pore_pressure,
                            tensile_strength=tensile_strength, rate=rate_m3_per_h / 3600.0, injection_time=time,
                            seed=seed, time_scale=time_scale, propagation_time_scale=propagation_time_scale,
                            fluid_lag=fluid_lag, well_radius=well_radius, stop_after_breakdown=stop_after_breakdown)
    out = injection_summary(result)
    out.update(time_history=result.time.tolist(), pressure_history=result.well_pressure.tolist(),
               crack_history=result.cracks.tolist())
    return out


def injection_sweep(jobs, record=None, workers: int | None = None, scheduler: str | None = None,
                    progress: bool | None = None):
    """Many injection tests (dicts of :func:`injection_run`'s arguments) as one sweep on
    dask (:func:`fracrock.sweep.sweep`); resumes from ``record``.  Returns the
    :class:`~fracrock.sweep.SweepResult`; a failed run raises ``RuntimeError`` naming it
    after the others have finished."""
    from fracrock.sweep import sweep

    from .run import warm_kernels

    params = [dict(job, procedure=PROCEDURE_VERSION) for job in jobs]
    return sweep(injection_run, params, record=record, workers=workers, scheduler=scheduler, progress=progress,
                 warm=warm_kernels).raise_failures()
