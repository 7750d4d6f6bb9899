"""The breakdown pressure of a point well as a property of the rock: its distribution
over packings (seeds), for paper 2's field case (Table 5) or its base case.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_field_seeds.py --case field --seeds 3 4 5 \\
        [--well-radius 0] [--time 60] [--stop-after-breakdown 2] [--record benchmarks/out/field_seeds.jsonl]
    NUMBA_NUM_THREADS=1 python benchmarks/injection_field_seeds.py --case base --seeds 0 1 2 \\
        --well-radius 0 hole --time 60 --record benchmarks/out/base_seeds.jsonl

A point well (``well_radius`` 0: no disc drilled out, the well is the one pore that
holds the centre, as PFC2D users inject into one domain) breaks down at a pressure set
by that pore's shape (``benchmarks/injection_point_well.py``), so one run's figure is a
property of one pore; the model's prediction for the rock is the distribution over
seeds: the mean with its standard error, as one reports a lab's several specimens.

``--case field``: Table 5's loads (s1 13.88, s2 9.25, P0 6.64 MPa, tensile strength
2.0 MPa, 10.48 m^3/h) on the paper's 150 m x 75 m at the paper's radii (~9,550 discs),
as ``benchmarks/injection_field.py``.  ``--case base``: paper 2's base run (s1 9.36, s2
7.2, P0 4 MPa, the preset's tensile strength, 8.676 m^3/h, 50 m x 50 m, ~2130 discs).
``--well-radius``: metres, or ``hole`` for the default drilled hole (two mean radii);
several values run each seed with each.  ``--stop-after-breakdown S`` ends each run S s
of field time after its breakdown drop (:func:`dem.lab.injection.injection_test`'s
``stop_after_breakdown``): the breakdown pressure and time are those of the run that
goes on, to the bit, while the half-length, angle and cracks are the fracture's at the
stop.

Every run is appended to ``--record`` (JSON lines) when it ends, and a run cut short
resumes from its checkpoint (``--checkpoint-dir``, one file per case, seed, well, time,
time scale and records, removed once the run's record is written); runs already
recorded (same case, seed, well, time, time scale, records, procedure) are not run
again, and a run recorded twice counts once (its first record).  Two processes may
append to one record file, for disjoint seeds only: nothing stops two from running the
same seed at once, and they would share its checkpoint.  It prints per run the
breakdown pressure, the well's pore once the stresses are installed (triangles /
discs / area m^2, :func:`dem.lab.injection.well_pore`), the half-length, the angle
and the CPU seconds; then per well: n, mean, standard deviation, standard error,
min-max, Hubbert-Willis, and (field) the mean's error against the field's 45.10 MPa
and how many seeds lie within 20 % of it; (with several seeds) the correlation of Pb
with the pore's disc count, triangle count, area and log area.

Measured (procedure 7, time scale 100, one thread; CPU s per run as printed):

* field case, point well, seeds 0-19 in one record (``--seeds 0 2 ... 18`` and ``--seeds
  1 3 ... 19``, two processes, ``--well-radius 0 --time 60 --stop-after-breakdown 2``;
  load 2.6-3.7 on two cores; 9503-9610 discs; 87-127 CPU s a run, 193 for the first run
  of a fresh numba cache; 2179 CPU s for the 20): Pb 44.04, 56.03, 41.96, 39.66, 25.51,
  26.56, 23.46, 55.79, 28.84, 37.11, 59.14, 35.04, 29.86, 37.73, 26.63, 25.10, 26.56,
  36.52, 37.34, 35.55 MPa (seeds 0-19) from pores of 4, 3, 4, 4, 5, 7, 9, 3, 7, 4, 3, 4,
  5, 5, 5, 4, 5, 4, 4, 4 discs (0.052-1.244 m^2); breakdown at 0.36-3.93 s, each run
  stopped by 2.8-7.9 s.  **n 20, mean 36.42, sd 10.73, s.e. 2.40 MPa, median 36.03,
  23.46-59.14; -19.2 +- 5.3 % of the field's 45.10** (the 20 % line, 36.08 MPa, lies
  0.14 s.e. below the mean); 7 of 20 seeds within 20 %; 20/20 broke down, ledgers below
  3e-12.  By the pore: three-disc pores 57.0 MPa (3 seeds), four-disc 36.9 (9), five-disc
  29.3 (5), seven-disc 27.7 (2), nine-disc 23.5 (1); Pb against the pore's discs Pearson
  r -0.70 (Spearman -0.77), its log area -0.78 (-0.65).  Seeds 0-9 give the 60 s runs'
  Pb of an earlier session (procedure 7, 182-266 CPU s a run, load 5-10; seeds 0-2 from
  ``python -m dem injection --well-radius 0``) to the last printed digit, as the stop
  must: a run's steps do not depend on its injection time or records before its last
  flow step, and the stop only ends the loop.  The half-lengths (0.6-3.8 m) and angles
  of these records are those of the 2-11 cracks at the stop, not a fracture's.
* base case, seeds 0-9 (60 s a run, load 5-10; 2104-2140 discs, 19-38 CPU s a run):
  point well 21.72, 17.11, 34.38, 51.42, 42.82, 21.46, 13.20, 19.11, 21.56, 22.67 MPa,
  mean 26.55, sd 12.28, s.e. 3.88 (2.76x Hubbert-Willis 9.61); 3-disc pores 47.1 (2
  seeds), 4-disc 28.5 (2), 5-disc 18.5 (5), 6-disc 21.6 (1); Pb against the pore's
  discs r -0.85.  The drilled hole 11.89,
  13.83, 14.12, 14.72, 15.82, 19.95, 14.87, 14.64, 13.94, 17.62 MPa, mean 15.14, sd 2.24,
  s.e. 0.71 (1.58x Hubbert-Willis): a fifth of the point well's spread.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
from scipy.stats import rankdata  # ranks with ties averaged, for Spearman's correlation

from dem.lab.injection import MEASURED_TENSILE_STRENGTH, PROCEDURE_VERSION, injection_summary, injection_test, \
    well_pore
from dem.papers import FIELD, FIELD_PB, FIELD_SIZE, WITHIN, ensemble_statistics
from fem_check.kirsch import hubbert_willis

#: The two cases: injection_test's loads (Pa), rate (m^3/h) and size (m).
CASES = dict(
    field=dict(s1=FIELD["s1"], s2=FIELD["s2"], pore_pressure=FIELD["pore_pressure"],
               tensile_strength=FIELD["tensile_strength"], rate=FIELD["rate"], size=tuple(FIELD_SIZE)),
    base=dict(s1=9.36e6, s2=7.2e6, pore_pressure=4e6, tensile_strength=None, rate=8.676, size=50.0),
)


def well_radius_arg(text: str):
    """``hole`` -> None (injection_test's drilled hole); otherwise metres."""
    return None if text == "hole" else float(text)


def well_name(radius) -> str:
    return "hole" if radius is None else ("point" if radius == 0 else f"r {radius:g} m")


#: The fields of a record that make two runs the same run.
RUN_KEY = ("case", "seed", "well_radius", "time", "records", "time_scale", "procedure", "stop_after_breakdown")


def run_key(case, seed, radius, args) -> dict:
    """What makes two runs the same run (the record's identity).  A record written
    before ``--stop-after-breakdown`` existed has no such field: it is a run to the end
    (None), as it was."""
    return dict(case=case, seed=seed, well_radius=radius, time=args.time, records=args.records,
                time_scale=args.time_scale, procedure=PROCEDURE_VERSION,
                stop_after_breakdown=getattr(args, "stop_after_breakdown", None))


def load_records(path) -> list:
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def first_per_run(records) -> list:
    """The first record of each run (its :func:`run_key` identity), in file order: a
    run recorded twice (two processes on one seed) must not count twice."""
    seen, first = set(), []
    for record in records:
        identity = json.dumps({k: record.get(k) for k in RUN_KEY}, sort_keys=True)
        if identity not in seen:
            seen.add(identity)
            first.append(record)
    return first


def checkpoint_path(case, seed, radius, args) -> str:
    """The run's checkpoint file: every argument that changes the run in its name, so
    that a restart with another time scale or record count starts its own file."""
    stop = getattr(args, "stop_after_breakdown", None)
    return os.path.join(args.checkpoint_dir, f"seeds_{case}_{seed}_{well_name(radius).replace(' ', '')}"
                                             f"_{args.time:g}_s{args.time_scale:g}_r{args.records}"
                                             f"{'' if stop is None else f'_stop{stop:g}'}.pickle")


def run_one(case, seed, radius, args) -> dict:
    """One injection of ``case`` on ``seed``'s packing from a well of ``radius``; the
    well's pore read at the start of injection (the monitor's first call)."""
    loads = CASES[case]
    pore = {}

    def look(state):
        if not pore:
            pore.update(well_pore(state["fluid"]))

    checkpoint = checkpoint_path(case, seed, radius, args)
    cpu = time.process_time()
    result = injection_test("coal", size=loads["size"], s1=loads["s1"], s2=loads["s2"],
                            pore_pressure=loads["pore_pressure"], tensile_strength=loads["tensile_strength"],
                            rate=loads["rate"] / 3600.0, injection_time=args.time, seed=seed, well_radius=radius,
                            time_scale=args.time_scale, records=args.records, monitor=look, checkpoint=checkpoint,
                            stop_after_breakdown=args.stop_after_breakdown)
    summary = injection_summary(result)
    st = MEASURED_TENSILE_STRENGTH if loads["tensile_strength"] is None else loads["tensile_strength"]
    # The key last: its well_radius is the one asked for (None: the hole), the summary's
    # the one drilled (m), kept as well_radius_m.
    record = dict(summary, well_radius_m=summary["well_radius"], **run_key(case, seed, radius, args),
                  pore=pore or None,  # None: resumed from a checkpoint, the start not seen again
                  hubbert_willis=hubbert_willis(loads["s1"], loads["s2"], st, loads["pore_pressure"]),
                  cpu_seconds=time.process_time() - cpu, load=os.getloadavg(),
                  time_history=result.time.tolist(), pressure_history=result.well_pressure.tolist())
    return record  # its checkpoint is removed by main once the record is written


def describe(record) -> str:
    pore = record["pore"]
    pore_text = "resumed" if pore is None else f"{pore['triangles']} / {pore['discs']} / {pore['area']:.3f}"
    return (f"{record['seed']:4d}  {well_name(record['well_radius']):6s}  {record['breakdown_pressure'] / 1e6:7.2f}  "
            f"{record['breakdown_pressure'] / record['hubbert_willis']:5.2f}  {record['breakdown_time']:5.1f}  "
            f"{record['simulated_time']:5.1f}  {pore_text:16s}  "
            f"{record['fracture_half_length']:6.1f}  {record['fracture_angle']:6.1f}  {record['n_cracks']:5d}  "
            f"{record['cpu_seconds']:6.0f}")


HEADER = "seed  well    Pb MPa   /HW    t_b  t_end  pore tri/disc/m^2  half m  angle  cracks  CPU s"


def correlation(x, y) -> float:
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def report(case, records) -> None:
    print(HEADER)
    for record in sorted(records, key=lambda r: (str(r["well_radius"]), r["seed"])):
        print(describe(record))
    for radius in sorted({r["well_radius"] for r in records}, key=str):
        group = [r for r in records if r["well_radius"] == radius]
        pb = [r["breakdown_pressure"] / 1e6 for r in group]
        s = ensemble_statistics(pb, FIELD_PB if case == "field" else None)
        hw = group[0]["hubbert_willis"] / 1e6
        seeds = " ".join(str(r["seed"]) for r in sorted(group, key=lambda r: r["seed"]))
        print(f"{case}, {well_name(radius)} (seeds {seeds}): n {s['n']}, Pb mean {s['mean']:.2f} MPa, sd {s['sd']:.2f}, "
              f"s.e. {s['se']:.2f}, median {s['median']:.2f}, {s['min']:.2f}-{s['max']:.2f}; "
              f"Hubbert-Willis {hw:.2f} (mean / HW "
              f"{s['mean'] / hw:.2f}); {sum(r['broke_down'] for r in group)}/{s['n']} broke down")
        if case == "field":
            print(f"  against the field's {FIELD_PB} MPa: mean {100 * s['error']:+.1f} % "
                  f"(+- {100 * s['error_se']:.1f} % s.e.), {s['within']}/{s['n']} seeds within 20 % "
                  f"({(1 - WITHIN) * FIELD_PB:.2f}-{(1 + WITHIN) * FIELD_PB:.2f} MPa)")
        seen = [r for r in group if r["pore"] is not None]
        if len(seen) >= 3:
            y = [r["breakdown_pressure"] / 1e6 for r in seen]
            for key in ("discs", "triangles", "area", "log area"):
                x = [r["pore"][key] if key != "log area" else np.log(r["pore"]["area"]) for r in seen]
                print(f"  Pb against the pore's {key:9s}: Pearson r {correlation(x, y):+.2f}, "
                      f"Spearman {correlation(rankdata(x), rankdata(y)):+.2f} ({len(seen)} seeds)")
            for discs in sorted({r["pore"]["discs"] for r in seen}):
                sub = [r["breakdown_pressure"] / 1e6 for r in seen if r["pore"]["discs"] == discs]
                print(f"    {discs}-disc pores: {len(sub)} seeds, Pb {np.mean(sub):.2f} MPa "
                      f"({min(sub):.2f}-{max(sub):.2f})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=tuple(CASES), default="field")
    parser.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5, 6, 7])
    parser.add_argument("--well-radius", type=well_radius_arg, nargs="+", default=[0.0],
                        help="m (0: a point well), or 'hole' for the default drilled hole; several run each")
    parser.add_argument("--time", type=float, default=60.0, help="field injection time per run, s")
    parser.add_argument("--time-scale", type=float, default=100.0)
    parser.add_argument("--records", type=int, default=200)
    parser.add_argument("--stop-after-breakdown", type=float, default=None, metavar="S",
                        help="stop each run S field seconds after its breakdown drop (Pb is the full run's, to "
                             "the bit; the half-length and angle are then the fracture's at the stop)")
    parser.add_argument("--record", default=None, help="JSON lines (default benchmarks/out/CASE_seeds.jsonl)")
    parser.add_argument("--checkpoint-dir", default="benchmarks/out")
    parser.add_argument("--report-only", action="store_true", help="print the records' tables, run nothing")
    args = parser.parse_args(argv)
    record_path = args.record or os.path.join("benchmarks", "out", f"{args.case}_seeds.jsonl")
    os.makedirs(os.path.dirname(os.path.abspath(record_path)), exist_ok=True)
    os.makedirs(args.checkpoint_dir, exist_ok=True)
    wanted = [(seed, radius) for seed in args.seeds for radius in args.well_radius]
    if not args.report_only:
        for seed, radius in wanted:
            key = run_key(args.case, seed, radius, args)
            if any(all(r.get(k) == v for k, v in key.items()) for r in load_records(record_path)):
                continue
            record = run_one(args.case, seed, radius, args)
            with open(record_path, "a") as f:  # one write per run
                f.write(json.dumps(record) + "\n")
            # Only now: a kill before the record was written resumes from the checkpoint.
            checkpoint = checkpoint_path(args.case, seed, radius, args)
            if os.path.exists(checkpoint):
                os.remove(checkpoint)
            print(describe(record), flush=True)
    done = [r for r in first_per_run(load_records(record_path))
            if (r["seed"], r["well_radius"]) in wanted
            and all(r.get(k) == v for k, v in run_key(args.case, r["seed"], r["well_radius"], args).items())]
    discs = [r["n_discs"] for r in done]
    stop = "" if args.stop_after_breakdown is None else f" (stopped {args.stop_after_breakdown:g} s after breakdown)"
    print(f"\n{args.case} case, {args.time:g} s of injection{stop} at time scale {args.time_scale:g}, "
          f"{f'{min(discs)}-{max(discs)}' if done else '?'} discs, load {os.getloadavg()[0]:.1f}")
    if done:
        report(args.case, done)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
