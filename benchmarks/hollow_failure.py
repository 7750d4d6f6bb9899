"""Paper 4's hollow cylinder: why the 2D annulus fails at 20 MPa against the paper's 32.

    NUMBA_NUM_THREADS=1 python benchmarks/hollow_failure.py lab [--confining 2 5 10] [--seeds 0] [--full]
    NUMBA_NUM_THREADS=1 python benchmarks/hollow_failure.py run [--discs 2000] [--jacketed] [--seed 0]
    python benchmarks/hollow_failure.py table [--ucs 45.86] [--phi 26.0] [--nu 0.21]

``lab``: the limestone's Mohr-Coulomb strength, from the uniaxial test, biaxial tests at
``--confining`` MPa and a Brazilian test (``dem.lab.run_lab_test``; fast specimens, ~600
discs and platens 3x, unless ``--full``: the preset's radii, the hollow test's UCS
conditions), fitted by ``dem.lab.hollow_theory.mohr_coulomb_fit``.

``run``: one annulus through the paper's schedule to failure
(``dem.lab.hollow.hollow_cylinder_test``, full stage length), drained (the paper's test:
the fluid flows through the wall) or ``--jacketed`` (the outline loaded through an
impermeable jacket, no pore pressure in the wall); prints first crack, failure, the
radii of the ring the load acts on, CPU seconds (``time.process_time``) and the load.

``table``: theory beside this code's figures (those recorded below, from ``lab`` and
``run``) and the paper's: the elastic onsets (a brittle rock's lower figure) and the
elastic-perfectly-plastic Mohr-Coulomb collapses (``dem.lab.hollow_theory``), jacketed
and drained, on the nominal radii and on the ring that carries the load.

Measured (one numba thread, two cores shared with other jobs, load 8-12; seed 0):

* ``lab --seeds 0 1`` (fast specimens, ~600 discs, platens 3x): peak sigma_1 at sigma_3
  0, 2, 5, 10 MPa: 46.32, 54.05, 65.59, 83.06 MPa (seed 0), 52.87, 59.23, 71.27, 90.30
  (seed 1): UCS 46.65 and 52.34 MPa, N 3.67 and 3.78, phi 34.9 and 35.6 degrees, c 12.2
  and 13.5 MPa (rms misfit 0.37 and 0.43 MPa; the biaxial tests alone 34.5 and 36.1
  degrees); Brazilian sigma_t 8.59 and 8.68 MPa, UCS / sigma_t 5.4 and 6.1; 11-77 CPU s a
  test (load 8-12).
* ``run``, 2000 discs asked (1698 kept, a wall 12.9 diameters thick): drained (the
  default, ``benchmarks/hollow_cost.py``) first crack 14.54 MPa at 11.8 mm, failure
  20.00 MPa (a crack burst); ``--jacketed``: first crack 14.00 MPa at 11.8 mm, failure
  24.80 MPa (the inner wall caved in, 11 % of its discs moved in; 450 cracks, 418
  tensile), 240 CPU s (2299 wall s at load 10).
* The loaded rings at rest (seed 0, 1698 discs): drained 11.51-17.73 mm (the cavity
  polygon to the outer boundary domains), jacketed 11.51-18.03 mm (to the outline).

``table`` prints (UCS 45.86 MPa of the hollow test, phi 34.9, nu 0.21; MPa)::

                                                nominal 10.65-18.90   drained ring 11.51-17.73  jacketed ring 11.51-18.03
    jacketed onset (Lame; brittle: collapse)                  15.65                      13.27                      13.59
    drained onset (poroelastic)                               18.38                      15.10                      15.53
    jacketed collapse (Mohr-Coulomb, phi)                     62.37                      37.32                      39.83
    jacketed collapse (phi = 0: UCS ln(b/a))                  26.31                      19.82                      20.59
    drained collapse (UCS ln(b/a), any phi)                   26.31                      19.82                      20.59

The drained annulus fails at the drained collapse of its loaded ring (1.01 x; 0.95-1.07 x
at 191-3126 discs, ``benchmarks/hollow_failure_resolution.py``); jacketed, 1.20 x the
``phi = 0`` collapse of its ring, far below the plastic Mohr-Coulomb figure (a brittle
wall).  The paper's 32.4 MPa is 1.23 x the drained collapse of the nominal wall with its
UCS of 46 MPa.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

R_I, R_O = 10.65e-3, 18.9e-3

#: This code's figures, as ``lab`` and ``run`` printed them (seed 0, see above).
RECORDED = dict(
    ucs=45.86e6, phi=34.9, nu=0.21,
    drained=dict(discs=1698, ring=(11.508e-3, 17.729e-3), first=14.54e6, failure=20.00e6, why="crack burst"),
    jacketed=dict(discs=1698, ring=(11.508e-3, 18.030e-3), first=14.00e6, failure=24.80e6,
                  why="inner wall caved in"),
)


def lab(args) -> None:
    from dem.lab import run_lab_test
    from dem.lab.hollow_theory import mohr_coulomb_fit

    fast = not args.full
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}; "
          f"{'fast specimens' if fast else 'the preset radii'}", flush=True)
    s3, s1, seeds = [], [], []
    for seed in args.seeds:
        for sigma3 in [0.0] + [c * 1e6 for c in args.confining]:
            c0, w0 = time.process_time(), time.perf_counter()
            if sigma3 == 0:
                r = run_lab_test("uniaxial", "limestone", fast=fast, seed=seed)
            else:
                r = run_lab_test("biaxial", "limestone", fast=fast, seed=seed, confining_stress=sigma3)
            s3.append(sigma3)
            s1.append(r["ucs"] + sigma3)
            seeds.append(seed)
            print(f"seed {seed}  sigma_3 {sigma3 / 1e6:5.1f} MPa  peak sigma_1 {s1[-1] / 1e6:7.2f} MPa  "
                  f"E {r['E'] / 1e9:5.2f} GPa  nu {r['nu']:.3f}  cracks {r['cracks']} (shear {r['shear_cracks']})  "
                  f"{r['particles']} discs  cpu {time.process_time() - c0:.0f} s  wall {time.perf_counter() - w0:.0f} s"
                  f"  load {os.getloadavg()[0]:.1f}", flush=True)
        r = run_lab_test("brazilian", "limestone", fast=fast, seed=seed)
        print(f"seed {seed}  Brazilian sigma_t {r['tensile_strength'] / 1e6:.2f} MPa", flush=True)
        tensile = r["tensile_strength"]
    s3, s1, seeds = np.array(s3), np.array(s1), np.array(seeds)
    groups = [(f"seed {seed}", seeds == seed) for seed in args.seeds] + ([("all seeds", seeds >= 0)]
                                                                       if len(args.seeds) > 1 else [])
    for (name, of_seed), (label, tests) in ((g, t) for g in groups
                                            for t in (("uniaxial and biaxial", s3 >= 0), ("biaxial only", s3 > 0))):
        use = of_seed & tests
        fit = mohr_coulomb_fit(s3[use], s1[use])
        print(f"Mohr-Coulomb, {name}, {label}: UCS {fit['ucs'] / 1e6:.2f} MPa, N {fit['N']:.3f}, "
              f"phi {np.degrees(fit['friction_angle']):.1f} deg, c {fit['cohesion'] / 1e6:.2f} MPa, "
              f"rms misfit {fit['residual'] / 1e6:.2f} MPa")
    print(f"UCS / sigma_t (uniaxial, last seed's Brazilian): {s1[s3 == 0][-1] / tensile:.2f}")


def run(args) -> None:
    from dem.lab.hollow import hollow_cylinder_test

    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}",
          flush=True)
    c0, w0 = time.process_time(), time.perf_counter()
    r = hollow_cylinder_test("limestone", n=args.discs, seed=args.seed, measure_ucs=False, keep=True,
                             jacketed=args.jacketed, progress=args.progress)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    a_in, a_out = r.effective_radii  # at the last stage (effective_radii_at_rest: before loading)
    wall_d = (R_O - R_I) / (2 * r.sim.radius.mean())
    print(f"{'jacketed' if args.jacketed else 'drained'}, {args.discs} asked: {r.n_discs} discs, wall {wall_d:.1f} "
          f"diameters; loaded ring at the last stage {a_in * 1e3:.2f}-{a_out * 1e3:.2f} mm; first crack "
          f"{r.first_crack_pressure / 1e6:.2f} MPa at {r.first_crack_radius * 1e3:.2f} mm; failure "
          f"{r.failure_pressure / 1e6:.2f} MPa ({r.failure_reason}); cracks {r.n_cracks} (tensile {r.n_tensile}); "
          f"cpu {cpu:.0f} s, wall {wall:.0f} s, load {os.getloadavg()[0]:.1f}", flush=True)


def table(args) -> None:
    from dem.lab.hollow import PAPER_FAILURE, lame_onset_pressure
    from dem.lab.hollow_theory import (drained_collapse_pressure, drained_onset_pressure,
                                       mohr_coulomb_collapse_pressure)

    ucs = (RECORDED["ucs"] if args.ucs is None else args.ucs * 1e6)
    phi = np.radians(RECORDED["phi"] if args.phi is None else args.phi)
    nu = RECORDED["nu"] if args.nu is None else args.nu
    rings = [("nominal", R_I, R_O)] + [(f"{label} ring", *RECORDED[key]["ring"])
                                       for label, key in (("drained", "drained"), ("jacketed", "jacketed"))
                                       if key in RECORDED]
    print(f"UCS {ucs / 1e6:.2f} MPa, phi {np.degrees(phi):.1f} deg, nu {nu}; MPa:")
    print(f"{'':44s}" + "".join(f"{f'{name} {a * 1e3:.2f}-{b * 1e3:.2f}':>27s}" for name, a, b in rings))
    theory = [
        ("jacketed onset (Lame; brittle: collapse)", lambda a, b: lame_onset_pressure(ucs, a, b)),
        ("drained onset (poroelastic)", lambda a, b: drained_onset_pressure(ucs, a, b, nu)),
        ("jacketed collapse (Mohr-Coulomb, phi)", lambda a, b: mohr_coulomb_collapse_pressure(ucs, phi, a, b)),
        ("jacketed collapse (phi = 0: UCS ln(b/a))", lambda a, b: mohr_coulomb_collapse_pressure(ucs, 0.0, a, b)),
        ("drained collapse (UCS ln(b/a), any phi)", lambda a, b: drained_collapse_pressure(ucs, a, b)),
    ]
    for label, formula in theory:
        print(f"{label:44s}" + "".join(f"{formula(a, b) / 1e6:27.2f}" for _, a, b in rings))
    for key in ("drained", "jacketed"):
        if key in RECORDED:
            r = RECORDED[key]
            print(f"this code, {key} ({r['discs']} discs, recorded): first crack {r['first'] / 1e6:.2f}, failure "
                  f"{r['failure'] / 1e6:.2f} ({r['why']})")
    print(f"paper 4 (PFC3D, drained, a slice loaded, fixed walls elsewhere): failure "
          f"{PAPER_FAILURE[0] / 1e6:.1f}-{PAPER_FAILURE[1] / 1e6:.1f}, first crack ~26; its drained collapse "
          f"UCS ln(b/a) with its UCS of 46: {drained_collapse_pressure(46e6, R_I, R_O) / 1e6:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    p_lab = sub.add_parser("lab")
    p_lab.add_argument("--confining", nargs="+", type=float, default=[2.0, 5.0, 10.0], help="MPa")
    p_lab.add_argument("--seeds", nargs="+", type=int, default=[0])
    p_lab.add_argument("--full", action="store_true")
    p_run = sub.add_parser("run")
    p_run.add_argument("--discs", type=int, default=2000)
    p_run.add_argument("--seed", type=int, default=0)
    p_run.add_argument("--jacketed", action="store_true")
    p_run.add_argument("--progress", action="store_true")
    p_table = sub.add_parser("table")
    p_table.add_argument("--ucs", type=float, default=None, help="MPa")
    p_table.add_argument("--phi", type=float, default=None, help="degrees")
    p_table.add_argument("--nu", type=float, default=None)
    args = parser.parse_args()
    dict(lab=lab, run=run, table=table)[args.what](args)


if __name__ == "__main__":
    main()
