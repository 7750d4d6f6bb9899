"""Paper 3's permeability at high and low normal stress with discs as fine as the paper's
along the fracture: one slice, a band of fine discs about the trace, coarse discs
elsewhere, beside the coarse specimen's same-seed run.

    python benchmarks/shear_band.py [--stresses 20e6 1.9e6] [--discs 1000 | --fast] [--band 2e-3]
                                    [--band-r-min 0.12e-3] [--displacement 4e-3] [--records 41]
                                    [--speeds 0.2] [--seed 0] [--no-coarse | --no-band]
                                    [--faces mismatched | mated] [--profile-dx 0.1e-3]
                                    [--record FILE.jsonl ...] [--packings DIR] [--show]

For each normal stress and speed it runs :func:`dem.lab.rough_shear.direct_shear_test`
(JRC 14.62, Hurst 0.8, seed 0, faces ``--faces``, by default mismatched below the discs,
joints of paper 3's Table 6 with friction 0.6; the trace sampled at ``--profile-dx``,
by default Z2's 0.5 mm) on

* the banded specimen (``rough_joint_specimen(..., band=B)``): discs of 0.12-0.20 mm
  (paper 3: 0.11-0.18 mm) within ``B`` of the trace's amplitude, the coarse discs of
  ``--discs`` elsewhere, layers graded in size between them, the fine discs
  mass-scaled to the coarse discs' critical step;
* and, unless ``--no-coarse``, the coarse specimen of the same seed (no band);
  ``--no-band`` runs it alone.

The specimens are those of ``shear_run(..., band=B, band_r_min=R, profile_dx=DX)`` and
``python -m dem shear --jrc 14.62 --band B [--band-r-min R] [--profile-dx DX]``
(:func:`dem.lab.rough_shear.rough_joint_specimen` builds the band and samples the
trace); this script adds its observations at every record (closed bins, fragments).

The faces: a trace sampled at 0.5 mm has no wavelength below 1 mm, and the band's
sub-grid cutoff is its discs' diameter, 0.32 mm, so the band's faces come out mated
whatever ``--faces`` asks (the specimen warns and says ``faces == "mated"``; the coarse
specimen's cutoff, 1.7 mm, leaves them mismatched).  The like-for-like baseline of the
band is the coarse specimen with ``--faces mated``; a band with mismatched faces needs
a finer trace (``--profile-dx 0.1e-3``: the same JRC, 14.62, and Z2, 0.283, at 0.5 mm,
another trace of the same seed).

Each run is a JSON line in the first ``--record`` file (default
``shear_band.jsonl``): parameters, the summary, the records against the displacement
(shear stress, dilation, cracks, contact area, k = a_h^2 / 12 through
:func:`fracnet.trace.trace_permeability`, the share of closed bins, fragments) and the
CPU seconds of the specimen and of the test.  A run already in any of the ``--record``
files is not run again (resume; two invocations on two cores each write their own file
and ``--show`` reads them all).  The packings are kept in ``--packings`` (default
``/tmp/shear_band_packings``): a banded packing of ~8000 discs costs minutes.

Several ``--speeds`` make the quasi-static check: the peak, residual, largest dilation
and k at the end, each with the speed halved against the full speed.

Printed: a summary row per run (the peak against Barton, JCS 184.91 MPa, phi_r
atan(0.6)), the records every 0.5 mm, and the speed check.

Measured (Dec 2026, one thread per run, two to three runs at a time, load 3.8-8.3 on
two shared cores; 4 mm, 41 records; ``--stresses 20e6`` and ``--stresses 1.9e6`` as
two invocations; the mated baseline ``--no-band --faces mated``; the fine trace
``--no-coarse --profile-dx 1e-4 --stresses 20e6``; the speed check ``--fast --stresses
20e6 --speeds 0.2 0.1 --displacement 0.5e-3 --records 6 --no-coarse``)::

  run (faces)            discs (< coarse r_min)  peak MPa (Barton)  resid  max dil um  cracks t/s  frag  rel contact  k0 m^2    k(0.1 mm)/k0  max/k0 @ u mm  end/k0  closed %  CPU s spec+test
  coarse 20 (mismatched)   930 (   0)  22.19 (20.06)  16.39     287       42/0    18   82 -> 14 %  1.14e-13      1.10       3.25 @ 2.70   2.42   78 -> 28     1 + 142
  coarse 20 (mated)        930 (   0)  24.23 (20.06)  15.52     504       51/1    34   78 -> 13 %  9.80e-14      1.18       4.55 @ 2.90   2.58   85 -> 26    88 + 132
  band 20 (mated *)       7145 (6600)  21.91 (20.06)  12.12       0      700/20  657   91 -> 40 %  8.90e-14      1.15       1.58 @ 3.40   1.53   94 -> 53     4 + 1512
  coarse 1.9 (mismatched)  930 (   0)   3.64 ( 3.30)   2.14    1001        6/0     5   36 ->  8 %  4.16e-13      0.65      51.63 @ 4.00  51.63   20 ->  5     1 + 142
  coarse 1.9 (mated)       930 (   0)   3.66 ( 3.30)   2.13    1037        6/0     5   78 ->  4 %  3.76e-12      0.05       5.32 @ 2.70   1.42    0 ->  5     0 + 126
  band 1.9 (mated *)      7145 (6600)   3.10 ( 3.30)   2.49     722       45/0    72   88 ->  7 %  2.18e-12      0.08       1.00 @ 0.00   0.24    0 -> 10     3 + 1325
  band 20 fine trace (mismatched), to 3.6 mm (unfinished): peak >= 23.86 @ 0.90, max dil 0 (sinks 162 um), 842/15 cracks, 829 frag, rel 92 -> 44 %, k0 8.95e-14, k(0.1)/k0 1.12, max 1.43 @ 0.3, 1.21 at 3.6 mm, closed 93 -> 71 %, 1176 CPU s
  band 1.9 fine trace (mismatched), to 3.4 mm (unfinished): peak >= 3.54 @ 0.70, max dil 543 um, 147/2 cracks, 337 frag, rel 78 -> 10 %, k0 3.56e-13, k(0.1)/k0 0.51, max 1.38 @ 1.3, 0.62 at 3.4 mm, closed 18 -> 25 %, 907 CPU s

(* run as ``faces="mismatched"``, but a trace sampled at 0.5 mm leaves no sub-grid
roughness below the band's 0.32 mm discs: the faces are mated, and the joint set is
kept up as on mismatched faces, with zero gaps.  The banded packing, 7145 discs, 139 s
CPU once, kept in ``--packings``.)  Like for like (both mated): at 20 MPa the band's k
rises 1.58 times at most against the coarse specimen's 4.55 (3.25 mismatched), and
neither falls; the band sinks (121 um) where the coarse block rides up (504 um), and
grinds 20 times the fragments: the finer discs' effect stands.  At 1.9 MPa the 12-fold
fall in the first 0.1 mm is the mated faces', not the band's: the coarse specimen with
mated faces falls 21-fold (to 0.05 k0) and stays at 0.05-0.25 k0 to 2.6 mm, then jumps
between 0.24 and 5.3 k0 as its block rides up to 1 mm (ends 1.42 k0); the band stays at
0.08-0.24 k0 to 4 mm (rides up 0.72 mm).  Both k0
at 1.9 MPa are set by the assumed ``ZERO_STRESS_APERTURE`` (10 um) less a few um of
closure, so their ratios ``k / k0`` against the mismatched coarse run's (k0 from the
sub-grid gaps) mix two definitions of the start; in absolute terms at 4 mm: band
5.2e-13, coarse mated 5.3e-12, coarse mismatched 2.1e-11 m^2.  Speed halved, one case
only (the fast banded specimen, 7039 discs, 20 MPa, 0.5 mm; 307 s packing + 172 / 279 s
CPU): the largest shear stress (the last record: no peak within 0.5 mm) +0.1 %,
residual -0.2 %, final compaction 0.6 % less (-57.78 -> -57.43 um; no dilation in
either), final and largest k +0.0 / -0.2 %, contact -0.4 %, cracks 55 / 55; the 1.9 MPa
runs and the shear past 0.5 mm are not checked.  At 1.9 MPa the records' normal stress
wanders by 5.1 % rms (-12 / +10.8 %) on the band, 4.7 % / 3.9 % on the coarse
mismatched / mated runs, 10 % on the fine-trace band, against 0.6 % on the band at 20
MPa.  The fine trace (``--profile-dx 1e-4``: JRC 14.62, Z2 0.283 at 0.5 mm, amplitude
0.97 mm, another trace than the 0.5 mm one) gives the band mismatched faces: at 1.9 MPa
its k0 (3.6e-13) and first 1.4 mm (0.51-1.38 k0) are the coarse mismatched run's
(4.2e-13, 0.65-1.44 k0): with mismatched faces on both, the disc size changes little
there; at 20 MPa it rises 1.12-1.43 times, as the mated band (1.15-1.47).  Both runs
stopped at the deadline (the records above, ``.partial``).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from dem.lab.rough_shear import (PAPER3_JRC, direct_shear_test, fragments, joint_apertures,
                                 rough_joint_specimen)
from dem.materials import GRANITE
from dem.simulation import set_threads
from dem.shear_theory import barton_peak_shear
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE

HISTORY = ("displacement", "shear_stress", "normal_stress", "dilation", "n_tensile", "n_shear",
           "effective_contact", "relative_contact", "hydraulic_aperture", "permeability", "balance")


def run(params: dict, partial: str | None = None) -> dict:
    """One test from its parameters (see the module); returns its JSON record.  With
    ``partial`` (a path), every record is also appended there as it is taken (a JSON
    line: the parameters and that record's figures), so a run cut short keeps them."""
    from dem.lab.rough_shear import contact_areas, fracture_forces, fracture_permeability

    start = time.process_time()
    # The specimen of shear_run / `python -m dem shear --band B [--profile-dx DX]`; the
    # test is run here with an observer at every record (closed bins, fragments).
    spec = rough_joint_specimen(GRANITE, jrc=PAPER3_JRC, n=params["discs"], fast=params["fast"],
                                seed=params["seed"], band=params["band"], band_r_min=params["band_r_min"],
                                faces=params.get("faces", "mismatched"), profile_dx=params.get("profile_dx"))
    made = time.process_time()
    closed, open_median, loose = [], [], []

    grip_y = []

    def on_record(spec_, u):
        _, aperture = joint_apertures(spec_)
        shut = aperture <= DEFAULT_RESIDUAL_APERTURE
        closed.append(float(np.mean(shut)))
        open_median.append(float(np.median(aperture[~shut])) if (~shut).any() else 0.0)
        loose.append(int(fragments(spec_).sum()))
        if partial is not None:
            sim = spec_.sim
            area = spec_.length * sim.thickness
            force = fracture_forces(spec_)
            grip_y.append(float(sim.x[spec_.upper_grip, 1].mean()))
            cracks = sim.cracks()["type"]
            row = dict(params=params, u=float(u), tau=float(-force[0] / area), sigma=float(force[1] / area),
                       dilation=grip_y[-1] - grip_y[0], n_tensile=int(np.sum(cracks == 0)),
                       n_shear=int(np.sum(cracks == 1)), relative_contact=float(contact_areas(spec_)[1]),
                       permeability=float(fracture_permeability(spec_).permeability), closed=closed[-1],
                       open_median=open_median[-1], fragments=loose[-1], cpu=time.process_time() - start)
            with open(partial, "a") as f:
                f.write(json.dumps(row) + "\n")

    result = direct_shear_test(spec, params["normal_stress"], params["displacement"], speed=params["speed"],
                               records=params["records"], on_record=on_record)
    r = spec.sim.radius
    out = dict(params=params, summary=result.summary(),
               history={name: getattr(result, name).tolist() for name in HISTORY},
               closed=closed, open_median=open_median, fragments=loose,
               specimen=dict(discs=len(r), fine=int(np.sum(r < spec.material.r_min)), r_min=float(r.min()),
                             r_max=float(r.max()), coarse_r_min=float(spec.material.r_min),
                             face_radius=float(spec.face_radius), dt=float(spec.sim.dt), joints=int(spec.joints),
                             faces=spec.faces, subgrid_rms=0.0 if spec.subgrid is None else
                             float(np.std(spec.subgrid.lower))),
               cpu_specimen=made - start, cpu_test=result.seconds, steps=int(result.steps))
    return out


def key(params: dict) -> str:
    return json.dumps(params, sort_keys=True)


def read(files) -> dict:
    done = {}
    for name in files:
        if os.path.exists(name):
            with open(name) as f:
                for line in f:
                    if line.strip():
                        row = json.loads(line)
                        done[key(row["params"])] = row
    return done


def label(p):
    name = "band" if p["band"] is not None else "coarse"
    if p.get("faces", "mismatched") != "mismatched":
        name += " " + p["faces"]
    if p.get("profile_dx") is not None:
        name += f" dx {p['profile_dx'] * 1e3:g}mm"
    return name + f" {p['normal_stress'] / 1e6:.1f} MPa v {p['speed']:g}"


def show(rows):
    print("\nrun                          discs (< coarse r_min)  u mm  peak MPa (Barton)  resid  max dil um  cracks t/s  frag  "
          "rel contact  k0 m^2     max/k0 @ u mm   end/k0  closed %     CPU s spec+test")
    for row in rows:
        p, s, h = row["params"], row["summary"], row["history"]
        k = np.array(h["permeability"])
        u = np.array(h["displacement"])
        i = int(np.argmax(k))
        barton = barton_peak_shear(p["normal_stress"], PAPER3_JRC, GRANITE.lab["ucs"], np.degrees(np.arctan(0.6)))
        print(f"{label(p):34s} {row['specimen']['discs']:5d} ({row['specimen']['fine']:5d}) {u[-1] * 1e3:4.1f}  "
              f"{s['peak_shear_stress'] / 1e6:6.2f} ({barton / 1e6:5.2f})  {s['residual_shear_stress'] / 1e6:5.2f}  "
              f"{s['max_dilation'] * 1e6:8.0f}  {s['n_tensile']:4d}/{s['n_shear']:<4d}  {row['fragments'][-1]:4d}  "
              f"{s['contact_area_initial'] * 100:4.0f}->{s['contact_area_final'] * 100:3.0f} %  {k[0]:.2e}  "
              f"{k[i] / k[0]:7.2f} @ {u[i] * 1e3:4.2f}  {k[-1] / k[0]:7.2f}  {row['closed'][0] * 100:3.0f}->"
              f"{row['closed'][-1] * 100:3.0f}  {row['cpu_specimen']:6.0f}+{row['cpu_test']:6.0f}")
    for row in rows:
        p, h = row["params"], row["history"]
        u = np.array(h["displacement"])
        k = np.array(h["permeability"])
        print(f"\n{label(p)}, {row['specimen']['discs']} discs: records every 0.5 mm")
        print("  u mm   tau MPa  sigma MPa  dil um  cracks  frag  rel %   k m^2     k/k0   closed %  open median um")
        marks = [int(np.argmin(np.abs(u - m))) for m in np.arange(0, u[-1] + 0.25e-3, 0.5e-3)]
        for j in sorted(set(marks)):
            print(f"  {u[j] * 1e3:4.2f}  {h['shear_stress'][j] / 1e6:7.2f}  {h['normal_stress'][j] / 1e6:8.2f}  "
                  f"{h['dilation'][j] * 1e6:6.0f}  {h['n_tensile'][j] + h['n_shear'][j]:6d}  {row['fragments'][j]:4d}  "
                  f"{h['relative_contact'][j] * 100:4.0f}  {k[j]:.2e}  {k[j] / k[0]:6.2f}  {row['closed'][j] * 100:6.0f}"
                  f"  {row['open_median'][j] * 1e6:8.1f}")
    # The quasi-static check: a run at half the speed of another, all else the same.
    by = {key(dict(r["params"], speed=None)): [] for r in rows}
    for r in rows:
        by[key(dict(r["params"], speed=None))].append(r)
    for group in by.values():
        speeds = sorted(r["params"]["speed"] for r in group)
        if len(speeds) < 2:
            continue
        fast_run = max(group, key=lambda r: r["params"]["speed"])
        slow_run = min(group, key=lambda r: r["params"]["speed"])
        print(f"\nquasi-static check, {label(fast_run['params'])} against v {slow_run['params']['speed']:g} "
              "(change with the speed halved):")
        for name in ("peak_shear_stress", "residual_shear_stress", "max_dilation", "final_dilation",
                     "permeability_final", "permeability_max", "contact_area_final", "n_cracks"):
            if name == "final_dilation":
                a, b = fast_run["history"]["dilation"][-1], slow_run["history"]["dilation"][-1]
            else:
                a, b = fast_run["summary"][name], slow_run["summary"][name]
            change = f"{100 * (b - a) / abs(a):+.1f} %" if a != 0 else f"{b - a:+.3g}"
            print(f"  {name:24s} {a:.4g} -> {b:.4g}  {change}")


def show_partial(jobs, files):
    """The records so far of runs not finished (their ``.partial`` lines)."""
    lines = []
    for name in files:
        if os.path.exists(name):
            with open(name) as f:
                lines += [json.loads(line) for line in f if line.strip()]
    for params in jobs:
        rows = [r for r in lines if key(r["params"]) == key(params)]
        if not rows:
            continue
        # The last attempt only: a restarted run begins again at u = 0.
        starts = [j for j, r in enumerate(rows) if r["u"] == 0.0]
        rows = rows[starts[-1]:]
        k0 = rows[0]["permeability"]
        print(f"\n{label(params)}: NOT FINISHED, its records so far ({rows[-1]['cpu']:.0f} CPU s)")
        print("  u mm   tau MPa  sigma MPa  dil um  cracks  frag  rel %   k m^2     k/k0   closed %  open median um")
        for r in rows:
            print(f"  {r['u'] * 1e3:4.2f}  {r['tau'] / 1e6:7.2f}  {r['sigma'] / 1e6:8.2f}  {r['dilation'] * 1e6:6.0f}  "
                  f"{r['n_tensile'] + r['n_shear']:6d}  {r['fragments']:4d}  {r['relative_contact'] * 100:4.0f}  "
                  f"{r['permeability']:.2e}  {r['permeability'] / k0:6.2f}  {r['closed'] * 100:6.0f}  "
                  f"{r['open_median'] * 1e6:8.1f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stresses", type=float, nargs="+", default=[20e6, 1.9e6])
    ap.add_argument("--discs", type=int, default=1000)
    ap.add_argument("--fast", action="store_true", help="the fast specimen's 400 coarse discs (--discs ignored)")
    ap.add_argument("--band", type=float, default=2e-3)
    ap.add_argument("--band-r-min", type=float, default=None, help="default: the granite preset's r_min, 0.12 mm")
    ap.add_argument("--displacement", type=float, default=4e-3)
    ap.add_argument("--records", type=int, default=41)
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.2])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-coarse", action="store_true")
    ap.add_argument("--no-band", action="store_true", help="the coarse specimen only")
    ap.add_argument("--faces", choices=("mismatched", "mated"), default="mismatched")
    ap.add_argument("--profile-dx", type=float, default=None,
                    help="sample the synthetic trace at this spacing (m; default 0.5 mm, Z2's)")
    ap.add_argument("--record", nargs="+", default=["shear_band.jsonl"])
    ap.add_argument("--packings", default="/tmp/shear_band_packings")
    ap.add_argument("--show", action="store_true", help="print the records files, run nothing")
    args = ap.parse_args(argv)
    set_threads(1)
    os.makedirs(args.packings, exist_ok=True)
    # The folder dem.lab.specimens keeps packings in for other processes (a sweep's
    # workers'): a second invocation reuses the banded packing.
    os.environ["FRACROCK_SWEEP_SCRATCH"] = args.packings
    jobs = []
    for stress in args.stresses:
        for speed in args.speeds:
            bands = [None, args.band]  # the cheap one first
            bands = [b for b in bands if not (b is None and args.no_coarse) and not (b is not None and args.no_band)]
            for band in bands:
                params = dict(normal_stress=stress, speed=speed, band=band,
                              band_r_min=None if band is None else args.band_r_min,
                              discs=None if args.fast else args.discs, fast=args.fast, seed=args.seed,
                              displacement=args.displacement, records=args.records)
                # Keys only where they differ from the defaults: the runs recorded before
                # these options keep their keys (resume).
                if args.faces != "mismatched":
                    params["faces"] = args.faces
                if args.profile_dx is not None:
                    params["profile_dx"] = args.profile_dx
                jobs.append(params)
    done = read(args.record)
    start = time.process_time()
    if not args.show:
        for params in jobs:
            if key(params) in done:
                continue
            row = run(params, partial=args.record[0] + ".partial")
            with open(args.record[0], "a") as f:
                f.write(json.dumps(row) + "\n")
            done[key(params)] = row
            print(f"done: {label(params)}, CPU {row['cpu_specimen']:.0f} + {row['cpu_test']:.0f} s", flush=True)
    rows = [done[key(p)] for p in jobs if key(p) in done]
    show(rows)
    show_partial([p for p in jobs if key(p) not in done], [name + ".partial" for name in args.record])
    print(f"\nthis invocation: {time.process_time() - start:.0f} CPU s (runs already recorded not counted)")


if __name__ == "__main__":
    main()
