"""CPU cost of the rough-fracture direct shear (dem.lab.rough_shear) on one core, and its
extrapolation to paper 3's 34,222 discs.

    python benchmarks/shear_cost.py [--discs 400 1000] [--displacement 0.5e-3]

For each disc count: CPU seconds (``time.process_time``) of the specimen (packing,
bonding, release) and of the shear per mm (JRC 14.62, 1.9 MPa, 0.2 m/s), steps per mm
and microseconds per disc-step.  The extrapolation: the cost of a step grows as the
disc count ``N`` and the steps per mm as ``1 / dt ~ 1 / r ~ sqrt(N)`` (the box's size
fixed), so the cost per mm as ``N^1.5``: an estimate from the largest count run, not
a measurement.
"""

from __future__ import annotations

import argparse
import time

from dem.lab.rough_shear import direct_shear_test, rough_joint_specimen
from dem.simulation import set_threads

PAPER_DISCS = 34_222


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, nargs="+", default=[400, 1000])
    parser.add_argument("--displacement", type=float, default=0.5e-3)
    args = parser.parse_args(argv)
    set_threads(1)
    for n in args.discs:
        cpu = time.process_time()
        spec = rough_joint_specimen(jrc=14.62, n=n)
        made = time.process_time() - cpu
        r = direct_shear_test(spec, 1.9e6, args.displacement, records=6)
        per_mm = r.seconds * 1e-3 / args.displacement
        discs = len(spec.sim.x)
        per_step = r.seconds / r.steps / discs * 1e6
        print(f"{discs} discs: specimen {made:.1f} s CPU; shear {per_mm:.1f} s CPU per mm "
              f"({r.steps * 1e-3 / args.displacement:.0f} steps per mm, {per_step:.3f} us per disc-step); "
              f"{PAPER_DISCS} discs estimated {per_mm * (PAPER_DISCS / discs) ** 1.5 / 3600:.1f} h per mm", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
