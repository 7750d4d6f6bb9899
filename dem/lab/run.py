"""One call per virtual lab test of a preset material: specimen, test, derived figures.

Used by ``python -m dem lab uniaxial|brazilian|biaxial --preset coal ...`` and the
calibration tutorial.  Every figure is in SI units in the returned dict.

Presets (:data:`dem.materials.PRESETS`): ``coal`` (paper 2, Table 2), ``granite`` and
``limestone`` (calibrated by :func:`dem.lab.calibration.calibrate` to papers 3 and 4),
``granite-paper`` and ``limestone-paper`` (the papers' own parameters).
"""

from __future__ import annotations

import time

import numpy as np

from ..materials import Material, preset
from .procedures import biaxial_compression, brazilian_test, uniaxial_compression
from .specimens import brazilian_specimen, rectangular_specimen

__all__ = ["run_lab_test", "lab_sweep", "FAST_DISCS", "FAST_RATE", "TESTS"]

TESTS = ("uniaxial", "brazilian", "biaxial")

#: ``fast``: specimens of about this many discs, platens this many times faster
#: (see :mod:`dem.materials` for why 3x and no more).
FAST_DISCS = 600
FAST_RATE = 3.0

#: Bumped whenever specimens or tests change what they measure, so that a record file
#: of :func:`lab_sweep` never hands back figures of an older procedure.  5: platen
#: specimens are released until at rest (``dem.lab.specimens._settle_on_platens``).
PROCEDURE_VERSION = 5


def _for_test(material: Material, test: str, n: int | None, fast: bool) -> Material:
    """The material scaled so that the test's specimen holds about ``n`` discs."""
    rate = FAST_RATE if fast else 1.0
    if n is None and fast:
        n = FAST_DISCS
    if n is not None and test == "brazilian":
        # scaled() counts discs in the uniaxial sample: convert.
        w, h = material.uniaxial_size
        n = int(round(n * w * h / (np.pi * material.brazilian_diameter**2 / 4)))
    return material.scaled(n=n, rate=rate)


def _check_options(test, n, confining_stress, thickness) -> None:
    """Reject bad options before the specimen is made (that takes seconds to minutes)."""
    if test not in TESTS:
        raise ValueError(f"unknown lab test {test!r}; available: {list(TESTS)}")
    if n is not None and not (int(n) == n and n >= 10):
        raise ValueError(f"n must be a whole number of at least 10 discs, got {n}")
    if confining_stress is not None:
        if test != "biaxial":
            raise ValueError(f"confining_stress applies to the biaxial test only (the {test} test has free "
                             f"sides), got {float(confining_stress)!r} Pa")
        if not (confining_stress > 0 and np.isfinite(confining_stress)):
            raise ValueError(f"confining_stress must be positive (Pa, compression positive), "
                             f"got {float(confining_stress)!r}")
    if not (thickness > 0 and np.isfinite(thickness)):
        raise ValueError(f"thickness must be positive, got {float(thickness)!r} m")


def _check_memory(material: Material, test: str) -> None:
    """Refuse a specimen that cannot fit in memory, before making it."""
    from ..bench import BONDED_BYTES_PER_DISC, _require_memory

    w, h = material.uniaxial_size
    area = np.pi * material.brazilian_diameter**2 / 4 if test == "brazilian" else w * h
    _require_memory(material.discs_in(area), BONDED_BYTES_PER_DISC, f"a {test} specimen", "use a smaller n")


def _crack_counts(sim) -> dict:
    kinds = sim.cracks()["type"]
    return dict(cracks=int(len(kinds)), tensile_cracks=int(np.sum(kinds == 0)), shear_cracks=int(np.sum(kinds == 1)))


def run_lab_test(test: str, material: str | Material = "coal", n: int | None = None, fast: bool = False,
                 seed: int = 0, confining_stress: float | None = None, thickness: float = 1.0,
                 keep: bool = False, curves: bool = False) -> dict:
    """Make a bonded specimen of ``material`` and run ``test`` on it.

    Parameters
    ----------
    test : {"uniaxial", "brazilian", "biaxial"}
    material : a preset name or a :class:`~dem.materials.Material`
    n : int, optional
        About this many discs in the specimen (default: the paper's sample).
    fast : bool
        ``FAST_DISCS`` discs (unless ``n`` is given) and platens ``FAST_RATE`` x faster.
    confining_stress : float, optional
        Biaxial confinement, Pa (default 10 x the material's genesis stress).
    keep : bool
        Also return the ``result`` object and the ``specimen`` (for plots).
    curves : bool
        Also return, as plain lists (a sweep can record them), ``curves``: the test's
        records (uniaxial and biaxial: ``axial_strain``, ``lateral_strain``,
        ``axial_stress`` in Pa and the cumulative ``cracks``; Brazilian:
        ``displacement`` in m, ``force`` in N, ``cracks``), and ``discs``: the specimen
        at the end with its cracks (:func:`dem.export.disc_snapshot`, for
        :func:`dem.export.draw_discs`).

    Returns
    -------
    dict with ``test``, ``material``, ``particles``, ``bonds``, ``porosity``,
    ``floating``, crack counts, ``seconds`` and, by test, ``E`` (Pa), ``nu``, ``ucs``
    (Pa; the peak deviator in a biaxial test), or ``peak_force`` (N) and
    ``tensile_strength`` (Pa); ``lab`` and ``paper_model`` hold the paper's figures.
    """
    _check_options(test, n, confining_stress, thickness)
    base = preset(material) if isinstance(material, str) else material
    m = _for_test(base, test, n, fast)
    _check_memory(m, test)
    t0 = time.perf_counter()
    if test == "brazilian":
        specimen = brazilian_specimen(m, seed=seed, thickness=thickness)
    else:
        specimen = rectangular_specimen(m, seed=seed, thickness=thickness, confined=(test == "biaxial"))
    t1 = time.perf_counter()
    sim = specimen.sim
    out = dict(test=test, material=base.name, particles=int(len(sim.radius)), bonds=specimen.bonds,
               broken_at_release=specimen.broken_at_release, porosity=specimen.porosity,
               floating=specimen.floating, r_min=m.r_min, platen_speed=m.platen_speed)
    if test == "brazilian":
        result = brazilian_test(sim, specimen.width, m.brazilian_speed, loading_angle=specimen.loading_angle)
        out.update(peak_force=result.peak_force, tensile_strength=result.tensile_strength,
                   cracks_near_loaded_diameter=result.central_fraction, crack_spread_ratio=result.spread_ratio)
    else:
        if test == "uniaxial":
            result = uniaxial_compression(sim, m.platen_speed, max_strain=0.03)
        else:
            sigma3 = 10 * m.genesis_stress if confining_stress is None else float(confining_stress)
            result = biaxial_compression(sim, sigma3, m.platen_speed, max_strain=0.05)
            out.update(confining_stress=sigma3)
        out.update(E=result.youngs_modulus, nu=result.poisson_ratio, ucs=result.ucs, peak_strain=result.peak_strain)
    out.update(_crack_counts(sim), steps=int(sim.steps), dt=sim.dt,
               seconds=dict(specimen=t1 - t0, test=time.perf_counter() - t1, total=time.perf_counter() - t0),
               lab=dict(base.lab), paper_model=dict(base.model))
    if curves:
        from ..export import disc_snapshot

        names = ("displacement", "force", "cracks") if test == "brazilian" else (
            "axial_strain", "lateral_strain", "axial_stress", "cracks")
        out.update(curves={k: np.asarray(getattr(result, k)).tolist() for k in names}, discs=disc_snapshot(sim))
    if keep:
        out.update(result=result, specimen=specimen)
    return out


# ------------------------------------------------------------------ sweeps of lab tests
def material_fields(material: Material) -> dict:
    """A material as a JSON-like dict of its fields (a sweep's parameters)."""
    from dataclasses import asdict

    fields = asdict(material)
    fields["uniaxial_size"] = list(fields["uniaxial_size"])
    return fields


def material_from_fields(fields: dict) -> Material:
    """The inverse of :func:`material_fields`."""
    fields = dict(fields)
    fields["uniaxial_size"] = tuple(fields["uniaxial_size"])
    return Material(**fields)


def lab_run(test: str, material: dict, n: int | None = None, fast: bool = False, seed: int = 0,
            confining_stress: float | None = None, curves: bool = False,
            procedure: int = PROCEDURE_VERSION) -> dict:
    """:func:`run_lab_test` with the material as a dict of its fields and a JSON-like
    result: the run function of :func:`lab_sweep`.  ``procedure`` is part of a run's
    parameters so that a record file never hands back figures of an older procedure."""
    if procedure != PROCEDURE_VERSION:
        raise ValueError(f"procedure version {procedure} asked for, this code runs {PROCEDURE_VERSION}")
    return run_lab_test(test, material_from_fields(material), n=n, fast=fast, seed=seed,
                        confining_stress=confining_stress, curves=curves)


def lab_cost(params: dict) -> float:
    """A lab test's expected cost (arbitrary units), for a sweep to start the longest
    tests first: discs times steps, the steps being the platens' travel (the specimen's
    size) over their speed times the time step, which scales with the smallest radius."""
    test, fast = params["test"], params.get("fast", False)
    m = _for_test(material_from_fields(params["material"]), test, params.get("n"), fast)
    if test == "brazilian":
        size, speed = m.brazilian_diameter, m.brazilian_speed
        area = np.pi * size**2 / 4
    else:
        (width, size), speed = m.uniaxial_size, m.platen_speed
        area = width * size
    return float(m.discs_in(area) * size / (speed * m.r_min))


def warm_kernels() -> None:
    """Load the numba kernels of a bonded simulation from their cache (or compile them)
    with a tiny run: called once per worker process before a sweep."""
    from ..bonds import ParallelBond
    from ..contact import LinearContact
    from ..gallery import square_packing
    from ..simulation import Simulation, Walls

    x, r, _ = square_packing(3, 3)
    # A wall well clear of the discs: its kernel is loaded too.
    sim = Simulation(x, r, LinearContact(1e6, 1e6), walls=Walls(np.array([[-1.0, 0.0]]), np.array([[1.0, 0.0]])),
                     bond=ParallelBond(1e6, 1.0, 1e6, 1e6))
    sim.bond_contacts(gap=1e-9)
    sim.run(2)


def lab_sweep(jobs, record=None, workers: int | None = None, scheduler: str | None = None,
              progress: bool | None = None):
    """Run many lab tests, on a dask cluster when ``workers`` > 1 or ``scheduler`` is
    given (see :func:`fracrock.sweep.sweep`).

    ``jobs`` is a list of dicts with ``test``, ``material`` (a :class:`Material` or
    a preset name) and optionally ``n``, ``fast``, ``seed``, ``confining_stress``,
    ``curves`` (see :func:`run_lab_test`).  On a cluster the costliest tests start
    first (:func:`lab_cost`).
    Returns the :class:`fracrock.sweep.SweepResult` (``.results``: the result dicts in
    the order of ``jobs``); a test that fails raises ``RuntimeError`` naming it, after
    the others have finished (and are recorded).
    """
    from fracrock.sweep import sweep

    params = []
    for job in jobs:
        job = dict(job)
        material = job.pop("material", "coal")
        material = preset(material) if isinstance(material, str) else material
        params.append(dict(job, material=material_fields(material)))
    result = sweep(lab_run, params, record=record, workers=workers, scheduler=scheduler, progress=progress,
                   warm=warm_kernels, cost=lab_cost)
    return result.raise_failures()
