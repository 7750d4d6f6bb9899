"""Does a fluid lag behind fresh cracks make paper 2's breakdown pressure rise with s2 as
the paper's does?  Pb and the propagation pressure Pp against s2, with and without the
lag (``injection_test(fluid_lag=True)``, :class:`dem.fluid.coupling.PoreFluid`).

    NUMBA_NUM_THREADS=1 python benchmarks/injection_lag.py [--discs N] [--s2 5.2 7.2 9.2]
        [--time 60] [--seeds 0] [--sealed] [--out FILE]
    NUMBA_NUM_THREADS=1 python benchmarks/injection_lag.py --design [--time 60] [--out FILE]

Paper 2's base case (s1 9.36, P0 4 MPa, 8.676 m^3/h) at the paper's radii (~2100 discs;
``--discs 300`` for the fast model), s2 at three values, each run without and with the
lag, interleaved.  Without the lag a bond that breaks opens its pipe by its whole gap,
the elastic stretch it broke at (~1-2 mm on these discs), and the pore behind it fills
from the well at the next flow step; with it the pipe opens only by the opening since
the break, and the two pores merge only once that reaches the pipe law's reach.

Each finished run is appended to ``--out`` (JSON lines) and not run again; the table
prints at the end, with the slopes dPb/ds2 and dPp/ds2 (least squares over the s2
values; Hubbert-Willis 3, paper 2's Eq. 10 fit 5.71, its Table 4 fitted freely 5.0).
"gap" is the median gap (mm) the run's bonds broke at (read from the lagging fluid).

``--sealed`` adds the bound of an endless lag (:data:`SEALED_EXTRA_GAP`: the fluid enters
a crack only through ``a0``, its pores never merge): not a model, how far any lag could
move Pb.

Measured (injection procedure 7, 2127 discs, seed 0, 60 s of injection, 100 records;
17.5-29.6 CPU s a run on one thread, load 3.9-6.6 on two cores; ``--sealed --out
benchmarks/out/lag.jsonl``; fluid ledgers 3.8e-13 or better).  "gap" the median gap the
run's bonds broke at, mm; HW 3.61, 9.61, 15.61 MPa:

======  ======  ======  =====  =====  ======  ======  ======  ======
lag     s2 MPa  Pb MPa  /HW    t_b s  Pp MPa  cracks  half m  gap mm
======  ======  ======  =====  =====  ======  ======  ======  ======
no      5.2     7.67    2.12   4.5    10.88   36      16.0
yes     5.2     7.84    2.17   4.7    10.86   37      16.0    1.61
sealed  5.2     (32.93) 9.12   -      -       188     17.9    0.66
no      7.2     11.89   1.24   9.9    14.23   32      18.3
yes     7.2     12.16   1.27   10.3   14.38   32      18.3    1.62
sealed  7.2     (34.97) 3.64   -      -       117     10.7    0.33
no      9.2     15.92   1.02   15.2   17.40   34      17.9
yes     9.2     16.05   1.03   15.4   17.55   37      17.4    1.71
sealed  9.2     (37.02) 2.37   -      -       85      8.9     0.47
======  ======  ======  =====  =====  ======  ======  ======  ======

dPb/ds2: +2.06 without the lag, +2.05 with it (Hubbert-Willis 3, paper 2 5.71); dPp/ds2
+1.63 and +1.67.  Seed 1 (``--seeds 1``, 16.4-24.7 CPU s a run, load 2.3-3.2): Pb 10.63,
13.87, 16.77 MPa without and 10.69, 14.04, 16.83 with (+0.4 to +1.2 %), dPb/ds2 +1.54 and
+1.53, dPp/ds2 +1.41 and +1.42.  (On the fast model, ``--discs 300``, no bond breaks in
60 s at any s2, with or without: the well levels off at 10.0-10.3 MPa.)  Sealed: no breakdown at all in 60 s; in brackets the highest well
pressure, still rising at the end, with 85-188 dry cracks round the well.

What it says.  The lag is there and is short.  Following the base run's first crack
flow step by flow step (s2 7.2): it breaks at a gap of 1.20 mm; without the lag its pipe
opens to 1.22 mm and the pore behind it is at the well's pressure at once (11.680 against
11.685 MPa); with the lag its pipe is ``a0`` (20 um) and the pore holds 4.64 MPa against
the well's 11.90.  But within the next flow step (50 mechanical steps, 0.40 s of field
time at S 100) the discs open the crack to 3.60 mm, 2.4 mm past its gap at break and
beyond the reach (1.98 mm): the two pores merge.  (Without the lag the crack is at
5.54 mm by then.)  A disc-sized crack opens by millimetres within tens of mechanical
steps, and through a millimetre the cubic law fills a pore in microseconds: the lag
lasts less than a flow step, and it moves Pb +0.8 to +2.3 % and its slope on s2 not at
all.  Only a crack the fluid never enters (sealed) keeps the pressure climbing, to 2.4-9.1
times Hubbert-Willis in 60 s, into the range of paper 2's Pb (28-53 MPa in Table 4 at s2
6.2-9.2), and then there is no breakdown: the drop at breakdown is the fluid entering
the cracks.  The paper's steep slope is not a lag at the scale of a disc.

The 25 runs of Table 4 (``--design``, 60 s each: every run breaks down by 22 s; 487 CPU s
for the 25 without the lag and 486 with it, one thread each, two sweeps side by side at
load 3-7; records in ``benchmarks/out/lag_design.jsonl``; ledgers 3.2e-13 or better):

* without: Pb 9.76-24.59 MPa, Eq. 10 a 5.503, c 2.588, R 0.825 (tutorial 06's 400 s runs:
  5.51, 2.59, 0.82), 14.4 MPa at the field's loads; Pp a 5.470, c 2.886, R 0.876; free
  fit ``1.30 st - 0.50 s1 + 1.70 s2 + 0.38 P0 + 1.7``;
* with: Pb 9.81-24.81 MPa, a 5.660, c 2.579, R 0.816, 14.7 MPa at the field's loads; Pp
  a 5.532, c 2.879, R 0.875; free fit ``1.76 st - 0.44 s1 + 1.61 s2 + 0.33 P0 + 1.3``;
* run by run +0.2 to +1.4 % in 22 runs (median +0.9 %); in three the watch reads another
  peak: run 4 10.83 -> 14.49 MPa (+34 %), run 8 15.20 -> 13.05 (-14 %), run 24 16.87 ->
  17.80 (+5.5 %).  c does not move (2.59 -> 2.58); the paper's is 5.71.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from dem.lab.injection import MEASURED_TENSILE_STRENGTH, injection_test
from fem_check.kirsch import hubbert_willis

BASE = dict(s1=9.36e6, pore_pressure=4e6)
S2 = (5.2, 7.2, 9.2)


#: The bound of an endless lag: a broken bond's opening never counts (its gap at break is
#: booked 1 m larger than it was), so the fluid enters a crack only through a0 and two
#: pores never merge across it.  Not a model: how far any lag could move Pb.
SEALED_EXTRA_GAP = 1.0


class _Sealed:
    """PoreFluid._note_breaks for the ``sealed`` runs (see :data:`SEALED_EXTRA_GAP`)."""

    def __enter__(self):
        from dem.fluid.coupling import PoreFluid

        self.original = original = PoreFluid._note_breaks

        def note_breaks(fluid):
            before = fluid._intact_seen.copy()
            original(fluid)
            newly = before & ~fluid._intact_seen
            fluid._break_gap[newly] += SEALED_EXTRA_GAP

        PoreFluid._note_breaks = note_breaks
        return self

    def __exit__(self, *exc):
        from dem.fluid.coupling import PoreFluid

        PoreFluid._note_breaks = self.original


def run(s2, lag, discs, seconds, seed) -> dict:
    """One run; ``lag`` False, True or "sealed"."""
    cpu = time.process_time()
    if lag == "sealed":
        with _Sealed():
            result = injection_test("coal", n=discs, s2=s2, injection_time=seconds, seed=seed, records=100,
                                    keep=True, fluid_lag=True, **BASE)
    else:
        result = injection_test("coal", n=discs, s2=s2, injection_time=seconds, seed=seed, records=100, keep=lag,
                                fluid_lag=lag, **BASE)
    cpu = time.process_time() - cpu
    row = dict(lag=lag, s2=s2, seed=seed, discs=int(result.counts["n_discs"]), time=seconds,
               breakdown_pressure=result.breakdown_pressure, breakdown_time=result.breakdown_time,
               broke_down=result.broke_down, propagation_pressure=result.propagation_pressure,
               propagation_time=result.propagation_time, n_cracks=result.n_cracks,
               half_length=result.fracture_half_length,
               hubbert_willis=hubbert_willis(BASE["s1"], s2, MEASURED_TENSILE_STRENGTH, BASE["pore_pressure"]),
               fluid_mass_error=result.fluid_mass_error, cpu_seconds=cpu, load=os.getloadavg()[0])
    if lag:
        fluid = result.fluid
        broken = ~np.asarray(fluid.sim.intact)
        gaps = fluid._break_gap[broken] - (SEALED_EXTRA_GAP if lag == "sealed" else 0.0)
        row["median_break_gap"] = float(np.median(gaps)) if broken.any() else float("nan")
    return row


def slope(rows, key) -> float:
    s2 = np.array([r["s2"] for r in rows])
    y = np.array([r[key] for r in rows])
    return float(np.polyfit(s2, y, 1)[0]) if len(rows) >= 2 else float("nan")


def _name(lag) -> str:
    return {False: "no", True: "yes", "sealed": "sealed"}[lag]


def table(rows) -> str:
    lines = ["lag     seed  s2 MPa  Pb MPa  /HW   t_b s  Pp MPa  cracks  half m  gap mm  ledger   CPU s  load",
             "------  ----  ------  ------  ----  -----  ------  ------  ------  ------  -------  -----  ----"]
    for r in rows:
        lines.append(f"{_name(r['lag']):6s}  {r['seed']:4d}  {r['s2'] / 1e6:6.2f}  "
                     f"{r['breakdown_pressure'] / 1e6:6.2f}  {r['breakdown_pressure'] / r['hubbert_willis']:4.2f}  "
                     f"{r['breakdown_time']:5.1f}  {r['propagation_pressure'] / 1e6:6.2f}  {r['n_cracks']:6d}  "
                     f"{r['half_length']:6.1f}  {r.get('median_break_gap', float('nan')) * 1e3:6.2f}  "
                     f"{r['fluid_mass_error']:7.1e}  {r['cpu_seconds']:5.1f}  {r['load']:4.1f}")
    lines.append("")
    lines.append("dPb/ds2, dPp/ds2 (Hubbert-Willis 3; paper 2: Eq. 10 5.71, Table 4 fitted freely 5.0):")
    for seed in sorted({r["seed"] for r in rows}):
        for lag in (False, True, "sealed"):
            mine = sorted((r for r in rows if r["lag"] == lag and r["seed"] == seed), key=lambda r: r["s2"])
            if len(mine) >= 2 and not all(r["broke_down"] for r in mine):
                lines.append(f"  seed {seed}, lag {_name(lag)}: not every run broke down; the highest well "
                             f"pressure {slope(mine, 'breakdown_pressure'):+.2f}")
            elif len(mine) >= 2:
                lines.append(f"  seed {seed}, lag {_name(lag)}: Pb {slope(mine, 'breakdown_pressure'):+.2f}, "
                             f"Pp {slope(mine, 'propagation_pressure'):+.2f}")
    return "\n".join(lines)


def design(seconds, record) -> str:
    """Table 4's 25 runs at ``seconds`` of injection without and with the lag (one
    sweep each, resumed from ``record``): Eq. 10 fits of Pb and Pp, the free fit of Pb,
    and Pb run by run."""
    from dem.lab.injection import injection_sweep
    from dem.papers import FIELD, TABLE4, regression

    st, s2, s1, p0 = (np.array(v, dtype=float) for v in zip(*[(r[3], r[2], r[1] * r[2], r[4]) for r in TABLE4]))
    field = [FIELD[k] / 1e6 for k in ("tensile_strength", "s1", "s2", "pore_pressure")]
    lines, pbs = [], {}
    for lag in (False, True):
        extra = dict(fluid_lag=True) if lag else {}
        jobs = [dict(s1=ratio * s2_ * 1e6, s2=s2_ * 1e6, pore_pressure=p0_ * 1e6, tensile_strength=st_ * 1e6,
                     time=seconds, **extra) for _, ratio, s2_, st_, p0_, _ in TABLE4]
        cpu = time.process_time()
        results = injection_sweep(jobs, record=record, workers=1).results
        cpu = time.process_time() - cpu
        pb = pbs[lag] = np.array([r["breakdown_pressure"] for r in results]) / 1e6
        pp = np.array([r["propagation_pressure"] for r in results]) / 1e6
        a, c, R = regression(st, s1, s2, p0, pb)
        a_p, c_p, R_p = regression(st, s1, s2, p0, pp)
        free = np.linalg.lstsq(np.column_stack([st, s1, s2, p0, np.ones_like(st)]), pb, rcond=None)[0]
        lines.append(f"lag {_name(lag)}: Pb {pb.min():.2f}-{pb.max():.2f} MPa, Eq. 10 a {a:.3f} c {c:.3f} R {R:.3f} "
                     f"(at the field's loads {a * field[0] - field[1] + c * field[2] - field[3]:.1f} MPa); Pp a "
                     f"{a_p:.3f} c {c_p:.3f} R {R_p:.3f}; free fit Pb = {free[0]:.2f} st {free[1]:+.2f} s1 "
                     f"{free[2]:+.2f} s2 {free[3]:+.2f} P0 {free[4]:+.1f}; ledgers <= "
                     f"{max(r['fluid_mass_error'] for r in results):.1e}; {cpu:.0f} CPU s")
    change = 100 * (pbs[True] / pbs[False] - 1)
    lines.append("Pb with the lag over Pb without, run by run (%): " + " ".join(f"{v:+.1f}" for v in change))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the paper's radii)")
    parser.add_argument("--s2", type=float, nargs="+", default=list(S2), help="MPa")
    parser.add_argument("--time", type=float, default=60.0, help="field injection time, s")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--sealed", action="store_true", help="also the bound of an endless lag (SEALED_EXTRA_GAP)")
    parser.add_argument("--design", action="store_true",
                        help="Table 4's 25 runs instead (at --time s), without and with the lag")
    parser.add_argument("--out", default="benchmarks/out/lag.jsonl")
    args = parser.parse_args(argv)
    if args.design:
        print(design(args.time, args.out.replace(".jsonl", "_design.jsonl")))
        return 0
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    done = []
    if os.path.exists(args.out):
        with open(args.out) as f:
            done = [json.loads(line) for line in f if line.strip()]
    rows = []
    for seed in args.seeds:
        for s2 in args.s2:
            for lag in (False, True) + (("sealed",) if args.sealed else ()):  # interleaved: the load drifts alike
                old = [r for r in done if r["lag"] == lag and r["s2"] == s2 * 1e6 and r["seed"] == seed
                       and r["time"] == args.time
                       and (args.discs is None or abs(r["discs"] - args.discs) < 0.1 * args.discs)]
                if old:
                    rows.append(old[-1])
                    continue
                row = run(s2 * 1e6, lag, args.discs, args.time, seed)
                rows.append(row)
                with open(args.out, "a") as f:
                    f.write(json.dumps(row) + "\n")
                print(table([row]).splitlines()[2], flush=True)
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
