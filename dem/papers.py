"""Paper 2's Table 2 as a sweep of lab tests: the coal's parameters in this code.

Paper 2 (a PFC2D study of hydraulic fracturing in a coal seam; see README for the
citation) calibrates its bonded-disc coal on uniaxial and Brazilian tests (Table 2:
contact and bond modulus 2.4 GPa, k_n/k_s 2.5, bond strengths 7 MPa) and reports the
lab's and its model's E, nu, UCS and tensile strength.  ``paper2-table2`` runs the same
parameters through this code's specimens and tests, several seeds each, as one sweep
(:func:`dem.lab.lab_sweep`), and sets this code's figures beside the paper's model.

The same micro-parameters need not give the same macro-properties in another code
(packing, disc count, Brazilian loading differ): tutorial 05 calibrates this code's own
parameters.  The tolerances below say how close the uncalibrated parameters come.
"""

from __future__ import annotations

import numpy as np

from .lab import lab_sweep
from .materials import COAL

__all__ = ["paper2_table2", "paper2_table4", "paper2_field", "FIELD", "FIELD_SIZE", "TABLE4", "FAST_RUNS",
           "FIELD_PB", "WITHIN", "POINT_WELL", "field_point_wells", "ensemble_statistics",
           "orthogonal_design", "regression", "tables", "PAPER3_STRESSES", "shear_series", "paper3_shear"]

#: Paper 2, Table 4 (the orthogonal design): run, s1/s2, s2 (MPa), tensile strength st
#: (MPa), initial pore pressure P0 (MPa), breakdown pressure Pb (MPa) of the paper's PFC2D.
TABLE4 = (
    (1, 1.3, 7.2, 2.3, 4, 48.36), (2, 1.9, 14.2, 1.8, 4, 68.34), (3, 1.5, 11.2, 2.3, 5, 58.33),
    (4, 1.9, 7.2, 2.2, 6, 39.95), (5, 1.0, 14.2, 2.3, 8, 64.51), (6, 1.9, 9.2, 2.3, 7, 43.61),
    (7, 1.3, 6.2, 2.2, 8, 30.81), (8, 1.5, 7.2, 2.0, 8, 30.93), (9, 1.5, 6.2, 1.8, 7, 28.22),
    (10, 1.0, 6.2, 1.7, 4, 39.01), (11, 1.7, 6.2, 2.3, 6, 36.39), (12, 1.7, 7.2, 1.7, 7, 30.62),
    (13, 1.3, 14.2, 2.0, 7, 69.67), (14, 1.0, 11.2, 2.2, 7, 56.78), (15, 1.9, 6.2, 2.0, 5, 38.90),
    (16, 1.5, 9.2, 2.2, 4, 53.13), (17, 1.7, 11.2, 2.0, 4, 64.65), (18, 1.0, 9.2, 2.0, 6, 48.14),
    (19, 1.5, 14.2, 1.7, 6, 67.61), (20, 1.0, 7.2, 1.8, 5, 41.44), (21, 1.3, 11.2, 1.8, 6, 57.33),
    (22, 1.7, 9.2, 1.8, 8, 36.92), (23, 1.3, 9.2, 1.7, 5, 50.76), (24, 1.9, 11.2, 1.7, 8, 42.93),
    (25, 1.7, 14.2, 2.2, 5, 68.57),
)

#: The five runs of the fast design: the corners of (st, s2) and a middle one.
FAST_RUNS = (1, 5, 10, 18, 19)

#: Paper 2's Eq. 10 fit ``Pb = a st - s1 + c s2 - P0`` and Hubbert-Willis' (Eq. 11).
PAPER_FIT = dict(a=6.985, c=5.713)
HUBBERT_WILLIS = dict(a=1.0, c=3.0)


def paper2_table2(fast: bool = False, workers=None, scheduler=None, out=None):
    """Table 2: E, nu, UCS and tensile strength of the coal, this code against the
    paper's PFC2D model."""
    from fracrock.reproduce import Row, Table

    seeds = range(2) if fast else range(3)
    jobs = [dict(test=test, material=COAL, fast=fast, seed=s) for test in ("uniaxial", "brazilian") for s in seeds]
    run = lab_sweep(jobs, workers=workers, scheduler=scheduler)
    results = run.results
    uniaxial = [r for r in results if r["test"] == "uniaxial"]
    brazilian = [r for r in results if r["test"] == "brazilian"]

    def mean(runs, key):
        return float(np.mean([r[key] for r in runs]))

    model, lab = COAL.model, COAL.lab
    # Coarse (fast) specimens of ~600 discs are softer than the paper-size ones of ~3000:
    # E 2.47 GPa and UCS 8.80 MPa (2 seeds, fast) against 2.77 GPa and 8.95 MPa.
    tol_e, tol_ucs = (0.25, 0.25) if fast else (0.15, 0.20)
    size = f"{uniaxial[0]['particles']} and {brazilian[0]['particles']} discs"
    rows = [
        Row("E (GPa)", model["E"] / 1e9, None, mean(uniaxial, "E") / 1e9, tol_e,
            note=f"lab {lab['E'] / 1e9:.2f} GPa"),
        Row("nu", model["nu"], None, mean(uniaxial, "nu"), 0.15, note=f"lab {lab['nu']:.2f}"),
        Row("UCS (MPa)", model["ucs"] / 1e6, None, mean(uniaxial, "ucs") / 1e6, tol_ucs,
            note=f"lab {lab['ucs'] / 1e6:.2f} MPa"),
        Row("tensile strength (MPa)", model["tensile"] / 1e6, None, mean(brazilian, "tensile_strength") / 1e6,
            note="not checked: this code's Brazilian disc gives 1.2-1.5 MPa with these parameters; "
                 "tutorial 05 calibrates tau_b/sigma_b to reach the lab's 2.0 MPa"),
        Row("tensile cracks / all cracks, uniaxial", None, None,
            mean(uniaxial, "tensile_cracks") / max(mean(uniaxial, "cracks"), 1.0),
            note="the paper: mostly tensile micro-cracks"),
    ]
    return Table("paper2-table2", "Paper 2, Table 2: the calibrated coal's parameters in this code", rows,
                 engine=run.engine, workers=run.workers,
                 notes=f"Mean of {len(seeds)} seeds; specimens of {size}"
                       + (" (fast: coarser discs, platens 3x faster)." if fast else "."))


def orthogonal_design(fast: bool = False, n: int | None = None, workers=None, scheduler=None, record=None,
                      time_scale: float = 100.0, propagation_time_scale: float | None = None,
                      fluid_lag: bool = False, well_radius: float | None = None, seed: int | None = None,
                      time: float | None = None):
    """Paper 2's Table 4 run through :func:`dem.lab.injection.injection_sweep`: all 25
    runs (fast: :data:`FAST_RUNS`, on 300 discs), at ``time_scale`` S, with
    ``propagation_time_scale`` S' while the fracture grows if given, with the fluid lag
    behind fresh cracks if ``fluid_lag`` (:func:`~dem.lab.injection.injection_test`),
    from a well of ``well_radius`` (m; 0 a point well; default the drilled hole), on the
    packing of ``seed`` (default 0), for ``time`` s of injection (default the paper's
    400).  Returns (rows of TABLE4, results, sweep)."""
    from .lab.injection import FAST_DISCS, injection_sweep

    rows = [row for row in TABLE4 if not fast or row[0] in FAST_RUNS]
    # S' only in the runs' parameters when given: the records of runs at S throughout
    # keep their keys.
    extra = {} if propagation_time_scale is None else dict(propagation_time_scale=float(propagation_time_scale))
    if fluid_lag:
        extra["fluid_lag"] = True
    # Likewise: in a run's parameters only when given.
    for name, value in (("well_radius", well_radius), ("seed", seed), ("time", time)):
        if value is not None:
            extra[name] = value
    jobs = [dict(s1=ratio * s2 * 1e6, s2=s2 * 1e6, pore_pressure=p0 * 1e6, tensile_strength=st * 1e6,
                 n=FAST_DISCS if fast else n, time_scale=time_scale, **extra)
            for _, ratio, s2, st, p0, _ in rows]
    run = injection_sweep(jobs, record=record, workers=workers, scheduler=scheduler)
    return rows, run.results, run


def regression(st, s1, s2, p0, pb):
    """Least-squares ``a``, ``c`` of ``Pb = a st - s1 + c s2 - P0`` (paper 2's Eq. 10 form)
    and the correlation coefficient R of the fitted against the measured Pb."""
    st, s1, s2, p0, pb = (np.asarray(v, dtype=float) for v in (st, s1, s2, p0, pb))
    design = np.column_stack([st, s2])
    (a, c), *_ = np.linalg.lstsq(design, pb + s1 + p0, rcond=None)
    fitted = a * st - s1 + c * s2 - p0
    r = float(np.corrcoef(fitted, pb)[0, 1]) if len(pb) > 2 else float("nan")
    return float(a), float(c), r


def paper2_table4(fast: bool = False, workers=None, scheduler=None, out=None):
    """Table 4 and Eq. 10: breakdown pressures of the orthogonal design and their
    regression, this code beside the paper's PFC2D and Hubbert-Willis."""
    from fracrock.reproduce import Row, Table

    rows, results, run = orthogonal_design(fast, workers=workers, scheduler=scheduler)
    pb = [r["breakdown_pressure"] / 1e6 for r in results]
    st = [row[3] for row in rows]
    s2 = [row[2] for row in rows]
    s1 = [row[1] * row[2] for row in rows]
    p0 = [row[4] for row in rows]
    a, c, r = regression(st, s1, s2, p0, pb)
    # Eq. 10 on the propagation pressure: only the runs that broke down have one (nan
    # otherwise, which would make the whole fit nan).
    broke = [k for k, x in enumerate(results) if x["broke_down"] and np.isfinite(x["propagation_pressure"])]
    a_p, c_p, r_p = regression(*([v[k] for k in broke] for v in (st, s1, s2, p0)),
                               [results[k]["propagation_pressure"] / 1e6 for k in broke])
    hw = [HUBBERT_WILLIS["a"] * t - x + HUBBERT_WILLIS["c"] * y - p for t, x, y, p in zip(st, s1, s2, p0)]
    table_rows = [Row(f"run {row[0]}: Pb (MPa)", row[5], h, v,
                      note=f"s1 {row[1] * row[2]:.2f}, s2 {row[2]}, st {row[3]}, P0 {row[4]} MPa")
                  for row, v, h in zip(rows, pb, hw)]
    table_rows += [
        Row("Eq. 10: a (on st)", PAPER_FIT["a"], HUBBERT_WILLIS["a"], a, note="theory: Hubbert-Willis"),
        Row("Eq. 10: c (on s2)", PAPER_FIT["c"], HUBBERT_WILLIS["c"], c, note="theory: Hubbert-Willis"),
        Row("sign of a", 1.0, None, float(np.sign(a)), 0.0, note="the paper: Pb rises with st"),
        Row("sign of c", 1.0, None, float(np.sign(c)), 0.0, note="the paper: Pb rises with s2"),
        Row("R of the fit", 0.945, None, r),
        Row("Eq. 10 on the propagation pressure: a", PAPER_FIT["a"], None, a_p,
            note=f"not checked: the highest pressure after breakdown while the fracture grows "
                 f"({len(broke)} runs that broke down)"),
        Row("Eq. 10 on the propagation pressure: c", PAPER_FIT["c"], None, c_p, note="not checked"),
        Row("Eq. 10 on the propagation pressure: R", 0.945, None, r_p, note="not checked"),
        Row("runs that broke down", float(len(rows)), None, float(sum(x["broke_down"] for x in results)),
            0.0),
        Row("largest fluid ledger error", None, 0.0, max(x["fluid_mass_error"] for x in results), 0.0,
            absolute=1e-6),
    ]
    notes = (f"{len(rows)} runs on {results[0]['n_discs']} discs, time scale {results[0]['time_scale']:g}. "
             "Pb and Hubbert-Willis in MPa; Hubbert-Willis is Pb = st - s1 + 3 s2 - P0.")
    figures = [_plot_design(rows, pb, hw, a, c, out)] if out is not None else []
    return Table("paper2-table4", "Paper 2, Table 4 and Eq. 10: the orthogonal design of injections",
                 table_rows, engine=run.engine, workers=run.workers, notes=notes, figures=figures)


#: Paper 2, Table 5: the field case (total stresses, pore pressure and tensile strength
#: in Pa, rate in m^3/h, time in s) and its model's size (m, x along s1).
FIELD = dict(s1=13.88e6, s2=9.25e6, pore_pressure=6.64e6, tensile_strength=2.0e6, rate=10.48, time=4580.0)
FIELD_SIZE = (150.0, 75.0)

#: ``paper2-field --fast``: about this many discs on the field's 150 m x 75 m.  Since
#: intact bonds in tension stay shut (``PipeAperture.bonded_tension="closed"``) the
#: fracture of a coarser model turns towards the nearer walls (seed 0, angle from s1:
#: 385 discs 68.6 degrees, seed 1 -67.8; 685 discs -29.2; 980 discs -13.9; 2404 discs
#: -0.4; the paper's 9560 discs 6.1): with ~7 discs from the well to the top wall the
#: first cracks' direction is the packing's, not the stresses'.
FIELD_FAST_DISCS = 1000


#: Table 5's measured breakdown pressure, MPa, and issue 9's goal for the model's: within 20 %.
FIELD_PB = 45.10
WITHIN = 0.20

#: ``paper2-field``'s point-well ensemble: the seeds (packings) of full and fast mode,
#: the injection time (s) and the stop after the breakdown drop (s of field time,
#: :func:`~dem.lab.injection.injection_test`'s ``stop_after_breakdown``).  A point well
#: (``well_radius`` 0, the pore at the centre, as PFC2D users inject into one domain)
#: breaks down at a pressure set by that one pore (``benchmarks/injection_field_seeds.py``),
#: so the model's prediction for the rock is the distribution over packings, reported
#: as its mean and standard error, as a lab reports several specimens.  The breakdown
#: comes at 0.4-3.9 s of field time at the paper's radii (seeds 0-19): the runs stop 2 s
#: after the drop (the breakdown pressure is that of the run that goes on, to the bit),
#: with 60 s as a cap for a seed that breaks down late.  Measured
#: (``benchmarks/injection_field_seeds.py``, seeds 0-19): mean 36.42 +- 2.40 MPa (s.e.;
#: sd 10.73), -19.2 +- 5.3 % of the field's 45.10, 7 of 20 seeds within 20 %.
POINT_WELL = dict(seeds=tuple(range(20)), fast_seeds=(0, 1, 2), time=60.0, stop_after_breakdown=2.0)


def ensemble_statistics(values, reference: float | None = None, within: float = WITHIN) -> dict:
    """An ensemble's n, mean, standard deviation (n - 1 in the denominator), standard
    error of the mean (sd / sqrt n), median, min and max; with ``reference`` also the
    mean's relative error against it, that error's standard error (s.e. / reference)
    and how many values lie within ``within`` of it (relative)."""
    values = np.asarray(values, dtype=float)
    n = len(values)
    if n == 0:
        raise ValueError("an ensemble needs at least one value")
    sd = float(np.std(values, ddof=1)) if n > 1 else float("nan")
    out = dict(n=n, mean=float(values.mean()), sd=sd, se=float(sd / np.sqrt(n)), median=float(np.median(values)),
               min=float(values.min()), max=float(values.max()))
    if reference is not None:
        out.update(error=out["mean"] / reference - 1, error_se=float(out["se"] / abs(reference)),
                   within=int(np.sum(np.abs(values - reference) <= within * abs(reference))))
    return out


def field_point_wells(fast: bool = False, seeds=None, n: int | None = None, size=FIELD_SIZE,
                      time: float | None = None, workers=None, scheduler=None, record=None):
    """Table 5's loads injected into a point well on each seed's packing, as one sweep
    (:func:`dem.lab.injection.injection_sweep`: workers, and a ``record`` to resume
    from), each run stopped :data:`POINT_WELL`'s 2 s after its breakdown.  Defaults:
    :data:`POINT_WELL`'s seeds on the field model (150 m x 75 m, ``size`` m) at the
    paper's radii (``n`` discs otherwise), for at most its 60 s (``time``); ``fast``
    its fast seeds on :data:`FIELD_FAST_DISCS` discs.  Returns ``(seeds, results,
    sweep)``."""
    from .lab.injection import injection_sweep

    seeds = tuple(POINT_WELL["fast_seeds" if fast else "seeds"] if seeds is None else seeds)
    n = (FIELD_FAST_DISCS if fast else None) if n is None else n
    jobs = [dict(s1=FIELD["s1"], s2=FIELD["s2"], pore_pressure=FIELD["pore_pressure"],
                 tensile_strength=FIELD["tensile_strength"], rate_m3_per_h=FIELD["rate"],
                 time=float(POINT_WELL["time"] if time is None else time),
                 size=[float(x) for x in np.broadcast_to(size, 2)], n=n, seed=int(seed), well_radius=0.0,
                 stop_after_breakdown=POINT_WELL["stop_after_breakdown"])
            for seed in seeds]
    run = injection_sweep(jobs, record=record, workers=workers, scheduler=scheduler)
    return seeds, run.results, run


def point_well_rows(seeds, results, fast: bool) -> list:
    """``paper2-field``'s rows of the point-well ensemble: its mean breakdown pressure
    against the field's (checked within :data:`WITHIN` in full mode only; its s.e.,
    sd, n and how many seeds lie within 20 % in the note) and how many seeds broke
    down."""
    from fracrock.reproduce import Row

    pb = [r["breakdown_pressure"] / 1e6 for r in results]
    s = ensemble_statistics(pb, FIELD_PB)
    per_seed = ", ".join(f"{x:.2f}" for x in pb)
    why = ("not checked in fast mode: on ~1000 discs the pore at the centre is a coarser model's pore, not one "
           "of the paper's radii, and three seeds leave the mean to the packings drawn; "
           if fast else f"checked within {WITHIN:.0%} of the field's; ")
    return [
        Row(f"breakdown pressure, point well: mean of {s['n']} seeds (MPa)", FIELD_PB, None, s["mean"],
            None if fast else WITHIN,
            note=why + f"s.e. {s['se']:.2f}, sd {s['sd']:.2f}, median {s['median']:.2f}, "
                       f"{s['min']:.2f}-{s['max']:.2f} MPa, n {s['n']}; mean {100 * s['error']:+.1f} +- "
                       f"{100 * s['error_se']:.1f} % of the field's; {s['within']}/{s['n']} seeds within "
                       f"{WITHIN:.0%}; seeds {' '.join(str(k) for k in seeds)}: {per_seed}"),
        Row("point wells that broke down", float(len(results)), None, float(sum(r["broke_down"] for r in results)),
            0.0),
    ]


def paper2_field(fast: bool = False, workers=None, scheduler=None, out=None, record=None):
    """Table 5's field case on the paper's 150 m x 75 m model: the breakdown pressure
    of a point well over :data:`POINT_WELL`'s seeds (the ensemble's mean against the
    field's, :func:`field_point_wells`) and of the drilled hole (seed 0), the drilled
    hole's fracture half-length and angle, beside the field's and the paper's PFC2D.
    Full: the paper's radii (~9,600 discs; the drilled hole's 4580 s ~40 CPU min,
    ``benchmarks/injection_field.py`` runs the same with progress lines; the 20 point
    wells, stopped 2 s after breakdown, 87-127 CPU s each (193 for the first run on a
    fresh numba cache), 2179 CPU s for the 20, one thread); fast: ~1000 discs (the drilled hole 74 CPU s) and three point wells.
    ``record``: a JSON-lines file the runs resume from (both sweeps)."""
    from fracrock.reproduce import Row, Table
    from fem_check.kirsch import hubbert_willis

    from .lab.injection import injection_sweep

    job = dict(s1=FIELD["s1"], s2=FIELD["s2"], pore_pressure=FIELD["pore_pressure"],
               tensile_strength=FIELD["tensile_strength"], rate_m3_per_h=FIELD["rate"], time=FIELD["time"],
               size=list(FIELD_SIZE), n=FIELD_FAST_DISCS if fast else None)
    run = injection_sweep([job], record=record, workers=workers, scheduler=scheduler)
    result = run.results[0]
    seeds, points, _ = field_point_wells(fast, workers=workers, scheduler=scheduler, record=record)
    hw = hubbert_willis(FIELD["s1"], FIELD["s2"], FIELD["tensile_strength"], FIELD["pore_pressure"])
    rows = point_well_rows(seeds, points, fast) + [
        Row("breakdown pressure, drilled hole (MPa)", FIELD_PB, None, result["breakdown_pressure"] / 1e6,
            note=f"not checked: PFC2D 46.43, Eq. 10 46.3, Hubbert-Willis {hw / 1e6:.2f} MPa; the default well, a "
                 "hole two mean radii wide (seed 0), breaks down at 1.1-3.6x Hubbert-Willis over Table 4 "
                 "(benchmarks/injection_breakdown.py measures what sets it; "
                 "benchmarks/injection_field.py: 21.3 MPa at 12.5 s of its 4580 s at the paper's size)"),
        Row("propagation pressure, drilled hole (MPa)", None, None, result["propagation_pressure"] / 1e6,
            note="not checked, the paper gives none (the field's 45.10 is its breakdown pressure): the "
                 "highest pressure after breakdown while the fracture grows (dem.lab.injection.PropagationWatch)"),
        Row("fracture half-length, drilled hole (m)", 65.0, None, result["fracture_half_length"],
            note="not checked: the field's 60-70 m"),
        Row("fracture angle from s1, drilled hole (degrees)", 0.0, None, result["fracture_angle"], 0.0,
            absolute=30.0, note="the paper: the fracture runs along s1"),
        Row("the drilled well broke down", 1.0, None, float(result["broke_down"]), 0.0),
        Row("largest fluid ledger error", None, 0.0, max(r["fluid_mass_error"] for r in [result, *points]), 0.0,
            absolute=1e-6, note="the drilled hole's run and every point well's"),
    ]
    discs = [r["n_discs"] for r in points]
    notes = (f"Drilled hole: {result['n_discs']} discs on {FIELD_SIZE[0]:g} m x {FIELD_SIZE[1]:g} m, "
             f"{FIELD['rate']} m^3/h for {FIELD['time']:g} s (time scale {result['time_scale']:g}); "
             f"{result['n_cracks']} cracks ({result['n_tensile']} tensile).  Point wells: {min(discs)}-{max(discs)} "
             f"discs, no disc drilled out, the well the pore at the centre; each run stopped "
             f"{POINT_WELL['stop_after_breakdown']:g} s after its breakdown (at most {POINT_WELL['time']:g} s).")
    return Table("paper2-field", "Paper 2, Table 5: the field case at the paper's size", rows,
                 engine=run.engine, workers=run.workers, notes=notes)


def _plot_design(rows, pb, hw, a, c, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    paper = [row[5] for row in rows]
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot(paper, pb, "o", label=f"this code (a {a:.2f}, c {c:.2f})")
    ax.plot(paper, hw, "s", mfc="none", label="Hubbert-Willis")
    top = max(max(paper), max(pb)) * 1.1
    ax.plot([0, top], [0, top], "k:", lw=1)
    ax.set_xlabel("paper 2's PFC2D Pb (MPa)")
    ax.set_ylabel("Pb (MPa)")
    ax.legend()
    fig.tight_layout()
    path = Path(out) / "paper2-table4.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ------------------------------------------------------------------ paper 3
#: Paper 3's effective normal stresses, Pa (the direct shear series), and the two of
#: the fast series (the lowest, and the lowest of the "high" ones where the paper's
#: permeability only falls).
PAPER3_STRESSES = (1.9e6, 5e6, 10e6, 15e6, 20e6)
PAPER3_FAST_STRESSES = (1.9e6, 10e6)

#: Peak shear stress against Barton's criterion: how far this code may lie from it.
#: Barton's ``tau = sigma_n tan(phi_r + JRC log10(JCS / sigma_n))`` is an empirical
#: envelope fitted to lab shear tests, not a solution of this model, and the model's
#: discs (0.6-1.0 mm radii on 1000 discs, 1.0-1.7 mm on the fast 400) are coarse beside the trace's
#: 0.5 mm sampling: they ride over the short asperities that the paper's 0.11-0.18 mm
#: discs shear off, which makes the peak too high at high stress.  Measured (JRC 14.62,
#: seed 0), faces mismatched below the discs (the default since procedure 3) with the
#: servo of procedure 4 (which holds the normal stress while the block rides up: the
#: former one let it run up to 27 % high and the peaks with it): fast mode -20 / -4 /
#: +7 / +17 % at 1.9 / 5 / 10 / 20 MPa, 930 discs +11 / +13 / +14 / +17 / +15 % at
#: 1.9 / 5 / 10 / 15 / 20 MPa.  35 % holds all of them, with the least margin at
#: 1.9 MPa in fast mode, and still fails a peak that is a Coulomb slide
#: ``mu sigma_n`` (a planar joint: -65 % at 1.9 MPa, -40 % at 20 MPa) or that forgot
#: the roughness altogether.
BARTON_TOLERANCE = 0.35


def shear_series(fast: bool = False, stresses=None, jrc: float | None = None, n: int | None = None,
                 displacement: float | None = None, records: int | None = None, seed: int = 0, workers=None,
                 scheduler=None, record=None, **options):
    """Paper 3's normal-stress series: one direct shear test per normal stress on the
    same trace and packing (``seed``), as one sweep (:func:`dem.lab.rough_shear.shear_sweep`).

    Defaults: the paper's five stresses, 1000 discs, 4 mm of shear, 40 records; with
    ``fast`` 1.9 and 10 MPa on the fast specimen (400 discs), 2 mm, 21 records.
    ``options`` go to every run (:func:`~dem.lab.rough_shear.shear_run`).  Returns
    ``(stresses, results, sweep)``: the results are :func:`shear_run` dicts, in the
    order of ``stresses``.
    """
    from .lab.rough_shear import PAPER3_JRC, shear_sweep

    stresses = tuple(PAPER3_FAST_STRESSES if fast else PAPER3_STRESSES) if stresses is None else tuple(stresses)
    if not stresses:
        raise ValueError("stresses must name at least one normal stress (Pa)")
    base = dict(jrc=PAPER3_JRC if jrc is None else jrc, fast=bool(fast and n is None), n=n, seed=seed,
                displacement=(2e-3 if fast else 4e-3) if displacement is None else displacement,
                records=(21 if fast else 40) if records is None else records, **options)
    jobs = [dict(base, normal_stress=float(sigma)) for sigma in stresses]
    run = shear_sweep(jobs, record=record, workers=workers, scheduler=scheduler)
    return stresses, run.results, run


def _rising(values) -> float:
    """Fraction of the successive pairs of ``values`` that rise (1.0: strictly increasing)."""
    values = np.asarray(values, dtype=float)
    return float(np.mean(np.diff(values) > 0)) if len(values) > 1 else 1.0


def _not_falling(values) -> float:
    """Fraction of the successive pairs of ``values`` that do not fall (1.0: never falling)."""
    values = np.asarray(values, dtype=float)
    return float(np.mean(np.diff(values) >= 0)) if len(values) > 1 else 1.0


def paper3_shear(fast: bool = False, workers=None, scheduler=None, out=None):
    """Paper 3's direct shear series: peak shear stress against Barton at each normal
    stress, and the trends the paper reports across the series (peak and contact area
    rising, initial permeability falling with normal stress), every trace solve's mass
    balance."""
    from fracrock.reproduce import Row, Table

    from fracnet.solve import BALANCE_TOLERANCE

    from .lab.rough_shear import PAPER3_JOINT
    from .materials import GRANITE
    from .shear_theory import barton_peak_shear

    stresses, results, run = shear_series(fast, workers=workers, scheduler=scheduler)
    jcs, phi_r = GRANITE.lab["ucs"], float(np.degrees(np.arctan(PAPER3_JOINT["friction"])))
    barton = [barton_peak_shear(s, r["jrc"], jcs, phi_r) for s, r in zip(stresses, results)]
    peaks = [r["peak_shear_stress"] for r in results]
    rows = [Row(f"peak shear stress at {s / 1e6:g} MPa (MPa)", None, b / 1e6, p / 1e6, BARTON_TOLERANCE,
                note=f"theory: Barton, JRC {r['jrc']:.2f}, JCS {jcs / 1e6:.1f} MPa, phi_r {phi_r:.1f} deg")
            for s, r, b, p in zip(stresses, results, barton, peaks)]
    k0 = [r["permeability_initial"] for r in results]
    contact = [r["contact_area_initial"] for r in results]
    rows += [
        Row("peak rises with normal stress (rising steps / steps)", 1.0, None, _rising(peaks), 0.0),
        Row("initial permeability falls with normal stress (falling steps / steps)", 1.0, None,
            _rising([-k for k in k0]), 0.0, note="paper: 1e-12 to 1e-16 m^2, falling as normal stress rises"),
        Row("initial contact area never falls as normal stress rises (steps not falling / steps)", 1.0, None,
            _not_falling(contact), 0.0,
            note="paper: 42.9 % at 1.9 MPa, over 80 % at 20 MPa; the faces mismatched below the discs "
                 "(dem.lab.rough_shear.SubgridFaces): the joints close one after another, until all are closed "
                 "(930 discs: 81.7 % at both 15 and 20 MPa)"),
        Row("initial contact area, highest over lowest normal stress", None, None, contact[-1] / contact[0],
            note="shown: 2.3 on 930 discs (1.9 and 20 MPa), 3.5 in fast mode (1.9 and 10 MPa); mated faces 1.0"),
        Row(f"initial relative contact area at {stresses[0] / 1e6:g} MPa (%)",
            42.9 if stresses[0] == 1.9e6 else None, None, 100 * contact[0],
            note="shown, not checked: see the tutorial 08 and the module dem.lab.rough_shear"),
        Row(f"initial permeability at {stresses[0] / 1e6:g} MPa (m^2)", 1e-12 if stresses[0] == 1.9e6 else None,
            None, k0[0], note="shown: the zero-stress aperture (10 um) is assumed, set near this figure"),
        Row("largest mass balance of the trace solves", None, 0.0, max(r["mass_balance"] for r in results), 0.0,
            absolute=BALANCE_TOLERANCE, note="every record of every run: |Q_in - Q_out| / Q_in"),
    ]
    first = results[0]
    notes = (f"{len(stresses)} normal stresses on {first['discs']} discs, JRC {first['jrc']:.2f} "
             f"(Z2 {first['z2']:.3f}), {first['history']['displacement'][-1] * 1e3:.1f} mm of shear at 0.2 m/s; "
             f"peak shear stresses in MPa.")
    figures = _plot_series(stresses, results, barton, out) if out is not None else []
    title = f"Paper 3: direct shear of a rough granite fracture at {len(stresses)} normal stresses"
    return Table("paper3-shear", title,
                 rows, engine=run.engine, workers=run.workers, notes=notes, figures=figures)


def _plot_series(stresses, results, barton, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    sigma = np.array(stresses) / 1e6
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    left.plot(sigma, [r["peak_shear_stress"] / 1e6 for r in results], "o-", label="this code")
    left.plot(sigma, np.array(barton) / 1e6, "s--", mfc="none", label="Barton (JRC-JCS)")
    left.set_xlabel("normal stress (MPa)")
    left.set_ylabel("peak shear stress (MPa)")
    left.legend()
    for s, r in zip(sigma, results):
        right.semilogy(np.array(r["history"]["displacement"]) * 1e3, r["history"]["permeability"], label=f"{s:g} MPa")
    right.set_xlabel("shear displacement (mm)")
    right.set_ylabel("fracture permeability (m^2)")
    right.legend(fontsize=8)
    fig.tight_layout()
    path = Path(out) / "paper3-shear.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def tables() -> dict:
    """dem's reproducible tables (the entry point registered in setup.cfg)."""
    return {"paper2-table2": paper2_table2, "paper2-table4": paper2_table4, "paper2-field": paper2_field,
            "paper3-shear": paper3_shear}
