"""What sets the breakdown pressure of paper 2's injection in this model?  One table of Pb
against the parameters the paper does not give, or gives without their effect.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_breakdown.py [--discs N] [--only NAME ...] [--seeds 0 1]
        [--out FILE]

Paper 2's base case (s1 9.36, s2 7.2, P0 4 MPa, 8.676 m^3/h; Hubbert-Willis 9.61 MPa with
this coal's 1.37 MPa) at the paper's radii (~2100 discs; ``--discs 300`` for the fast
model), injected for ``--time`` s (breakdown comes in the first tens of seconds; the time
is stretched by 1 / rate factor so that each run injects the same volume), one change
at a time:

* the well's radius, in mean disc radii (default 2);
* the pipes: a0 5, 80, 200 um (default 20 um), F0 (default 1e7 N), and closed pipes (a0 1 nm: no leak-off
  into the intact rock, non-penetrating; a broken bond still opens a + gap);
* the pressurisation: the injection rate x 1/3 and x 3, and the time scale S 33 and 300
  (default 100);
* the bonds: the macroscopic tensile strength 0.7, 2.74 and 5.48 MPa (bond strengths
  scaled, default 1.37);
* the fluid's viscosity x 1e3 and x 1e5 (the fluid lags behind the opening crack);
* the loads, for the slopes Hubbert-Willis predicts: s2 + 2 MPa (HW + 6), s1 + 2 MPa
  (HW - 2), P0 + 2 MPa (HW - 2).

Measured (paper's radii, 2124 discs, seed 0 unless said; 120 s of injection, 14-38 CPU s a
run on one thread; load 9-13 on two cores), Pb in MPa, Hubbert-Willis 9.61, with intact
bonds in tension opened by their stretch (``PipeAperture.bonded_tension="stretch"``, the
default then; under today's "closed" the base run's Pb is 12.74 MPa, seed 1 12.61, over
400 s in 100 records, ``benchmarks/injection_arrest.py``):

=============================  =====  =====  ==================================
run                            Pb     /HW    note
=============================  =====  =====  ==================================
base, seeds 0, 1, 2            10.67  1.11   11.44, 9.91: seeds scatter +-7 %
closed pipes (a0 1 nm)         10.21  1.06   seed 1 11.31: no leak-off, same Pb
a0 5 / 80 / 200 um             10.19  10.03  200 um: no breakdown (peak 6.08)
F0 1e6 / 1e8 N                 10.05  10.65
well 1.5 / 4 / 6 mean radii    10.92  11.32  9.60; closed and well 4: 9.88
rate x 3 / x 1/3               11.33  10.39
time scale S 33 / 300          10.25  11.59  +4 % from 33 to 100, +9 % to 300
viscosity x 1e3 / x 1e5        11.05  12.31
sigma_t 0.69 / 2.74 / 5.48     8.89   12.44  5.48: no breakdown, leak-off caps 13.8
s2 + 2 (HW + 6)                12.35         dPb/ds2 0.84 (HW 3, paper's Eq. 10 5.7)
s1 + 2 (HW - 2)                9.35          dPb/ds1 -0.66 (HW -1)
P0 + 2 (HW - 2)                10.72         dPb/dP0 0.03 (HW -1)
dry, well 2 / 6 (no flow)      11.05  10.25  first bond; cracks at 3 a: 20.8, 22.2
=============================  =====  =====  ==================================

Every choice the paper leaves open (a0, F0, the well's size) and the pressurisation
moves Pb by at most ~15 %, about the seeds' scatter; none comes near the paper's 4-5x
Hubbert-Willis.  Leak-off does not set it (closed pipes give the same Pb: the well's
pressure rises on the fluid's storage alone; only a0 >= 80 um drains it).  What the
measurements say sets it: the first bond at the well, broken by the fluid in the wall's
pores (its pressure follows the in-situ stresses at a quarter to two thirds of Kirsch's
factors, :func:`dem.fluid.verification.case_hole_in_situ`), and the fluid following the
crack at once: kept out of the cracks (dry), the cracks need ~2.2x Hubbert-Willis to
reach 3 well radii.

Each finished run is appended to ``--out`` (JSON lines) as it ends, so a run cut short
keeps its rows; the table prints at the end: Pb, Pb / Hubbert-Willis (with that run's
tensile strength), breakdown time, cracks, CPU seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from dem.fluid.domains import PipeAperture
from fracnet import WATER, Fluid
from dem.lab.injection import COAL_PIPES, MEASURED_TENSILE_STRENGTH, coal_injection_material, injection_test
from fem_check.kirsch import hubbert_willis

BASE = dict(s1=9.36e6, s2=7.2e6, pore_pressure=4e6)


def pipes(**change):
    values = dict(a0=COAL_PIPES.a0, half_force=COAL_PIPES.half_force, a_max=COAL_PIPES.a_max,
                  bonded_tension=COAL_PIPES.bonded_tension)
    values.update(change)
    return PipeAperture(**values, source=f"benchmark: {change}")


#: name: (what it changes, injection_test keyword changes, rate factor)
VARIANTS = {
    "base": ("defaults", {}, 1.0),
    "stretch": ("intact bonds in tension open by their stretch",
                dict(pipes=pipes(bonded_tension="stretch")), 1.0),
    "closed pipes": ("a0 1 nm (no leak-off)", dict(pipes=pipes(a0=1e-9)), 1.0),
    "well 4": ("well radius 4 mean radii", dict(well_radius=4.0), 1.0),
    "a0 5um": ("a0 5 um", dict(pipes=pipes(a0=5e-6)), 1.0),
    "a0 80um": ("a0 80 um", dict(pipes=pipes(a0=8e-5)), 1.0),
    "a0 200um": ("a0 200 um", dict(pipes=pipes(a0=2e-4)), 1.0),
    "st x2": ("sigma_t 2.74 MPa", dict(tensile_strength=2.74e6), 1.0),
    "rate x3": ("rate x 3", {}, 3.0),
    "rate /3": ("rate / 3", {}, 1.0 / 3.0),
    "F0 1e6": ("F0 1e6 N", dict(pipes=pipes(half_force=1e6)), 1.0),
    "F0 1e8": ("F0 1e8 N", dict(pipes=pipes(half_force=1e8)), 1.0),
    "well 6": ("well radius 6 mean radii", dict(well_radius=6.0), 1.0),
    "st x4": ("sigma_t 5.48 MPa", dict(tensile_strength=5.48e6), 1.0),
    "st /2": ("sigma_t 0.69 MPa", dict(tensile_strength=0.685e6), 1.0),
    "S 33": ("time scale 33", dict(time_scale=33.0), 1.0),
    "S 300": ("time scale 300", dict(time_scale=300.0), 1.0),
    "closed, well 4": ("a0 1 nm and well 4 mean radii", dict(pipes=pipes(a0=1e-9), well_radius=4.0), 1.0),
    "well 1.5": ("well radius 1.5 mean radii", dict(well_radius=1.5), 1.0),
    "viscous x1e3": ("fluid viscosity x 1000 (lag into the crack)",
                     dict(fluid=Fluid(viscosity=1e3 * WATER.viscosity, bulk_modulus=WATER.bulk_modulus)), 1.0),
    "viscous x1e5": ("fluid viscosity x 1e5",
                     dict(fluid=Fluid(viscosity=1e5 * WATER.viscosity, bulk_modulus=WATER.bulk_modulus)), 1.0),
    "s2 +2": ("s2 9.2 MPa (HW + 6 MPa)", dict(s2=9.2e6), 1.0),
    "s1 +2": ("s1 11.36 MPa (HW - 2 MPa)", dict(s1=11.36e6), 1.0),
    "P0 +2": ("P0 6 MPa (HW - 2 MPa)", dict(pore_pressure=6e6), 1.0),
}


def run(name, discs, seconds, seed):
    what, change, rate_factor = VARIANTS[name]
    change = dict(change)
    material = coal_injection_material(50.0, discs)
    mean_radius = material.r_min * (1 + material.radius_ratio) / 2
    if "well_radius" in change:
        change["well_radius"] = change["well_radius"] * mean_radius
    st = change.get("tensile_strength", MEASURED_TENSILE_STRENGTH)
    loads = {**BASE, **{k: change.pop(k) for k in list(change) if k in BASE}}
    cpu = time.process_time()
    result = injection_test("coal", n=discs, rate=rate_factor * 8.676 / 3600, injection_time=seconds / rate_factor,
                            seed=seed, records=400, **loads, **change)
    hw = hubbert_willis(loads["s1"], loads["s2"], st, loads["pore_pressure"])
    return dict(name=name, what=what, discs=int(result.counts["n_discs"]), seed=seed,
                breakdown_pressure=result.breakdown_pressure, broke_down=result.broke_down,
                breakdown_time=result.breakdown_time, hubbert_willis=hw, n_cracks=result.n_cracks,
                fracture_half_length=result.fracture_half_length, fluid_mass_error=result.fluid_mass_error,
                cpu_seconds=time.process_time() - cpu, load=os.getloadavg()[0])


def dry_run(discs, seed, well_radius=2.0):
    """The same loads with no flow at all (:func:`dem.fluid.verification.hole_in_situ`):
    the well's domain pressurised 0.05 MPa per 100 steps, the network never rebuilt, so
    the fluid does not follow the cracks: the first-bond pressure, and the pressure at
    which the (dry) cracks reach 3 hole radii."""
    from dem.fluid.verification import hole_in_situ

    cpu = time.process_time()
    n = discs if discs is not None else coal_injection_material(50.0).uniaxial_discs
    out = hole_in_situ(seed, n=n, well_radius=well_radius, measure_stress=False, runaway=3.0, **BASE)
    return dict(name=f"dry, well {well_radius:g}", what="no flow: fluid never enters the cracks", seed=seed,
                discs=out["n_discs"], first_bond=out["first_crack_pressure"], runaway=out["runaway_pressure"],
                hubbert_willis=out["hubbert_willis"], cpu_seconds=time.process_time() - cpu,
                load=os.getloadavg()[0])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the paper's radii)")
    parser.add_argument("--time", type=float, default=120.0, help="field injection time at the base rate, s")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--only", nargs="+", choices=list(VARIANTS) + ["none"], help="these variants (default: all)")
    parser.add_argument("--dry", type=float, nargs="*", metavar="WELL",
                        help="also (or, with --only none, only) the no-flow pressurisation at these well radii")
    parser.add_argument("--out", default="benchmarks/out/breakdown.jsonl")
    args = parser.parse_args(argv)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    for well, seed in [(w, seed) for seed in args.seeds for w in args.dry or ()]:
        row = dry_run(args.discs, seed, well)
        with open(args.out, "a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"{row['name']:16s} {row['what']:32s} seed {seed} first bond {row['first_bond'] / 1e6:6.2f} MPa "
              f"(/HW {row['first_bond'] / row['hubbert_willis']:4.2f}), cracks at 3 a {row['runaway'] / 1e6:6.2f} MPa "
              f"(/HW {row['runaway'] / row['hubbert_willis']:4.2f})  CPU {row['cpu_seconds']:5.0f} s", flush=True)
    if args.only == ["none"]:
        return 0
    rows = []
    for name, seed in [(name, seed) for seed in args.seeds for name in args.only or VARIANTS]:
        row = run(name, args.discs, args.time, seed)
        rows.append(row)
        with open(args.out, "a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"{name:16s} {row['what']:32s} seed {seed} Pb {row['breakdown_pressure'] / 1e6:6.2f} MPa  "
              f"Pb/HW {row['breakdown_pressure'] / row['hubbert_willis']:5.2f}  broke {row['broke_down']!s:5s} "
              f"at {row['breakdown_time']:6.1f} s  cracks {row['n_cracks']:4d}  CPU {row['cpu_seconds']:5.0f} s  "
              f"load {row['load']:.1f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
