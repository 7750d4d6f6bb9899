"""Where across the wall does the bonded annulus carry its hoop load?  (tutorial 07)

    NUMBA_NUM_THREADS=1 python benchmarks/hollow_wall_profile.py [--discs 2000] [--seeds 0 1 2]
                                                                 [--pressure 2e6]

Runs the limestone annulus of ``dem.lab.hollow`` (fast stage length) up to one small
pressure, below the first crack, and bins the change of the discs' own stresses
(``dem.measure.disc_stress``, Love-Weber per disc) by the radius of their centres, one
mean disc diameter per bin.  Per bin it prints the effective (contact) hoop and radial
stress, each the sum of the discs' stress times their area over the bin's ring area
(pores included), over ``P``, beside Lamé's effective stress (total plus the pore
pressure of the nearest domain, Biot 1) on the nominal radii and on the ring where the
network holds its pressures (``HollowCylinderResult.effective_radii``: the cavity
polygon, the outer boundary domains).  Then the integral of the binned hoop stress over
the wall against the hoop force across a radial cut (``hoop_force``) and what
equilibrium asks, and the measurement circles' readings against both Lamés.  CPU seconds
beside wall seconds and the load.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.spatial import cKDTree

import dem.lab.hollow as hollow
from dem.measure import disc_stress
from fem_check.lame import lame_stresses


def run(n: int, seed: int, pressure: float) -> None:
    snapshots = []
    effective, pore_pressure = hollow._Circles.effective, hollow._Circles.pore_pressure

    def record_effective(self, sim):  # the stresses of every record, "before" loading first
        snapshots.append(dict(stress=disc_stress(sim), x=sim.x.copy()))
        return effective(self, sim)

    def record_pore_pressure(self, pore):
        free = np.ones(pore.pores.n_domains, dtype=bool)
        free[pore.well_domain] = False
        snapshots[-1].update(p=pore.pressure[free].copy(), nodes=pore.pores.network.nodes[free].copy())
        return pore_pressure(self, pore)

    hollow._Circles.effective, hollow._Circles.pore_pressure = record_effective, record_pore_pressure
    try:
        c0, w0 = time.process_time(), time.perf_counter()
        r = hollow.hollow_cylinder_test("limestone", n=n, fast=True, seed=seed, measure_ucs=False,
                                        schedule=[(pressure, 10.0)], keep=True)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    finally:
        hollow._Circles.effective, hollow._Circles.pore_pressure = effective, pore_pressure
    sim, P = r.sim, float(r.pressure[-1])
    r_i, r_o = r.inner_radius, r.outer_radius
    a_in, a_out = r.effective_radii
    d = 2 * sim.radius.mean()
    print(f"n={n} seed {seed}: {r.n_discs} discs, wall {(r_o - r_i) / d:.1f} diameters, cracks {r.n_cracks}, "
          f"P {P / 1e6:.2f} MPa; loaded ring {a_in * 1e3:.2f}-{a_out * 1e3:.2f} mm; cpu {cpu:.0f} s, "
          f"wall-clock {wall:.0f} s")
    last = snapshots[-1]
    change = last["stress"] - snapshots[0]["stress"]
    x = last["x"]
    rr = np.hypot(*x.T)
    e_r = x / rr[:, None]
    e_t = np.column_stack([-e_r[:, 1], e_r[:, 0]])
    s_rr = np.einsum("ka,kab,kb->k", e_r, change, e_r)
    s_tt = np.einsum("ka,kab,kb->k", e_t, change, e_t)
    area = np.pi * sim.radius**2
    p_disc = last["p"][cKDTree(last["nodes"]).query(x)[1]]
    edges = np.append(np.arange(r_i, r_o - 0.5 * d, d), r_o)
    print("   r mm  discs  solid   s'_t/P  Lame+p  ring+p   s'_r/P  Lame+p  ring+p    p/P")
    integral = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (rr >= lo) & (rr < hi)
        ring = np.pi * (hi**2 - lo**2)
        s_t, s_r = np.sum(s_tt[m] * area[m]) / ring, np.sum(s_rr[m] * area[m]) / ring
        integral += s_t * (hi - lo)
        rm, pm = 0.5 * (lo + hi), float(np.mean(p_disc[m])) if m.any() else float("nan")
        lr, lt, _ = lame_stresses(rm, r_i, r_o, 0.0, P)
        if a_in < rm < a_out:
            er, et, _ = lame_stresses(rm, a_in, a_out, 0.0, P)
            er, et = float(er + pm) / P, float(et + pm) / P
        else:
            er = et = float("nan")
        print(f"  {rm * 1e3:6.2f} {m.sum():5d} {area[m].sum() / ring:6.2f} {s_t / P:8.3f} {float(lt + pm) / P:7.3f} "
              f"{et:7.3f} {s_r / P:8.3f} {float(lr + pm) / P:7.3f} {er:7.3f} {pm / P:6.3f}")
    t = sim.thickness
    print(f"   integral of the binned s'_t dr {integral:.4e} N/m; hoop force across a cut / t "
          f"{r.hoop_force[-1] / t:.4e}; equilibrium's / t {r.hoop_force_equilibrium[-1] / t:.4e}")
    for s in r.stress_samples[-3:]:
        lr, lt, _ = lame_stresses(s["r"], r_i, r_o, 0.0, P)
        er, et, _ = lame_stresses(s["r"], a_in, a_out, 0.0, P)
        print(f"   circle at r {s['r'] * 1e3:5.2f} mm: / Lamé nominal: radial {s['sigma_r'] / lr:.3f} hoop "
              f"{s['sigma_theta'] / lt:.3f};  / Lamé on the loaded ring: radial {s['sigma_r'] / er:.3f} hoop "
              f"{s['sigma_theta'] / et:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=hollow.DEFAULT_DISCS)
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--pressure", type=float, default=2e6)
    args = parser.parse_args()
    print(f"load {os.getloadavg()[0]:.2f}; NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}")
    for seed in args.seeds:
        run(args.discs, seed, args.pressure)


if __name__ == "__main__":
    main()
