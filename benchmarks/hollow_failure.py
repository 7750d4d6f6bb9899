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

Measured (one numba thread, two shared cores, load 5-9; seed 0):  see ``RECORDED``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

R_I, R_O = 10.65e-3, 18.9e-3

#: This code's figures, as ``lab`` and ``run`` printed them (seed 0).  Filled in below.
RECORDED = dict()


def lab(args) -> None:
    from dem.lab import run_lab_test
    from dem.lab.hollow_theory import mohr_coulomb_fit

    fast = not args.full
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}; "
          f"{'fast specimens' if fast else 'the preset radii'}", flush=True)
    s3, s1 = [], []
    for seed in args.seeds:
        for sigma3 in [0.0] + [c * 1e6 for c in args.confining]:
            c0, w0 = time.process_time(), time.perf_counter()
            if sigma3 == 0:
                r = run_lab_test("uniaxial", "limestone", fast=fast, seed=seed)
            else:
                r = run_lab_test("biaxial", "limestone", fast=fast, seed=seed, confining_stress=sigma3)
            s3.append(sigma3)
            s1.append(r["ucs"] + sigma3)
            print(f"seed {seed}  sigma_3 {sigma3 / 1e6:5.1f} MPa  peak sigma_1 {s1[-1] / 1e6:7.2f} MPa  "
                  f"E {r['E'] / 1e9:5.2f} GPa  nu {r['nu']:.3f}  cracks {r['cracks']} (shear {r['shear_cracks']})  "
                  f"{r['particles']} discs  cpu {time.process_time() - c0:.0f} s  wall {time.perf_counter() - w0:.0f} s"
                  f"  load {os.getloadavg()[0]:.1f}", flush=True)
        r = run_lab_test("brazilian", "limestone", fast=fast, seed=seed)
        print(f"seed {seed}  Brazilian sigma_t {r['tensile_strength'] / 1e6:.2f} MPa", flush=True)
        tensile = r["tensile_strength"]
    s3, s1 = np.array(s3), np.array(s1)
    for label, use in (("uniaxial and biaxial", s3 >= 0), ("biaxial only", s3 > 0)):
        fit = mohr_coulomb_fit(s3[use], s1[use])
        print(f"Mohr-Coulomb, {label}: UCS {fit['ucs'] / 1e6:.2f} MPa, N {fit['N']:.3f}, "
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
    a_in, a_out = r.effective_radii
    wall_d = (R_O - R_I) / (2 * r.sim.radius.mean())
    print(f"{'jacketed' if args.jacketed else 'drained'}, {args.discs} asked: {r.n_discs} discs, wall {wall_d:.1f} "
          f"diameters; loaded ring {a_in * 1e3:.2f}-{a_out * 1e3:.2f} mm; first crack "
          f"{r.first_crack_pressure / 1e6:.2f} MPa at {r.first_crack_radius * 1e3:.2f} mm; failure "
          f"{r.failure_pressure / 1e6:.2f} MPa ({r.failure_reason}); cracks {r.n_cracks} (tensile {r.n_tensile}); "
          f"cpu {cpu:.0f} s, wall {wall:.0f} s, load {os.getloadavg()[0]:.1f}", flush=True)


def table(args) -> None:
    raise SystemExit("table: written once the figures are in")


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
