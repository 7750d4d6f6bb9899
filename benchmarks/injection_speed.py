"""Cost of the coupled injection test on one core: the base run's time split, the
fluid's share, and the DEM step with and without the fluid.

    python benchmarks/injection_speed.py [--discs N] [--steps 5000] [--threads 1]

Builds paper 2's injection model (the paper's radii, ~2100 discs at 50 m, or ``--discs``)
and runs the base case (s1 9.36, s2 7.2, P0 4 MPa, 8.676 m^3/h for 400 s).  Prints CPU
seconds (``time.process_time``: what one core spends, whatever the machine's load) and
wall seconds of the specimen, the installation of the stresses and the injection, and
the fluid's share of the injection.  Then times ``--steps`` more mechanical steps from
the final state twice: the discs alone (servo walls, the fluid's last forces frozen)
and coupled (undrained update every 5 steps, flow every 50).
"""

from __future__ import annotations

import argparse
import copy
import time

from dem.lab.injection import injection_test
from dem.simulation import set_threads


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)
    set_threads(args.threads)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = injection_test(n=args.discs, keep=True)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    s = result.seconds
    pore = result.fluid
    sim = pore.sim
    print(f"base run: {pore.pores.n_discs} discs, {sim.steps} mechanical steps, {cpu:.1f} s CPU ({wall:.1f} s wall: "
          f"specimen {s['specimen']:.1f}, stresses {s['install']:.1f}, injection {s['injection']:.1f}, "
          f"of which fluid {s['fluid']:.1f} = {100 * s['fluid'] / s['injection']:.0f} %)")
    print(f"breakdown {result.breakdown_pressure / 1e6:.2f} MPa (broke down: {result.broke_down}), "
          f"{result.n_cracks} cracks, half-length {result.fracture_half_length:.1f} m at {result.fracture_angle:.0f} deg, "
          f"fluid ledger {result.fluid_mass_error:.1e}, beta {result.fluid_stiffness_scale:.1f}")
    from dem.servo import ServoWall

    servos = [ServoWall(w, 1e6, 50.0) for w in range(4)]
    alone = copy.deepcopy(sim)
    t = time.process_time()
    done = 0
    while done < args.steps:  # the same servo cadence as the coupled run
        alone.run(25)
        for servo in servos:
            servo.update(alone, 25)
        done += 25
    dry = (time.process_time() - t) / done
    t = time.process_time()
    pore.advance(args.steps, servos)
    wet = (time.process_time() - t) / args.steps
    print(f"DEM step (CPU, {args.threads} thread): {1e6 * dry:.0f} us alone, {1e6 * wet:.0f} us coupled "
          f"(the fluid {100 * (1 - dry / wet):.0f} % of the coupled step)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
