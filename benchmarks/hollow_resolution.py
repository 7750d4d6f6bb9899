"""Paper 4's annulus at several resolutions: stresses beside Lamé before cracking.

    NUMBA_NUM_THREADS=1 python benchmarks/hollow_resolution.py [--discs 0 400 1400] [--seeds 0]
                                                               [--pressures 1e6 2e6] [--full]

For each disc count (0: the material's own radii, ~190 bonded discs) it runs the limestone
annulus through small pressures (default 1 and 2 MPa, below the first crack) with the
fast stage length, and prints the wall's thickness in mean disc diameters and, at the
three measurement radii, the total radial and hoop stress over Lamé's at the largest
pressure.  ``--full`` runs the paper's schedule to failure instead (the full stage
length, the UCS of the material measured too) and prints first crack, failure, the Lamé
onset and the flow beside radial Darcy.  CPU seconds (``time.process_time``) beside wall
seconds and the load.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from dem.lab.hollow import hollow_cylinder_test
from fem_check.lame import lame_stresses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", nargs="+", type=int, default=[0, 400, 1400])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--pressures", nargs="+", type=float, default=[1e6, 2e6])
    parser.add_argument("--full", action="store_true")
    args = parser.parse_args()
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}")
    for n in args.discs:
        for seed in args.seeds:
            c0, w0 = time.process_time(), time.perf_counter()
            if args.full:
                r = hollow_cylinder_test("limestone", n=n, seed=seed, keep=True)
            else:
                r = hollow_cylinder_test("limestone", n=n, fast=True, seed=seed, measure_ucs=False,
                                         schedule=[(p, 10.0) for p in args.pressures], keep=True)
            cpu, wall = time.process_time() - c0, time.perf_counter() - w0
            thick = (r.outer_radius - r.inner_radius) / (2 * r.sim.radius.mean())
            print(f"n={n or 'own'} seed {seed}: {r.n_discs} discs, wall {thick:.1f} diameters, cracks {r.n_cracks}, "
                  f"cpu {cpu:.0f} s, wall-clock {wall:.0f} s")
            intact = [s for s in r.stress_samples if s["pressure"] <= (r.first_crack_pressure
                                                                         if np.isfinite(r.first_crack_pressure)
                                                                         else np.inf)]
            p = max(s["pressure"] for s in intact) if intact else None
            # Lame also with the radii where the network holds its pressures (the cavity
            # polygon through the inner discs' centres, the outer boundary domains): the
            # ring the fluid loads.  Thin against the nominal wall at coarse resolution.
            r_in, r_out = r.effective_radii
            print(f"   the network holds its pressures at r {r_in * 1e3:.2f} and {r_out * 1e3:.2f} mm "
                  f"(nominal {r.inner_radius * 1e3:.2f}, {r.outer_radius * 1e3:.2f})")
            for s in (x for x in intact if x["pressure"] == p):
                lr, lt, _ = lame_stresses(s["r"], r.inner_radius, r.outer_radius, 0.0, p)
                er, et, _ = lame_stresses(s["r"], r_in, r_out, 0.0, p)
                print(f"   P {p / 1e6:5.2f} MPa r {s['r'] * 1e3:6.2f} mm: sigma_r/Lame {s['sigma_r'] / lr:5.2f}  "
                      f"sigma_theta/Lame {s['sigma_theta'] / lt:5.2f}   with the network's radii: "
                      f"{s['sigma_r'] / er:5.2f} {s['sigma_theta'] / et:5.2f}")
            k = len(intact) // 3 - 1  # the last stage before the first crack
            if k >= 0:
                print(f"   hoop force across a radial cut / equilibrium's: {r.hoop_force[k] / r.hoop_force_equilibrium[k]:.3f}"
                      f" at {r.pressure[k] / 1e6:.2f} MPa")
            if args.full:
                i = np.flatnonzero(r.n_cracks_history == 0)
                k = int(i[-1]) if len(i) else 0
                print(f"   first crack {r.first_crack_pressure / 1e6:.2f} MPa at r {r.first_crack_radius * 1e3:.2f} mm; "
                      f"failure {r.failure_pressure / 1e6:.2f} MPa ({r.failure_reason}); UCS {r.ucs / 1e6:.2f} MPa, "
                      f"Lame onset {r.lame_onset / 1e6:.2f} MPa; flow {r.flow_rate[k]:.3e} vs Darcy "
                      f"{r.darcy_rate[k]:.3e} m^3/s ({r.flow_rate[k] / r.darcy_rate[k]:.2f}) at {r.pressure[k] / 1e6:.1f} MPa; "
                      f"cracks {r.n_cracks} (tensile {r.n_tensile}, shear {r.n_shear}); seconds {r.seconds}")


if __name__ == "__main__":
    main()
