"""The UCS of the hollow cylinder's material at the preset's radii and at the annulus's.

    NUMBA_NUM_THREADS=1 python benchmarks/hollow_ucs.py [--discs 2000] [--seeds 0] [--rate 1]
                                                        [--skip-preset]
    NUMBA_NUM_THREADS=1 python benchmarks/hollow_ucs.py --sample-discs 480 1382 3500 [--seeds 0 1 2] [--rate 10]

The hollow-cylinder test (``dem.lab.hollow``) compares its failure pressure with the UCS
of the same material; by default it runs the uniaxial test at the preset's radii (~1390
discs in paper 4's 37.8 x 100 mm sample), while its annulus of ``--discs`` discs has
finer ones (``dem.lab.hollow.annulus_material``: 2000 asked, radii x 0.375).  This runs
the same uniaxial test (``dem.lab.run_lab_test``, platens ``--rate`` x the preset's
speed: 1 is the hollow test's own, 10 the calibration's) on the sample made of the
annulus's discs (~9900 of them) beside the preset's, and prints E, nu, UCS, the ratio
and CPU seconds (``time.process_time``) with the load.  ``--sample-discs N ...`` runs
instead a size series: the same 37.8 x 100 mm sample made of about ``N`` discs
(``Material.scaled(n=N)``), printing how many mean disc diameters it is across.

Why it can differ: bond and contact parameters are per unit area, so a finer disc is
the same rock with finer grains, and a sample of the same size in finer discs is, by
the model's scale invariance, a larger sample in disc diameters (59 across instead of
22): what the comparison measures is the UCS's size effect in grains.

Measured (one numba thread, two shared cores at load 5-13; the CPU seconds are per
sample).  The annulus's radii against the preset's, ``--rate 10``: seed 0 (459 CPU s),
1382 discs E 36.66 GPa, nu 0.208, UCS 50.76 MPa; 9878 discs E 41.05 GPa, nu 0.205,
UCS 58.54 MPa, 1.153 x; seed 1: 1380 discs UCS 54.10 MPa; 9839 discs E 40.52 GPa, nu 0.207,
UCS 59.46 MPa, 1.099 x (445 CPU s).

The size series (``--sample-discs 250 480 1382 3500``, ``--rate 10``; W: the sample's
width in mean disc diameters; the 59-across row is the annulus's radii above):

       W    seeds   UCS MPa mean (range)       CPU s each
     9.4    0-5     45.5 (33.2-59.5)             2-6
    13.1    0-5     45.8 (39.9-50.9)             3-5
    22.2    0-5     52.1 (49.7-55.0)            16-27   (+ the preset's radii: 50.76, 54.10)
    35.3    0-2     55.2 (54.0-56.1)            80-97
    59.0    0-1     59.0 (58.5-59.5)              ~440

The UCS grows with the sample's size in grains and has not levelled off at 59 across:
+14 % from 13 to 22 across, +13 % from 22 to 59; below ~13 across the seeds scatter by
+-20 %, and the mean stops falling.  ``UCS = UCS_bulk (1 - w / W)`` over every sample
(:func:`bulk_ucs`): UCS_bulk 58.8 MPa, w 2.4 diameters (over W >= 13: 61.7 MPa, 3.4): a weak layer along the free surfaces, about as thick as what the hollow
cylinder's loaded ring leaves out of its wall (12.9 - 9.7 = 3.2 diameters, 1698 discs).

The platens' rate (``--rate 1``, the hollow test's own, against 10): at 13.1 across,
seeds 0-2, 39.86 / 44.06 / 43.06 MPa against 39.88 / 44.46 / 47.23 (-0.1, -0.9, -8.8
%; 19-26 CPU s each); at the preset's radii, seed 0, 45.86 against 50.76 (-9.7 %; 138
CPU s against 21), seed 1, 54.03 against 54.10 (-0.1 %).  Ten times slower platens lower the UCS by 0-10 %, the
same at 13 and 22 across within the seeds' spread; the 59-across sample at rate 1
(~2900 CPU s: 6.6 x its 440 at 10x, the preset's ratio) was not run.
"""

from __future__ import annotations

import argparse
import os
import time

from dem.lab import run_lab_test
from dem.lab.hollow import DEFAULT_DISCS, annulus_material
from dem.materials import preset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=DEFAULT_DISCS, help="the annulus's disc count asked for")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--rate", type=float, default=1.0)
    parser.add_argument("--skip-preset", action="store_true", help="only the annulus's radii")
    parser.add_argument("--sample-discs", nargs="+", type=int, default=None,
                        help="a size series instead: the uniaxial sample made of about N discs, each N")
    args = parser.parse_args()
    base = preset("limestone")
    if args.sample_discs:
        size_series(base, args.sample_discs, args.seeds, args.rate)
        return
    fine = annulus_material(base, args.discs)
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}; "
          f"r_min {base.r_min * 1e3:.4f} mm (preset), {fine.r_min * 1e3:.4f} mm (annulus of {args.discs})",
          flush=True)
    cases = ([] if args.skip_preset else [("preset radii", base)]) + [("annulus radii", fine)]
    ucs = {}
    for label, material in cases:
        for seed in args.seeds:
            c0, w0 = time.process_time(), time.perf_counter()
            r = run_lab_test("uniaxial", material.scaled(rate=args.rate), seed=seed)
            ucs.setdefault(label, []).append(r["ucs"])
            print(f"{label:>13} seed {seed}: {r['particles']:5d} discs  E {r['E'] / 1e9:6.2f} GPa  nu {r['nu']:.3f}  "
                  f"UCS {r['ucs'] / 1e6:6.2f} MPa  peak strain {r['peak_strain']:.2e}  cpu "
                  f"{time.process_time() - c0:.0f} s  wall {time.perf_counter() - w0:.0f} s  "
                  f"load {os.getloadavg()[0]:.2f}", flush=True)
    if len(ucs) == 2:
        mean = {k: sum(v) / len(v) for k, v in ucs.items()}
        print(f"UCS at the annulus's radii / at the preset's: {mean['annulus radii'] / mean['preset radii']:.3f}")


def size_series(base, sample_discs, seeds, rate) -> None:
    """The UCS of the same 37.8 x 100 mm sample made of about ``N`` discs for each ``N``
    (finer discs: more grains across), one row per seed, then the mean and spread."""
    width = base.uniaxial_size[0]
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}; "
          f"rate {rate:g} x the preset's platen speed", flush=True)
    summary = []
    for n in sample_discs:
        material = base.scaled(n=n, rate=rate)
        across = width / (material.r_min * (1 + material.radius_ratio))  # mean diameter of uniform radii
        values = []
        for seed in seeds:
            c0, w0 = time.process_time(), time.perf_counter()
            r = run_lab_test("uniaxial", material, seed=seed)
            values.append(r["ucs"])
            print(f"asked {n:5d} seed {seed}: {r['particles']:5d} discs, {across:5.1f} across  E {r['E'] / 1e9:6.2f} GPa"
                  f"  nu {r['nu']:.3f}  UCS {r['ucs'] / 1e6:6.2f} MPa  cpu {time.process_time() - c0:.0f} s  "
                  f"wall {time.perf_counter() - w0:.0f} s  load {os.getloadavg()[0]:.2f}", flush=True)
        summary.append((n, across, values))
    print("asked  across  UCS MPa: mean, min-max over the seeds")
    for n, across, values in summary:
        print(f"{n:5d} {across:7.1f}  {sum(values) / len(values) / 1e6:6.2f}, "
              f"{min(values) / 1e6:.2f}-{max(values) / 1e6:.2f} ({len(values)} seeds)")
    if len(summary) >= 2:
        bulk, layer = bulk_ucs([a for _, a, v in summary for _ in v], [u for _, _, v in summary for u in v])
        print(f"UCS = UCS_bulk (1 - w / W) fitted over every sample (W discs across): UCS_bulk {bulk / 1e6:.2f} MPa, "
              f"w {layer:.2f} disc diameters")


def bulk_ucs(across, ucs) -> tuple:
    """The UCS a sample would have with no edges, by least squares of ``UCS = UCS_bulk (1
    - w / W)`` (linear in ``1 / W``) over samples ``across`` (``W``) mean disc diameters
    wide: returns ``(UCS_bulk, w)``, Pa and diameters.  ``w`` reads as the weak layer of
    discs bonded on one side only, along the sample's free surfaces (the same thing that
    makes the hollow cylinder's loaded ring thinner than its wall)."""
    import numpy as np

    slope, intercept = np.polyfit(1.0 / np.asarray(across, dtype=float), np.asarray(ucs, dtype=float), 1)
    return float(intercept), float(-slope / intercept)


if __name__ == "__main__":
    main()
