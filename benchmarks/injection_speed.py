"""Cost of the coupled injection test: the fluid's share of the time and the DEM step
with and without the fluid.

    python benchmarks/injection_speed.py [--discs N] [--steps 5000]

Builds paper 2's injection model (the paper's radii, ~2100 discs at 50 m, or ``--discs``),
installs the stresses, then times ``--steps`` mechanical steps three ways on the same
state: the discs alone (servo walls only), coupled with the default settings (undrained
update every 5 steps, flow every 50), and the full base run's own timing split
(specimen, stress installation, injection, of which fluid).
"""

from __future__ import annotations

import argparse
import copy
import time

from dem.fluid.injection import injection_test


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None)
    parser.add_argument("--steps", type=int, default=5000)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    result = injection_test(n=args.discs, keep=True)
    total = time.perf_counter() - t0
    s = result.seconds
    pore = result.fluid
    sim = pore.sim
    print(f"base run: {pore.pores.n_discs} discs, {sim.steps} steps in all, {total:.1f} s "
          f"(specimen {s['specimen']:.1f}, stresses {s['install']:.1f}, injection {s['injection']:.1f}, "
          f"of which fluid {s['fluid']:.1f} s = {100 * s['fluid'] / s['injection']:.0f} %)")
    print(f"breakdown {result.breakdown_pressure / 1e6:.2f} MPa, {result.n_cracks} cracks, "
          f"fluid ledger {result.fluid_mass_error:.1e}, beta {result.fluid_stiffness_scale:.1f}")
    from dem.servo import ServoWall, run_with_servos

    servos = [ServoWall(w, 1e6, 50.0) for w in range(4)]
    alone = copy.deepcopy(sim)
    alone.external[:] = pore._force
    t = time.perf_counter()
    run_with_servos(alone, args.steps, servos, every=5)
    dry = (time.perf_counter() - t) / args.steps
    t = time.perf_counter()
    pore.advance(args.steps, servos)
    wet = (time.perf_counter() - t) / args.steps
    print(f"DEM step: {1e6 * dry:.0f} us alone, {1e6 * wet:.0f} us coupled "
          f"(fluid {100 * (1 - dry / wet):.0f} % of the coupled step)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
