"""A slower time scale only while the fracture grows (``injection_test(...,
propagation_time_scale=S')``): does it give the propagation pressure of a run at S'
throughout, at the cost of one at S?

    NUMBA_NUM_THREADS=1 python benchmarks/injection_adaptive_scale.py > adaptive.jsonl

Paper 2's base case at the paper's radii (2127 discs), 60 s of injection, seeds 0 and 1.
Measured (one thread, load 6-7 on two cores; beside the runs at one time scale of
``benchmarks/injection_breakdown.py``'s propagation table, load 3-5):

==========  =====  ===========  ===========  =====  =====  =============================
S -> S'     seed   Pb MPa       Pp MPa       CPU s  out s  Pp at S' throughout / at S
==========  =====  ===========  ===========  =====  =====  =============================
100 -> 33   0      11.89        13.34        13     20.8   13.30 / 14.20
100 -> 11   0      11.89        12.97        19     24.6   12.98 / 14.20
300 -> 33   0      12.36        13.39        7      21.5   13.30 / 15.82
100 -> 33   1      13.50        13.89        14     21.0   13.75 / 14.79
100 -> 11   1      13.31        13.51        19     23.6   13.49 / 14.79
300 -> 33   1      14.17        14.07        10     25.7   13.75 / 16.73
==========  =====  ===========  ===========  =====  =====  =============================

S 100 -> 33 gives the propagation pressure of S 33 throughout within 0.3 and 1.0 %, and
S' 11 -> 33 moves it +2.9 / +2.8 %: converged, at 1.1-1.2x the CPU of S 100 throughout
(11-13 CPU s) where S 33 throughout takes 1.6-1.8x (18-23).  Even from S 300 the slowed
window brings it to 13.39 / 14.07 (S 300 throughout: 15.82 / 16.73).  Pb is set before
the window opens (at the first crack at the well), so it stays at S's value.
"""
import time, os, json, sys
from dem.lab.injection import injection_test
for seed in (0, 1):
    for S, Sp in ((100.0, 33.0), (100.0, 11.1), (300.0, 33.0)):
        c = time.process_time()
        r = injection_test("coal", seed=seed, injection_time=60.0, records=400, time_scale=S, propagation_time_scale=Sp)
        row = dict(seed=seed, S=S, Sp=Sp, pb=r.breakdown_pressure, tb=r.breakdown_time, pp=r.propagation_pressure,
                   tp=r.propagation_time, outline=r.outline_time, cracks=r.n_cracks, half=r.fracture_half_length,
                   ledger=r.fluid_mass_error, end=float(r.time[-1]), cpu=time.process_time() - c, load=os.getloadavg()[0])
        print(json.dumps(row), flush=True)
