"""Paper 2's orthogonal design (Table 4) from a point well: the breakdown pressure when
the fluid is injected into one pore, as PFC2D users inject into one domain, instead of
a drilled hole.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_point_well.py [--seeds 0 3] [--time 60]
        [--workers 1] [--record benchmarks/out/point_well.jsonl]

For each seed (packing): the pore the well injects into (its triangles and discs, its
area), then the 25 runs of Table 4 at the paper's radii (~2130 discs) with
``well_radius=0`` (:func:`dem.papers.orthogonal_design`), each injected for ``--time``
s (breakdown comes within the first seconds from a point well; the paper's 400 s only
lengthen the fracture), and the fits: paper 2's Eq. 10 form ``Pb = a st - s1 + c s2 -
P0`` (paper: a 6.985, c 5.713, R 0.945) and a free fit ``Pb = a st + b s1 + c s2 + d P0
+ e`` beside the same free fit of the paper's own 25 Pb, and what each fit predicts for
the field's loads (Table 5; field 45.10 MPa).  With several seeds it then fits the
seeds' mean Pb per design row (the rock's prediction rather than one pore's; Eq. 10 is
linear in Pb, so that fit's a and c are the mean of the seeds' own) and says whether
every coefficient has the paper's sign.  Runs are recorded in ``--record`` as they end
(JSON lines), so an interrupted run resumes.

Measured (``--seeds 3 0`` and ``--seeds 4``, 60 s a run, 19-34 CPU s each on one
thread, load 3-4; every run broke down):

=========================  ===========  =====  =====  =====  ===========  ==========
seed: the well's pore      Pb MPa       a      c      R      field (Eq.10) field (free)
=========================  ===========  =====  =====  =====  ===========  ==========
3: 1 triangle, 3 discs     43.5-89.6    17.61  5.03   0.924  61.2         60.4
4: 1 triangle, 3 discs     41.1-78.8    18.18  4.14   0.945  54.1         53.5
0: 3 triangles, 5 discs    20.9-46.2    8.70   3.59   0.615  30.1         31.0
1: 3 triangles, 5 discs    16.7-30.3    8.37   2.79   0.716  22.0         23.0
2: 2 triangles, 4 discs    33.0-67.0    14.84  4.05   0.670  46.7         47.2
mean of seeds 0-4          33.7-59.9    13.54  3.92   0.886  42.8         43.0
paper's PFC2D              28.2-69.7    6.985  5.713  0.945  46.3         44.9
=========================  ===========  =====  =====  =====  ===========  ==========

Seeds 1 and 2: ``--seeds 1 2 --workers 2 --no-pores``, 50 runs in 11.5 min wall at load
2-3 (their pores from ``benchmarks/injection_field_seeds.py --case base``).  The mean
of seeds 0-4 is the fit of the seeds' mean Pb per row (s.e. over the seeds 5.0-10.2 MPa
a row); the seeds' own a 13.54 +- 2.12 s.e., c 3.92 +- 0.37, Eq. 10 at the field 42.8 +-
7.3 MPa.

Free fits: seed 3 ``19.41 st - 0.12 s1 + 3.74 s2 - 2.55 P0 + 5.6``, seed 4 ``12.16 st
- 1.39 s1 + 4.55 s2 - 2.09 P0 + 20.3``, seed 0 ``7.59 st + 0.96 s1 + 0.57 s2 - 0.46 P0 +
0.3``, seed 1 ``6.10 st + 0.15 s1 + 0.96 s2 - 0.09 P0 + 0.4``, seed 2 ``15.16 st + 1.29
s1 + 0.57 s2 - 1.02 P0 + 0.4``, the mean of seeds 0-4 ``12.09 st + 0.18 s1 + 2.08 s2 -
1.24 P0 + 5.4`` (s1's sign not the paper's, and not resolved: the seeds' own s1
coefficients +0.18 +- 0.47 s.e.), the paper's ``6.50 st - 0.53 s1 + 4.99 s2 - 3.43 P0 + 15.9``.  A three-disc pore
is as steep in s2 and P0 as the paper's PFC2D, but levers the bonds' strength 2-3x more.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from dem.lab.injection import injection_test, well_pore as pore_of_well
from dem.papers import FIELD, TABLE4, orthogonal_design, regression


class _Stop(Exception):
    pass


def well_pore(seed: int) -> dict:
    """The pore a point well injects into on ``seed``'s packing, once the in-situ stresses
    are installed (base loads): :func:`dem.lab.injection.well_pore`'s triangles, discs
    round it and area (m^2)."""
    seen = {}

    def look(state):
        seen.update(pore_of_well(state["fluid"]))
        raise _Stop

    try:
        injection_test("coal", well_radius=0.0, seed=seed, injection_time=1.0, monitor=look)
    except _Stop:
        pass
    return seen


def free_fit(st, s1, s2, p0, pb):
    design = np.column_stack([st, s1, s2, p0, np.ones_like(st)])
    return np.linalg.lstsq(design, pb, rcond=None)[0]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 3])
    parser.add_argument("--time", type=float, default=60.0, help="field injection time per run, s")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--record", default="benchmarks/out/point_well.jsonl")
    parser.add_argument("--no-pores", action="store_true",
                        help="skip the well's pore (it costs a specimen and its in-situ stresses per seed)")
    args = parser.parse_args(argv)
    os.makedirs(os.path.dirname(os.path.abspath(args.record)), exist_ok=True)
    st, s1, s2, p0 = (np.array(v, dtype=float) for v in zip(*[(r[3], r[1] * r[2], r[2], r[4]) for r in TABLE4]))
    paper = np.array([r[5] for r in TABLE4])
    field = np.array([FIELD[k] / 1e6 for k in ("tensile_strength", "s1", "s2", "pore_pressure")] + [1.0])
    paper_free = free_fit(st, s1, s2, p0, paper)
    print(f"paper's PFC2D, free fit: Pb = {paper_free[0]:.2f} st {paper_free[1]:+.2f} s1 {paper_free[2]:+.2f} s2 "
          f"{paper_free[3]:+.2f} P0 {paper_free[4]:+.1f} MPa; at the field's loads {paper_free @ field:.1f}")
    by_seed, fits, broke_by_seed = {}, {}, {}
    for seed in args.seeds:
        pore = dict(triangles="?", discs="?", area=float("nan")) if args.no_pores else well_pore(seed)
        cpu = time.process_time()
        rows, results, _ = orthogonal_design(well_radius=0.0, seed=seed, time=args.time, workers=args.workers,
                                             record=args.record)
        pb = np.array([r["breakdown_pressure"] for r in results]) / 1e6
        broke = sum(bool(r["broke_down"]) for r in results)
        print(f"seed {seed}: well pore of {pore['triangles']} triangles, {pore['discs']} discs, "
              f"{pore['area']:.3f} m^2; {broke}/25 broke down; Pb {pb.min():.2f}-{pb.max():.2f} MPa "
              f"(paper {paper.min():.2f}-{paper.max():.2f}); ratio to the paper's run by run "
              f"{np.min(pb / paper):.2f}-{np.max(pb / paper):.2f}")
        fits[seed] = print_fits(st, s1, s2, p0, pb, field)
        by_seed[seed], broke_by_seed[seed] = pb, broke
        print("  run  paper  this  " + " ".join(f"{r[0]}:{v:.1f}" for r, v in zip(rows, pb)))
        print(f"  CPU {time.process_time() - cpu:.0f} s (this process; workers' CPU not counted), "
              f"load {os.getloadavg()[0]:.1f}", flush=True)
    if len(by_seed) > 1:
        ensemble(st, s1, s2, p0, paper, field, by_seed, fits, broke_by_seed)
    return 0


def print_fits(st, s1, s2, p0, pb, field) -> dict:
    """Eq. 10's and the free fit of ``pb`` (MPa, Table 4's rows), printed with what each
    predicts at the field's loads; returns a, c, R, the free fit's coefficients and the
    two predictions."""
    a, c, R = regression(st, s1, s2, p0, pb)
    k = free_fit(st, s1, s2, p0, pb)
    eq10_field = a * field[0] - field[1] + c * field[2] - field[3]
    print(f"  Eq. 10 fit: a {a:.3f} c {c:.3f} R {R:.3f} (paper 6.985, 5.713, 0.945); at the field's loads "
          f"{eq10_field:.1f} MPa (field 45.10)")
    print(f"  free fit: Pb = {k[0]:.2f} st {k[1]:+.2f} s1 {k[2]:+.2f} s2 {k[3]:+.2f} P0 {k[4]:+.1f} MPa; "
          f"at the field's loads {k @ field:.1f}")
    return dict(a=a, c=c, R=R, free=k, eq10_field=eq10_field, free_field=float(k @ field))


def ensemble(st, s1, s2, p0, paper, field, by_seed, fits, broke_by_seed) -> None:
    """The seeds' mean Pb per design row (with its standard error over the seeds) and
    the fits of that mean; beside it the spread of the seeds' own fits.  A run that did
    not break down holds its peak pressure, a lower bound, averaged in with the rest:
    how many runs broke down is printed first."""
    seeds = sorted(by_seed)
    pb = np.array([by_seed[s] for s in seeds])  # (seeds, 25)
    broke = sum(broke_by_seed[s] for s in seeds)
    print(f"\nseeds {' '.join(map(str, seeds))}: {broke}/{pb.size} runs broke down"
          + ("" if broke == pb.size else f"; the other {pb.size - broke} hold their peak pressure (a lower bound), "
                                         "averaged in below"))
    mean = pb.mean(axis=0)
    se = pb.std(axis=0, ddof=1) / np.sqrt(len(seeds))
    print(f"seeds {' '.join(map(str, seeds))}: the mean Pb per run, {mean.min():.2f}-{mean.max():.2f} MPa "
          f"(paper {paper.min():.2f}-{paper.max():.2f}), s.e. over the seeds {se.min():.2f}-{se.max():.2f} MPa "
          f"(median {np.median(se):.2f}); mean / paper run by run {np.min(mean / paper):.2f}-"
          f"{np.max(mean / paper):.2f}")
    mean_fit = print_fits(st, s1, s2, p0, mean, field)
    signs = dict(a=mean_fit["a"] > 0, c=mean_fit["c"] > 0, st=mean_fit["free"][0] > 0, s1=mean_fit["free"][1] < 0,
                 s2=mean_fit["free"][2] > 0, P0=mean_fit["free"][3] < 0)
    print("  signs as the paper's (a, c, st, s2 > 0; s1, P0 < 0): "
          + ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in signs.items()))
    for name, values in (("a", [fits[s]["a"] for s in seeds]), ("c", [fits[s]["c"] for s in seeds]),
                         ("R", [fits[s]["R"] for s in seeds]),
                         ("Eq. 10 at the field", [fits[s]["eq10_field"] for s in seeds]),
                         ("free fit at the field", [fits[s]["free_field"] for s in seeds])):
        values = np.array(values)
        print(f"  the seeds' own {name}: mean {values.mean():.2f} +- {values.std(ddof=1) / np.sqrt(len(values)):.2f} "
              f"s.e. ({values.min():.2f}-{values.max():.2f})")
    print("  run: mean +- s.e. MPa  " + " ".join(f"{k + 1}:{m:.1f}+-{e:.1f}" for k, (m, e) in
                                                  enumerate(zip(mean, se))))


if __name__ == "__main__":
    raise SystemExit(main())
