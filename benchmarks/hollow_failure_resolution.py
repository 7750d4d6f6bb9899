"""Paper 4's hollow cylinder to failure at several resolutions: does the failure
pressure rise towards the paper's 32 MPa as the wall gets more discs thick?

    NUMBA_NUM_THREADS=1 python benchmarks/hollow_failure_resolution.py [--discs 0 2000 2700 3500]
                                                                       [--seed 0] [--ucs 45.86]

For each disc count asked for (0: the material's own radii) it runs the limestone annulus
through the paper's schedule (``dem.lab.hollow.hollow_cylinder_test``, the full stage
length, seed ``--seed``) and prints one row: discs kept, the wall's thickness in mean
disc diameters, the first crack (pressure, radius, and where across the wall: 0 at the
cavity, 1 outside), the failure pressure and why, both over the Lamé onset
``UCS (1 - (r_i/r_o)^2) / 2`` and the failure over the paper's 32.4 MPa, with CPU
seconds (``time.process_time``), wall seconds and the load.  The UCS is the hollow test's
own (the uniaxial test of the preset at its radii, ``dem.lab.run_lab_test``, seed
``--seed``: 45.86 MPa for seed 0, 138 CPU s); ``--ucs`` (MPa) gives it instead of
measuring it.  Each disc count is its own process-sized run (the 3500-disc one is ~10 CPU
minutes): run several at once with one ``--discs`` each.

Measured (seed 0, UCS 45.86 MPa, onset 15.65 MPa; one numba thread, load 7-15 on two
shared cores; the 2700 and 3500 rows from ``benchmarks/hollow_cost.py --discs N --no-ucs``,
the same test):

    asked  discs  wall/d  first crack MPa (r mm)  failure MPa  1st/onset  fail/onset  CPU s
      own    191     4.8          8.20 (16.49)     9.20 burst       0.52        0.59     68
     2000   1698    12.9         14.54 (11.79)    20.00 burst       0.93        1.28    272
     2700   2340   ~15.0         11.48 (11.33)    20.00 burst       0.73        1.28    407
     3500   3126   ~17.1         14.28 (11.57)    22.87 collapse    0.91        1.46    706

(~: the thickness from the radii's 1/sqrt(n) scaling.)  What this script printed
(``--discs 0 --ucs 45.86``, seed 0, one numba thread, load 12.5 on two shared cores;
the 2000-3500 rows above are from earlier runs of the same test, not rerun: 272-706
CPU s each)::

    asked discs wall/d 1st MPa   r mm across fail MPa 1st/on fail/on /paper  cpu s wall s  load  failure
      own   191    4.8    8.20  16.49   0.71     9.20   0.52    0.59   0.28     26    303  12.5  ring at rest
      13.18-15.90 mm, failure / UCS ln(r_out/r_in) 1.07 (last stage 13.06-15.86 mm, 1.03); crack burst
      (32 bonds in one stage); cracks 32 (tensile 32); steps {'settle': 5750, 'rise': 219050, 'schedule': 74250}

(the row folded here; 26 CPU s now against 68 before the rise steps ended early).  The
failure pressure rises
slowly past ~13 discs across, far below the paper's 32.4 MPa (0.71 at 3126 discs).

Why (``benchmarks/hollow_failure.py``, ``dem.lab.hollow_theory``): a drained wall (the
fluid flowing through it) of perfectly-plastic rock collapses at ``UCS ln(r_out/r_in)``
whatever its friction angle, and the ring that carries the load runs from the cavity
polygon to the outer boundary domains (``effective_radii_at_rest``, seed 0):

    discs  loaded ring mm   UCS ln(r_out/r_in) MPa   failure / it
      191  13.18-15.90                8.63               1.07
     1698  11.51-17.73               19.82               1.01
     2340  11.34-17.95               21.06               0.95
     3126  11.28-18.08               21.66               1.06

(the rings from the annulus built and settled, the cavity well and boundary domains of
its pore network; 1.6-140 CPU s each).  The script prints the ring and the ratio too.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from dem.lab.hollow import PAPER_FAILURE, hollow_cylinder_test, lame_onset_pressure
from dem.lab.hollow_theory import drained_collapse_pressure


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", nargs="+", type=int, default=[0, 2000, 2700, 3500])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--ucs", type=float, default=None, help="UCS in MPa (default: measure it)")
    args = parser.parse_args()
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}",
          flush=True)
    if args.ucs is None:
        from dem.lab import run_lab_test

        ucs = float(run_lab_test("uniaxial", "limestone", seed=args.seed)["ucs"])
    else:
        ucs = args.ucs * 1e6
    r_i, r_o = 10.65e-3, 18.9e-3
    onset = lame_onset_pressure(ucs, r_i, r_o)
    paper = float(np.mean(PAPER_FAILURE))
    print(f"UCS {ucs / 1e6:.2f} MPa, Lame onset {onset / 1e6:.2f} MPa, paper {paper / 1e6:.1f} MPa", flush=True)
    print(f"{'asked':>5} {'discs':>5} {'wall/d':>6} {'1st MPa':>7} {'r mm':>6} {'across':>6} {'fail MPa':>8} "
          f"{'1st/on':>6} {'fail/on':>7} {'/paper':>6} {'cpu s':>6} {'wall s':>6} {'load':>5}  failure", flush=True)
    for n in args.discs:
        c0, w0 = time.process_time(), time.perf_counter()
        r = hollow_cylinder_test("limestone", n=n, seed=args.seed, measure_ucs=False, keep=True)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        thick = (r_o - r_i) / (2 * r.sim.radius.mean())
        across = (r.first_crack_radius - r_i) / (r_o - r_i)
        ring_in, ring_out = r.effective_radii_at_rest  # the table above's ring, before loading
        last_in, last_out = r.effective_radii  # and at the last stage recorded
        print(f"{n or 'own':>5} {r.n_discs:5d} {thick:6.1f} {r.first_crack_pressure / 1e6:7.2f} "
              f"{r.first_crack_radius * 1e3:6.2f} {across:6.2f} {r.failure_pressure / 1e6:8.2f} "
              f"{r.first_crack_pressure / onset:6.2f} {r.failure_pressure / onset:7.2f} {r.failure_pressure / paper:6.2f} "
              f"{cpu:6.0f} {wall:6.0f} {os.getloadavg()[0]:5.1f}  ring at rest {ring_in * 1e3:.2f}-{ring_out * 1e3:.2f} mm, "
              f"failure / UCS ln(r_out/r_in) {r.failure_pressure / drained_collapse_pressure(ucs, ring_in, ring_out):.2f} "
              f"(last stage {last_in * 1e3:.2f}-{last_out * 1e3:.2f} mm, "
              f"{r.failure_pressure / drained_collapse_pressure(ucs, last_in, last_out):.2f}); "
              f"{r.failure_reason}; cracks {r.n_cracks} "
              f"(tensile {r.n_tensile}); steps {r.mechanical_steps}", flush=True)


if __name__ == "__main__":
    main()
