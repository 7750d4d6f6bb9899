"""The fracture's permeability during shear under the linear and the hyperbolic closure
law of a pressing pair's aperture, on the same states (issue 11, paper 3's stages).

    NUMBA_NUM_THREADS=1 python benchmarks/shear_closure_law.py [--stresses 1.9e6 5e6 10e6 20e6]
                                                              [--discs 1000] [--seed 0]
                                                              [--displacement 4e-3] [--records 41]
                                                              [--save PREFIX]

For each normal stress (JRC 14.62, faces mismatched below the discs, 0.2 m/s: the
settings of ``benchmarks/shear_high_stress.py``) it runs one
:func:`dem.lab.rough_shear.direct_shear_test` and, at every record, turns the aperture
along the trace into a permeability under both laws of
:func:`dem.lab.rough_shear.contact_aperture` (an observer: no second run):

* ``linear``: a pressing pair's aperture ``max(a_0 - c, 0)`` (``c = -g`` its closure),
  closed bins floored at the chain's residual 1 um;
* ``hyperbolic``: ``a_0^2 / (a_0 + c)`` (Bandis et al. 1983's hyperbola with ``K_ni =
  k_n``, ``V_m = a_0``);
* ``hyp_joint`` (a diagnostic): the hyperbolic law with ``c`` the smooth joint's own
  spring closure ``U_n`` where a section's two discs hold a pressing joint
  (:func:`apertures_joint_closure`).

Printed per record: shear displacement, dilation, relative contact, closed bins (at or
below the residual aperture) and k / k0 under each law; then per stress k0 (the
fracture's ``a_h^2 / 12`` and the core's ``a_h^3 / (12 D)``, D = 38 mm), the largest k
/ k0 after 0.1 mm of shear and where, k / k0 at the end, and the stage: "only falls"
(largest k / k0 <= 1.1 after 0.1 mm of shear) or "rises >= 5x then falls below k0" (paper 3: the first at >= 10
MPa, the second at <= 5 MPa), else "neither".

It also checks what ``c`` is: for every active smooth joint, the closure ``-g`` that
the aperture uses (:func:`dem.lab.rough_shear.pair_gaps`: the discs' overlap along their
line of centres plus the faces' sub-grid gap at the current shear offset) against the
joint's own spring closure ``U_n`` (``F_n = k_n A U_n``), as the median and the 90th
percentile of ``|-g - U_n|`` over the joints that press, beside their median ``U_n``.

``--save PREFIX`` writes every record's figures as JSON lines (``PREFIX-<stress>MPa-seed<s>.jsonl``).

Measured (Dec 2026; one thread, load 6-9 on two shared cores; 166-189 CPU s a run:
specimen, loading, 4 mm and the three evaluations at 41 records), 930 discs on seed 0,
943 on seed 1, JRC 14.62, 4 mm: ``k / k0`` largest after 0.1 mm (at mm), at the end,
smallest; linear -> hyperbolic (-> hyperbolic on ``U_n``), and the stage of each::

    MPa seed  largest                      end                 smallest            k0 m^2 lin -> hyp
    1.9  0    51.6@4.0 -> 6.91@4.0 (8.74)  51.6 -> 6.91 (8.74)  0.65 -> 0.10 (0.14)  4.16e-13 -> 3.63e-12
    1.9  1    0.44@2.6 -> 0.08@2.6 (0.19)  0.27 -> 0.06 (0.10)  0.09 -> 0.02 (0.06)  2.09e-12 -> 1.23e-11
    5    0    34.4@4.0 -> 7.83@4.0 (1.73)  34.4 -> 7.83 (0.96)  0.62 -> 0.18 (0.27)  2.76e-13 -> 1.35e-12
    5    1    1.53@4.0 -> 0.21@4.0 (0.45)  1.53 -> 0.21 (0.45)  0.48 -> 0.07 (0.16)  3.75e-13 -> 2.74e-12
    10   0    3.93@3.8 -> 0.89@2.4 (1.28)  2.98 -> 0.67 (0.97)  1.00 -> 0.31 (0.43)  1.44e-13 -> 6.41e-13
    10   1    1.99@3.9 -> 0.38@3.9 (0.69)  1.99 -> 0.38 (0.69)  0.96 -> 0.21 (0.39)  1.60e-13 -> 8.32e-13
    20   0    3.25@2.7 -> 1.48@2.7 (2.04)  2.42 -> 1.17 (1.61)  1.00 -> 0.68 (0.83)  1.14e-13 -> 2.55e-13
    20   1    1.86@4.0 -> 0.69@4.0 (1.03)  1.86 -> 0.69 (1.03)  1.00 -> 0.53 (0.70)  1.06e-13 -> 2.87e-13

Stages: "rises >= 5x then falls below k0" in no run under any law.  "Only falls":
linear 1 run of 8 (1.9 MPa seed 1), hyperbolic 5 of 8 (1.9 / 5 MPa seed 1, 10 MPa both
seeds, 20 MPa seed 1), hyperbolic on ``U_n`` 4 of 8 (the seed-1 runs).  The core's k0
(``a_h^3 / (12 D)``, D = 38 mm; paper 3: 1e-12 .. 1e-16 m^2), linear -> hyperbolic:
2.4e-17 -> 6.3e-16, 1.3e-17 -> 1.4e-16, 5.0e-18 -> 4.7e-17, 3.5e-18 -> 1.2e-17 m^2 at
1.9 / 5 / 10 / 20 MPa on seed 0; 2.7e-16 -> 3.9e-15, 2.1e-17 -> 4.1e-16, 5.8e-18 ->
6.9e-17, 3.2e-18 -> 1.4e-17 on seed 1.  Bins closed after the normal load, linear /
hyperbolic: 20 / 0, 32 / 0, 63 / 0, 78 / 7 % (seed 0), 7 / 0, 32 / 0, 54 / 2, 80 / 12 %
(seed 1).  ``|c - U_n|`` median 7-16 um after the load (median ``U_n`` 11-56 um), 26-700 um at
the records of the shear (170-330 um over a run): the pairs' geometric closure is not
the joints' closure once they slide.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import replace

import numpy as np

import dem.lab.rough_shear as rs
from dem.lab.rough_shear import PAPER3_CORE_WIDTH, ZERO_STRESS_APERTURE
from dem.simulation import set_threads
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE, core_permeability, trace_permeability
from shear_high_stress import run as shear_run  # the same test with an observer at every record
from shear_high_stress import series_parser


def closure_check(spec):
    """``(median |-g - U_n|, 90th percentile, median U_n)`` (m) over the active smooth
    joints that press (``U_n > 0``), ``g`` the gap of :func:`dem.lab.rough_shear.pair_gaps`."""
    j = spec.sim.joints()
    on = j["active"] & (j["closure"] > 0)
    if not on.any():
        return (float("nan"),) * 3
    i, k = j["pairs"][on].T
    c = -rs.pair_gaps(spec, i, k)
    diff = np.abs(c - j["closure"][on])
    return float(np.median(diff)), float(np.percentile(diff, 90)), float(np.median(j["closure"][on]))


def apertures_joint_closure(spec, zero_stress_aperture=ZERO_STRESS_APERTURE):
    """The hyperbolic law's bins with ``c`` the joint's own spring closure: as
    :func:`dem.lab.rough_shear.joint_apertures` (``"hyperbolic"``), but a section
    between the faces whose two discs hold an active, pressing smooth joint takes ``g =
    -U_n`` (so ``k_n c`` is the joint's stress ``F_n / A`` exactly) instead of the
    discs' geometric gap.  A diagnostic of how much the choice of ``c`` matters."""
    law = "hyperbolic"
    s = rs.aperture_sections(spec, zero_stress_aperture, law)
    j = spec.sim.joints()
    on = j["active"] & (j["closure"] > 0)
    closure = {}
    for (a, b), c in zip(j["pairs"][on], j["closure"][on]):
        closure[(min(a, b), max(a, b))] = c
    gap = s.gap.copy()
    for n in np.flatnonzero(s.lower >= 0):
        key = (min(s.lower[n], s.upper[n]), max(s.lower[n], s.upper[n]))
        if key in closure:
            gap[n] = -closure[key]
    return rs.binned_apertures(spec, replace(s, gap=gap), zero_stress_aperture, law)


#: The variants evaluated at every record: the two laws of ``joint_apertures`` and the
#: hyperbolic law on the joints' own closure (:func:`apertures_joint_closure`).
VARIANTS = {"linear": lambda spec, a0: rs.joint_apertures(spec, a0, "linear"),
            "hyperbolic": lambda spec, a0: rs.joint_apertures(spec, a0, "hyperbolic"),
            "hyp_joint": apertures_joint_closure}


def compare(spec, zero_stress_aperture=ZERO_STRESS_APERTURE):
    """One record: under each variant the permeability (m^2), the hydraulic aperture
    (m) and the share of closed bins; and :func:`closure_check`."""
    out = {}
    for law, rule in VARIANTS.items():
        xc, a = rule(spec, zero_stress_aperture)
        flow = trace_permeability(xc, a, y=spec.trace_y(xc), width=spec.sim.thickness)
        out[f"k_{law}"] = float(flow.permeability)
        out[f"ah_{law}"] = float(flow.hydraulic_aperture)
        out[f"closed_{law}"] = float(np.mean(a <= DEFAULT_RESIDUAL_APERTURE))
        out[f"amin_{law}"] = float(a.min())
    out["check"] = closure_check(spec)
    return out


def stage(u, ratio):
    """Paper 3's stage of a curve ``k / k0`` against ``u`` (m)."""
    after = u > 0.1e-3
    top = int(np.argmax(ratio))
    if not after.any():
        return "too short to tell"
    if ratio[after].max() <= 1.1:
        return "only falls"
    if ratio[top] >= 5 and np.any(ratio[top:] < 1.0):
        return "rises >= 5x then falls below k0"
    return "neither"


def report(sigma, result, snaps):
    r = result
    u = np.array([s["u"] for s in snaps])
    print(f"\n== {sigma / 1e6:g} MPa, {len(r.specimen.sim.x)} discs: peak {r.peak_shear_stress / 1e6:.2f} MPa at "
          f"{r.displacement[r.peak_index] * 1e3:.2f} mm, dilation max {r.dilation.max() * 1e6:.0f} um, cracks "
          f"{r.n_tensile[-1]} tensile / {r.n_shear[-1]} shear")
    print(" u mm  dil um  rel %  closed % lin/hyp   k/k0 lin  k/k0 hyp  k/k0 hyp(U_n)   |c-U_n| med,90% um  "
          "U_n med um")
    k = {law: np.array([s[f"k_{law}"] for s in snaps]) for law in VARIANTS}
    for i, s in enumerate(snaps):
        c = s["check"]
        print(f"{u[i] * 1e3:5.2f} {s['dil'] * 1e6:7.0f} {100 * s['rel']:6.1f}   {100 * s['closed_linear']:5.1f} /"
              f" {100 * s['closed_hyperbolic']:5.1f}   {k['linear'][i] / k['linear'][0]:8.2f}  "
              f"{k['hyperbolic'][i] / k['hyperbolic'][0]:8.2f}  {k['hyp_joint'][i] / k['hyp_joint'][0]:8.2f}"
              f"        {c[0] * 1e6:6.2f},{c[1] * 1e6:6.2f}"
              f"         {c[2] * 1e6:6.1f}")
    after = u > 0.1e-3  # the largest k / k0 is taken after 0.1 mm of shear (the first record, u = 0, is 1)
    for law in VARIANTS:
        ratio = k[law] / k[law][0]
        ah0 = snaps[0][f"ah_{law}"]
        largest = "none (no record past 0.1 mm)"
        if after.any():
            top = np.argmax(ratio[after])
            largest = f"{ratio[after][top]:.2f} at {u[after][top] * 1e3:.2f} mm"
        print(f"  {law:10s}: k0 {k[law][0]:.2e} m^2 (a_h {ah0 * 1e6:.2f} um, core "
              f"{core_permeability(ah0, PAPER3_CORE_WIDTH):.1e} m^2), largest k/k0 after 0.1 mm {largest}, "
              f"end {ratio[-1]:.2f}, smallest {ratio.min():.2f} at "
              f"{u[np.argmin(ratio)] * 1e3:.2f} mm: {stage(u, ratio)}")


def main(argv=None) -> int:
    parser = series_parser(__doc__.splitlines()[0])
    parser.set_defaults(stresses=[1.9e6, 5e6, 10e6, 20e6])
    parser.add_argument("--seed", type=int, default=0, help="trace and packing seed")
    parser.add_argument("--save", default=None, help="file prefix for the records (JSON lines)")
    args = parser.parse_args(argv)
    set_threads(1)
    for sigma in args.stresses:
        cpu = time.process_time()
        path = f"{args.save}-{sigma / 1e6:g}MPa-seed{args.seed}.jsonl" if args.save else None

        def checkpoint(spec, snaps):
            if path:
                with open(path, "a") as f:
                    f.write(json.dumps({k: v for k, v in snaps[-1].items()}, default=float) + "\n")

        if path and os.path.exists(path):
            os.remove(path)
        _, result, snaps = shear_run(sigma, args.discs, args.displacement, args.records, seed=args.seed,
                                     joint_friction=args.joint_friction, observe=compare, checkpoint=checkpoint)
        report(sigma, result, snaps)
        print(f"({time.process_time() - cpu:.0f} s CPU: specimen, loading and {args.displacement * 1e3:g} mm of "
              f"shear)", flush=True)
    os.system("uptime")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
