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

Measured under injection procedure 6 (frictionless box walls; the breakdown pressure
watched after every coupling step and a flow step at once after a bond breaks,
:class:`dem.lab.injection.BreakdownWatch`).  Paper's radii, 2127 discs (2098-2130 with
another well), seed 0, 120 s of injection, 8-38 CPU s a run on one thread, load 8-13 on
two cores (``--out benchmarks/out/breakdown_p6.jsonl``); fluid ledgers 8e-13 or better.
Pb in MPa, /HW against that run's Hubbert-Willis (base 9.61), half-length in m.  The
column "proc. 5" is the table of procedure 5 (the watch shown only the flow steps'
pressures: at the default's 0.40 s flow steps it missed the first crack's drop and read
the later peak of the curve, see below).

==============================  ======  =====  =====  =======  ======  =======  ==========================
run                             Pb      /HW    at s   cracks   half    proc. 5  note
==============================  ======  =====  =====  =======  ======  =======  ==========================
base                            11.89   1.24   9.9    33       18.3    14.02    +0.0 % on base
stretch (the old law, today)    12.93   1.35   12.7   32       15.9    12.72    +8.8 % on base
closed pipes (a0 1 nm)          11.80   1.23   9.6    24       14.1    14.06    -0.7 % on base
a0 5 um                         11.80   1.23   9.6    24       13.8    14.05    -0.8 % on base
a0 80 um                        12.53   1.30   22.6   40       17.0    12.73    +5.4 % on base
a0 200 um                       6.83    0.71   -      0        0.0     6.53     no breakdown: the peak well pressure
F0 1e6 N                        11.71   1.22   9.5    32       18.3    13.99    -1.5 % on base
F0 1e8 N                        11.99   1.25   10.1   40       20.4    14.12    +0.9 % on base
well 1.5 mean radii             13.26   1.38   5.9    29       1.7     15.64    +11.5 % on base
well 4 mean radii               15.89   1.65   44.7   31       9.9     15.84    +33.7 % on base
well 6 mean radii               14.28   1.49   84.1   28       14.3    14.25    +20.1 % on base
closed pipes and well 4         15.91   1.66   43.4   38       18.2    15.89    +33.9 % on base
rate x 3                        12.16   1.27   3.4    45       17.1    15.44    +2.3 % on base
rate x 1/3                      11.68   1.22   29.8   34       16.0    11.67    -1.7 % on base
time scale S 33                 11.68   1.22   9.6    24       14.1    11.63    -1.7 % on base
time scale S 300                12.36   1.29   10.5   43       20.6    15.27    +4.0 % on base
viscosity x 1e3                 11.92   1.24   9.9    32       18.3    14.06    +0.3 % on base
viscosity x 1e5                 12.00   1.25   9.9    44       21.0    14.27    +0.9 % on base
sigma_t 0.69 MPa                11.70   1.31   10.7   63       21.1    11.58    -1.6 % on base
sigma_t 2.74 MPa                16.86   1.54   16.9   24       14.1    18.69    +41.8 % on base
sigma_t 5.48 MPa                25.83   1.88   30.5   24       7.2     25.82    +117.3 % on base
s2 + 2 (HW + 6)                 15.95   1.02   15.3   33       17.9    17.41    dPb/ds2 +2.03 (HW +3)
s1 + 2 (HW - 2)                 10.66   1.40   8.1    36       16.0    13.83    dPb/ds1 -0.61 (HW -1)
P0 + 2 (HW - 2)                 11.10   1.46   6.5    37       17.9    13.10    dPb/dP0 -0.40 (HW -1)
==============================  ======  =====  =====  =======  ======  =======  ==========================

A point well (``well_radius`` 0: no disc drilled out, the well is the pore that holds
the centre), procedure 7, 60 s of injection, 2132 discs, 15-67 CPU s a run at load 2-7
(``--time 60 --seeds 0 1 2 3 4 --only "point well" ... --out FILE``); the pore is the
well's domain once the stresses are installed (triangles / discs round it / m^3 per m);
Pb in MPa, the slopes per MPa from the +-2 MPa variants:

====  ===============  ======  =====  ======  =========  =======  ===========  ===========
seed  pore             Pb      /HW    at s    s2 -2/+2   s1 +2    P0 +2        rate x3 (/3)
====  ===============  ======  =====  ======  =========  =======  ===========  ===========
0     3 / 5 / 0.209    21.72   2.26   0.8     - / 22.82  24.47    21.75        27.47 (20.81)
1     3 / 5 / 0.320    17.11   1.78   0.9     - / 19.60  17.30    16.57        18.92
2     2 / 4 / 0.219    34.38   3.58   1.4
3     1 / 3 / 0.054    51.40   5.35   0.6     37.69 / 51.80  48.63    42.36
4     1 / 3 / 0.045    42.84   4.46   0.4     34.61 / 52.54  43.24    40.03
====  ===============  ======  =====  ======  =========  =======  ===========  ===========

The pore decides: a three-disc pore (a single triangle) needs 4.5-5.4x Hubbert-Willis,
and from it Pb rises +3.5 (seed 3, levelling off above 7.2 MPa) and +4.48 (seed 4) per
MPa of s2, against +0.55 and +1.25 from the five-disc pores and +2.03 from the drilled
hole.  Seed 0 at S 33: 20.76 MPa (-4.4 %).

The time scale, with the flow step's length in field time (``flow_every`` mechanical
steps of dt 7.9e-5 s, times S; 50 steps at S 100 are 0.40 s), 40 s of injection, seed 0,
load 7-11 on two cores (``--time 40 --only base "S 33" ... --out
benchmarks/out/breakdown_p6_timescale.jsonl``); "proc. 5" the same run under procedure
5 (the watch fed only the flow steps' pressures; five of its rows then at 120 s):

==============================  ==========  ======  =====  =======  ======
run                             flow step   Pb      at s   proc. 5  CPU s
==============================  ==========  ======  =====  =======  ======
S 11.1, flow every 150          0.13 s      11.61   9.5    11.59    28
S 33, flow every 15             0.04 s      11.62   9.5    11.62    40
S 33 (flow every 50)            0.13 s      11.68   9.6    11.63    15
S 33.3, flow every 150          0.40 s      11.70   9.6    13.20    12
S 100, flow every 15            0.12 s      11.75   9.7    11.70    18
S 100 (base, flow every 50)     0.40 s      11.89   9.9    14.02    9
S 300, flow every 5             0.12 s      12.06   10.1   12.06    15
S 300, flow every 15            0.36 s      12.07   10.1   15.64    9
S 300 (flow every 50)           1.19 s      12.36   10.5   15.27    5
==============================  ==========  ======  =====  =======  ======

At the default (S 100, 50 steps) Pb moves -1.8 % for S / 3, +4.0 % for 3 S and -1.2 %
for flow steps 3.3x shorter: within the issue's 5 % per factor 3 (seed 1, 20 s runs:
13.39, 13.83, 14.29 MPa at S 33, 100, 300: -3.2 %, +3.3 %).  What moves it is the
rock's loading rate (S 300 at 0.12 s: +2.6 % on S 100 at 0.12 s) and a flow step of
more than 1 s (S 300 at 50 steps: +2.5 % on 0.12 s).

Why procedure 5 failed the rule (-17 % from S 100 to 33).  Logged per flow step (seed 0,
S 100): the first bond at the well breaks at 11.7-11.9 MPa, 2.7 m from the well's
centre; when the next rebuild joins its pore to the well's domain (its volume 6.36 ->
6.57 m^3) the pressure drops 1.7 % (11.89 -> 11.69 MPa), then climbs on with a few more
cracks to the curve's peak, 14.0 MPa at 14.7 s, after which it falls for good as the
fracture runs (12.7 MPa at 15.9 s).  At 0.40 s flow steps the well pressurises 0.30 MPa
(2.6 %) per step, more than the drop, and the watch, shown only the flow steps'
pressures, never saw a drop until the curve's peak: 14.02.  At 0.12 s (0.09 MPa per
step) it saw the drop at once: 11.75.  The two pressure curves are the same (peaks
14.02 and 14.18 MPa); it was not a lag of the fluid behind the crack.  Procedure 6
shows the watch the pressure after every coupling step (5 mechanical steps) and takes a
flow step at once after a bond breaks; at 120 s of injection it costs the same CPU as
procedure 5 (16.4-16.9 against 17.0 CPU s, interleaved, load 11).  The curve's later
peak is not converged in S (13.24-13.30, 14.02-14.05, 15.26-15.27 MPa at S 33, 100,
300): it comes when the cracks have grown far enough to take the fluid faster than it
comes, and how fast they grow in field time depends on how many mechanical steps a
field second has.

The propagation pressure (procedure 7, :class:`dem.lab.injection.PropagationWatch`: the
highest well pressure after breakdown until the fracture reaches the outline or the well
drains), against the time scale and the flow step, seeds 0 and 1, 60 s of injection
(every window closed by 41 s), 5-58 CPU s a run on one thread, load 3-5 on two cores
(``--time 60 --seeds 0 1 --only base "S 33" "S 300" "S 100, flow 15" "S 33, flow 15"
"S 300, flow 15" "S 11" --out benchmarks/out/propagation.jsonl``).  Pb and Pp in MPa,
"at" their field times in s, "outline" when the window closed:

=====================  ====  =====  =====  =====  =====  =======  ======  ======
run                    seed  Pb     at s   Pp     at s   outline  cracks  CPU s
=====================  ====  =====  =====  =====  =====  =======  ======  ======
S 11.1                 0     11.61  9.5    12.98  13.7   24.6     33      48
S 33                   0     11.68  9.6    13.30  14.1   20.8     24      18
S 33, flow every 15    0     11.62  9.5    13.27  14.1   20.7     24      49
S 100 (base)           0     11.89  9.9    14.20  15.4   27.6     32      11
S 100, flow every 15   0     11.75  9.7    14.21  15.4   27.5     32      21
S 300                  0     12.36  10.5   15.82  17.7   40.5     41      5
S 300, flow every 15   0     12.07  10.1   15.75  17.7   40.6     43      11
S 11.1                 1     13.23  8.7    13.49  9.8    22.1     34      58
S 33                   1     13.41  8.9    13.75  10.1   24.9     40      23
S 33, flow every 15    1     13.38  8.8    13.85  15.2   26.2     57      38
S 100 (base)           1     13.83  9.2    14.79  16.7   30.1     51      13
S 100, flow every 15   1     13.83  9.2    14.75  16.6   25.5     59      19
S 300                  1     14.29  9.6    16.73  16.5   38.4     46      6
S 300, flow every 15   1     14.29  9.6    16.49  14.0   28.6     30      10
=====================  ====  =====  =====  =====  =====  =======  ======  ======

Per factor 3 of S the propagation pressure moves +2.5 / +1.9 % from S 11 to 33
(seeds 0 / 1), +6.8 / +7.6 % from 33 to 100 (``benchmarks/injection_scaling.py``'s
+6.8 / +6.7 % are from S / 3 = 33.3, these from 33.0) and +11.4 / +13.1 % from 100 to 300: it
has converged (under 5 % per factor 3) at S 33, not at the default S 100, where it
stands 7-8 % above its converged value.  A 3.3x shorter flow step moves it by -1.4 to
+0.7 %: it is not the flow step (nor the fluid front in the crack: the fluid's
equations are scaled exactly, and the fluid reaches a new crack at once, procedure 6),
nor the undrained sawtooth (a flow step every 15 steps shrinks its teeth 3.3x).  It is
the rock's loading rate.  After the first bonds break, the next ones wait for the
discs round them to move: the third crack comes 150-900 mechanical steps after the
second (read off the records of seed 0; a stress wave crosses the 25 m from the well
to the outline in ~210 steps at sqrt(E / rho) ~1500 m/s), and over those steps the well
pressurises S times further in field time, so the fracture catches up at a higher
pressure the larger S: from breakdown to the propagation peak takes
1720, 690 and 300 mechanical steps at S 33, 100, 300 (seed 0) and the peak comes at
13.3, 14.2 and 15.8 MPa.  As S falls the second peak comes down towards Pb (seed 1 at
S 11: 13.49 against 13.23 MPa, 1.1 s after it).  No cheaper setting of the flow step
converges it; what would is a smaller S only while the fracture grows (an adaptive
time scale, not done), or S 33 throughout (2-3x the CPU: 18-23 against 11-13 CPU s for
these 60 s).  Pb moves -0.6 / -1.3 % from S 33 to 11: converged, as before.

No flow at all (``--dry 2 --dry-loads base "s2 +2" "s1 +2" "P0 +2"``, the fluid never
enters the cracks; 2-15 CPU s a run; no pipe is ever rebuilt, so the aperture law does
not enter): the first bond breaks at 11.65 MPa (procedure 3: 10.55) and the cracks reach
3 well radii at 21.50 MPa (19.05; 2.24x HW); with s2 + 2 at 15.75 and 32.70, P0 + 2
10.75 and 16.80; with s1 + 2 the wall cracks at once (4.80 MPa, 0.8 above P0: the
in-situ loads alone break it, a breakout).  Per MPa, the first bond moves with s2
+2.05, P0 -0.45; the cracks at 3 radii with s2 +5.60, P0 -2.35
(``benchmarks/injection_regime.py``: over s2 5.2-9.2 MPa +2.07 and +4.61, and why c
stays near 1.6: every flow run is on the impermeable side, the pressure front a
quarter of the hole's radius into the rock at breakdown, and c does not move over 4.5
decades of permeability).

With the fluid in the cracks Pb moves as the first bond at the wall does (s2 +2.03 with
flow, +2.05 dry; HW 3), and less with s1 (-0.61) and P0 (-0.40).  Every choice the
paper leaves open (a0 up to 80 um, F0, leak-off, viscosity) moves Pb by at most 5.4 %
(the old "stretch" law +8.8 %), the pressurisation (rate x 1/3 to x 3, S 33 to 300) by
-1.7 to +4.0 %, the well's size by +11.5 to +34 % (a wider hole: a flatter wall whose
first bond needs more); none comes near the paper's 4-5x Hubbert-Willis.  The weak
rock (sigma_t 0.69 MPa) made 297 cracks under procedure 5, 236 of them after 40 s,
spread (median 19 m from the well, 48 within 3 m of the outline) once the fracture had
reached the drained outline; under procedure 6 it makes 63, 3 of them after 40 s: its
late cracking depends on how soon the fluid reaches each new
crack, in a rock that cracks at 0.69 MPa (one seed each: a look, not a study).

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
    # Towards the limit: a slower rock loading at the same 0.13 s flow step as S 33's
    # default, and S 33 with a ten times finer flow step.
    # The propagation pressure's convergence (procedure 7): a third factor of 3 below S 33.
    "S 11": ("time scale 11.1", dict(time_scale=11.1), 1.0),
    "S 11, flow 150": ("time scale 11.1, a flow step every 150 steps", dict(time_scale=11.1, flow_every=150), 1.0),
    "S 33, flow 15": ("time scale 33, a flow step every 15 steps", dict(time_scale=33.0, flow_every=15), 1.0),
    # The default S with the flow step of S 33's default (0.13 s of field time), and S 300 likewise.
    "S 100, flow 15": ("time scale 100, a flow step every 15 steps", dict(time_scale=100.0, flow_every=15), 1.0),
    "S 300, flow 5": ("time scale 300, a flow step every 5 steps", dict(time_scale=300.0, flow_every=5), 1.0),
    "closed, well 4": ("a0 1 nm and well 4 mean radii", dict(pipes=pipes(a0=1e-9), well_radius=4.0), 1.0),
    "well 1.5": ("well radius 1.5 mean radii", dict(well_radius=1.5), 1.0),
    "viscous x1e3": ("fluid viscosity x 1000 (lag into the crack)",
                     dict(fluid=Fluid(viscosity=1e3 * WATER.viscosity, bulk_modulus=WATER.bulk_modulus)), 1.0),
    "viscous x1e5": ("fluid viscosity x 1e5",
                     dict(fluid=Fluid(viscosity=1e5 * WATER.viscosity, bulk_modulus=WATER.bulk_modulus)), 1.0),
    # A point well (no disc drilled out: the pore at the centre, PFC2D's injection into
    # one domain), with the loads and the pressurisation changed as for the hole.
    "point well": ("a point well: the pore at the centre", dict(well_radius=0.0), 1.0),
    "point well, s2 +2": ("a point well, s2 9.2 MPa", dict(well_radius=0.0, s2=9.2e6), 1.0),
    "point well, s2 -2": ("a point well, s2 5.2 MPa", dict(well_radius=0.0, s2=5.2e6), 1.0),
    "point well, s1 +2": ("a point well, s1 11.36 MPa", dict(well_radius=0.0, s1=11.36e6), 1.0),
    "point well, P0 +2": ("a point well, P0 6 MPa", dict(well_radius=0.0, pore_pressure=6e6), 1.0),
    "point well, rate x3": ("a point well, rate x 3", dict(well_radius=0.0), 3.0),
    "point well, rate /3": ("a point well, rate / 3", dict(well_radius=0.0), 1.0 / 3.0),
    "point well, S 33": ("a point well, time scale 33", dict(well_radius=0.0, time_scale=33.0), 1.0),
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
                breakdown_time=result.breakdown_time, propagation_pressure=result.propagation_pressure,
                propagation_time=result.propagation_time, outline_time=result.outline_time,
                hubbert_willis=hw, n_cracks=result.n_cracks,
                fracture_half_length=result.fracture_half_length, fluid_mass_error=result.fluid_mass_error,
                cpu_seconds=time.process_time() - cpu, load=os.getloadavg()[0],
                # The curves, for reading either pressure off them afterwards.
                time_history=result.time.tolist(), pressure_history=result.well_pressure.tolist(),
                crack_history=result.cracks.tolist(), half_length_history=result.half_length.tolist())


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
              f"at {row['breakdown_time']:6.1f} s  Pp {row['propagation_pressure'] / 1e6:6.2f} MPa at "
              f"{row['propagation_time']:6.1f} s (outline {row['outline_time']:6.1f} s)  "
              f"cracks {row['n_cracks']:4d}  half {row['fracture_half_length']:5.1f} m  CPU {row['cpu_seconds']:5.0f} s  "
              f"load {row['load']:.1f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
