"""A slower time scale only while the fracture grows (``injection_test(...,
propagation_time_scale=S')``): does it give the propagation pressure of a run at S'
throughout, at the cost of one at S?

    NUMBA_NUM_THREADS=1 python benchmarks/injection_adaptive_scale.py > adaptive.jsonl

Paper 2's base case at the paper's radii (2127 discs), 60 s of injection, seeds 0 and 1;
S' starts at breakdown (the drop after the peak) and ends when the watch closes, so Pb
is S's.  Measured (one thread, load 1.3-2.2 on two cores; the last column from
``benchmarks/injection_breakdown.py``'s propagation table, runs at one time scale, load 3-5):

==========  =====  ===========  ===========  =====  =====  =============================
S -> S'     seed   Pb MPa       Pp MPa       CPU s  out s  Pp at S' throughout / at S
==========  =====  ===========  ===========  =====  =====  =============================
100 -> 33   0      11.89        13.34        10     20.8   13.30 / 14.20
100 -> 11   0      11.89        12.97        20     24.6   12.98 / 14.20
300 -> 33   0      12.36        13.39        8      21.5   13.30 / 15.82
100 -> 33   1      13.83        13.99        12-15  25.7   13.75 / 14.79
100 -> 11   1      13.83        13.68        19     22.2   13.49 / 14.79
300 -> 33   1      14.29        14.71        10     25.7   13.75 / 16.73
100         0      11.89        14.20        14     -      (S 100 throughout, the peer)
100         1      13.83        14.79        12     -      (S 100 throughout, the peer)
==========  =====  ===========  ===========  =====  =====  =============================

(The first run's CPU, 45 s in the full set, held numba's compilation; 10 s is its re-run
beside the peers.)  S 100 -> 33 gives the propagation pressure of S 33 throughout within
+0.3 and +1.7 %, and S' 11 -> 33 moves it +2.9 / +2.3 %, at 0.75-1.0x the CPU of S 100
throughout (10-12 against 12-14 CPU s, side by side) where S 33 throughout takes 1.6-1.8x
(18-23, an earlier set).  From S 300 the window, opened at S 300's later breakdown, brings
it to 13.39 / 14.71 (S 300 throughout: 15.82 / 16.73), +0.6 / +7.0 % over S 33.  Pb is
S's: 13.83 MPa on seed 1 at S 100 with or without S'.  (Until this change S' began at the
first crack at the well, before the peak, and moved Pb: seed 1 13.50 and 13.31 MPa.)
"""
import time, os, json
from dem.lab.injection import injection_test
for seed in (0, 1):
    for S, Sp in ((100.0, 33.0), (100.0, 11.1), (300.0, 33.0), (100.0, None)):
        c = time.process_time()
        r = injection_test("coal", seed=seed, injection_time=60.0, records=400, time_scale=S, propagation_time_scale=Sp)
        row = dict(seed=seed, S=S, Sp=Sp, pb=r.breakdown_pressure, tb=r.breakdown_time, pp=r.propagation_pressure,
                   tp=r.propagation_time, outline=r.outline_time, cracks=r.n_cracks, half=r.fracture_half_length,
                   ledger=r.fluid_mass_error, end=float(r.time[-1]), cpu=time.process_time() - c, load=os.getloadavg()[0])
        print(json.dumps(row), flush=True)
