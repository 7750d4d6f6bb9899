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
same JRC and Hurst exponent as a trace), cut into ``N`` slices along x, one at the
centre of each of ``N`` equal strips across the core's 38 mm width.

The slices (plane strain)
-------------------------
Each slice is one direct shear test as today (:func:`slice_run`): two bonded blocks
meeting on that slice's trace, sheared at the same normal stress and speed, recorded at
the same shear displacements.  **Assumption: the slices do not interact
mechanically** (plane strain in each; no force passes between neighbouring slices, so
an asperity that holds one slice up does not hold up the next): the blocks of a real
core are one body across the width, and its faces ride up together.  What the slices
share is the surface (neighbouring traces are correlated as one surface's are) and the
loading.  Each slice has its own packing (seed ``seed + j``) so that the grains of
neighbouring slices do not line up along the width.  The slices run through
:func:`fracrock.sweep.sweep` (:func:`shear_slices`): they resume from a record file and
run on workers.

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

Units SI; stresses compression positive, Pa.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np

from ..profiles import rough_surface
from .rough_shear import (PAPER3_CORE_WIDTH, PAPER3_JRC, PROCEDURE_VERSION, ZERO_STRESS_APERTURE, HISTORIES, _check_loading,
                          direct_shear_test, joint_apertures, rough_joint_specimen)

__all__ = ["SLICES_VERSION", "slice_run", "slice_jobs", "shear_slices", "SliceShear", "aperture_maps"]

#: Version of the slice procedure (with the shear procedure's, in every run's
#: parameters): a record file never hands back figures of an older one.
SLICES_VERSION = 1

#: Length (m) of the surface along x: paper 3's specimen, 70 mm.
SURFACE_LENGTH = 0.070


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
    :func:`dem.lab.rough_shear.shear_run`), the slice's position ``z`` (m) and, under
    ``apertures``, at every record: ``x`` (bin centres, m), ``aperture`` (m) and ``y``
    (the trace's height at the bins, m), lists of lists.  ``seconds``: the CPU time.
    """
    from ..materials import preset as material_preset

    if version != SLICES_VERSION:
        raise ValueError(f"slice procedure version {version} asked for, this code runs {SLICES_VERSION}")
    if procedure != PROCEDURE_VERSION:
        raise ValueError(f"shear procedure version {procedure} asked for, this code runs {PROCEDURE_VERSION}")
    _check_slice(slice_index, slices)
    start = _time.process_time()
    _check_loading(normal_stress, displacement, speed, records)  # before the specimen is built
    surface = rough_surface(SURFACE_LENGTH, width, jrc, hurst=hurst, seed=surface_seed)
    positions, traces = surface.slices(slices)
    spec = rough_joint_specimen(material_preset(preset), profile=traces[slice_index], n=n, fast=fast, seed=seed + slice_index,
                                joint=dict(friction=joint_friction, dilation_angle=dilation), faces=faces)
    kept = {"x": [], "aperture": [], "y": []}

    def keep_apertures(spec_, u):
        xc, aperture = joint_apertures(spec_, ZERO_STRESS_APERTURE)
        for key, value in zip(kept, (xc, aperture, spec_.trace_y(xc) - spec_.trace_height)):
            kept[key].append(np.asarray(value, dtype=float).tolist())

    result = direct_shear_test(spec, normal_stress, displacement, speed=speed, records=records,
                               on_record=keep_apertures)
    out = result.summary()
    out["history"] = {name: getattr(result, name).tolist() for name in HISTORIES}
    out["apertures"] = kept
    out["z"] = float(positions[slice_index])
    out["discs"] = int(len(spec.sim.x))
    out["slice_z2"] = float(spec.z2)
    out["seconds"] = _time.process_time() - start
    return out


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
    return [dict(normal_stress=float(normal_stress), displacement=float(displacement), slice_index=j, slices=int(slices),
                 **options, version=SLICES_VERSION, procedure=PROCEDURE_VERSION) for j in range(int(slices))]
