"""Why the fracture's permeability rises during shear at 10-20 MPa: the aperture, the
fragments and the bonds at the asperities, taken apart record by record.

    python benchmarks/shear_high_stress.py [--stresses 10e6 20e6] [--discs 1000] [--seed 0]
                                           [--displacement 4e-3] [--records 41] [--save PREFIX]
    python benchmarks/shear_high_stress.py --show PREFIX-10MPa-1000.npz ...   (several: and a table, one row each)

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

Records are printed as a table, with the peak against Barton (JCS 184.91 MPa, phi_r
atan(0.6)).  ``--save PREFIX`` writes them (numpy .npz, ``PREFIX-<stress>MPa-<n>.npz``)
after every record, so a run cut short keeps its records so far; ``--show FILE...``
prints saved files (finished or not).

Measured (seed 0, 4 mm, 41 records, one thread, load 8-12 on two shared cores, Dec 2026),
930 -> 3879 discs at 10 / 20 MPa: bins closed after the normal load 63 / 78 -> 88 / 92 %
(9642 discs at 20 MPa: 96 %), at the end 21 / 28 -> 14 / 34 %; cracks 18 / 32 -> 34 /
112 (3 in shear, at 20 MPa); fragments 11 / 17 -> 20 / 96; largest dilation 446 / 282 ->
646 / 408 um (20 MPa: 199 um at the end); peak against Barton +14 / +11 -> +3 / -3 %; k
initial 1.44e-13 / 1.14e-13 -> 9.58e-14 / 9.21e-14 m^2 (the all-closed floor 8.3e-14),
largest over initial 3.75 / 3.13 -> 9.55 / 3.65, final 3.02 / 2.45 -> 9.55 / 2.27; the
ratios with a residual aperture of 0.1 or 3 um instead of 1 um within 10 %.  Shear CPU
per mm (records included): 15 / 15 s on 930 discs, 147 / 150 s on 3879, 660 s on 9642
(20 MPa, 0.9 mm).  Seed 1, 2 mm, 943 -> 3867 discs: closed 54 / 80 -> 89 / 92 %; cracks
10 / 33 -> 73 / 91; fragments 9 / 42 -> 86 / 97; largest dilation 423 / 347 -> 159 / 3 um
(20 MPa: -54 um at 2 mm); k largest over initial 1.61 / 1.70 -> 2.57 / 2.37.  9642 discs,
20 MPa, seed 0, to 0.9 mm (cut short): 62 cracks, 136 fragments, dilation -33 um, k 1.62
times its start (3879 discs at 0.9 mm: 2.55).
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
        aperture=aperture, x=xc, y=spec.trace_y(xc), closed=closed.mean(), closed_stoss=closed[stoss].mean(),
        closed_lee=closed[~stoss].mean(),
        open_median=float(np.median(aperture[~closed])) if (~closed).any() else 0.0,
        open_median_stoss=float(np.median(aperture[~closed & stoss])) if (~closed & stoss).any() else 0.0,
        open_median_lee=float(np.median(aperture[~closed & ~stoss])) if (~closed & ~stoss).any() else 0.0,
        fragments=int(fragment.sum()), fragments_upper=frag_upper, loose=int(np.sum(np.bincount(label)[label] == 1)),
        bins_with_fragment=int(in_gap.sum()), bins_with_fragment_closed=int(np.sum(in_gap & closed)),
        stretch=stretch, bonds=bond_utilisation(spec, 2 * r_max), joints=joint_stresses(spec),
    )


def record_state(spec, flow, origin):
    """What :func:`dem.lab.rough_shear.direct_shear_test` records, taken again at the
    record (the same functions): shear displacement ``u`` (the grip's offset, m), shear
    stress ``tau`` (Pa), dilation ``dil`` (m, the grip's rise since the first record), cracks by
    type, relative contact, hydraulic aperture ``a_h`` (m) and permeability ``k`` (m^2),
    so that a checkpoint holds the curve as far as the run got.  ``origin``: the upper
    grip's mean position (x, y) at the first record, after the normal load."""
    sim = spec.sim
    cracks = sim.cracks()["type"]
    _, rel = rs.contact_areas(spec)
    area = spec.length * sim.thickness
    return dict(u=sim.x[spec.upper_grip, 0].mean() - origin[0], tau=-rs.fracture_forces(spec)[0] / area,
                dil=sim.x[spec.upper_grip, 1].mean() - origin[1], n_tensile=int(np.sum(cracks == 0)),
                n_shear=int(np.sum(cracks == 1)), rel=rel, a_h=flow.hydraulic_aperture, k=flow.permeability)


def run(normal_stress, n, displacement, records, seed=0, joint_friction=0.6, observe=None, checkpoint=None):
    """A direct shear test on a fresh specimen, with ``observe(spec, a0)`` (default
    :func:`snapshot`) taken at every record: returns the specimen, the result and the
    observations (``benchmarks/shear_fragments.py`` passes its own).  Each observation
    also holds :func:`record_state`'s figures; ``checkpoint(spec, snaps)``, if given, is
    called after every record (a killed run keeps the records so far)."""
    observe = snapshot if observe is None else observe
    spec = rough_joint_specimen(jrc=PAPER3_JRC, n=n, seed=seed, joint=dict(friction=joint_friction))
    snaps = []
    original = rs.fracture_permeability
    grip = {}

    def recorded(spec_, a0=ZERO_STRESS_APERTURE, closure_law="linear"):
        flow = original(spec_, a0, closure_law)
        if not snaps:  # the first record comes right after the normal load, before shear
            grip["origin"] = spec_.sim.x[spec_.upper_grip].mean(axis=0)
        snap = observe(spec_, a0)
        snap.update(record_state(spec_, flow, grip["origin"]))
        snaps.append(snap)
        if checkpoint is not None:
            checkpoint(spec_, snaps)
        return flow

    rs.fracture_permeability = recorded  # direct_shear_test's records call it once each
    try:
        result = direct_shear_test(spec, normal_stress, displacement, records=records)
    finally:
        rs.fracture_permeability = original
    return spec, result, snaps


def barton_peak(normal_stress):
    """Barton's peak shear stress (Pa) of the trace sheared here: JRC 14.62, JCS the
    preset's UCS (184.91 MPa), ``phi_r = atan(0.6)`` (as ``benchmarks/shear_barton.py``)."""
    from dem.materials import GRANITE
    from dem.lab.rough_shear import PAPER3_JOINT
    from dem.shear_theory import barton_peak_shear

    return barton_peak_shear(normal_stress, PAPER3_JRC, GRANITE.lab["ucs"],
                             np.degrees(np.arctan(PAPER3_JOINT["friction"])))


def report(snaps, meta):
    """Print the records (``snaps``: :func:`snapshot` + :func:`record_state` per record,
    from a run or a saved file) and the run's ``meta`` (stress, discs, radii, friction)."""
    col = lambda key: np.array([s[key] for s in snaps])  # noqa: E731
    u, tau, dil, k = col("u"), col("tau"), col("dil"), col("k")
    peak = int(np.argmax(tau))
    sigma = meta["normal_stress"]
    barton = barton_peak(sigma)
    print(f"\n== {sigma / 1e6:g} MPa, joint friction {meta['joint_friction']:g}, {meta['discs']} discs (r "
          f"{meta['r_min'] * 1e3:.2f}-{meta['r_max'] * 1e3:.2f} mm), {u[-1] * 1e3:.2f} mm of shear"
          f"{'' if meta.get('complete', True) else ' (run cut short)'}: peak {tau[peak] / 1e6:.2f} MPa at "
          f"{u[peak] * 1e3:.2f} mm (Barton {barton / 1e6:.2f} MPa, {100 * (tau[peak] / barton - 1):+.0f} %), "
          f"dilation max {dil.max() * 1e6:.0f} um, cracks {snaps[-1]['n_tensile']} tensile / "
          f"{snaps[-1]['n_shear']} shear; k initial {k[0]:.2e} m^2, largest / initial {k.max() / k[0]:.2f} "
          f"(at {u[np.argmax(k)] * 1e3:.2f} mm), final / initial {k[-1] / k[0]:.2f}")
    print(" u mm  tau MPa  dil um   k m^2    a_h um  rel %  closed % (stoss/lee)  open med um (stoss/lee)  "
          "frag (up) in-gap(closed) cracks t/s  bond t/ts max,99%  bond s/ss max,99%  joint sn med,max MPa  |Fs|/Fn")
    for i, s in enumerate(snaps):
        if i % max(1, len(snaps) // 10) and i != peak and i != len(snaps) - 1:
            continue
        b, j = s["bonds"], s["joints"]
        print(f"{u[i] * 1e3:5.2f} {tau[i] / 1e6:7.2f} {dil[i] * 1e6:7.0f} "
              f"{k[i]:9.2e} {s['a_h'] * 1e6:6.2f} {s['rel'] * 100:6.1f} "
              f"{s['closed'] * 100:6.1f} ({s['closed_stoss'] * 100:4.1f}/{s['closed_lee'] * 100:4.1f})"
              f"  {s['open_median'] * 1e6:7.1f} ({s['open_median_stoss'] * 1e6:6.1f}/{s['open_median_lee'] * 1e6:6.1f})"
              f"  {s['fragments']:4d} ({s['fragments_upper']:3d}) {s['bins_with_fragment']:4d}"
              f"({s['bins_with_fragment_closed']:3d})  {s['n_tensile']:4d}/{s['n_shear']:<3d}"
              f"   {b[0]:.2f},{b[1]:.2f}        {b[2]:.2f},{b[3]:.2f}"
              f"        {j[0] / 1e6:6.1f},{j[1] / 1e6:7.1f}      {j[2]:.2f}" + ("  <- peak" if i == peak else ""))
    if "cpu" in snaps[0] and len(snaps) > 1:  # the shear's cost, from the first record (after the loading)
        cost = (snaps[-1]["cpu"] - snaps[0]["cpu"]) / ((u[-1] - u[0]) * 1e3)
        print(f"CPU: specimen and normal loading {snaps[0]['cpu']:.0f} s, shear {cost:.0f} s per mm (records included)")
    print("aperture by 10-mm stretch (cubic mean, um): initial / peak / end")
    for name, i in (("initial", 0), ("peak", peak), ("end", len(snaps) - 1)):
        print(f"  {name:7s} " + " ".join(f"{a * 1e6:7.2f}" for a in snaps[i]["stretch"]))


def summary_row(snaps, meta):
    """One line of the resolution table (``--show`` with several files): discs, shear
    reached, peak against Barton, largest dilation and the dilation at the end, cracks
    by type, fragments, closed bins initially and at the end, k initially (and the core
    figure ``a_h^3 / (12 D)``, D = 38 mm), largest and final k over the initial, CPU s
    per mm of shear."""
    from fracnet.trace import core_permeability

    col = lambda key: np.array([s[key] for s in snaps])  # noqa: E731
    u, tau, dil, k, a_h = col("u"), col("tau"), col("dil"), col("k"), col("a_h")
    barton = barton_peak(meta["normal_stress"])
    cost = ((snaps[-1]["cpu"] - snaps[0]["cpu"]) / ((u[-1] - u[0]) * 1e3)
            if "cpu" in snaps[0] and len(snaps) > 1 else float("nan"))
    return (f"{meta['normal_stress'] / 1e6:4.0f} {meta['discs']:6d} {u[-1] * 1e3:5.2f} {tau.max() / 1e6:6.2f} "
            f"{100 * (tau.max() / barton - 1):+5.0f} % {dil.max() * 1e6:6.0f} {dil[-1] * 1e6:6.0f} "
            f"{snaps[-1]['n_tensile']:4d}/{snaps[-1]['n_shear']:<3d} {snaps[-1]['fragments']:5d} "
            f"{100 * snaps[0]['closed']:5.0f} -> {100 * snaps[-1]['closed']:3.0f} %  {k[0]:.2e} "
            f"({core_permeability(a_h[0], 0.038):.1e})  {k.max() / k[0]:5.2f} {k[-1] / k[0]:5.2f}  {cost:6.0f}")


SUMMARY_HEADER = ("MPa  discs  u mm  peak  vs Barton  dil max,end um  cracks t/s  frag  closed bins   "
                  "k0 m^2 (core k0)     max/k0 end/k0  s CPU/mm")


#: The records' per-bin arrays (padded with NaN in a file: the bins shorten with the shear).
BINNED = ("x", "y", "aperture")


def save(path, snaps, meta):
    """Write the records so far to ``path`` (numpy .npz, through a temporary file: a kill
    mid-write leaves the previous file whole).  The bins cover the overlap of the
    faces, which shortens with the shear: the per-bin arrays are padded with NaN."""
    width = max(len(s["x"]) for s in snaps)
    pad = lambda a: np.concatenate([a, np.full(width - len(a), np.nan)])  # noqa: E731
    arrays = {key: np.array([s[key] for s in snaps]) for key in snaps[0] if key not in BINNED}
    binned = {key: np.array([pad(s[key]) for s in snaps]) for key in BINNED if key in snaps[0]}
    with open(path + ".tmp", "wb") as f:
        np.savez(f, **binned, **arrays, **{f"meta_{key}": value for key, value in meta.items()})
    os.replace(path + ".tmp", path)


def load(path):
    """The records and the meta of a file written by :func:`save`."""
    with np.load(path) as data:
        meta = {key[5:]: data[key].item() for key in data.files if key.startswith("meta_")}
        keys = [key for key in data.files if not key.startswith("meta_")]
        n = len(data["u"])
        snaps = [{key: data[key][i] for key in keys} for i in range(n)]
    for s in snaps:
        keep = np.isfinite(s["x"])
        for key in BINNED:
            if key in s:
                s[key] = s[key][keep]
    return snaps, meta


def residual_aperture_ratios(snaps, residual_apertures):
    """The permeability's largest and final value over its initial one, recomputed from
    the saved apertures with each residual aperture (m) in turn: ``{a_res: (max/k0,
    end/k0)}``.  The chain follows the trace's heights ``y`` where the file has them
    (files written before they were saved give the chain along x: k within 2 %)."""
    from fracnet.trace import trace_permeability

    out = {}
    for a_res in residual_apertures:
        k = np.array([trace_permeability(s["x"], s["aperture"], y=s.get("y"), residual_aperture=a_res).permeability
                      for s in snaps])
        out[a_res] = (k.max() / k[0], k[-1] / k[0])
    return out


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
    parser.add_argument("--seed", type=int, default=0, help="trace and packing seed")
    parser.add_argument("--save", default=None,
                        help="file prefix for the records (PREFIX-<stress>MPa-<n>.npz, rewritten after every record)")
    parser.add_argument("--show", nargs="+", default=None, metavar="FILE",
                        help="print the records of saved files (also of runs cut short) and exit")
    parser.add_argument("--residual-apertures", type=float, nargs="+", default=None, metavar="M",
                        help="with --show: k's ratios recomputed from the saved apertures with these "
                             "residual apertures")
    args = parser.parse_args(argv)
    if args.show:
        rows = []
        for path in args.show:
            snaps, meta = load(path)
            report(snaps, meta)
            rows.append(summary_row(snaps, meta))
            if args.residual_apertures:
                ratios = residual_aperture_ratios(snaps, args.residual_apertures)
                print("k largest, final / initial with the residual aperture " + ", ".join(
                    f"{a * 1e6:g} um: {m:.2f}, {e:.2f}" for a, (m, e) in ratios.items()))
        if len(rows) > 1:
            print("\n" + SUMMARY_HEADER + "\n" + "\n".join(rows))
        return 0
    set_threads(1)
    for sigma in args.stresses:
        cpu = time.process_time()
        meta = dict(normal_stress=sigma, joint_friction=args.joint_friction, seed=args.seed, n=args.discs,
                    displacement=args.displacement, complete=False)
        path = f"{args.save}-{sigma / 1e6:g}MPa-{args.discs}.npz" if args.save else None

        def checkpoint(spec, snaps):
            snaps[-1]["cpu"] = time.process_time() - cpu  # CPU s since the run began, at this record
            r_min = spec.material.r_min
            meta.update(discs=len(spec.sim.x), r_min=r_min, r_max=r_min * spec.material.radius_ratio,
                        cpu_seconds=time.process_time() - cpu)
            if path:
                save(path, snaps, meta)

        spec, result, snaps = run(sigma, args.discs, args.displacement, args.records, seed=args.seed,
                                  joint_friction=args.joint_friction, checkpoint=checkpoint)
        meta.update(complete=True, cpu_seconds=time.process_time() - cpu, steps=result.steps,
                    dt=spec.sim.dt, shear_seconds=result.seconds)
        if path:
            save(path, snaps, meta)
        report(snaps, meta)
        print(f"({meta['cpu_seconds']:.0f} s CPU: specimen, loading and {args.displacement * 1e3:g} mm of shear)",
              flush=True)
    os.system("uptime")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
