"""Where a full-size hollow-cylinder run spends its seconds.

    NUMBA_NUM_THREADS=1 python benchmarks/hollow_cost.py [--discs N] [--seed 0] [--no-ucs]
                                                         [--max-pressure 60e6]

Runs ``dem.lab.hollow.hollow_cylinder_test`` (the default resolution unless ``--discs``)
with timers wrapped round its parts and prints CPU seconds (``time.process_time``) per
part beside the wall-clock total and the load:

* ``dem``: the discs' mechanical steps (``Simulation.run``, inside the coupling too);
* ``flow``: the flow steps (pore network rebuilt or reused, one implicit flow solve:
  ``PoreFluid.update``, less its ``dem`` share, which is none);
* ``undrained``: the short coupling steps between flow steps (``PoreFluid.relax``);
* ``records``: the stage-end records (measurement circles, the network's permeability,
  hoop force across radial cuts);
* ``specimen``: packing, carving, bonding, release; ``ucs``: the uniaxial test.

Also the mechanical steps run per stage kind (rise, the paper's stages), which is what
the schedule costs.
"""

from __future__ import annotations

import argparse
import os
import time
from collections import defaultdict

import dem.lab.hollow as hollow
import dem.lab.run as lab_run
from dem.fluid.coupling import PoreFluid
from dem.simulation import Simulation

CPU = defaultdict(float)


def timed(owner, name, part, whole=False):
    """Wrap ``owner.name`` so that its CPU seconds add up in CPU[part]; nested timed
    parts count as theirs (the innermost wins), except inside a ``whole`` part (the
    specimen, the UCS test), which counts all its seconds as its own."""
    original = getattr(owner, name)
    stack = timed.stack

    def wrapper(*args, **kwargs):
        if timed.inside_whole:
            return original(*args, **kwargs)
        t0 = time.process_time()
        timed.inside_whole = whole
        stack.append(0.0)
        try:
            return original(*args, **kwargs)
        finally:
            timed.inside_whole = False
            inner = stack.pop()
            spent = time.process_time() - t0
            CPU[part] += spent - inner
            if stack:
                stack[-1] += spent
    setattr(owner, name, wrapper)


timed.stack = []
timed.inside_whole = False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the test's default)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-ucs", action="store_true")
    parser.add_argument("--max-pressure", type=float, default=60e6)
    args = parser.parse_args()
    timed(Simulation, "run", "dem")
    timed(PoreFluid, "update", "flow")
    timed(PoreFluid, "relax", "undrained")
    for name in ("network_permeability", "hoop_force", "_pore_pressure_integral", "_cavity_inflow"):
        timed(hollow, name, "records")
    timed(hollow._Circles, "effective", "records")
    timed(hollow._Circles, "pore_pressure", "records")
    timed(hollow, "_annulus", "specimen", whole=True)
    timed(lab_run, "run_lab_test", "ucs", whole=True)
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}",
          flush=True)
    c0, w0 = time.process_time(), time.perf_counter()
    r = hollow.hollow_cylinder_test("limestone", n=args.discs, seed=args.seed, measure_ucs=not args.no_ucs,
                                    schedule=hollow.paper_schedule(max_pressure=args.max_pressure))
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    print(f"{r.n_discs} discs, {r.n_bonds} bonds; first crack {r.first_crack_pressure / 1e6:.2f} MPa at r "
          f"{r.first_crack_radius * 1e3:.2f} mm; failure {r.failure_pressure / 1e6:.2f} MPa ({r.failure_reason}); "
          f"UCS {r.ucs / 1e6:.2f} MPa")
    print(f"stages run {len(r.pressure)}; mechanical steps {r.mechanical_steps}")
    print(f"CPU s total {cpu:.0f} (wall-clock {wall:.0f} s, load now {os.getloadavg()[0]:.2f}); seconds (wall) "
          f"{ {k: round(v) for k, v in r.seconds.items()} }")
    for part, seconds in sorted(CPU.items(), key=lambda kv: -kv[1]):
        print(f"   {part:>10}: {seconds:7.1f} CPU s ({seconds / cpu:.0%})")
    print(f"   {'other':>10}: {cpu - sum(CPU.values()):7.1f} CPU s")


if __name__ == "__main__":
    main()
