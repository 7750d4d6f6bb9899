"""Fragments in the aperture: the fracture's permeability during shear with the
fragments as part of the aperture (rough_shear procedure 6) and as part of their
block's face (procedure 5), on the same states.

    NUMBA_NUM_THREADS=1 python benchmarks/shear_fragments.py [--stresses 10e6 20e6] [--discs 1000]
                                                            [--displacement 4e-3] [--records 41]
                                                            [--joint-friction 0.6]

For each normal stress (JRC 14.62, seed 0, faces mismatched below the discs, 0.2 m/s) it
runs :func:`dem.lab.rough_shear.direct_shear_test` and, at every record, turns the
aperture along the trace into a permeability twice:

* ``now``: :func:`dem.lab.rough_shear.joint_apertures` (procedure 6): the fragments
  (discs in neither block's bonded body) are grains in the aperture; the section past
  each is its two passages, under and over it, side by side
  (``(a_below^3 + a_above^3)^(1/3)``);
* ``before``: procedure 5's rule, kept here (:func:`apertures_fragments_as_faces`): every
  disc is part of the face of the block it came from, fragments included, so a grain
  of the upper block lying on the lower face closed the bin (aperture ``a_0``) whatever
  the opening above it.

Printed per record: shear displacement, dilation, cracks, fragments (how many lie where
the faces overlap, how many make their bin's narrowest section), closed bins (aperture
at or below the flow chain's residual 1 um) and the permeability by both rules; then
the largest and final permeability over the initial one.
"""

from __future__ import annotations

import os
import time

import numpy as np

import dem.lab.rough_shear as rs
from dem.lab.rough_shear import ZERO_STRESS_APERTURE
from dem.simulation import set_threads
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE, trace_permeability
from shear_high_stress import run as shear_run  # the same test with an observer at every record
from shear_high_stress import series_parser


def apertures_fragments_as_faces(spec, zero_stress_aperture=ZERO_STRESS_APERTURE):
    """Procedure 5's aperture (m) at the bins of :func:`dem.lab.rough_shear.joint_apertures`:
    every lower-block disc (fragments included) with its three nearest upper-block
    discs, ``max(a_0 + g_min, 0)`` per bin."""
    from scipy.spatial import cKDTree

    x, r = spec.sim.x, spec.sim.radius
    upper, lower = np.flatnonzero(spec.upper), np.flatnonzero(~spec.upper)
    k = min(3, len(upper))
    dist, near = cKDTree(x[upper]).query(x[lower], k=k)
    dist, near = dist.reshape(len(lower), k), upper[near.reshape(len(lower), k)]
    gap = (dist - r[lower, None] - r[near]).ravel()
    mid = (0.5 * (x[lower, None, 0] + x[near, 0])).ravel()
    if spec.subgrid is not None:
        half = np.minimum(r[lower, None], r[near]).ravel()
        gap = gap + spec.subgrid.gaps(mid, half, spec.shear_offset())
    offset = spec.shear_offset()
    start, stop = max(offset, 0.0), min(spec.length, spec.length + offset)
    covered = (mid >= start) & (mid <= stop)
    centres, which = rs.aperture_bins(spec, mid[covered], start, stop)
    smallest = np.full(len(centres), np.inf)
    np.minimum.at(smallest, which, gap[covered])
    full = np.isfinite(smallest)
    g = np.interp(centres, centres[full], smallest[full])
    return centres, np.maximum(zero_stress_aperture + g, 0.0)


def compare(spec, zero_stress_aperture=ZERO_STRESS_APERTURE):
    """One record: the permeability (m^2) by both rules, the closed bins' shares, and
    the fragments where the faces overlap and those that make their bin's narrowest
    section."""
    a_res = DEFAULT_RESIDUAL_APERTURE
    y = spec.trace_y
    out = {}
    for name, rule in (("now", rs.joint_apertures), ("before", apertures_fragments_as_faces)):
        xc, a = rule(spec, zero_stress_aperture)
        flow = trace_permeability(xc, a, y=y(xc), width=spec.sim.thickness)
        out[name] = flow.permeability
        out[f"closed_{name}"] = float(np.mean(a <= a_res))
        out[f"aperture_{name}"] = a
    out["x"] = xc
    s = rs.aperture_sections(spec, zero_stress_aperture)
    centres, which = rs.aperture_bins(spec, s.mid, s.start, s.stop)
    order = np.lexsort((s.gap, which))
    first = order[np.r_[True, np.diff(which[order]) != 0]]
    out["fragments"] = int(np.sum(s.fragment >= 0))
    out["narrowest_past_fragment"] = int(np.sum(s.fragment[first] >= 0))
    out["closed_past_fragment"] = int(np.sum((s.fragment[first] >= 0)
                                             & (zero_stress_aperture + s.gap[first] <= a_res)))
    out["fragments_all"] = int(rs.fragments(spec).sum())
    return out


def report(normal_stress, result, records, friction):
    r = result
    print(f"\n== {normal_stress / 1e6:g} MPa, joint friction {friction:g}: peak {r.peak_shear_stress / 1e6:.2f} MPa "
          f"at {r.displacement[r.peak_index] * 1e3:.2f} mm, dilation max {r.dilation.max() * 1e6:.0f} um, "
          f"cracks {r.n_tensile[-1]} tensile / {r.n_shear[-1]} shear")
    print(" u mm  dil um  cracks  frag (overlap, narrowest, closed)  closed % now/before   k now     k before")
    for k, rec in enumerate(records):
        print(f"{r.displacement[k] * 1e3:5.2f} {r.dilation[k] * 1e6:7.0f} {r.n_tensile[k] + r.n_shear[k]:6d}"
              f"  {rec['fragments_all']:4d} ({rec['fragments']:3d}, {rec['narrowest_past_fragment']:3d}, "
              f"{rec['closed_past_fragment']:3d})            {100 * rec['closed_now']:5.1f} / "
              f"{100 * rec['closed_before']:5.1f}     {rec['now']:9.2e} {rec['before']:9.2e}")
    for name in ("now", "before"):
        k = np.array([rec[name] for rec in records])
        print(f"  {name:6s}: k initial {k[0]:.2e} m^2, largest / initial {k.max() / k[0]:.2f} "
              f"(at {r.displacement[np.argmax(k)] * 1e3:.2f} mm), final / initial {k[-1] / k[0]:.2f}")


def main(argv=None) -> int:
    args = series_parser(__doc__.splitlines()[0]).parse_args(argv)
    set_threads(1)
    for sigma in args.stresses:
        cpu = time.process_time()
        _, result, records = shear_run(sigma, args.discs, args.displacement, args.records,
                                       joint_friction=args.joint_friction, observe=compare)
        report(sigma, result, records, args.joint_friction)
        print(f"({time.process_time() - cpu:.0f} s CPU)", flush=True)
    os.system("uptime")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
