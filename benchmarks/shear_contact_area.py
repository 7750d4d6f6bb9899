"""Contact area of paper 3's fracture against normal stress, mated and mismatched faces.

For each face model and disc count: the specimen (JRC 14.62, seed 0), closed under
1.9, 5, 10 and 20 MPa (``dem.lab.rough_shear.normal_load``, a fresh specimen each), and
printed: the relative and effective contact area (paper 3: 42.9 % at 1.9 MPa, over
80 % at 20 MPa), the active joints, and the closure, taken apart:

* ``grip``: the upper grip's displacement since creation (what a wall would measure);
* ``joint``: the fracture's own closure, the mean approach of the discs across it
  along the trace normal (``dem.lab.rough_shear.fracture_closure``), beside
  Barton-Bandis's closure of the same joint (JRC, JCS = UCS, initial aperture from
  Barton 1985);
* ``blocks``: grip minus joint, the rock's shortening between the grips and the
  fracture (elastic estimate ``sigma_n (1 - nu^2) h / E`` over the free height ``h``
  of both blocks);
* ``springs``: the mean closure ``U_n`` of the active joints, ``sigma / k_n`` of the
  joints that carry the load: ``sigma_n / (k_n A_eff)`` with ``A_eff`` the effective
  contact area (their sections over the length; printed beside it), at least
  ``sigma_n / k_n``, the floor a joint of paper 3's linear ``k_n`` cannot go below
  whatever its faces;
* ``gaps``: the mean sub-grid gap of the active joints (what they closed before they
  touched) and of all the first joints.

    NUMBA_NUM_THREADS=1 python benchmarks/shear_contact_area.py [--discs 400 1000] [--faces mated mismatched]
"""

import argparse
import time

import numpy as np

from dem.lab.rough_shear import (PAPER3_JRC, contact_areas, fracture_closure, fracture_forces, mean_closure,
                                  normal_load, rough_joint_specimen)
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
    print(f"Barton-Bandis: V_m {vm * 1e6:.1f} um, K_ni {kni / 1e9:.1f} GPa/m; closures in um")
    for n in args.discs:
        for faces in args.faces:
            for sigma in STRESSES:
                wall, cpu = time.perf_counter(), time.process_time()
                spec = rough_joint_specimen(GRANITE, jrc=PAPER3_JRC, n=n, seed=args.seed, faces=faces)
                y0 = spec.sim.x[spec.upper_grip, 1].mean()
                steps = normal_load(spec, sigma, max_updates=args.updates)
                grip = y0 - spec.sim.x[spec.upper_grip, 1].mean()
                joint = fracture_closure(spec)
                eff, rel = contact_areas(spec)
                sigma_now = fracture_forces(spec)[1] / (spec.length * spec.sim.thickness)
                j = spec.sim.joints()
                # Which of the first joints are active now (matched by pair: rows move).
                key = lambda p: np.sort(p, axis=1) @ np.array([len(spec.sim.x), 1])  # noqa: E731
                active_keys = key(j["pairs"][j["active"]])
                active_first = np.isin(key(spec.across_pairs), active_keys)
                gaps_active = spec.initial_gaps[active_first].mean() if active_first.any() else float("nan")
                bb, _, _ = barton_bandis_closure(sigma, PAPER3_JRC, GRANITE.lab["ucs"])
                lab = spec.material.lab
                r_max = spec.material.r_min * spec.material.radius_ratio
                free = spec.height - 2 * max(3 * r_max, spec.height / 6)  # both blocks between grips and trace
                blocks_elastic = sigma * (1 - lab["nu"] ** 2) * free / lab["E"]
                print(f"{n:5d} {faces:10s} {sigma / 1e6:5.1f} MPa: relative {100 * rel:5.1f} %  effective "
                      f"{100 * eff:5.1f} %  active {j['active'].sum():3d}/{len(j['active']):3d}  closure: grip "
                      f"{grip * 1e6:6.1f} = joint {joint * 1e6:6.1f} (Barton-Bandis {bb * 1e6:5.1f}) + blocks "
                      f"{(grip - joint) * 1e6:5.1f} (elastic {blocks_elastic * 1e6:4.1f}); springs "
                      f"{mean_closure(spec) * 1e6:5.1f} (sigma_n/(k_n A_eff) "
                      f"{sigma / (spec.joint['normal_stiffness'] * eff) * 1e6:5.1f}, "
                      f"sigma_n/k_n {sigma / spec.joint['normal_stiffness'] * 1e6:5.1f}),"
                      f" gaps {gaps_active * 1e6:5.1f} active / {spec.initial_gaps.mean() * 1e6:5.1f} all; "
                      f"{steps} steps ({sigma_now / 1e6:.2f} MPa)  "
                      f"cpu {time.process_time() - cpu:5.1f} s  wall {time.perf_counter() - wall:5.1f} s",
                      flush=True)


if __name__ == "__main__":
    main()
