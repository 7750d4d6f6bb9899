"""Flow around the closed spots: a rough fracture sheared as parallel DEM slices.

Why slices
----------
:func:`dem.lab.rough_shear.direct_shear_test` shears one 2D trace, and its permeability
is that of the aperture along that trace, a chain in series: one closed bin throttles
it to about the residual aperture.  After the normal load 63-96 % of the bins are
closed, so the chain starts at the floor of a fracture closed everywhere
(``a_res^2 / 12``) and any bin that opens raises it.  In the rock the fluid goes
round the contact spots, across the fracture's width.  This module gives the width a
dimension: the fracture is a rough *surface* (:func:`dem.profiles.rough_surface`, the
same JRC and Hurst exponent as a trace), cut into ``N`` slices along x, one for each
of ``N`` equal strips across the core's 38 mm width (the surface's grid row nearest
the strip's centre, within 0.25 mm of it).

The slices (plane strain)
-------------------------
Each slice is one direct shear test as today (:func:`slice_run`): two bonded blocks
meeting on that slice's trace, sheared at the same normal stress and speed, recorded at
the same shear displacements.  **Assumption: the slices do not interact
mechanically** (plane strain in each; no force passes between neighbouring slices, so
an asperity that holds one slice up does not hold up the next): the blocks of a real
core are one body across the width, and its faces ride up together (``coupled=True``
below gives them one upper block).  What the slices
share is the surface (neighbouring traces are correlated as one surface's are) and the
loading.  Each slice has its own packing (seed ``seed + j``) so that the grains of
neighbouring slices do not line up along the width.  The slices run through
:func:`fracrock.sweep.sweep` (:func:`shear_slices`): they resume from a record file and
run on workers.

One upper block (``coupled=True``)
----------------------------------
Independent slices ride up independently: at 20 MPa by -37 to 940 um across 8 slices
after 4 mm.  A core's upper half is one body: it cannot rise more over one strip
than over another; where one strip's asperities would lift it, the others hold it
down and bear more of the load.  With ``coupled=True`` (:func:`coupled_run`) one
:class:`~dem.lab.rough_shear.UpperGrip` moves the upper grips of all the slices
together, in lockstep (the same time step, each slice's DEM stepped in turn):

* one normal displacement: one servo (:class:`~dem.lab.rough_shear._NormalServo`)
  on the slices' *total* normal force, held at ``sigma_n sum_j L_j t`` (their mean
  normal stress at ``sigma_n``); each slice's own stress is what its contacts carry;
* one shear displacement: every grip at the shear speed;
* one zero: at zero load the block rests on the first contact of the whole
  fracture, not on one per slice (:func:`~dem.lab.rough_shear.common_datum`: each
  slice's joints set back by how much lower its own first contact is).

Each slice keeps its own packing, trace, joint set and records.  The block does not
tilt (a shear box holds it) and the slices pass no force to each other except
through it.  A coupled series is one run of the sweep: it resumes once finished, not
from a record part-way (that would take the eight simulations' states).

It does not bring the fall either (``benchmarks/shear_slices.py --coupled``, 20 MPa, 8
slices of 930-967 discs, 4 mm): the block rides up 549 um (one value, every slice the
same to 2e-15 m; the mean normal stress 19.4-20.2 MPa at the records), the load moves
between the slices (18.0-23.3 MPa after the normal load, 4.0-36.2 MPa at the end; the
slice the block first rested on bears 11.5 MPa on average), the closed nodes fall from
87 to 28 %, and the map's k rises 15x by the peak and 117x by 4 mm (independent slices:
6.9x at the end).  The open nodes stay disc-sized (median open aperture 459 um before
shear, 813 um at the end, up to 3.8-4.8 mm): one block keeps the slices from riding up
apart, not the discs' faces from leaving holes between them.

The aperture map and its flow
-----------------------------
At each record, slice ``j``'s apertures in its bins along x
(:func:`dem.lab.rough_shear.joint_apertures`) are one row of a map over the fracture
plane, ``x`` along the shear, ``z`` across.  :func:`fracnet.aperture_map.map_permeability`
turns it into a lattice (node spacing the bin length along x and the slice spacing
across, the cubic law on each edge), drives it by a pressure drop along x with no flow
across the sides, and reads the permeability from the solved flux: the fracture's
``a_h^2 / 12`` and the core's ``a_h^3 / (12 D)``.  With one slice it is today's chain
(:func:`dem.lab.rough_shear.fracture_permeability`).

What it shows (``benchmarks/shear_slices.py``, JRC 14.62, 930-967 discs a slice, 4 mm)
---------------------------------------------------------------------------------------
Flow round the closed spots does not turn the rise at high stress into a fall; it makes
the rise larger.  At 20 MPa, 8 slices: 88 % of the map's nodes are closed after the
normal load, and its k starts at 1.09e-13 m^2, 1.3 times the floor ``a_res^2 / 12``
(the slices' own chains 1.0-1.4 times); shear opens the nodes (36 % closed at the end)
as the slices ride up (450 um on average, from -37 to 940 um: the slices do not hold
each other), and k rises 12 times by the peak, 8-62 times between 1.6 and 3.6 mm, 6.9
times at the end (the median over the last mm 12 times), against 4.1 times for the
chains (geometric mean of their largest over initial).  At 10 MPa: 74 % closed at
first, k0 1.7 times the floor, 22 times that by 1.2 mm, up to 97 times (2.7 mm), 52
times at the end.  At 1.9 MPa the map is open from the start (19 % closed; k 7.9e-12
m^2, 95 times the floor: the open nodes connect round the closed ones); k first drops
to a fifteenth by 0.1 mm (the closed nodes up to 46 %: the faces' first slip shuts
the open ones), then rises
without a fall, 20000 times k0 by 4 mm, as the slices ride up by 1.0-3.2 mm.  N = 4
(every other slice) gives the same picture at 20 and 10 MPa: k0 within 1 and 7 %, the
rises of the same orders but record by record apart by up to 4.7 (20 MPa) and 16
times (10 MPa); at 1.9 MPa its k0 is a third of N = 8's (whether a path of open nodes
crosses the plane turns on a few nodes; k is not converged in N).  The edge rule and
``a_res`` move the rise at 20 MPa (largest over initial 4.9 with the harmonic mean of
``a^3``, 578 with the geometric; at the end 4.2-7.1) but never to a fall.  The rise is
the slices' dilation: the faces of 1.7 mm discs leave holes of up to two discs between
them (before shear the open nodes at 20 MPa are up to 3.8 mm open), and once the closed
spots no longer cut every path the flow finds them.  (Figures since the nearest-bin
resampling of :func:`aperture_maps`; the linear interpolant before it opened closed
bins and gave 79 % closed, k0 1.7 times the floor and 4000 times k0 on the way at 20
MPa.)  A slice costs 57-98 s CPU (specimen, loading and 4 mm), 8 slices 8-10 min per
stress; the maps of a recorded series are read back in 6 s.

Units SI; stresses compression positive, Pa.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np

from ..profiles import rough_surface, slice_positions
from .rough_shear import (HISTORIES, PAPER3_CORE_WIDTH, PAPER3_JRC, PROCEDURE_VERSION, ZERO_STRESS_APERTURE,
                          _check_loading, common_datum, coupled_shear_test, direct_shear_test, joint_apertures,
                          release_specimen, rough_joint_specimen)

__all__ = ["SLICES_VERSION", "slice_run", "coupled_run", "slice_jobs", "shear_slices", "SliceShear",
           "aperture_maps", "slices_command"]

#: Version of the slice procedure (with the shear procedure's, in every run's
#: parameters): a record file never hands back figures of an older one.
SLICES_VERSION = 1

#: Length (m) of the surface along x: paper 3's specimen, 70 mm.
SURFACE_LENGTH = 0.070


def _slice_specimen(slice_index, slices, jrc, hurst, surface_seed, width, n, fast, seed, joint_friction, dilation,
                    preset, faces, release=True):
    """Slice ``slice_index`` of ``slices``' specimen (see :func:`slice_run`; not yet
    released with ``release=False``) and the grid rows the slices' traces are (m)."""
    from ..materials import preset as material_preset

    surface = rough_surface(SURFACE_LENGTH, width, jrc, hurst=hurst, seed=surface_seed)
    positions, traces = surface.slices(slices)
    spec = rough_joint_specimen(material_preset(preset), profile=traces[slice_index], n=n, fast=fast,
                                seed=seed + slice_index, joint=dict(friction=joint_friction, dilation_angle=dilation),
                                faces=faces, release=release)
    return spec, positions


class _ApertureKeeper:
    """An ``on_record`` hook: keeps a slice's apertures at every record (``x``, bin
    centres; ``aperture``; ``y``, the trace's height at the bins; m, lists of lists)."""

    def __init__(self):
        self.kept = {"x": [], "aperture": [], "y": []}

    def __call__(self, spec, u):
        xc, aperture = joint_apertures(spec, ZERO_STRESS_APERTURE)
        for key, value in zip(self.kept, (xc, aperture, spec.trace_y(xc) - spec.trace_height)):
            self.kept[key].append(np.asarray(value, dtype=float).tolist())


def _slice_result(spec, result, kept, slice_index, slices, width, positions) -> dict:
    """A slice's figures as :func:`slice_run` returns them (``seconds`` not set)."""
    out = result.summary()
    out["history"] = {name: getattr(result, name).tolist() for name in HISTORIES}
    out["apertures"] = kept
    out["z"] = float(positions[slice_index])  # the grid row the trace is (RoughSurface.slices)
    out["z_strip"] = float(slice_positions(width, slices)[slice_index])  # the centre of its strip
    out["discs"] = int(len(spec.sim.x))
    out["length"] = float(spec.length)  # m, the packing's: its nominal area L t
    out["slice_z2"] = float(spec.z2)
    return out


def _check_versions(version, procedure):
    if version != SLICES_VERSION:
        raise ValueError(f"slice procedure version {version} asked for, this code runs {SLICES_VERSION}")
    if procedure != PROCEDURE_VERSION:
        raise ValueError(f"shear procedure version {procedure} asked for, this code runs {PROCEDURE_VERSION}")


def slice_run(normal_stress: float, displacement: float, slice_index: int, slices: int, jrc: float = PAPER3_JRC,
              hurst: float = 0.8, surface_seed: int = 0, width: float = PAPER3_CORE_WIDTH, n: int | None = None,
              fast: bool = False, seed: int = 0, speed: float = 0.2, records: int = 40,
              joint_friction: float = 0.6, dilation: float = 0.0, preset: str = "granite",
              faces: str = "mismatched", version: int = SLICES_VERSION,
              procedure: int = PROCEDURE_VERSION) -> dict:
    """One slice's direct shear test from JSON-like parameters (the run function of
    :func:`shear_slices`' sweep).

    The surface (:func:`dem.profiles.rough_surface`: ``jrc``, ``hurst``, seeded by
    ``surface_seed``, 70 mm by ``width``) is cut at the centre of strip ``slice_index`` of
    ``slices``; the specimen (:func:`dem.lab.rough_shear.rough_joint_specimen`) follows
    that trace, its packing seeded by ``seed + slice_index``; the test is
    :func:`dem.lab.rough_shear.direct_shear_test`.  Returns
    :meth:`~dem.lab.rough_shear.ShearResult.summary`, the histories (``history``, as
    :func:`dem.lab.rough_shear.shear_run`), the slice's position ``z`` (m: the grid
    row its trace is, within half a row spacing, 0.25 mm, of its strip's centre
    ``z_strip``) and, under
    ``apertures``, at every record: ``x`` (bin centres, m), ``aperture`` (m) and ``y``
    (the trace's height at the bins, m), lists of lists.  ``seconds``: the CPU time.
    """
    _check_versions(version, procedure)
    _check_slice(slice_index, slices)
    start = _time.process_time()
    _check_loading(normal_stress, displacement, speed, records)  # before the specimen is built
    spec, positions = _slice_specimen(slice_index, slices, jrc, hurst, surface_seed, width, n, fast, seed,
                                      joint_friction, dilation, preset, faces)
    keeper = _ApertureKeeper()
    result = direct_shear_test(spec, normal_stress, displacement, speed=speed, records=records, on_record=keeper)
    out = _slice_result(spec, result, keeper.kept, slice_index, slices, width, positions)
    out["seconds"] = _time.process_time() - start
    return out


def coupled_run(normal_stress: float, displacement: float, slices: int, jrc: float = PAPER3_JRC,
                hurst: float = 0.8, surface_seed: int = 0, width: float = PAPER3_CORE_WIDTH, n: int | None = None,
                fast: bool = False, seed: int = 0, speed: float = 0.2, records: int = 40,
                joint_friction: float = 0.6, dilation: float = 0.0, preset: str = "granite",
                faces: str = "mismatched", datum: str = "common", version: int = SLICES_VERSION,
                procedure: int = PROCEDURE_VERSION) -> dict:
    """All ``slices`` slices sheared under one rigid upper block (the run function of
    :func:`shear_slices` with ``coupled=True``; arguments as :func:`slice_run`).

    The specimens are :func:`slice_run`'s, one per slice; one
    :class:`~dem.lab.rough_shear.UpperGrip` moves all their upper grips
    (:func:`dem.lab.rough_shear.coupled_shear_test`): one servo holds the mean normal
    stress over the slices (their total normal force over their total area) at
    ``normal_stress``, and every slice has the same shear and normal displacement.
    ``datum``: ``"common"`` (default) sets every slice's joints back from the first
    contact of the whole fracture (:func:`dem.lab.rough_shear.common_datum`: the block
    rests on one asperity at zero load, not on one per slice), ``"own"`` leaves each
    slice's own (as the uncoupled slices have it).

    Returns ``runs``, one dict per slice as :func:`slice_run`'s (each ``seconds`` the
    series' CPU time over the slices, so that their sum is the series'), ``datum`` (m,
    the common datum, or the slices' own largest) and ``datum_shifts`` (m, how much
    further open each slice's joints start), ``seconds`` (CPU, the whole series).
    Resumes as one run: a series stopped part-way starts again from its specimens.
    """
    _check_versions(version, procedure)
    _check_slice(0, slices)
    if datum not in ("common", "own"):
        raise ValueError(f"datum must be 'common' or 'own', got {datum!r}")
    start = _time.process_time()
    _check_loading(normal_stress, displacement, speed, records)  # before the specimens are built
    built = [_slice_specimen(j, slices, jrc, hurst, surface_seed, width, n, fast, seed, joint_friction, dilation,
                             preset, faces, release=False) for j in range(int(slices))]
    specs = [spec for spec, _ in built]
    positions = built[0][1]
    own = np.array([0.0 if spec.subgrid is None else spec.subgrid.datum for spec in specs])
    # The datum before the release: each slice releases on its final joints.
    common = common_datum(specs) if datum == "common" else float(own.max())
    for spec in specs:
        release_specimen(spec)
    keepers = [_ApertureKeeper() for _ in specs]
    results = coupled_shear_test(specs, normal_stress, displacement, speed=speed, records=records,
                                 on_record=lambda j, spec, u: keepers[j](spec, u))
    seconds = _time.process_time() - start
    runs = []
    for j, (spec, result, keeper) in enumerate(zip(specs, results, keepers)):
        out = _slice_result(spec, result, keeper.kept, j, slices, width, positions)
        out["seconds"] = seconds / len(specs)
        runs.append(out)
    shifts = (common - own).tolist() if datum == "common" else [0.0] * len(specs)
    return dict(runs=runs, datum=common, datum_shifts=shifts, seconds=seconds)


def _check_slice(slice_index, slices):
    if isinstance(slices, (bool, np.bool_)) or int(slices) != slices or slices < 1:
        raise ValueError(f"slices must be a whole number, at least 1, got {slices!r}")
    if isinstance(slice_index, (bool, np.bool_)) or int(slice_index) != slice_index or not (0 <= slice_index < slices):
        raise ValueError(f"slice_index must be a whole number from 0 to slices - 1 = {int(slices) - 1}, "
                         f"got {slice_index!r}")


def slice_jobs(normal_stress: float, displacement: float, slices: int = 4, **options) -> list[dict]:
    """The parameter sets (JSON-like dicts of :func:`slice_run`) of one slice series:
    ``slices`` runs, one per slice, all else equal (``options``: :func:`slice_run`'s
    other arguments)."""
    _check_slice(0, slices)
    return [dict(normal_stress=float(normal_stress), displacement=float(displacement), slice_index=j,
                 slices=int(slices), **options, version=SLICES_VERSION, procedure=PROCEDURE_VERSION)
            for j in range(int(slices))]


def _common_bins(xs) -> np.ndarray:
    """A grid along x that every slice's bins cover: from the last of the slices' first
    bin centres to the first of their last ones, as many points as the slice with the
    fewest bins (the slices' packings differ, so their bins differ by a percent or so;
    one slice's bins are its own)."""
    if len(xs) == 1:
        return np.asarray(xs[0], dtype=float)
    start = max(x[0] for x in xs)
    stop = min(x[-1] for x in xs)
    return np.linspace(start, stop, min(len(x) for x in xs))


def _nearest_bins(grid, x, values) -> np.ndarray:
    """``values`` of the bins centred at ``x`` resampled onto the bins centred at
    ``grid``: each target bin takes the value of the source bin it overlaps most (the
    one whose centre is nearest).

    Why not interpolate: a bin's aperture is a value over the bin, and a closed bin
    (aperture 0) beside an open one is a step, not a slope.  The slices' bins differ
    in spacing by a few percent, so a linear interpolant read slightly off a closed
    bin's centre opens it (at 20 MPa a third of one slice's closed bins did).  The
    nearest bin keeps every value a bin had: the map closes as many bins as the slices
    do, within the one bin a slice may gain or lose on a grid of a different count."""
    x = np.asarray(x, dtype=float)
    right = np.clip(np.searchsorted(x, grid), 1, len(x) - 1) if len(x) > 1 else np.zeros(len(grid), dtype=int)
    if len(x) > 1:
        left = right - 1
        nearest = np.where(np.abs(grid - x[left]) <= np.abs(x[right] - grid), left, right)
    else:
        nearest = right
    return np.asarray(values, dtype=float)[nearest]


def aperture_maps(runs) -> list[dict]:
    """The aperture map of every record from the results of a slice series (dicts of
    :func:`slice_run`, in the order of their slices, evenly spaced across the width):
    a list with, per record, ``x`` (nx,) m, ``z`` (nz,) m (the strips' centres),
    ``aperture`` and ``y``
    (nz, nx) m, each slice's bins resampled onto the bins every slice covers
    (:func:`_common_bins`): the apertures from the nearest bin (:func:`_nearest_bins`,
    so that no closed bin opens), the heights linearly."""
    runs = list(runs)
    if not runs:
        raise ValueError("runs must hold at least one slice's result")
    counts = {len(run["apertures"]["x"]) for run in runs}
    if len(counts) != 1:
        raise ValueError(f"the slices hold different numbers of records: {sorted(counts)}")
    # The lattice's rows are the strips' centres, evenly spaced (each slice stands for
    # its strip, W / N wide, whatever row of the surface's grid its trace is); records
    # from before z_strip was kept hold the centres under z.
    z = np.array([run.get("z_strip", run["z"]) for run in runs])
    maps = []
    for r in range(counts.pop()):
        xs = [np.asarray(run["apertures"]["x"][r]) for run in runs]
        grid = _common_bins(xs)
        aperture = np.array([_nearest_bins(grid, x, run["apertures"]["aperture"][r]) for x, run in zip(xs, runs)])
        y = np.array([np.interp(grid, x, run["apertures"]["y"][r]) for x, run in zip(xs, runs)])
        maps.append(dict(x=grid, z=z, aperture=aperture, y=y))
    return maps


@dataclass(eq=False)
class SliceShear:
    """A rough fracture sheared as parallel slices, with the flow through its aperture map.

    Arrays against the records (``displacement``, m, the shear displacement):

    * ``permeability`` (m^2), ``hydraulic_aperture`` (m), ``balance``, ``cross_flow``:
      :func:`fracnet.aperture_map.map_permeability` of the map at each record;
    * ``closed`` : share of the map's nodes at or below the residual aperture
      (:func:`fracnet.trace.closed_share`);
    * ``chain_permeability`` (slices, records) m^2: each slice's own chain (today's
      :func:`dem.lab.rough_shear.fracture_permeability`);
    * ``shear_stress``, ``normal_stress``, ``dilation`` (slices, records): each slice's
      records (Pa, m; under one upper block, ``coupled``, every slice's dilation is the
      same and their normal stresses, weighted by their lengths, average to the target).

    ``z`` (slices,) m: the slices' positions; ``width`` m: the core's width ``D``;
    ``runs``: the slices' results (dicts of :func:`slice_run`); ``maps``: the maps
    (:func:`aperture_maps`); ``seconds``: the slices' CPU time together.  ``coupled``:
    whether one upper block held them (:func:`coupled_run`), ``datum_shifts`` (slices,)
    m, then how much further open each slice's joints started.
    """

    displacement: np.ndarray
    permeability: np.ndarray
    hydraulic_aperture: np.ndarray
    balance: np.ndarray
    cross_flow: np.ndarray
    closed: np.ndarray
    chain_permeability: np.ndarray
    shear_stress: np.ndarray
    dilation: np.ndarray
    z: np.ndarray
    width: float
    runs: list
    maps: list
    seconds: float
    normal_stress: np.ndarray | None = None
    coupled: bool = False
    datum_shifts: np.ndarray | None = None

    @classmethod
    def from_runs(cls, runs, width: float = PAPER3_CORE_WIDTH, residual_aperture: float | None = None,
                  conductance: str = "linear") -> "SliceShear":
        """The result of slice runs (dicts of :func:`slice_run`, in the order of their
        slices; any evenly spaced subset of a series, e.g. every other of 8 for 4):
        the maps and their flow at every record (``residual_aperture``, m, default 1 um,
        and ``conductance``: :func:`fracnet.aperture_map.map_permeability`'s)."""
        from fracnet.aperture_map import map_permeability
        from fracnet.trace import DEFAULT_RESIDUAL_APERTURE

        runs = list(runs)
        a_res = DEFAULT_RESIDUAL_APERTURE if residual_aperture is None else float(residual_aperture)
        maps = aperture_maps(runs)
        flows = [map_permeability(m["x"], m["z"], m["aperture"], y=m["y"], residual_aperture=a_res,
                                  width=width if len(runs) == 1 else None, conductance=conductance) for m in maps]
        hist = lambda key: np.array([run["history"][key] for run in runs])  # noqa: E731
        return cls(
            displacement=hist("displacement").mean(axis=0),  # the slices' records differ by their time steps
            permeability=np.array([f.permeability for f in flows]),
            hydraulic_aperture=np.array([f.hydraulic_aperture for f in flows]),
            balance=np.array([f.balance for f in flows]),
            cross_flow=np.array([f.cross_flow for f in flows]),
            closed=np.array([f.residual_fraction for f in flows]),  # fracnet.trace.closed_share
            chain_permeability=hist("permeability"), shear_stress=hist("shear_stress"), dilation=hist("dilation"),
            normal_stress=hist("normal_stress"),
            z=np.array([run["z"] for run in runs]), width=float(width), runs=runs, maps=maps,
            seconds=float(sum(run["seconds"] for run in runs)),
        )

    def mean_normal_stress(self) -> np.ndarray:
        """The slices' mean normal stress at every record, Pa: their total normal force
        over their total area (each slice's stress weighted by its length ``L_j``), what
        one upper block's servo holds (``coupled``)."""
        # Records from before the lengths were kept: equal weights (the packings'
        # lengths differ by a percent or so); one missing length means equal weights
        # for all, not 1 m against the others' 0.07 m.
        if all("length" in run for run in self.runs):
            lengths = np.array([run["length"] for run in self.runs], dtype=float)
        else:
            lengths = np.ones(len(self.runs))
        return lengths @ self.normal_stress / lengths.sum()

    def core_permeability(self, core_width: float | None = None) -> np.ndarray:
        """A core's permeability ``a_h^3 / (12 D)`` (m^2) at every record, ``D`` the
        core's width (default :attr:`width`, 38 mm)."""
        from fracnet.trace import core_permeability

        return core_permeability(self.hydraulic_aperture, self.width if core_width is None else core_width)

    def summary(self) -> dict:
        """The figures of ``python -m dem shear --slices N --json``: ``slices``, ``z``
        (m); the map's ``permeability_initial``, ``_peak`` (at the peak of the slices'
        mean shear stress), ``_max``, ``_final`` (m^2, ``a_h^2 / 12``) and the core's
        ``core_permeability_*`` (``a_h^3 / (12 D)``, D = :attr:`width`); ``closed_initial``,
        ``closed_final`` (shares of the map's nodes); ``cross_flow_initial``;
        ``chain_permeability_initial``, ``chain_permeability_max`` (the slices' own
        chains: geometric means over the slices); ``peak_shear_stress``,
        ``peak_displacement`` (of the slices' mean record, Pa, m), ``max_dilation`` (m,
        the slices' mean); ``slice_z2`` (each slice's Z2), ``mass_balance`` (the map
        solves' largest), ``seconds`` (CPU, the slices together); ``coupled`` (one upper
        block over the slices?) and ``slice_normal_stress_min``, ``_max`` (Pa, the
        slices' normal stresses over every record: ``sigma_n`` give or take the servo's
        lag when independent, spread by the load sharing under one block)."""
        tau = self.shear_stress.mean(axis=0)
        peak = int(np.argmax(tau))
        core = self.core_permeability()
        gmean = lambda a: float(np.exp(np.mean(np.log(a))))  # noqa: E731
        return dict(
            slices=len(self.z), z=self.z.tolist(),
            permeability_initial=float(self.permeability[0]), permeability_peak=float(self.permeability[peak]),
            permeability_max=float(self.permeability.max()), permeability_final=float(self.permeability[-1]),
            core_permeability_initial=float(core[0]), core_permeability_max=float(core.max()),
            core_permeability_final=float(core[-1]),
            closed_initial=float(self.closed[0]), closed_final=float(self.closed[-1]),
            cross_flow_initial=float(self.cross_flow[0]),
            chain_permeability_initial=gmean(self.chain_permeability[:, 0]),
            chain_permeability_max=gmean(self.chain_permeability.max(axis=1)),
            peak_shear_stress=float(tau[peak]), peak_displacement=float(self.displacement[peak]),
            max_dilation=float(self.dilation.mean(axis=0).max()),
            slice_z2=[float(run["slice_z2"]) for run in self.runs],
            mass_balance=float(self.balance.max()), seconds=self.seconds, coupled=bool(self.coupled),
            slice_normal_stress_min=float(self.normal_stress.min()),
            slice_normal_stress_max=float(self.normal_stress.max()),
        )


def shear_slices(normal_stress: float, displacement: float, slices: int = 4, record=None, workers: int | None = 1,
                 scheduler: str | None = None, progress: bool | None = None, coupled: bool = False,
                 **options) -> SliceShear:
    """Shear a rough fracture as ``slices`` parallel slices and solve the flow through
    its aperture map at every record (see the module).

    Parameters
    ----------
    normal_stress : float
        ``sigma_n``, Pa (> 0): on every slice, or (``coupled``) the mean over them.
    displacement : float
        Shear displacement, m (> 0), the same records on every slice.
    slices : int
        ``N``, slices across the width (``N = 1``: today's single trace, the chain).
    record : path, optional
        JSON-lines record of the finished slices (:func:`fracrock.sweep.sweep`): a
        series run again resumes from it (a coupled series is one run: it resumes
        once it has finished, not part-way).
    workers, scheduler, progress :
        As :func:`fracrock.sweep.sweep` (``workers=1``: one after another here).
    coupled : bool
        ``False`` (default): the slices are independent tests (:func:`slice_run`), each
        with its own grip and servo.  ``True``: one rigid upper block over them all
        (:func:`coupled_run`): one servo on the mean normal stress, one normal and one
        shear displacement; ``datum`` (an option) as :func:`coupled_run`'s.
    **options :
        :func:`slice_run`'s other arguments: ``jrc`` (14.62), ``hurst``, ``surface_seed``,
        ``width`` (0.038 m), ``n``, ``fast``, ``seed``, ``speed``, ``records``,
        ``joint_friction``, ``dilation``, ``preset``, ``faces``.

    Returns
    -------
    SliceShear

    Cost: one slice is one direct shear test, ``N`` slices ``N`` times one (930-967 discs,
    4 mm, 41 records: 57-98 s CPU a slice with its specimen and loading; fast mode, about
    380 discs, 0.6 mm: 4 s); coupled, about the same (the slices step in turn).
    """
    from fracrock.sweep import sweep

    from .run import warm_kernels

    if not isinstance(coupled, (bool, np.bool_)):
        raise ValueError(f"coupled must be True or False, got {coupled!r}")
    if "datum" in options and not coupled:
        raise ValueError("datum is an option of coupled slices (coupled=True): independent slices rest on their own")
    jobs = slice_jobs(normal_stress, displacement, slices, **options)
    for job in jobs:  # fail here, before any run, on a bad argument
        _check_loading(job["normal_stress"], job["displacement"], job.get("speed", 0.2), job.get("records", 40))
    width = options.get("width", PAPER3_CORE_WIDTH)
    if not coupled:
        result = sweep(slice_run, jobs, record=record, workers=workers, scheduler=scheduler, progress=progress,
                       warm=warm_kernels).raise_failures()
        return SliceShear.from_runs(result.results, width=width)
    job = dict(normal_stress=float(normal_stress), displacement=float(displacement), slices=int(slices), **options,
               version=SLICES_VERSION, procedure=PROCEDURE_VERSION)
    (series,) = sweep(coupled_run, [job], record=record, workers=workers, scheduler=scheduler, progress=progress,
                      warm=warm_kernels).raise_failures().results
    result = SliceShear.from_runs(series["runs"], width=width)
    result.coupled, result.datum_shifts = True, np.asarray(series["datum_shifts"])
    result.seconds = float(series["seconds"])
    return result


def slices_command(slices, jrc=None, profile=None, normal_stress=None, displacement=None, discs=None,
                   joint_friction=0.6, dilation=0.0, speed=0.2, fast=False, seed=0, records=40, preset="granite",
                   faces="mismatched", coupled=False) -> dict:
    """What ``python -m dem shear --slices N [--coupled]`` runs: :func:`shear_slices` on
    a surface of ``jrc`` (default 10, as the single trace's command) seeded by ``seed``
    (the slices' packings by ``seed + j``), the slices one after another (or, with
    ``coupled``, in lockstep under one upper block); returns :meth:`SliceShear.summary`."""
    if profile is not None:
        raise ValueError("--slices cuts a synthetic surface of --jrc: a measured --profile is one trace")
    if discs is not None and fast:
        raise ValueError("--fast sets the disc count: give --fast or --discs, not both")
    options = dict(jrc=10.0 if jrc is None else float(jrc), surface_seed=int(seed), seed=int(seed), speed=speed,
                   records=records, joint_friction=joint_friction, dilation=dilation, preset=preset, faces=faces)
    options.update(fast=True) if fast else options.update(n=discs)
    return shear_slices(normal_stress, displacement, slices, workers=1, progress=False, coupled=coupled,
                        **options).summary()
