"""Why does ``install_stress`` stall on some packings?  Its rounds, one line each.

    NUMBA_NUM_THREADS=1 python benchmarks/genesis_stall.py [--material limestone] [--seeds 0 1 2 3]
                                                           [--discs 400] [--size 0.07 0.038]
                                                           [--steps-per-stage 800 1500] [--trace]

Packs ``--discs`` discs of the material in a ``--size`` box (m) as ``dem.genesis.
rectangular_sample`` does, with the packing modulus frictionless (as the lab's
specimens), for each seed and number of growth steps per stage (the lab uses 800,
``rectangular_sample``'s default is 1500), and prints whether the stress was installed,
the steps and the four walls over the target.  With ``--trace``, every round's box
stresses over the target (``sigma_xx``, ``sigma_yy``), the four walls and the number of
touching pairs, for the packings that did not install.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import dem.genesis as genesis
from dem.contact import LinearContact
from dem.materials import preset
from dem.servo import ServoWall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--material", default="limestone")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3])
    parser.add_argument("--discs", type=int, default=400)
    parser.add_argument("--size", nargs=2, type=float, default=[0.07, 0.038])
    parser.add_argument("--steps-per-stage", nargs="+", type=int, default=[800, 1500])
    parser.add_argument("--trace", action="store_true")
    args = parser.parse_args()
    m = preset(args.material)
    density, r0, ratio, porosity, modulus, stress = m.packing_key()
    width, height = args.size
    r_min = r0 * np.sqrt(m.discs_in(width * height) / args.discs)
    contact = LinearContact(modulus, modulus, friction=0.0, damping_ratio=0.3)
    rounds = []
    box_stress = genesis._box_stress

    def logged(sim, w, h):
        sigma, stiffness = box_stress(sim, w, h)
        walls = [ServoWall(k, stress, (h, h, w, w)[k]).stress(sim) / stress for k in range(4)]
        _, _, overlap = sim.listed_pairs()
        rounds.append((sigma / stress, walls, int(np.sum(overlap > 0))))
        return sigma, stiffness

    genesis._box_stress = logged
    print(f"load {os.getloadavg()[0]:.2f}; {args.material}, {args.discs} discs asked, box {width} x {height} m, "
          f"E_c {modulus:.3g} Pa, stress {stress:.3g} Pa")
    for steps_per_stage in args.steps_per_stage:
        for seed in args.seeds:
            rounds.clear()
            c0 = time.process_time()
            s = genesis.rectangular_sample(width, height, r_min, ratio, porosity, contact=contact, density=density,
                                           confining_stress=stress, seed=seed, steps_per_stage=steps_per_stage)
            walls = np.round(rounds[-1][1], 3)
            print(f"growth {steps_per_stage} steps/stage seed {seed}: {len(s.radius)} discs, installed {s.installed}, "
                  f"{len(rounds)} rounds, {s.steps} steps, last walls / target {walls}, cpu "
                  f"{time.process_time() - c0:.1f} s", flush=True)
            if args.trace and not s.installed:
                for k, (sigma, walls, touching) in enumerate(rounds):
                    print(f"   round {k:3d}: sigma_xx, sigma_yy / target {sigma[0]:7.3f} {sigma[1]:7.3f}  walls "
                          f"{np.array2string(np.array(walls), precision=3)}  touching pairs {touching}")


if __name__ == "__main__":
    main()
