"""Contact area of paper 3's fracture against normal stress, mated and mismatched faces.

For each face model and disc count: the specimen (JRC 14.62, seed 0), closed under
1.9, 5, 10 and 20 MPa (``dem.lab.rough_shear.normal_load``, a fresh specimen each), and
printed: the relative and effective contact area (paper 3: 42.9 % at 1.9 MPa, over
80 % at 20 MPa), the active joints, the upper grip's closure since creation, and
Barton-Bandis's closure of the same joint (JRC, JCS = UCS, initial aperture from
Barton 1985) for comparison.

    NUMBA_NUM_THREADS=1 python benchmarks/shear_contact_area.py [--discs 400 1000] [--faces mated mismatched]
"""

import argparse
import time

import numpy as np

from dem.lab.rough_shear import PAPER3_JRC, contact_areas, fracture_forces, normal_load, rough_joint_specimen
from dem.materials import GRANITE

STRESSES = (1.9e6, 5e6, 10e6, 20e6)


def barton_bandis_closure(sigma, jrc, jcs):
    """Barton-Bandis closure (m) at ``sigma`` (Pa) of a fresh joint (Barton et al. 1985):
    initial aperture ``E0 = JRC / 5 (0.2 sigma_c / JCS - 0.1)`` mm (sigma_c = JCS),
    ``K_ni = -7.15 + 1.75 JRC + 0.02 JCS / E0`` MPa/mm, ``V_m = -0.1032 - 0.0074 JRC +
    1.135 (JCS / E0)^-0.251`` mm, ``dV = sigma V_m / (K_ni V_m + sigma)``."""
    jcs_mpa, s = jcs / 1e6, sigma / 1e6
    e0 = jrc / 5 * (0.2 - 0.1)
    kni = -7.15 + 1.75 * jrc + 0.02 * jcs_mpa / e0
    vm = -0.1032 - 0.0074 * jrc + 1.135 * (jcs_mpa / e0) ** -0.251
    return s * vm / (kni * vm + s) * 1e-3, vm * 1e-3, kni * 1e9


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--discs", type=int, nargs="+", default=[400, 1000])
    parser.add_argument("--faces", nargs="+", default=["mated", "mismatched"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--updates", type=int, default=400)
    args = parser.parse_args()
    _, vm, kni = barton_bandis_closure(1e6, PAPER3_JRC, GRANITE.lab["ucs"])
    print(f"Barton-Bandis: V_m {vm * 1e6:.1f} um, K_ni {kni / 1e9:.1f} GPa/m")
    for n in args.discs:
        for faces in args.faces:
            for sigma in STRESSES:
                wall, cpu = time.perf_counter(), time.process_time()
                spec = rough_joint_specimen(GRANITE, jrc=PAPER3_JRC, n=n, seed=args.seed, faces=faces)
                y0 = spec.sim.x[spec.upper_grip, 1].mean()
                steps = normal_load(spec, sigma, max_updates=args.updates)
                closure = y0 - spec.sim.x[spec.upper_grip, 1].mean()
                eff, rel = contact_areas(spec)
                sigma_now = fracture_forces(spec)[1] / (spec.length * spec.sim.thickness)
                j = spec.sim.joints()
                bb, _, _ = barton_bandis_closure(sigma, PAPER3_JRC, GRANITE.lab["ucs"])
                print(f"{n:5d} {faces:10s} {sigma / 1e6:5.1f} MPa: relative {100 * rel:5.1f} %  effective "
                      f"{100 * eff:5.1f} %  active {j['active'].sum():3d}/{len(j['active']):3d}  closure "
                      f"{closure * 1e6:6.1f} um (Barton-Bandis {bb * 1e6:5.1f})  {steps} steps "
                      f"({sigma_now / 1e6:.2f} MPa)  "
                      f"cpu {time.process_time() - cpu:5.1f} s  wall {time.perf_counter() - wall:5.1f} s",
                      flush=True)


if __name__ == "__main__":
    main()
