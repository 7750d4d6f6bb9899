"""Rough-fracture direct shear (dem.lab.rough_shear) against Barton's criterion and paper 3.

    python benchmarks/shear_barton.py [--jrc 14.62] [--stresses 1.9e6 10e6]
        [--displacement 2e-3] [--discs 400] [--seed 0] [--speed 0.2] [--faces mated mismatched]

For each normal stress: the peak shear stress beside Barton's
``sigma_n tan(phi_r + JRC log10(JCS / sigma_n))`` with JCS the preset's UCS (the
calibration's target, paper 3's Table 5: 184.91 MPa) and ``phi_r = atan(mu)`` of the
joint friction; the relative contact area before shear (paper 3: 42.9 % at 1.9 MPa);
the permeability before shear, at its largest and at the end, and the cracks.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dem.materials import GRANITE
from dem.lab.rough_shear import PAPER3_JOINT, direct_shear_test, rough_joint_specimen
from dem.shear_theory import barton_peak_shear
from dem.simulation import set_threads


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jrc", type=float, default=14.62)
    parser.add_argument("--stresses", type=float, nargs="+", default=[1.9e6, 10e6])
    parser.add_argument("--displacement", type=float, default=2e-3)
    parser.add_argument("--discs", type=int, default=400)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--speed", type=float, default=0.2)
    parser.add_argument("--faces", nargs="+", default=["mismatched"], choices=["mated", "mismatched"])
    args = parser.parse_args(argv)
    set_threads(1)
    jcs = GRANITE.lab["ucs"]
    phi_r = np.degrees(np.arctan(PAPER3_JOINT["friction"]))
    for faces, sigma in ((f, s) for f in args.faces for s in args.stresses):
        cpu = time.process_time()
        spec = rough_joint_specimen(jrc=args.jrc, n=args.discs, seed=args.seed, faces=faces)
        r = direct_shear_test(spec, sigma, args.displacement, speed=args.speed, records=41)
        s = r.summary()
        barton = barton_peak_shear(sigma, spec.jrc, jcs, phi_r)
        peak, residual = s["peak_shear_stress"], s["residual_shear_stress"]
        print(f"{faces}: sigma_n {sigma / 1e6:g} MPa, JRC {spec.jrc:.2f}, {s['discs']} discs: "
              f"peak {peak / 1e6:.3f} MPa "
              f"at {s['peak_displacement'] * 1e3:.2f} mm (Barton {barton / 1e6:.3f} MPa, "
              f"{100 * (peak / barton - 1):+.0f} %), residual {residual / 1e6:.3f} MPa "
              f"(sigma_n mu {sigma * PAPER3_JOINT['friction'] / 1e6:.3f}), "
              f"max dilation {s['max_dilation'] * 1e3:.3f} mm; "
              f"relative contact {100 * s['contact_area_initial']:.1f} % -> {100 * s['contact_area_final']:.1f} %; "
              f"permeability {s['permeability_initial']:.2e} -> max {s['permeability_max']:.2e} -> "
              f"{s['permeability_final']:.2e} m^2; cracks {s['n_cracks']} ({s['n_tensile']} tensile); "
              f"{time.process_time() - cpu:.1f} s CPU", flush=True)
        u = r.displacement * 1e3
        print("  u (mm)      " + " ".join(f"{v:8.2f}" for v in u[::4]))
        print("  tau (MPa)   " + " ".join(f"{v:8.3f}" for v in r.shear_stress[::4] / 1e6))
        print("  dil (mm)    " + " ".join(f"{v:8.3f}" for v in r.dilation[::4] * 1e3))
        print("  contact %   " + " ".join(f"{v:8.1f}" for v in 100 * r.relative_contact[::4]))
        print("  k (m^2)     " + " ".join(f"{v:8.1e}" for v in r.permeability[::4]))
        print("  cracks      " + " ".join(f"{v:8d}" for v in (r.n_tensile + r.n_shear)[::4]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
