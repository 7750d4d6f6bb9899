"""Why the fracture's permeability rises during shear at 10-20 MPa: the aperture, the
fragments and the bonds at the asperities, taken apart record by record.

    python benchmarks/shear_high_stress.py [--stresses 10e6 20e6] [--discs 1000]
                                           [--displacement 4e-3] [--records 41] [--save PREFIX]

For each normal stress (JRC 14.62, seed 0, faces mismatched below the discs, 0.2 m/s) it
runs :func:`dem.lab.rough_shear.direct_shear_test` and, at every record, takes the
aperture along the trace apart (:func:`dem.lab.rough_shear.joint_apertures`' bins):

* how many bins are closed (aperture at or below the residual 1 um of the flow chain)
  and the open ones' median aperture, on the lower face's up-slopes (facing the upper
  block's motion, ``dy/dx > 0``: the stoss side) and down-slopes (the lee side);
* the aperture in seven 10-mm stretches along x (the cubic mean ``<a^-3>^(-1/3)``, each
  bin at least 1 um: the stretch's hydraulic aperture), initially, at the peak and at
  the end;
* fragments: discs in no block's bonded body (:func:`dem.lab.rough_shear.fragments`: a
  disc with no intact bond left, or a bonded cluster cut off both the upper and the
  lower block); how many there are, on which block's label, and in how many bins the
  narrowest section is the one past a fragment (the aperture partly solid there) and
  how many of those are closed;
* the bonds near the trace (within ``2 r_max``): their largest tensile and shear
  utilisation, ``sigma / sigma_t`` (``sigma = F_n/A + |M| R / I``, tension positive)
  and ``tau / (c - (F_n/A) tan phi)``, and the smooth joints' stress ``F_n / A``
  and ``|F_s| / F_n``.

``--joint-friction 3.0`` runs paper 3's Table 6 value as printed (the code's default,
0.6, takes it for a typo): a diagnostic of what interlocking faces do, not a preset.

Records are printed as a table; ``--save`` writes them (numpy .npz) for plots.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import dem.lab.rough_shear as rs
from dem.lab.rough_shear import PAPER3_JRC, ZERO_STRESS_APERTURE, direct_shear_test, rough_joint_specimen
from dem.simulation import set_threads
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE

STRETCH = 10e-3  # m, the stretches the aperture profile is printed in


def narrowest_sections(spec, zero_stress_aperture=ZERO_STRESS_APERTURE):
    """The bins of :func:`dem.lab.rough_shear.joint_apertures` (same sections, same
    rule) with, for each, the discs of its narrowest section: ``(centres, pair,
    fragment)``, the pair (lower, upper) of a section between the faces and the
    fragment of a section past a fragment (-1 where not that kind, or where the bin has
    no section and its aperture is interpolated)."""
    from dem.lab.rough_shear import aperture_bins, aperture_sections

    s = aperture_sections(spec, zero_stress_aperture)
    centres, which = aperture_bins(spec, s.mid, s.start, s.stop)
    order = np.lexsort((s.gap, which))  # by bin, then gap: the first of each bin is its narrowest
    first = order[np.r_[True, np.diff(which[order]) != 0]]
    pair = np.full((len(centres), 2), -1)
    fragment = np.full(len(centres), -1)
    pair[which[first]] = np.column_stack([s.lower[first], s.upper[first]])
    fragment[which[first]] = s.fragment[first]
    return centres, pair, fragment


def bond_utilisation(spec, band):
    """Largest tensile and shear utilisation of the intact bonds within ``band`` (m) of
    the trace, and their 99th percentiles: ``(t_max, t_99, s_max, s_99)``."""
    sim = spec.sim
    pairs = sim.bond_pairs
    intact = sim.intact.copy()
    i, j = pairs[:, 0], pairs[:, 1]
    mid = 0.5 * (sim.x[i] + sim.x[j])
    near = intact & (np.abs(mid[:, 1] - spec.trace_y(mid[:, 0])) < band)
    param = sim._table.param[:len(pairs)]
    sigma_t, cohesion, tan_phi, lam = param[:, 2], param[:, 3], param[:, 4], param[:, 5]
    R = lam * np.minimum(sim.radius[i], sim.radius[j])
    area = 2 * R * sim.thickness
    inertia = 2 * R**3 * sim.thickness / 3
    normal = sim.bond_fn / area  # tension positive
    sigma = normal + np.abs(sim.bond_moment) * R / inertia
    tau = np.abs(sim.bond_fs) / area
    strength = cohesion - normal * tan_phi
    tensile = sigma[near] / sigma_t[near]
    shear = tau[near] / strength[near]
    if not near.any():
        return (0.0, 0.0, 0.0, 0.0)
    return (tensile.max(), np.percentile(tensile, 99), shear.max(), np.percentile(shear, 99))


def joint_stresses(spec):
    """Active smooth joints: median and largest ``F_n / A`` (Pa) and median ``|F_s| / F_n``."""
    j = spec.sim.joints()
    on = j["active"] & (j["normal_force"] > 0)
    if not on.any():
        return (0.0, 0.0, 0.0)
    stress = j["normal_force"][on] / j["area"][on]
    ratio = np.abs(j["shear_force"][on]) / j["normal_force"][on]
    return (float(np.median(stress)), float(stress.max()), float(np.median(ratio)))


def snapshot(spec, zero_stress_aperture=ZERO_STRESS_APERTURE):
    """The diagnostics of one record (see the module)."""
    a_res = DEFAULT_RESIDUAL_APERTURE
    xc, aperture = rs.joint_apertures(spec, zero_stress_aperture)
    centres, pair, narrowest_fragment = narrowest_sections(spec, zero_stress_aperture)
    label, upper_body, lower_body = rs.bonded_bodies(spec)
    fragment = (label != upper_body) & (label != lower_body)
    slope = np.gradient(spec.trace_y(xc), xc)
    closed = aperture <= a_res
    stoss = slope > 0
    in_gap = narrowest_fragment >= 0  # the bin's narrowest section is past a fragment
    frag_upper = int(np.sum(fragment & spec.upper))
    edges = np.arange(0.0, spec.length + 1e-12, STRETCH)
    which = np.clip(np.searchsorted(edges, xc) - 1, 0, len(edges) - 2)
    a = np.maximum(aperture, a_res)
    stretch = np.array([np.mean(a[which == s] ** -3.0) ** (-1 / 3) if np.any(which == s) else np.nan
                        for s in range(len(edges) - 1)])
    r_max = spec.material.r_min * spec.material.radius_ratio
    return dict(
        aperture=aperture, x=xc, closed=closed.mean(), closed_stoss=closed[stoss].mean(),
        closed_lee=closed[~stoss].mean(),
        open_median=float(np.median(aperture[~closed])) if (~closed).any() else 0.0,
        open_median_stoss=float(np.median(aperture[~closed & stoss])) if (~closed & stoss).any() else 0.0,
        open_median_lee=float(np.median(aperture[~closed & ~stoss])) if (~closed & ~stoss).any() else 0.0,
        fragments=int(fragment.sum()), fragments_upper=frag_upper, loose=int(np.sum(np.bincount(label)[label] == 1)),
        bins_with_fragment=int(in_gap.sum()), bins_with_fragment_closed=int(np.sum(in_gap & closed)),
        stretch=stretch, bonds=bond_utilisation(spec, 2 * r_max), joints=joint_stresses(spec),
    )


def run(normal_stress, n, displacement, records, seed=0, joint_friction=0.6, observe=None):
    """A direct shear test on a fresh specimen, with ``observe(spec, a0)`` (default
    :func:`snapshot`) taken at every record: returns the specimen, the result and the
    observations (``benchmarks/shear_fragments.py`` passes its own)."""
    observe = snapshot if observe is None else observe
    spec = rough_joint_specimen(jrc=PAPER3_JRC, n=n, seed=seed, joint=dict(friction=joint_friction))
    snaps = []
    original = rs.fracture_permeability

    def recorded(spec_, a0=ZERO_STRESS_APERTURE):
        snaps.append(observe(spec_, a0))
        return original(spec_, a0)

    rs.fracture_permeability = recorded  # direct_shear_test's records call it once each
    try:
        result = direct_shear_test(spec, normal_stress, displacement, records=records)
    finally:
        rs.fracture_permeability = original
    return spec, result, snaps


def report(spec, result, snaps, normal_stress):
    r = result
    peak = r.peak_index
    print(f"\n== {normal_stress / 1e6:g} MPa, joint friction {spec.joint['friction']:g}, {len(spec.sim.x)} discs (r {spec.material.r_min * 1e3:.2f}-"
          f"{spec.material.r_min * spec.material.radius_ratio * 1e3:.2f} mm): peak {r.peak_shear_stress / 1e6:.2f} MPa "
          f"at {r.displacement[peak] * 1e3:.2f} mm, dilation max {r.dilation.max() * 1e6:.0f} um, "
          f"cracks {r.n_tensile[-1]} tensile / {r.n_shear[-1]} shear")
    print(" u mm  tau MPa  dil um   k m^2    a_h um  rel %  closed % (stoss/lee)  open med um (stoss/lee)  "
          "frag (up) in-gap(closed)  bond t/ts max,99%  bond s/ss max,99%  joint sn med,max MPa  |Fs|/Fn")
    for k, s in enumerate(snaps):
        if k % max(1, len(snaps) // 10) and k != peak and k != len(snaps) - 1:
            continue
        b, j = s["bonds"], s["joints"]
        print(f"{r.displacement[k] * 1e3:5.2f} {r.shear_stress[k] / 1e6:7.2f} {r.dilation[k] * 1e6:7.0f} "
              f"{r.permeability[k]:9.2e} {r.hydraulic_aperture[k] * 1e6:6.2f} {r.relative_contact[k] * 100:6.1f} "
              f"{s['closed'] * 100:6.1f} ({s['closed_stoss'] * 100:4.1f}/{s['closed_lee'] * 100:4.1f})"
              f"  {s['open_median'] * 1e6:7.1f} ({s['open_median_stoss'] * 1e6:6.1f}/{s['open_median_lee'] * 1e6:6.1f})"
              f"  {s['fragments']:4d} ({s['fragments_upper']:3d}) {s['bins_with_fragment']:4d}"
              f"({s['bins_with_fragment_closed']:3d})   {b[0]:.2f},{b[1]:.2f}        {b[2]:.2f},{b[3]:.2f}"
              f"        {j[0] / 1e6:6.1f},{j[1] / 1e6:7.1f}      {j[2]:.2f}" + ("  <- peak" if k == peak else ""))
    print("aperture by 10-mm stretch (cubic mean, um): initial / peak / end")
    for name, k in (("initial", 0), ("peak", peak), ("end", len(snaps) - 1)):
        print(f"  {name:7s} " + " ".join(f"{a * 1e6:7.2f}" for a in snaps[k]["stretch"]))


def series_parser(description: str) -> argparse.ArgumentParser:
    """The options of a high-stress shear series (also ``benchmarks/shear_fragments.py``'s)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--stresses", type=float, nargs="+", default=[10e6, 20e6])
    parser.add_argument("--discs", type=int, default=1000)
    parser.add_argument("--displacement", type=float, default=4e-3)
    parser.add_argument("--records", type=int, default=41)
    parser.add_argument("--joint-friction", type=float, default=0.6,
                        help="smooth joints' friction (0.6 the default; paper 3's Table 6 prints 3.0)")
    return parser


def main(argv=None) -> int:
    parser = series_parser(__doc__.splitlines()[0])
    parser.add_argument("--save", default=None, help="file prefix for the records (.npz)")
    args = parser.parse_args(argv)
    set_threads(1)
    for sigma in args.stresses:
        cpu = time.process_time()
        spec, result, snaps = run(sigma, args.discs, args.displacement, args.records,
                                   joint_friction=args.joint_friction)
        report(spec, result, snaps, sigma)
        print(f"({time.process_time() - cpu:.0f} s CPU)", flush=True)
        if args.save:
            keys = [k for k in snaps[0] if np.ndim(snaps[0][k]) == 0]
            # The bins cover the overlap of the faces, which shortens with the shear: pad.
            width = max(len(s["x"]) for s in snaps)
            pad = lambda a: np.concatenate([a, np.full(width - len(a), np.nan)])  # noqa: E731
            np.savez(f"{args.save}-{sigma / 1e6:g}MPa.npz", displacement=result.displacement,
                     shear_stress=result.shear_stress, permeability=result.permeability,
                     dilation=result.dilation, relative_contact=result.relative_contact,
                     x=np.array([pad(s["x"]) for s in snaps]), aperture=np.array([pad(s["aperture"]) for s in snaps]),
                     **{k: np.array([s[k] for s in snaps]) for k in keys})
    os.system("uptime")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
