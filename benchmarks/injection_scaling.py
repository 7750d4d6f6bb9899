"""Is the injection test's time scaling harmless?  Breakdown pressure against the time
scale S and the fluid-stiffness scale beta (dem.lab.injection's docstring).

    python benchmarks/injection_scaling.py [--discs N] [--time-scale S] [--seeds 0 1]

Runs paper 2's base case (s1 9.36, s2 7.2, P0 4 MPa, 8.676 m^3/h for 400 s) at S / 3, S and
3 S, and at beta x 3, and prints the breakdown pressure and the propagation pressure
(:class:`dem.lab.injection.PropagationWatch`) of each beside the reference run (S / 3:
the slowest, most nearly quasi-static) and the relative changes.  The issue's check:
less than 5 % between S / 3 and S.

Measured under injection procedure 7 at the paper's radii (2127 / 2125 discs), 400 s,
seeds 0 and 1 (``--seeds 0 1``; 430 CPU s for the eight runs, one thread, load 4.5-5.2
on two cores); against S / 3 = 33.3:

======  ============  ===========  =======  ===========  =======  ======  ======
seed    run           Pb MPa       change   Pp MPa       change   L m     CPU s
======  ============  ===========  =======  ===========  =======  ======  ======
0       S / 3 (33.3)  11.685       0        13.297       0        14.1    103
0       S (100)       11.887       +1.7 %   14.196       +6.8 %   21.0    42
0       3 S (300)     12.362       +5.8 %   15.824       +19.0 %  20.6    18
0       S, beta x 3   11.905       +1.9 %   14.250       +7.2 %   21.0    55
1       S / 3 (33.3)  13.402       0        13.866       0        23.7    96
1       S (100)       13.827       +3.2 %   14.792       +6.7 %   25.2    46
1       3 S (300)     14.289       +6.6 %   16.730       +20.7 %  24.6    22
1       S, beta x 3   13.834       +3.2 %   14.952       +7.8 %   25.4    47
======  ============  ===========  =======  ===========  =======  ======  ======

The breakdown pressure passes the issue's check (+1.7 / +3.2 % from S / 3 to S); the
fluid's stiffness scale does not move it (beta x 3: +0.2 / +0.05 % on S).  The
propagation pressure fails it at the default (+6.8 / +6.7 %; ``benchmarks/injection_breakdown.py``
reads +6.8 / +7.6 % from S 33.0, not 33.3): it needs S 33, or S' 33
while the fracture grows (``propagation_time_scale``,
``benchmarks/injection_adaptive_scale.py``).  (Under procedure 5, 300 discs: Pb +0.2 %
from S 33 to 100, -5 % for beta x 3.)  The half-lengths are procedure 7's (a wing not
grown yet counts 0).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from dem.lab.injection import injection_test


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the paper's radii)")
    parser.add_argument("--time-scale", type=float, default=100.0)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--time", type=float, default=400.0, help="field injection time, s (paper: 400)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    S = args.time_scale
    rows = []
    for seed in args.seeds:
        base = base_p = None
        for label, scale, beta_factor in (("S/3", S / 3, 1.0), ("S", S, 1.0), ("3 S", 3 * S, 1.0),
                                          ("S, beta x 3", S, 3.0)):
            t0, cpu = time.perf_counter(), time.process_time()
            kwargs = dict(n=args.discs, time_scale=scale, seed=seed, injection_time=args.time)
            if beta_factor != 1.0:
                kwargs["fluid_stiffness_scale"] = beta_factor * base_beta
            result = injection_test(**kwargs)
            if base is None:
                base, base_beta = result.breakdown_pressure, result.fluid_stiffness_scale
                base_p = result.propagation_pressure
            rows.append(dict(seed=seed, run=label, time_scale=scale, beta=result.fluid_stiffness_scale,
                             breakdown_pressure=result.breakdown_pressure, broke_down=result.broke_down,
                             change=result.breakdown_pressure / base - 1.0, half_length=result.fracture_half_length,
                             propagation_pressure=result.propagation_pressure,
                             propagation_change=result.propagation_pressure / base_p - 1.0,
                             seconds=time.perf_counter() - t0, cpu_seconds=time.process_time() - cpu))
            r = rows[-1]
            print(f"seed {seed}  {label:12s} S {scale:7.1f}  beta {r['beta']:7.1f}  Pb {r['breakdown_pressure'] / 1e6:7.3f} MPa"
                  f"  ({100 * r['change']:+.1f} % vs S/3)  Pp {r['propagation_pressure'] / 1e6:7.3f} MPa "
                  f"({100 * r['propagation_change']:+.1f} %)  L {r['half_length']:.1f} m  {r['seconds']:.0f} s wall, "
                  f"{r['cpu_seconds']:.0f} CPU s", flush=True)
    if args.json:
        print(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
