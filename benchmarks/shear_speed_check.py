"""Quasi-static check of the rough-fracture direct shear (dem.lab.rough_shear): the same
specimen sheared at a speed and at half of it; the figures should move by < 5 %.

    python benchmarks/shear_speed_check.py [--jrc 14.62] [--normal-stress 1.9e6]
        [--displacement 2e-3] [--discs 400] [--speeds 0.2 0.1] [--seeds 0 1]

For each seed and speed, a fresh specimen (the same packing and trace: seeded) is
sheared; prints peak and residual shear stress, the peak's displacement, the largest
dilation, the final relative contact area and the final permeability, then for each
seed the relative change of each from one speed to the next (the permeability's as a
change of log10, as it moves by orders of magnitude), and CPU seconds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dem.lab.rough_shear import direct_shear_test, rough_joint_specimen
from dem.simulation import set_threads

KEYS = ("peak_shear_stress", "residual_shear_stress", "peak_displacement", "max_dilation", "contact_area_final",
        "permeability_final")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jrc", type=float, default=14.62)
    parser.add_argument("--normal-stress", type=float, default=1.9e6)
    parser.add_argument("--displacement", type=float, default=2e-3)
    parser.add_argument("--discs", type=int, default=400)
    parser.add_argument("--speeds", type=float, nargs="+", default=[0.2, 0.1])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--records", type=int, default=41)
    args = parser.parse_args(argv)
    set_threads(1)
    for seed in args.seeds:
        rows = []
        for speed in args.speeds:
            cpu = time.process_time()
            spec = rough_joint_specimen(jrc=args.jrc, n=args.discs, seed=seed)
            s = direct_shear_test(spec, args.normal_stress, args.displacement, speed=speed,
                                  records=args.records).summary()
            rows.append(s)
            print(f"seed {seed} speed {speed:g} m/s: " + ", ".join(f"{k} {s[k]:.4g}" for k in KEYS)
                  + f", cracks {s['n_cracks']}, {s['steps']} steps, {time.process_time() - cpu:.1f} s CPU", flush=True)
        for a, b, va, vb in zip(rows, rows[1:], args.speeds, args.speeds[1:]):
            change = {k: (b[k] - a[k]) / abs(a[k]) if a[k] else float("nan") for k in KEYS[:-1]}
            change["log10 permeability_final"] = np.log10(b["permeability_final"] / a["permeability_final"])
            print(f"seed {seed} {va:g} -> {vb:g} m/s: " + ", ".join(f"{k} {100 * v:+.1f} %" if "log10" not in k
                                                                  else f"{k} {v:+.2f}" for k, v in change.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
