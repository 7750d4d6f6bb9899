"""Paper 2's two pressures read off this code's injection curves: the breakdown pressure
(the peak before the first drop, the wall's first bond) and the propagation pressure
(the highest pressure after it while the fracture grows, :class:`dem.lab.injection.PropagationWatch`),
from records already written; and Eq. 10 fitted to each over Table 4's design.

    python benchmarks/injection_propagation.py design RECORD.jsonl [--time-scale S] [--propagation-time-scale S']
    python benchmarks/injection_propagation.py field FIELD.json [--checkpoint FILE.pickle]

``design`` takes a record of :func:`dem.papers.orthogonal_design` (tutorial 06's
``figures/06_injections.jsonl``, or any sweep record holding its runs).  Runs of
injection procedure 7 or later carry ``propagation_pressure`` (watched every coupling
step); older ones only their pressure curve (records 2 s apart at 400 s), from which
:func:`~dem.lab.injection.propagation_peak` reads it, up to the first record where the
well is drained (pressure back within ``DRAINED`` of ``P0``: their crack positions were
not recorded, so the outline rule cannot be applied; the value is then a lower bound
and labelled "records").  ``field`` does the same for ``benchmarks/injection_field.py``'s
``field.json``, and with its checkpoint (the run's whole state at its end, cracks with
their times) it replays the fracture's half-length record by record under procedure 7's
rule beside the one the run wrote, and finds when the fracture first reached the outline.

Measured, procedure 7 (the design re-run for it, 25 runs on 2127 discs, seed 0, 400 s,
``WORKERS=1``), and the field run of procedure 6 (its curve, 506 records, and its
checkpoint): see the tables printed; the figures are in README's paper-2 section.
"""

from __future__ import annotations

import argparse
import json
import pickle

import numpy as np

from dem.lab.injection import (CHECKPOINT_FIELDS, NEAR_OUTLINE, cracks_made_by, drained_level, fracture_cluster,
                               fracture_cluster_radii, fracture_geometry, propagation_peak, reached_outline)
from dem.papers import PAPER_FIT, TABLE4, regression


def drained_time(time, pressure, breakdown_time, breakdown_pressure, pore_pressure) -> float:
    """First record after breakdown at which the well is drained (pressure at most
    ``P0 + DRAINED (Pb - P0)``), s; nan if never."""
    time, pressure = np.asarray(time, dtype=float), np.asarray(pressure, dtype=float)
    low = (time > breakdown_time) & (pressure <= drained_level(breakdown_pressure, pore_pressure))
    return float(time[np.argmax(low)]) if low.any() else float("nan")


def from_curve(result: dict, pore_pressure: float, until: float | None = None) -> tuple[float, float, float]:
    """``(propagation pressure Pa, its time s, window's end s)`` read off a record's
    pressure curve (``time_history``, ``pressure_history``)."""
    t, p = result["time_history"], result["pressure_history"]
    end = drained_time(t, p, result["breakdown_time"], result["breakdown_pressure"], pore_pressure)
    # The outline's time, when there is one, closes the window if it comes first; a nan
    # (never reached) leaves the drained time.
    if until is not None and np.isfinite(until) and not until >= end:
        end = until
    pp, tp = propagation_peak(t, p, result["breakdown_time"], result["breakdown_pressure"], end)
    return pp, tp, end


def design(record: str, time_scale: float = 100.0, propagation_time_scale: float | None = None) -> int:
    rows = {(round(r * s2 * 1e6), round(s2 * 1e6), round(st * 1e6), round(p0 * 1e6)): (run, r, s2, st, p0, pb)
            for run, r, s2, st, p0, pb in TABLE4}
    found = {}
    with open(record) as f:
        for line in f:
            entry = json.loads(line)
            params, result = entry["params"], entry.get("result")
            # Table 4's runs at the paper's radii; not section 4's (other rates and times).
            if result is None or params.get("n") is not None or "rate_m3_per_h" in params \
                    or params.get("time_scale", 100.0) != time_scale \
                    or params.get("propagation_time_scale") != propagation_time_scale:
                continue
            key = (round(params["s1"]), round(params["s2"]), round(params.get("tensile_strength") or -1),
                   round(params["pore_pressure"]))
            if key in rows:
                found[rows[key][0]] = (rows[key], params, result)
    if len(found) < 3:
        print(f"{record}: {len(found)} of Table 4's runs at the paper's radii, too few to fit")
        return 1
    print(f"{record}: {len(found)} of Table 4's 25 runs (procedure {sorted({p['procedure'] for _, p, _ in found.values()})})")
    print(" run   s1    s2   st   P0 | paper |   Pb   at s | Pp watch  at s | Pp records at s | window end | half")
    table = []
    for run in sorted(found):
        (_, ratio, s2, st, p0, paper), params, result = found[run]
        s1 = ratio * s2
        watched = result.get("propagation_pressure")
        pp_rec, tp_rec, end = from_curve(result, p0 * 1e6, result.get("outline_time"))
        pp = watched if watched is not None and np.isfinite(watched) else pp_rec
        table.append((st, s1, s2, p0, result["breakdown_pressure"] / 1e6, pp / 1e6, pp_rec / 1e6, paper))
        w = "   -  " if watched is None else f"{watched / 1e6:6.2f} {result['propagation_time']:5.1f}"
        print(f"{run:4d} {s1:5.2f} {s2:5.1f} {st:4.1f} {p0:4.0f} | {paper:5.2f} | {result['breakdown_pressure'] / 1e6:6.2f} "
              f"{result['breakdown_time']:5.1f} | {w:>14s} | {pp_rec / 1e6:6.2f} {tp_rec:6.1f} | {end:10.1f} | "
              f"{result['fracture_half_length']:4.1f}")
    st, s1, s2, p0, pb, pp, pp_rec, paper = (np.array(v) for v in zip(*table))
    for name, values in (("breakdown Pb", pb), ("propagation Pp", pp), ("Pp from records", pp_rec),
                         ("max(Pb, Pp)", np.maximum(pb, pp)), ("paper's PFC2D", paper)):
        a, c, r = regression(st, s1, s2, p0, values)
        print(f"Eq. 10 on {name:16s}: a {a:6.3f}  c {c:6.3f}  R {r:5.3f}  (paper a {PAPER_FIT['a']}, c {PAPER_FIT['c']}, "
              f"R 0.945); {values.min():5.2f}-{values.max():5.2f} MPa")
    design_matrix = np.column_stack([st, s1, s2, p0, np.ones_like(st)])
    for name, values in (("Pb", pb), ("Pp", pp)):
        k, *_ = np.linalg.lstsq(design_matrix, values, rcond=None)
        print(f"free fit of {name}: {k[0]:.2f} st {k[1]:+.2f} s1 {k[2]:+.2f} s2 {k[3]:+.2f} P0 {k[4]:+.1f} MPa")
    print(f"Pp / Pb: {np.min(pp / pb):.2f}-{np.max(pp / pb):.2f} (median {np.median(pp / pb):.2f}); "
          f"runs with a second peak above Pb: {int(np.sum(pp > pb))} of {len(pb)}")
    return 0


def field(path: str, checkpoint: str | None, pore_pressure: float = 6.64e6) -> int:
    with open(path) as f:
        run = json.load(f)
    t, p = np.array(run["time_history"]), np.array(run["pressure_history"])
    pb, tb = run["breakdown_pressure"], run["breakdown_time"]
    until = None
    if checkpoint is not None:
        with open(checkpoint, "rb") as f:
            # By name: a procedure-6 checkpoint has the first fields only (no watch, no clock).
            state = dict(zip(CHECKPOINT_FIELDS, pickle.load(f)["state"]))
        sim, centre, well_radius, r_mean = state["sim"], state["centre"], state["well_radius"], state["r_mean"]
        cracks_before, t0 = state["cracks_before"], state["t0"]
        cracks = sim.cracks()
        xy, pair = cracks["position"][cracks_before:], cracks["pair"][cracks_before:]
        # The cracks' field times: the run's clock where it has one (a run with S' has
        # several pieces), else (t - t0) S, one time scale throughout.
        clock = state.get("clock")
        made = clock(cracks["time"][cracks_before:]) if clock is not None \
            else (cracks["time"][cracks_before:] - t0) * run["time_scale"]
        link, start = fracture_cluster_radii(r_mean, well_radius)
        print(f"{len(xy)} cracks; replayed at each record (the walls as at the run's end):")
        print("   t s   half-length m (run's record, procedure 6)   procedure 7")
        new = []
        for k, when in enumerate(t):
            m = cracks_made_by(made, when)
            new.append(fracture_geometry(xy[m], centre, link, start, pair[m])[0])
            if until is None and m.any():
                cluster = fracture_cluster(xy[m], centre, link, start, pair[m])
                if reached_outline(xy[m], cluster, sim.wall_point, NEAR_OUTLINE * r_mean):
                    until = float(when)
        old = run.get("half_length_history")
        for when in (15, 20, 25, 30, 35, 40, 45, 51, 60, 76, 100, 251, 331, 600):
            k = int(np.searchsorted(t, when))
            if k < len(t):
                print(f"  {t[k]:6.1f}   {old[k] if old else float('nan'):6.1f}   {new[k]:6.1f}")
        print(f"  largest fall from one record to the next: procedure 7 {max(0.0, -np.min(np.diff(new))):.1e} m "
              f"(the principal axis turning), the run's record {max(0.0, -np.min(np.diff(old))) if old else np.nan:.1f} m")
        print(f"  the cluster within {NEAR_OUTLINE:g} mean radii of the outline: "
              f"{'never' if until is None else f'at {until:.1f} s'}")
    end = drained_time(t, p, tb, pb, pore_pressure)
    if until is not None and until < end:
        end = until
    pp, tp = propagation_peak(t, p, tb, pb, end)
    print(f"field run ({len(t)} records to {t[-1]:.0f} s): breakdown {pb / 1e6:.2f} MPa at {tb:.1f} s (watched); "
          f"propagation {pp / 1e6:.2f} MPa at {tp:.1f} s from the records, window to {end:.1f} s "
          f"(drained at {drained_time(t, p, tb, pb, pore_pressure):.1f} s); the records' highest "
          f"{p.max() / 1e6:.2f} MPa at {t[np.argmax(p)]:.1f} s; field 45.10, PFC2D 46.43, Eq. 10 46.3 MPa")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    d = sub.add_parser("design")
    d.add_argument("record")
    d.add_argument("--time-scale", type=float, default=100.0, help="the runs at this time scale (default 100)")
    d.add_argument("--propagation-time-scale", type=float, default=None,
                   help="the runs with this S' while the fracture grows (default: none, S throughout)")
    f = sub.add_parser("field")
    f.add_argument("path")
    f.add_argument("--checkpoint")
    args = parser.parse_args(argv)
    return design(args.record, args.time_scale, args.propagation_time_scale) if args.what == "design" else field(args.path, args.checkpoint)


if __name__ == "__main__":
    raise SystemExit(main())
