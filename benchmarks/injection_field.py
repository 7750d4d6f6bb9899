"""Paper 2's field case (Table 5) at the paper's size: 150 m x 75 m of coal discs at the
paper's radii (~9,600 discs here, 10,588 in the paper), s1 13.88, s2 9.25, P0 6.64 MPa,
tensile strength 2.0 MPa, 10.48 m^3/h for 4580 s.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_field.py [--time 4580] [--out DIR]

Cost: 394 CPU s for the specimen, the in-situ stresses and 600 s of injection (one
thread, procedure 6; of the 2136 s wall at load 9-12, 141 s the specimen, 191 s the
stresses; procedure 3: 430 CPU s); the whole 4580 s 1626 CPU s (procedure 4) (27 min: ~0.9 CPU s per field second while the fracture grows,
~0.1 once the cracks stop and the network is reused).
It records as it goes: one progress line per record (field time, well pressure, cracks,
seconds) on stderr, so that a run cut short still shows its pressure history, and every
10 records it writes its whole state to ``--checkpoint``: started again with the same
arguments, an interrupted run resumes there (CPU seconds then count this session only).
At the end
it prints, and writes to ``DIR/field.json``, the breakdown pressure, half-length, angle,
cracks, fluid ledger and CPU seconds beside the field's 45.10 MPa (PFC2D 46.43, Eq. 10
46.3) and 60-70 m.  Give ``--records`` so that a record is ~1 s: breakdown comes at ~10 s.

Measured (9560 discs, seed 0), since contacts that part stay pipes while within the
pipe law's reach (``dem.fluid.domains.contact_graph``):

* the fluid lag behind fresh cracks (``--fluid-lag``, procedure 7; ``--time 25 --records
  50 --checkpoint none``, 141 and 143 CPU s with and without, load 4-7 on two cores): Pb
  21.42 MPa at 12.7 s against 21.31 at 12.5 s without it (+0.5 %; 0.47 of the field's
  45.10 either way), 28 and 26 cracks and half-lengths 13.5 and 14.0 m at 25 s, ledgers
  1.5e-13 and 2.1e-15 (why the lag moves so little: ``benchmarks/injection_lag.py``);

* procedure 7's two records read off the procedure-6 run below (its ``field.json``, 506
  records, and its checkpoint: ``python benchmarks/injection_propagation.py field
  field.json --checkpoint field_checkpoint.pickle``): after breakdown (21.32 MPa at
  12.5 s) the curve only falls (20.57 MPa at 13.1 s, 16.85 at 15.5 s, 13.3 at 30 s)
  until the well drains at 73.8 s (the fracture's tip 2.7 m from the left wall): the
  propagation pressure is the first pressure after the drop, 20.57 MPa from the records
  (the watch's, every coupling step, lies between that and about 21.1 MPa, the 1 % drop).
  Neither is the field's 45.10 (0.46-0.47 of it).  The half-length under procedure 7's
  rule (a wing not grown yet counts 0): 5.2 m at 15 s, 9.2 at 20 s, 18.9 at 31 s, 23.1
  at 40 s, 28.0 at 51 s, 42.4 from 76 s, 44.3 m from 251 s; the run's own record, with
  one wing counted whole, read 37.8 m at 31 s, 42.5 at 36 s and 43.4 at 39.3 s, then
  fell to 23.1 m at 40.5 s when the second wing's first crack came (the same from then on).

* ``--time 600 --records 600`` under injection procedure 6 (the breakdown watched after
  every coupling step, a flow step at once after a bond breaks; 394 CPU s, 2136 s wall
  at load 9-12 on two cores: specimen 141 s, stresses 191 s, injection 1804 s wall): Pb
  21.32 MPa at 12.5 s (2.3x Hubbert-Willis 9.23; 0.47 of the field's 45.10; the flow
  steps' records peak at 20.62), half-length 10.5 m at 15 s, 18.5 at 20 s, 28.0 at 51 s,
  42.4 from 76 s, 44.3 m from 251 s to the end, at -1.4 degrees from s1; 162 cracks (all
  tensile), the last at 331 s; from then the well swings between P0 (6.64 MPa, the
  fracture open to the outline) and 13.5 MPa with no crack more; ledger 1.1e-13.  The
  same fracture as procedure 4's below (44.3 m, 162 cracks, the last at 346 s): the
  procedure moved the breakdown pressure +3 %, not the fracture.

* the whole 4580 s, ``--time 4580 --records 4580`` (records 1.2 s apart), procedure 4's
  code with the breakdown read from the records (procedure 5 watches it every flow
  step, 0.4 s, so its Pb is at least this); 1626 CPU s in all (27 min; 5620 s wall,
  niced, load 10-12 on two cores for most of it; specimen 245 s, stresses 92 s wall;
  the injection sped up ~10x once the cracks stopped and the network was reused): Pb
  20.64 MPa at 13 s (the same as the 300 s run below), half-length 15.5 m at 20 s, 27.3
  at 51 s, 42.4 from 101 s, 44.3 m from 301 s to the end, at -1.4 degrees from s1; 162
  cracks (all tensile), the last at 346 s; at ~348 s the fracture opened the well to the
  outline for ~10 s (the well at P0 6.64 MPa), then the well held 9.1-9.8 MPa (s2 + 0.5)
  to 4580 s with no crack more; ledger 3.1e-12.  The field's 60-70 m is not reached:
  after 346 s the fluid leaves through the outline as fast as it comes.
* ``--time 300 --records 300`` under injection procedure 4 (frictionless box walls;
  quiet machine, 196 CPU s: specimen 26, stresses 28, injection 143): Pb 20.64 MPa at
  13 s, half-length 15.5 m at 20 s, 27.3 at 51 s, 42.4 from 101 s, 44.3 m at 300 s, at
  -1.4 degrees from s1; 133 cracks (all tensile); ledger 1.2e-13.  The runs below are
  procedure 3's (walls with the coal's friction):

* ``--time 600 --records 600`` with intact bonds in tension kept shut until they break
  (``PipeAperture.bonded_tension="closed"``, the default since; load 12-13 on two
  cores, 430 CPU s, 2140 s wall): Pb 20.30 MPa at 12 s (2.2x Hubbert-Willis 9.23; 0.45
  of the field's 45.10), half-length 63.8 m at 6.1 degrees from s1 (8.7 m at 15 s, 7.1
  at 20 s, 22.8 at 50 s, 39.5 at 75 s, 56.2 at 100 s, 62.3 at 125 s), 168 cracks (all
  tensile), the last by 138 s; the well then holds 9.1-10.4 MPa (s2 -0.1 to +1.2), ledger
  3.2e-13;
* the same with intact bonds opened by their stretch (``--bonded-tension stretch``,
  the default before; 373 CPU s, 1999 s wall, load 12-13): Pb
  14.69 MPa at 8 s (1.59x Hubbert-Willis 9.23; 0.33 of the field's 45.10), half-length
  42.6 m at 1.7 degrees from s1 (8.9 m at 11 s, 18.7 at 20 s, 29.6 at 51 s, 34.4 at
  101 s, 39.1 at 201 s), 153 cracks (all tensile), the last at 207 s; the well then holds
  10.45 MPa (s2 + 1.2), ledger 1.3e-12.  At 600 s the fluid leaves as fast as it is
  injected (98 %), 86 % of it through one bonded contact at the right wall stretched to
  163 um (a0 + 143 um); the pores at the fracture's pressure span x 6-150 m of the 151
  m (``benchmarks/injection_arrest.py`` explains the arrest on smaller models);
* before that change (contacts dropped the moment their discs parted): Pb 14.94 MPa at
  9.5 s, half-length 10.1 m at 8.7 degrees, 155 cracks, none after 184 s, the well at
  10.48 MPa; 355 CPU s (1925 s wall, load ~10): the fluid spread through pores that
  every hairline opening merged, and the cracks round the well;
* the whole 4580 s with 200 records (23 s apart, too coarse for the peak) cut at 575 s,
  and at time scale 300 cut at 443 s (both before that change): the same plateau
  (10.48 and 10.42 MPa), no crack after 184 s (290 s at S 300); at S 300 Pb is 16.83 MPa
  (+13 %);
* ``--time 300 --records 300 --a0 1e-9`` (closed pipes, no leak-off into the intact
  coal; before that change): Pb 14.95 MPa at 8 s (the same), one straight fracture:
  half-length 40.2 m at -1.8 degrees, 104 cracks (none after 144 s; the well holds
  11.11 MPa); 209 CPU s.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from dataclasses import replace

from dem.fluid.domains import BONDED_TENSION
from dem.lab.injection import COAL_PIPES, injection_summary, injection_test
from fem_check.kirsch import hubbert_willis

FIELD = dict(s1=13.88e6, s2=9.25e6, pore_pressure=6.64e6, tensile_strength=2.0e6)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=float, default=150.0, help="m (paper: 150)")
    parser.add_argument("--height", type=float, default=75.0, help="m (paper: 75)")
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the paper's radii)")
    parser.add_argument("--time", type=float, default=4580.0, help="field injection time, s (paper: 4580)")
    parser.add_argument("--rate", type=float, default=10.48, help="m^3/h (paper: 10.48)")
    parser.add_argument("--time-scale", type=float, default=100.0)
    parser.add_argument("--records", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--a0", type=float, default=None, help="pipe aperture at zero force, m (default COAL_PIPES')")
    parser.add_argument("--bonded-tension", choices=BONDED_TENSION, default=None,
                        help="aperture of an intact bond in tension (default: COAL_PIPES')")
    parser.add_argument("--fluid-lag", action="store_true",
                        help="a broken bond's pipe opens by its opening since it broke (injection_test's fluid_lag)")
    parser.add_argument("--out", default="benchmarks/out")
    parser.add_argument("--checkpoint", default=None,
                        help="state file, written every 10 records; a run with the same arguments resumes from it "
                             "(default DIR/field_checkpoint.pickle; 'none' for no checkpoint)")
    args = parser.parse_args(argv)
    pipes = COAL_PIPES if args.a0 is None else replace(COAL_PIPES, a0=args.a0, source=f"a0 {args.a0} m")
    if args.bonded_tension is not None:
        pipes = replace(pipes, bonded_tension=args.bonded_tension)
    os.makedirs(args.out, exist_ok=True)
    checkpoint = os.path.join(args.out, "field_checkpoint.pickle") if args.checkpoint is None else \
        (None if args.checkpoint == "none" else args.checkpoint)
    cpu, wall = time.process_time(), time.perf_counter()
    result = injection_test("coal", checkpoint=checkpoint, pipes=pipes, size=(args.width, args.height), n=args.discs,
                            rate=args.rate / 3600.0, injection_time=args.time, seed=args.seed, time_scale=args.time_scale,
                            records=args.records, progress=True, fluid_lag=args.fluid_lag, **FIELD)
    summary = injection_summary(result)
    summary.update(cpu_seconds=time.process_time() - cpu, wall_seconds=time.perf_counter() - wall,
                   seconds_by_stage=result.seconds, size=[args.width, args.height],
                   hubbert_willis=hubbert_willis(FIELD["s1"], FIELD["s2"], FIELD["tensile_strength"],
                                                 FIELD["pore_pressure"]),
                   time_history=result.time.tolist(), pressure_history=result.well_pressure.tolist(),
                   crack_history=result.cracks.tolist(), half_length_history=result.half_length.tolist(),
                   load=os.getloadavg(), bonded_tension=pipes.bonded_tension, fluid_lag=args.fluid_lag)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "field.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(f"field case {args.width:g} m x {args.height:g} m, {summary['n_discs']} discs, intact bonds in tension: "
          f"{pipes.bonded_tension}, fluid lag {'on' if args.fluid_lag else 'off'}, "
          f"{args.time:g} s at {args.rate:g} m^3/h (time scale {args.time_scale:g})")
    print(f"  breakdown pressure {summary['breakdown_pressure'] / 1e6:.2f} MPa (field 45.10, PFC2D 46.43, "
          f"Eq. 10 46.3, Hubbert-Willis {summary['hubbert_willis'] / 1e6:.2f}) at {summary['breakdown_time']:.0f} s")
    print(f"  propagation pressure {summary['propagation_pressure'] / 1e6:.2f} MPa at "
          f"{summary['propagation_time']:.0f} s (the highest after breakdown until the fracture reached the outline "
          f"or the well drained, at {summary['outline_time']:.0f} s)")
    print(f"  half-length {summary['fracture_half_length']:.1f} m (field 60-70 m), angle "
          f"{summary['fracture_angle']:.1f} deg from s1")
    print(f"  cracks {summary['n_cracks']} ({summary['n_tensile']} tensile, {summary['n_shear']} shear); "
          f"fluid ledger {summary['fluid_mass_error']:.1e}")
    print("  against time (s: well pressure MPa, cracks, half-length m):")
    for t in (5, 10, 20, 50, 100, 150, 200, 300, 400, 500, 600, 1000, 2000, 3000, 4580):
        if t <= result.time[-1]:
            k = int(np.searchsorted(result.time, t))
            print(f"    {result.time[k]:7.1f}: {result.well_pressure[k] / 1e6:6.2f}, {result.cracks[k]:4d}, "
                  f"{result.half_length[k]:5.1f}")
    print(f"  CPU {summary['cpu_seconds']:.0f} s, wall {summary['wall_seconds']:.0f} s, load {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
