"""Flow round the closed spots: paper 3's fracture sheared as N parallel DEM slices of one
rough surface, the permeability from the aperture map at every record.

    python benchmarks/shear_slices.py [--stresses 1.9e6 20e6] [--discs 1000 | --fast] [--slices 8]
                                      [--subsets 4] [--displacement 4e-3] [--records 41]
                                      [--coupled [--own-datum]] [--record FILE.jsonl] [--save PREFIX]

For each normal stress it runs :func:`dem.lab.slices.shear_slices` (JRC 14.62, H 0.8,
surface seed 0; slice ``j`` on packing seed ``j``; 0.2 m/s; faces mismatched below the
discs), the slices one after another on one thread.  ``--record`` keeps every finished
slice (a JSON line each, :func:`fracrock.sweep.sweep`): a run killed and started again
resumes from the last finished slice; the records of a slice come together when it ends.
``--subsets 4`` also reads the series as every other slice of the 8 (spacing W/4, the
same width): how k depends on N (with ``--coupled`` its rows say which slices of the
coupled 8 they are: not a series of 4 under a block of their own).  ``--save PREFIX`` writes the maps of every record
(``PREFIX-<stress>MPa-<N>-s<surface seed>.npz``: x, z, aperture, y per record; k, closed
share...).

Printed per stress and N: a table of the records (the slices' mean shear stress and
dilation, the map's k = a_h^2 / 12 and closed share, the share of the flow that crosses
between slices, the slices' own chains: geometric mean and range of k, the map's mass
balance), then a summary: the initial k over the floor of a fracture closed everywhere
(``a_res^2 / 12``, 8.3e-14 m^2 for a_res = 1 um), largest and final k over the initial,
where the largest falls, the core's k (``a_h^3 / (12 D)``, D = 38 mm), and the CPU time.

Measured (Dec 2026, one thread, load 4.5-5.4 on two shared cores; ``--stresses 1.9e6 10e6
20e6 --slices 8 --subsets 4 1``): a slice of 930-967 discs costs 57-70 s CPU (specimen,
normal loading and 4 mm of shear, 41 records; 66-98 s at 10 MPa, load 5-7), about 3 min
wall at that load.

  MPa   N  map k0 m^2 (/floor)  max/k0 @ u       end/k0   closed         chains k0 (/floor)  max/k0   core k0  balance
  1.9   8  7.93e-12 (95.10)  20183.08 @ 4.00 mm  20183.08    19 ->   6 %   4.81e-13 (5.77)   34.68   2.0e-15   4e-09
  1.9   4  2.64e-12 (31.64)  26335.29 @ 4.00 mm  26335.29    17 ->   6 %   5.92e-13 (7.11)   30.95   3.9e-16   9e-09
  1.9   1  4.47e-13 ( 5.37)   26.82 @ 3.90 mm   25.51    17 ->   8 %   4.47e-13 (5.37)   26.82   2.7e-17   7e-09
 10.0   8  1.44e-13 ( 1.73)   96.78 @ 2.70 mm   52.09    74 ->  25 %   1.15e-13 (1.38)    8.41   5.0e-18   9e-09
 10.0   4  1.34e-13 ( 1.61)   50.07 @ 3.00 mm   16.41    74 ->  22 %   1.16e-13 (1.40)    9.99   4.5e-18   9e-09
 10.0   1  1.01e-13 ( 1.21)   86.68 @ 3.00 mm    4.40    83 ->  15 %   1.01e-13 (1.21)   86.68   2.9e-18   1e-08
 20.0   8  1.09e-13 ( 1.31)   61.55 @ 3.60 mm    6.94    88 ->  36 %   9.63e-14 (1.16)    4.09   3.3e-18   9e-09
 20.0   4  1.08e-13 ( 1.30)   38.04 @ 3.60 mm   32.30    87 ->  30 %   9.91e-14 (1.19)    4.78   3.3e-18   7e-09
 20.0   1  9.25e-14 ( 1.11)   16.03 @ 2.30 mm    6.06    90 ->  21 %   9.25e-14 (1.11)   16.03   2.6e-18   5e-09

(Figures since the maps take each slice's apertures from the nearest bin; a linear
interpolant opened closed bins read off their centres, and the same record gave at 20 MPa,
N = 8: k0 1.42e-13 (1.70), max/k0 3973, end/k0 19.6, closed 79 -> 25 %.  The record is
read back in 6 s.)

At 20 MPa (8 slices) k rises 12 times by the peak shear stress (1.5 mm), 8-62 times
between 1.6 and 3.6 mm, 6.9 times at the end (median over the last mm 12): no fall.  The
same maps with the harmonic / geometric mean of a^3 on the edges: largest 4.9 / 578
times, end 4.2 / 7.1; with a_res 0.1 / 3 um: end 7.0 / 6.7.  At 1.9 MPa the map is open
from the start; k drops to a fifteenth by 0.1 mm (the closed nodes 19 -> 46 %), then
climbs 20000 times k0 by 4 mm, no rise-then-fall.  At 10 MPa k rises 22 times by 1.2 mm,
97 at most and 52 times at the end (N = 8; 16 times with N = 4).  The slices ride up by
-37..940 um (20 MPa) and 1.0..3.2 mm (1.9 MPa) at 4 mm: they do not hold each other.

One upper block (``--coupled``: :func:`dem.lab.slices.coupled_run`, one servo on the
slices' mean normal stress, one normal and one shear displacement, the joints set back
from the whole fracture's first contact; ``--own-datum`` from each slice's own).  It
also prints, per slice, its normal stress (after the load, at the peak, at the end, the
mean over the shear), its row's closed share and its chain, then how well the mean was
held and the map's largest and median open aperture.  Measured (Dec 2026, ``--stresses
20e6 --slices 8 --subsets --coupled``, one thread, load 3.3-6.1 on two shared cores):
1484 s CPU for the 8 slices (186 s a slice; 609,550 steps each in lockstep), 46 min
wall.  That is 2.7 times the independent slices' 57-70 s of the earlier session, but
the machine was slower that hour, not the coupling: on the fast specimens in the same
hour (``--stresses 20e6 --fast --slices 8 --subsets --displacement 1.5e-3 --records
16``) a slice cost 27 s independent, 26 s coupled, 24 s coupled with ``--own-datum``.

  MPa   N  map k0 m^2 (/floor)  max/k0 @ u       end/k0   closed         chains k0 (/floor)  max/k0
 20.0   8  1.12e-13 ( 1.34)  116.66 @ 4.00 mm  116.66    87 ->  28 %   9.80e-14 (1.18)    3.83

The block rides up 549 um at 4 mm (-18 um at 0.4 mm; independent slices: -37..940 um),
the same in every slice to 2e-15 m; the mean normal stress stays 19.39-20.20 MPa at the
records.  k rises 15x by the peak shear stress (18.9 MPa at 1.3 mm), dips to 6.6x (2.0
mm) and 12x (3.6 mm) and ends 117x: no fall, the rise larger than the independent
slices' (6.9x at the end, 62x at most).  The load moves between the slices: after the
normal load they bear 18.0-23.3 MPa, at the end 4.0-36.2 MPa (std / mean 0.25, median
over the shear); slice 5, the one the block first rests on (datum shift 0; the others
start 5.8-24 um further open), bears 11.5 MPa on average over the shear and 4.0 at the
end, while slices 3 and 4 bear 24 MPa.  The closed nodes fall 87 -> 28 %.  Edge rule
and a_res (the same maps): end / k0 6.6 (harmonic), 1040 (geometric), 523 (a_res 0.1
um), 57 (3 um): a rise in every variant.

Fast specimens (360-385 discs), 20 MPa, 1.5 mm, the same 8 strips (the commands above):

  slices                         map k0 (/floor)  end/k0  closed      sigma_n of slices (std/mean, median)
  independent                    1.56e-13 (1.88)   14.5   79 -> 50 %  -
  one block, common datum        1.89e-13 (2.27)    4.8   74 -> 51 %  0.28 (10.6-30.9 MPa at the end)
  one block, each slice's datum  1.65e-13 (1.98)    7.5   75 -> 49 %  0.17

One block lowers the rise over 1.5 mm (4.8-7.5x against 14.5x), but k still rises
(coupled: 1.5x at 0.4 mm, 2.2-2.6x over 0.8-1.2 mm, 4.8x at 1.5 mm), no fall; the fast
slices' datums differ by up to 76 um (the sub-grid band of their coarser discs), by up
to 24 um on 930 discs.  (The common-datum row is from the code that sets the datum
before the specimens' release, 21 s CPU a slice at load 3-4; the others, and the 930-disc
figures above, from the code before it, which set it after the release: 4.7x, 75 -> 50 %.)
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from dem.lab.rough_shear import PAPER3_CORE_WIDTH
from dem.lab.slices import SliceShear, shear_slices
from dem.simulation import set_threads
from fracnet.trace import DEFAULT_RESIDUAL_APERTURE

FLOOR = DEFAULT_RESIDUAL_APERTURE**2 / 12  # m^2: the chain (or map) closed everywhere


def table(result: SliceShear, every: int = 4) -> str:
    """The records, every ``every``-th one, the peak and the last."""
    tau = result.shear_stress.mean(axis=0)
    dil = result.dilation.mean(axis=0)
    chains = result.chain_permeability
    gmean = np.exp(np.mean(np.log(chains), axis=0))
    peak = int(np.argmax(tau))
    sn, mean_sn = result.normal_stress, result.mean_normal_stress()
    lines = [" u mm  tau MPa  dil um   map k m^2   k/k0  closed %  cross %   chains k gmean (min-max) m^2"
             "        balance" + ("   slices' sigma_n min-max MPa (mean)" if result.coupled else "")]
    for i in range(len(result.displacement)):
        if i % every and i not in (peak, len(result.displacement) - 1):
            continue
        lines.append(f"{result.displacement[i] * 1e3:5.2f} {tau[i] / 1e6:7.2f} {dil[i] * 1e6:7.0f}   "
                     f"{result.permeability[i]:9.2e} {result.permeability[i] / result.permeability[0]:6.2f}  "
                     f"{100 * result.closed[i]:6.1f}   {100 * result.cross_flow[i]:6.1f}    {gmean[i]:9.2e} "
                     f"({chains[:, i].min():.2e}-{chains[:, i].max():.2e})   {result.balance[i]:.1e}"
                     + (f"   {sn[:, i].min() / 1e6:6.2f}-{sn[:, i].max() / 1e6:6.2f} ({mean_sn[i] / 1e6:.2f})"
                        if result.coupled else "")
                     + ("  <- peak tau" if i == peak else ""))
    return "\n".join(lines)


def summary_line(sigma: float, result: SliceShear) -> str:
    """One row: stress, N, k0 (and over the floor), largest / k0 (where), final / k0,
    closed share initially and at the end, chains' k0 and their largest / k0 (geometric
    means over the slices), core k0, mass balance."""
    k = result.permeability
    chains = result.chain_permeability
    chain_k0 = np.exp(np.mean(np.log(chains[:, 0])))
    chain_rise = np.exp(np.mean(np.log(chains.max(axis=1) / chains[:, 0])))
    return (f"{sigma / 1e6:5.1f} {len(result.z):3d}  {k[0]:.2e} ({k[0] / FLOOR:5.2f})  "
            f"{k.max() / k[0]:6.2f} @ {result.displacement[np.argmax(k)] * 1e3:4.2f} mm  {k[-1] / k[0]:6.2f}   "
            f"{100 * result.closed[0]:3.0f} -> {100 * result.closed[-1]:3.0f} %   "
            f"{chain_k0:.2e} ({chain_k0 / FLOOR:4.2f})"
            f"  {chain_rise:6.2f}   {result.core_permeability()[0]:.1e}   {result.balance.max():.0e}")


def sensitivity(result: SliceShear) -> str:
    """How much the figures depend on the edge rule and the residual aperture: k0,
    largest / k0 and final / k0 recomputed from the same maps with the harmonic and
    geometric means of a^3 and with a_res 0.1 and 3 um."""
    out = []
    variants = (("harmonic", dict(conductance="harmonic")), ("geometric", dict(conductance="geometric")),
                ("a_res 0.1 um", dict(residual_aperture=0.1e-6)), ("a_res 3 um", dict(residual_aperture=3e-6)))
    for label, kwargs in variants:
        k = SliceShear.from_runs(result.runs, width=result.width, **kwargs).permeability
        out.append(f"{label}: k0 {k[0]:.2e}, max/k0 {k.max() / k[0]:.3g}, end/k0 {k[-1] / k[0]:.3g}")
    k = result.permeability
    tail = result.displacement >= result.displacement[-1] - 1e-3
    return ("   median k/k0 over the last mm " + f"{np.median(k[tail]) / k[0]:.3g}" + "; the same maps with "
            + "; ".join(out))


def coupled_report(sigma: float, result: SliceShear) -> str:
    """Under one upper block: which slices bear the load.  Per slice: its position, how
    much further open its joints started (the common datum), its normal stress after
    the normal load, at the peak of the mean shear stress, at the end and its mean over
    the shear, its row's closed share at the start and the end, its chain's k0 and
    end / k0; then how well the servo held the mean and the spread of the dilation
    across slices (one block: round-off)."""
    sn = result.normal_stress
    peak = int(np.argmax(result.shear_stress.mean(axis=0)))
    lines = ["  slice  z mm  datum shift um   sigma_n MPa: loaded  peak   end  mean   closed % start->end"
             "   chain k0 m^2  end/k0"]
    for j, run in enumerate(result.runs):
        closed = [np.mean(m["aperture"][j] <= DEFAULT_RESIDUAL_APERTURE) for m in (result.maps[0], result.maps[-1])]
        chain = result.chain_permeability[j]
        stresses = " ".join(f"{value / 1e6:{w}.2f}" for value, w in zip((sn[j, 0], sn[j, peak], sn[j, -1],
                                                                       sn[j, 1:].mean()), (8, 6, 5, 5)))
        lines.append(f"  {j:5d} {result.z[j] * 1e3:5.2f}  {result.datum_shifts[j] * 1e6:10.1f}        {stresses}"
                     f"   {100 * closed[0]:5.1f} -> {100 * closed[1]:5.1f}        {chain[0]:.2e}"
                     f"  {chain[-1] / chain[0]:6.2f}")
    mean = result.mean_normal_stress()
    spread = np.ptp(result.dilation, axis=0).max()
    cv = (sn.std(axis=0) / sn.mean(axis=0))[1:]
    lines.append(f"  mean sigma_n over the records {mean.min() / 1e6:.3f}-{mean.max() / 1e6:.3f} MPa "
                 f"(target {sigma / 1e6:g}; largest error {np.abs(mean / sigma - 1).max() * 100:.2f} %); "
                 f"slices' sigma_n spread (std / mean) over the shear {cv.min():.2f}-{cv.max():.2f} (median "
                 f"{np.median(cv):.2f}); dilation {result.dilation.mean(axis=0).min() * 1e6:.0f}.."
                 f"{result.dilation.mean(axis=0).max() * 1e6:.0f} um, across slices within {spread:.1e} m")
    opening = []
    for label, m in (("start", result.maps[0]), ("peak", result.maps[peak]), ("end", result.maps[-1])):
        a = m["aperture"]
        open_ = a[a > DEFAULT_RESIDUAL_APERTURE]
        opening.append(f"{label} {a.max() * 1e6:.0f} / {np.median(open_) * 1e6 if open_.size else 0:.0f} um")
    lines.append("  the map's largest / median open aperture: " + ", ".join(opening))
    return "\n".join(lines)


SUMMARY_HEADER = ("  MPa   N  map k0 m^2 (/floor)  max/k0 @ u       end/k0   closed         chains k0 (/floor)"
                  "  max/k0   core k0 m^2  balance")


def save(path: str, result: SliceShear) -> None:
    """The maps of every record (padded with NaN: the bins shorten with the shear) and
    the records' figures, numpy .npz, through a temporary file."""
    width = max(len(m["x"]) for m in result.maps)
    pad = lambda a: np.pad(a, [(0, 0)] * (a.ndim - 1) + [(0, width - a.shape[-1])], constant_values=np.nan)  # noqa
    with open(path + ".tmp", "wb") as f:
        np.savez(f, x=np.array([pad(m["x"]) for m in result.maps]), z=result.z,
                 aperture=np.array([pad(m["aperture"]) for m in result.maps]),
                 y=np.array([pad(m["y"]) for m in result.maps]), displacement=result.displacement,
                 permeability=result.permeability, hydraulic_aperture=result.hydraulic_aperture,
                 closed=result.closed, cross_flow=result.cross_flow, balance=result.balance,
                 chain_permeability=result.chain_permeability, shear_stress=result.shear_stress,
                 dilation=result.dilation)
    os.replace(path + ".tmp", path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stresses", type=float, nargs="+", default=[1.9e6, 20e6])
    parser.add_argument("--discs", type=int, default=None, help="disc count (default 1000, about 930 kept)")
    parser.add_argument("--fast", action="store_true", help="the fast specimen (about 380 discs)")
    parser.add_argument("--slices", type=int, default=8)
    parser.add_argument("--subsets", type=int, nargs="*", default=[4],
                        help="also read the series as N evenly spaced slices of it (N dividing --slices)")
    parser.add_argument("--displacement", type=float, default=4e-3)
    parser.add_argument("--records", type=int, default=41)
    parser.add_argument("--record", default=None, help="JSON-lines record of the finished slices (resumes)")
    parser.add_argument("--save", default=None, help="file prefix for the maps (PREFIX-<stress>MPa-<N>-s<surface seed>.npz)")
    parser.add_argument("--coupled", action="store_true",
                        help="one rigid upper block over the slices (one servo on the mean normal stress)")
    parser.add_argument("--own-datum", action="store_true",
                        help="with --coupled: each slice's joints set back from its own first contact")
    parser.add_argument("--surface-seed", type=int, default=0, help="the rough surface's seed (default 0)")
    args = parser.parse_args(argv)
    if args.fast and args.discs is not None:
        parser.error("give --fast or --discs, not both")
    for n in args.subsets:
        if n < 1 or args.slices % n:
            parser.error(f"--subsets {n} does not divide --slices {args.slices}")
    set_threads(1)
    options = dict(records=args.records)
    options.update(fast=True) if args.fast else options.update(n=args.discs or 1000)
    if args.surface_seed:  # only when asked: the parameters (and the record's keys) of seed 0 stay as they were
        options.update(surface_seed=args.surface_seed)
    if args.own_datum:
        if not args.coupled:
            parser.error("--own-datum needs --coupled")
        options.update(datum="own")
    rows = []
    for sigma in args.stresses:
        cpu, wall = time.process_time(), time.perf_counter()
        full = shear_slices(sigma, args.displacement, args.slices, record=args.record, workers=1, progress=False,
                            coupled=args.coupled, **options)
        discs = sorted({run["discs"] for run in full.runs})
        kind = "coupled slices" if args.coupled else "slices"
        print(f"\n== {sigma / 1e6:g} MPa, {args.slices} {kind} of {discs[0]}-{discs[-1]} discs, "
              f"{args.displacement * 1e3:g} mm; slices' CPU {full.seconds:.0f} s "
              f"({full.seconds / len(full.z):.0f} s each; this call {time.process_time() - cpu:.0f} s CPU, "
              f"{time.perf_counter() - wall:.0f} s wall, the rest read from the record)", flush=True)
        for n in sorted({args.slices, *args.subsets}, reverse=True):
            result = full if n == args.slices else SliceShear.from_runs(full.runs[::args.slices // n],
                                                                       width=PAPER3_CORE_WIDTH)
            # A subset of a coupled series is not a coupled series of n slices: its
            # slices were held by the block over all of them.  Labelled as such.
            picked = ", ".join(str(j) for j in range(0, args.slices, args.slices // n))
            subset = f", slices {picked} of the coupled {args.slices}" if args.coupled and n != args.slices else ""
            print(f"-- N = {n}{subset} (z = {', '.join(f'{z * 1e3:.2f}' for z in result.z)} mm)")
            print(table(result))
            rows.append(summary_line(sigma, result) + (f"  (of the coupled {args.slices})" if subset else ""))
            print(sensitivity(result))
            if result.coupled:
                print(coupled_report(sigma, result))
            if args.save:
                save(f"{args.save}-{sigma / 1e6:g}MPa-{n}-s{args.surface_seed}.npz", result)
    print("\n" + SUMMARY_HEADER + "\n" + "\n".join(rows))
    print(f"(floor a_res^2 / 12 = {FLOOR:.2e} m^2, a_res = {DEFAULT_RESIDUAL_APERTURE * 1e6:g} um)")
    os.system("uptime")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
