"""Is the hollow-cylinder test's time scaling harmless?  Failure and first-crack
pressure against the time scale S (dem.lab.hollow's docstring).

    python benchmarks/hollow_scaling.py [--discs N] [--seeds 0 1] [--json]

Runs paper 4's schedule on the limestone annulus at the default S (a 10 s stage is
STAGE_STEPS mechanical steps) and at S / 3 (three times the steps: the more nearly
quasi-static reference), and prints both pressures of each run and the relative change of
the failure pressure.  The issue's check: less than 5 %.  At the default resolution
(DEFAULT_DISCS) the pair costs ~4 x a full run's test (~15 CPU minutes); ``--discs 0``
runs the material's radii (~190 discs) in about a minute.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from dem.lab.hollow import hollow_cylinder_test


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the test's, DEFAULT_DISCS; 0: the material's radii)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = []
    for seed in args.seeds:
        reference = hollow_cylinder_test(n=args.discs, seed=seed, measure_ucs=False)
        S = reference.time_scale
        for label, scale in (("S", S), ("S/3", S / 3)):
            t0 = time.perf_counter()
            result = reference if label == "S" else hollow_cylinder_test(n=args.discs, seed=seed, time_scale=scale,
                                                                         measure_ucs=False)
            seconds = result.seconds["total"] if label == "S" else time.perf_counter() - t0
            rows.append(dict(seed=seed, run=label, time_scale=scale, n_discs=result.n_discs,
                             failure_pressure=result.failure_pressure, failure_reason=result.failure_reason,
                             first_crack_pressure=result.first_crack_pressure, n_cracks=result.n_cracks,
                             seconds=seconds))
        slow = rows[-1]["failure_pressure"]
        for row in rows[-2:]:
            row["change_vs_S/3"] = float((row["failure_pressure"] - slow) / slow) if np.isfinite(slow) else float("nan")
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        print(f"{'seed':>4} {'run':>4} {'S':>10} {'discs':>5} {'failure MPa':>11} {'first crack MPa':>15} "
              f"{'cracks':>6} {'change':>7} {'s':>6}")
        for row in rows:
            print(f"{row['seed']:4d} {row['run']:>4} {row['time_scale']:10.3e} {row['n_discs']:5d} "
                  f"{row['failure_pressure'] / 1e6:11.2f} {row['first_crack_pressure'] / 1e6:15.2f} "
                  f"{row['n_cracks']:6d} {row['change_vs_S/3']:+7.1%} {row['seconds']:6.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
