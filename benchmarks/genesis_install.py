"""Does genesis install its stress at every size?  Walls against the target, steps, seconds.

    NUMBA_NUM_THREADS=1 python benchmarks/genesis_install.py [--materials coal granite limestone]
                                                             [--discs 300 1000 3500] [--seed 0]

For each preset and disc count it packs the preset's uniaxial sample the way the lab's
specimens do (:func:`dem.lab.specimens._packing`: packing modulus, genesis stress,
frictionless, 800 steps per growth stage) and prints the four walls' stresses over the
target, whether all four are within ``dem.genesis.INSTALL_TOLERANCE`` (5 %), the porosity,
the steps after growth (the installation by scaling) and the CPU and wall
seconds of the whole genesis.  The issue: before the installation by scaling the
1382-disc limestone (its own radii) ended 40 servo stages with its walls at 0.07-0.98
of the target.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from dem.genesis import INSTALL_TOLERANCE
from dem.lab.specimens import _packing
from dem.materials import preset
from dem.servo import ServoWall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--materials", nargs="+", default=["coal", "granite", "limestone"])
    parser.add_argument("--discs", nargs="+", type=int, default=[300, 1000, 3500])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}")
    print(f"{'material':10s} {'discs':>6s} {'walls / target':>28s} {'ok':>3s} {'porosity':>8s} {'steps':>7s} "
          f"{'cpu s':>6s} {'wall s':>6s}")
    for name in args.materials:
        for n in args.discs:
            m = preset(name).scaled(n=n)
            c0, w0 = time.process_time(), time.perf_counter()
            sample = _packing(m, *m.uniaxial_size, args.seed, 1.0)
            cpu, wall = time.process_time() - c0, time.perf_counter() - w0
            walls = _wall_stresses(sample, m)
            ok = bool(np.all(np.abs(walls - 1) <= INSTALL_TOLERANCE))
            print(f"{name:10s} {len(sample.radius):6d} {np.array2string(walls, precision=3):>28s} {'yes' if ok else 'NO':>3s} "
                  f"{sample.porosity:8.4f} {sample.steps:7d} {cpu:6.1f} {wall:6.1f}", flush=True)


def _wall_stresses(sample, material) -> np.ndarray:
    """The four walls' stresses over the target, from the sample's end state (the
    overlaps of the discs with the box's sides, the packing contact modulus)."""
    from dem.contact import LinearContact
    from dem.simulation import Simulation, Walls

    modulus = material.packing_key()[4]
    sim = Simulation(sample.position, sample.radius, LinearContact(modulus, modulus, 0.0),
                     walls=Walls.box(sample.width, sample.height), overlap_tolerance=np.inf)
    lengths = (sample.height, sample.height, sample.width, sample.width)
    return np.array([ServoWall(k, material.genesis_stress, lengths[k]).stress(sim) for k in range(4)]) / \
        material.genesis_stress


if __name__ == "__main__":
    main()
