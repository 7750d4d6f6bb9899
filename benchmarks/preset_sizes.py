"""A calibrated preset at its calibration size and at the paper's: E, nu, UCS, seeds.

    NUMBA_NUM_THREADS=1 python benchmarks/preset_sizes.py [--material limestone] [--discs 700 0]
                                                          [--seeds 0 1] [--rate 10]

``--discs 0`` is the material's own radii (the paper's size; limestone ~1387 discs in
the uniaxial sample).  ``--rate`` as the calibration's platen rate (limestone 10x,
granite 5x: ``benchmarks/calibrate_presets.py``).  Prints one line per test, then per
size the means and their ratio to the first size's.  A preset should give about the
same figures at both sizes once genesis installs its stress (before: the limestone's
UCS 45.65 MPa at 700 discs, 8.6 MPa at 1387).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from dem.lab import run_lab_test
from dem.materials import preset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--material", default="limestone")
    parser.add_argument("--discs", nargs="+", type=int, default=[700, 0])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--rate", type=float, default=10.0)
    args = parser.parse_args()
    base = preset(args.material)
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}")
    means = {}
    for n in args.discs:
        rows = []
        for seed in args.seeds:
            m = base.scaled(n=n or None, rate=args.rate)
            c0, w0 = time.process_time(), time.perf_counter()
            r = run_lab_test("uniaxial", m, seed=seed)
            rows.append((r["E"], r["nu"], r["ucs"]))
            print(f"{args.material} discs {r['particles']:5d} seed {seed}: E {r['E'] / 1e9:6.2f} GPa  nu {r['nu']:.3f}  "
                  f"UCS {r['ucs'] / 1e6:6.2f} MPa  porosity {r['porosity']:.4f}  broken at release "
                  f"{r['broken_at_release']}  cpu {time.process_time() - c0:.0f} s  wall {time.perf_counter() - w0:.0f} s",
                  flush=True)
        means[n] = np.mean(rows, axis=0)
    first = means[args.discs[0]]
    for n, (E, nu, ucs) in means.items():
        print(f"n={n or 'own radii'}: mean E {E / 1e9:.2f} GPa ({E / first[0]:.3f}), nu {nu:.3f} ({nu - first[1]:+.3f}), "
              f"UCS {ucs / 1e6:.2f} MPa ({ucs / first[2]:.3f})")


if __name__ == "__main__":
    main()
