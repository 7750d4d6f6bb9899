"""What sets the breakdown pressure of paper 2's injection in this model?  One table of Pb
against the parameters the paper does not give, or gives without their effect.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_breakdown.py [--discs N] [--only NAME ...] [--seeds 0 1]
        [--dry WELL ...] [--dry-loads LOADS ...] [--out FILE]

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
  (HW - 2), P0 + 2 MPa (HW - 2);
* the aperture law of an intact bond in tension: ``stretch`` (the law before today's
  "closed" default);
* ``--dry WELL ... [--dry-loads base "s2 +2" ...]``: no flow at all, the well's domain
  pressurised until the first bond breaks and until the cracks reach 3 well radii.

Measured under injection procedure 3: the "closed" law (intact bonds in tension keep a0
until they break, ``PipeAperture.bonded_tension="closed"``) and box walls still carrying
the coal's friction, which kept ~0.27 of s - P0 from the rock (procedure 4 makes them
frictionless; the base run then breaks down at 13.70 MPa, seed 1 14.66, over 400 s in
200 records; the table was not re-run).  Paper's radii, 2127 discs (2098-2130 with
another well), seed 0, 120 s of injection in 400 records (0.3 s apart), 7-16 CPU s a run
on one thread (36 s for the first, which compiles), load 5-11 on two cores
(``--out benchmarks/out/breakdown_closed.jsonl``).  Pb in MPa, /HW against that run's
Hubbert-Willis (base 9.61).  The last column is the table measured before the law
changed, with intact bonds opened by their stretch (``"stretch"``, then the default,
on the code of then: load 9-13); the ``stretch`` variant runs that law on today's code.

==============================  ======  =====  =====  =======  ============  ==========================
run                             Pb      /HW    at s   cracks   stretch then  note
==============================  ======  =====  =====  =======  ============  ==========================
base                            12.91   1.34   13.5   46       10.67         +0.0 % on base
stretch (the old law, today)    11.50   1.20   10.7   45                     -10.9 % on base
closed pipes (a0 1 nm)          13.07   1.36   13.5   34       10.21         +1.3 % on base
a0 5 um                         12.89   1.34   13.1   34       10.19         -0.1 % on base
a0 80 um                        11.84   1.23   36.5   41       10.03         -8.3 % on base
a0 200 um                       6.12    0.64   -      0        none (6.08)   no breakdown: the peak well pressure
F0 1e6 N                        13.01   1.35   13.5   44       10.05         +0.8 % on base
F0 1e8 N                        12.99   1.35   13.9   44       10.65         +0.7 % on base
well 1.5 mean radii             14.46   1.50   8.3    50       10.92         +12.0 % on base
well 4 mean radii               14.73   1.53   40.5   51       11.32         +14.1 % on base
well 6 mean radii               13.20   1.37   76.2   40       9.60          +2.3 % on base
closed pipes and well 4         14.74   1.53   39.3   56       9.88          +14.2 % on base
rate x 3                        14.42   1.50   5.2    51       11.33         +11.7 % on base
rate x 1/3                      12.19   1.27   39.3   46       10.39         -5.6 % on base
time scale S 33                 12.18   1.27   12.6   37       10.25         -5.6 % on base
time scale S 300                14.31   1.49   15.5   51       11.59         +10.9 % on base
viscosity x 1e3                 13.07   1.36   13.5   48       11.05         +1.3 % on base
viscosity x 1e5                 13.08   1.36   13.5   34       12.31         +1.3 % on base
sigma_t 0.69 MPa                10.56   1.18   9.5    58       8.89          -18.1 % on base
sigma_t 2.74 MPa                17.78   1.62   22.6   28       12.44         +37.7 % on base
sigma_t 5.48 MPa                24.61   1.79   29.0   40       none (13.8)   +90.7 % on base
s2 + 2 (HW + 6)                 15.37   0.98   16.7   45       12.35         dPb/ds2 +1.23 (HW +3)
s1 + 2 (HW - 2)                 12.93   1.70   13.5   37       9.35          dPb/ds1 +0.01 (HW -1)
P0 + 2 (HW - 2)                 13.07   1.72   11.1   42       10.72         dPb/dP0 +0.08 (HW -1)
==============================  ======  =====  =====  =======  ============  ==========================

Seeds: under "stretch" then, seeds 0, 1, 2 gave 10.67, 11.44, 9.91 (+-7 %); under
"closed", seed 1 gives 12.61 (``benchmarks/injection_arrest.py``, 100 records over 400 s).
No flow at all (``--dry 2 --dry-loads base "s2 +2" "s1 +2" "P0 +2"``, the fluid never
enters the cracks; 7-12 CPU s a run; no pipe is ever rebuilt, so the aperture law does
not enter): the first bond breaks at 10.55 MPa (then 11.05) and the cracks reach 3 well
radii at 19.05 MPa (then 20.8; 1.98x HW); with s2 + 2 at 13.75 and 25.75, s1 + 2 9.50
and 19.15, P0 + 2 10.80 and 17.05.  Per MPa, the first bond moves with s2 +1.60, s1
-0.53, P0 +0.13; the cracks at 3 radii with s2 +3.35, s1 +0.05, P0 -1.00.

Kept shut, the intact bonds raise Pb by 12 % on the same code (11.50 -> 12.91 MPa), and
they change what moves it.  dPb/dsigma_t is 3.5 per MPa from 0.69 to 2.74 MPa (2.5 from
2.74 to 5.48; then 1.3 and a cap by leak-off; HW 1, Eq. 10 7.0): the well's wall no
longer drains through its stretched bonds, so a stronger rock holds a higher pressure.
dPb/ds2 rose from 0.84 to 1.23, still well under HW's 3 and Eq. 10's 5.7, and Pb does
not fall with s1 or P0 (+0.01, +0.08 against HW's -1).  Every choice the paper leaves
open (a0 up to 80 um, F0, leak-off, viscosity) moves Pb by at most 8 %; the well's size
and the pressurisation by up to 14 %; none comes near the paper's 4-5x Hubbert-Willis.  The
time scale moves it by more than the issue's 5 % per factor of 3 (-6 % at S 33, +11 %
at 300, at this record spacing).  What sets Pb, as before: the first bond at the well,
broken by the fluid in the wall's pores (their pressure follows the in-situ stresses at
a quarter to two thirds of Kirsch's factors, :func:`dem.fluid.verification.case_hole_in_situ`),
and the fluid following the crack at once.  With the fluid in the cracks Pb moves as the
opening pressure of a fluid-filled crack along s1 does, against the total least stress
(s2 +1.2, s1 and P0 ~0; tutorial 06's 25-run design fitted freely says the same); kept
out of them, the pressure that drives the cracks 3 radii out moves as Kirsch's wall
does (s2 +3.35, P0 -1.00, HW 3 and -1), at twice Hubbert-Willis' level.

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
    # The same field time per flow step as S 100's 50 steps: does Pb move with S through
    # the flow step's length in field time (50 dt S), or through the rock's loading rate?
    "S 33, flow 150": ("time scale 33, a flow step every 150 steps", dict(time_scale=33.3, flow_every=150), 1.0),
    "S 300, flow 15": ("time scale 300, a flow step every 15 steps", dict(time_scale=300.0, flow_every=15), 1.0),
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


def dry_run(discs, seed, well_radius=2.0, loads="base"):
    """The same loads (or those of the load variant ``loads``: "s2 +2", "s1 +2", "P0 +2")
    with no flow at all (:func:`dem.fluid.verification.hole_in_situ`): the well's domain
    pressurised 0.05 MPa per 100 steps, the network never rebuilt, so the fluid does not
    follow the cracks: the first-bond pressure, and the pressure at which the (dry)
    cracks reach 3 hole radii."""
    from dem.fluid.verification import hole_in_situ

    cpu = time.process_time()
    n = discs if discs is not None else coal_injection_material(50.0).uniaxial_discs
    stresses = {**BASE, **{k: v for k, v in VARIANTS[loads][1].items() if k in BASE}}
    out = hole_in_situ(seed, n=n, well_radius=well_radius, measure_stress=False, runaway=3.0, **stresses)
    name = f"dry, well {well_radius:g}" + ("" if loads == "base" else f", {loads}")
    return dict(name=name, what="no flow: fluid never enters the cracks", seed=seed, loads=stresses,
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
    parser.add_argument("--dry-loads", nargs="+", default=["base"], choices=["base", "s2 +2", "s1 +2", "P0 +2"],
                        help="the loads of the no-flow runs (default: the base case's)")
    parser.add_argument("--out", default="benchmarks/out/breakdown.jsonl")
    args = parser.parse_args(argv)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    for well, seed, loads in [(w, seed, loads) for seed in args.seeds for w in args.dry or ()
                              for loads in args.dry_loads]:
        row = dry_run(args.discs, seed, well, loads)
        with open(args.out, "a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"{row['name']:24s} {row['what']:32s} seed {seed} first bond {row['first_bond'] / 1e6:6.2f} MPa "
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
