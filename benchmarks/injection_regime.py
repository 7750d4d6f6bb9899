"""Why does the breakdown pressure of paper 2's injection respond so little to s2 here?
dPb/ds2 (the ``c`` of Eq. 10) under four kinds of run, each with the regime it is in.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_regime.py [--discs N] [--s2 5.2 7.2 9.2]
        [--only base "F0 x0.1" ...] [--time 120] [--out FILE]

Theory (a borehole of radius ``a`` in an elastic rock, s1 > s2 total stresses, P0 the
pore pressure, T the tensile strength):

* Hubbert-Willis, the impermeable wall (the fluid stays in the hole until the wall
  cracks): ``Pb = T + 3 s2 - s1 - P0``: 3 per MPa of s2, -1 of s1 and P0;
* Haimson-Fairhurst, the permeable wall (the fluid has penetrated the rock round the
  hole, the pore pressure there rises with the well's): ``Pb = (T + 3 s2 - s1 - 2 eta
  P0) / (2 - 2 eta)``, ``eta = alpha (1 - 2 nu) / (2 (1 - nu))`` in [0, 0.5]: 1.5 to 3
  per MPa of s2 (1.5 at eta = 0), -0.5 to -1 of s1.

Which applies depends on how far the pressure front reaches into the rock by breakdown
against the hole (Detournay and Cheng 1992, "Influence of pressurization rate on the
magnitude of the breakdown pressure"): the diffusion length ``l = sqrt(4 D t_b)``, with
``D = k K_f / (mu phi)`` the intact network's diffusivity (k from a permeameter on the
network at the start of injection, :func:`dem.fluid.verification.equivalent_permeability`,
phi the domains' volume fraction) and ``t_b`` the time to breakdown; ``l / a >> 1`` is the
permeable (drained) limit, ``l / a << 1`` the impermeable one.  Each run also reports the
front it actually has at breakdown: the mean excess pore pressure ``(p - P0) / (Pb - P0)``
of the domains within one hole radius of the wall (``a < r < 2 a``, from the network
snapshot at breakdown).

The runs (paper 2's base case, s1 9.36, P0 4 MPa, 8.676 m^3/h, at the paper's radii,
~2100 discs; s2 at three values, s1 >= s2 throughout):

* ``base``: today's model;
* ``F0 x0.1``, ``F0 x0.01``: the pipes of intact, compressed bonds closed harder (the
  force that halves the aperture F0 1e6 and 1e5 N instead of 1e7: ``a = a0 F0 / (F +
  F0)``), the intact rock 10^2-10^4 times less permeable;
* ``open x0.02`` (and with ``rate x3``): a broken bond's pipe opens by a fiftieth of its
  discs' gap (``PipeAperture.opening_factor`` 0.02, ``a_max`` 0.4 mm): does fluid that
  enters a fresh crack more slowly raise the slope?
* ``rate x3``, ``rate x10``: faster pressurisation (the injection time shortened by the
  same factor, the same volume);
* ``well 6``, ``dry, well 6``: a hole of 6 mean radii instead of 2, with and without
  flow (does the discrete wall of a small hole carry Kirsch's stress concentration?);
* ``dry``: no flow at all (:func:`dem.fluid.verification.hole_in_situ`): the hole's
  domain pressurised 0.05 MPa per 100 steps until the first bond breaks ("first bond")
  and until the dry cracks reach 3 hole radii ("3 a").

Each finished run is appended to ``--out`` (JSON lines) as it ends, and a run already
there is not run again, so a run cut short resumes; the table prints at the end.

Measured (injection procedure 7: the breakdown watched every coupling step, procedure
6's Pb, and beside it the propagation pressure Pp, :class:`dem.lab.injection.PropagationWatch`;
2127 discs, seed 0, 120 s at the base rate, 100 records; 5-18 CPU s a flow run at S 100,
31-34 at S 33, 6-15 a dry one, 380 CPU s for all 27 (8.1 min wall), one thread, load
3.9-6.6 on two cores; ``--out benchmarks/out/regime_p7.jsonl``; fluid ledgers 8.1e-13 or
better).  k and D at the start of injection; ``l / a`` the diffusion length ``sqrt(4 D
t_b)`` over the hole's radius ``a`` (2.1 m: the face round the drilled 1.1 m; 4.1 m for
``well 6``); "wall" the mean excess pore pressure one radius into the wall at
breakdown, over the well's.  HW is 3.61, 9.61, 15.61 MPa and Haimson-Fairhurst (eta 0)
3.81, 6.81, 9.81 MPa at s2 5.2, 7.2, 9.2.

============  ======  ======  =====  =====  ======  ======  ========  =======  =====  =====
variant       s2 MPa  Pb MPa  /HW    t_b s  Pp MPa  cracks  k m^2     D m^2/s  l/a    wall
============  ======  ======  =====  =====  ======  ======  ========  =======  =====  =====
base          5.2     7.67    2.12   4.5    10.90   36      4.8e-16   6.4e-3   0.16   0.10
base          7.2     11.89   1.24   9.9    14.20   33      3.9e-16   5.2e-3   0.21   0.08
base          9.2     15.95   1.02   15.3   17.38   33      3.2e-16   4.3e-3   0.24   0.09
F0 x0.1       5.2     10.13   2.81   8.6    10.80   35      1.3e-17   1.7e-4   0.04   0.08
F0 x0.1       7.2     11.71   1.22   9.5    14.04   32      7.0e-18   9.3e-5   0.03   0.07
F0 x0.1       9.2     15.72   1.01   14.7   17.26   33      4.2e-18   5.7e-5   0.03   0.06
F0 x0.01      5.2     7.63    2.11   4.4    10.79   36      2.5e-20   3.3e-7   0.00   0.09
F0 x0.01      7.2     11.72   1.22   9.5    14.11   32      1.2e-20   1.6e-7   0.00   0.06
F0 x0.01      9.2     15.73   1.01   14.6   17.25   33      6.6e-21   8.9e-8   0.00   0.06
rate x3       5.2     12.32   3.41   4.2    12.14   49                         0.15   0.09
rate x3       7.2     12.16   1.27   3.4    15.93   45                         0.13   0.07
rate x3       9.2     16.06   1.03   5.0    18.73   41                         0.14   0.06
rate x10      5.2     15.39   4.26   1.7    15.32   50                         0.10   0.07
rate x10      7.2     19.04   1.98   2.2    18.77   77                         0.10   0.07
rate x10      9.2     20.93   1.34   2.3    21.74   82                         0.09   0.07
well 6        5.2     11.86   3.28   62.9   11.72   41      4.8e-16   6.0e-3   0.30   0.09
well 6        7.2     14.28   1.49   84.1   14.13   28      3.9e-16   4.9e-3   0.32   0.12
well 6        9.2     14.73   0.94   88.4   14.61   27      3.2e-16   4.0e-3   0.29   0.13
S 33          5.2     7.53    2.09   4.3    10.07   35      4.8e-16   6.4e-3   0.16   0.10
S 33          7.2     11.68   1.22   9.6    13.30   24      3.9e-16   5.2e-3   0.21   0.08
S 33          9.2     15.77   1.01   15.0   16.57   36      3.2e-16   4.3e-3   0.24   0.09
============  ======  ======  =====  =====  ======  ======  ========  =======  =====  =====

No flow (first bond; cracks at 3 a): hole of 2 mean radii 7.45, 11.65, 15.75 MPa; 14.25,
21.50, 32.70 MPa.  Hole of 6: 12.00, 14.30, 16.35; 14.45, 22.10, 25.10 MPa (the same as
under procedure 5: no flow, nothing the watch changes).

dPb/ds2 and dPp/ds2 (HW 3, Haimson-Fairhurst 1.5 at eta 0, up to 3 at eta 0.5):

* base Pb +2.07, Pp +1.62; F0 x0.1 +1.40, +1.62; F0 x0.01 +2.02, +1.61; rate x3 +0.93,
  +1.65; rate x10 +1.38, +1.60; well 6 +0.72, +0.72; S 33 +2.06, +1.63;
* no flow: the first bond +2.07, the cracks at 3 a +4.61 (hole of 6: +1.09, +2.66).

Under procedure 7 (and 6) Pb is the first bond's: with flow at S 100 and S 33 alike it
moves +2.07 and +2.06 per MPa of s2, the dry first bond's +2.07, and stands 1.3-3.0 %
above it (7.67, 11.89, 15.95 against 7.45, 11.65, 15.75).  The exceptions are runs whose
first cracks at the well do not yet take the fluid faster than it comes, so that the
pressure climbs on past the first bond (F0 x0.1 and rate x3 at s2 5.2, rate x10 at
every s2).  The propagation pressure has one slope everywhere, +1.60 to +1.65 per MPa
of s2 (well 6: 0.72), the 1.68 of procedure 5 (whose watch read that peak at S 100):
the pressure that runs the fracture on with the fluid in it rises less with s2 than
the wall's first bond.  Below, "What it says" was written under procedure 5, whose Pb at S 100 was
the curve's later peak (+1.68): read its "Pb at S 100" as today's Pp.

What it says.  Every flow run is on the impermeable side: the pressure front has gone a
quarter of the hole's radius into the rock by breakdown under today's pipes (l / a
0.21-0.27) and nowhere with the pipes shut harder (0.00-0.04), and across those 4.5
decades of permeability Pb and its slope on s2 do not move (1.60-1.68; Pb within 2 %).
So c ~ 1.6 is not Haimson-Fairhurst's permeable wall: the 1.5 it predicts is a
coincidence.  (The excess pressure of ~0.1 one radius into the wall does not follow k
either: it is the pores' undrained response to the rock's deformation and the first
cracks, not flow.)  What sets c is the one bond that breaks first at the wall.  With
no flow at all it breaks at 7.45, 11.65 and 15.75 MPa (+2.07 per MPa of s2: the
discrete wall round a hole two discs wide carries two thirds of Kirsch's 3 s2 - s1),
and at the time scale where Pb has converged (S 33, flow step 0.13 s of field time,
``benchmarks/injection_breakdown.py``) the injection breaks down at that same pressure
at s2 7.2 and 9.2 (11.63, 15.68 MPa: within 0.5 %); at s2 5.2 the first crack stays
stable until 10.02 MPa.  So Pb is the initiation pressure of the wall's first bond, and
the fluid that follows it into the crack runs it on at once.  At the default S 100 a
broken bond waits up to 0.40 s of field time for its fluid (the next flow step) while
the well pressurises on: that adds 0.7-2.4 MPa, most at s2 7.2, and makes c 1.68
instead of 1.41.  Faster injection (x3, x10) adds more of the same overshoot, nearly
the same at each s2 (+1.4/+1.4/+0.8 MPa at x3; +5.3/+4.7/+4.1 at x10), so c falls
(1.51, 1.37); it is not the fluid's diffusion (l / a is already small).  A larger
hole does not bring Kirsch back: at 6 mean radii (a 4.1 m in the 50 m sample) c is
0.72 and the dry first bond 1.09 per MPa.  The only measure here steeper than Kirsch's
3 is the pressure that drives the dry cracks 3 radii out (+4.61): the far field's s2
closing a crack the fluid has not entered.  PFC2D's 5.7 (Eq. 10's form; 5.0 fitted
freely to the paper's own Table 4, with -3.4 per MPa of P0) is beyond every borehole
theory (at most 3, the impermeable wall) and matches that measure: the paper's peak
behaves as the pressure to drive a crack several radii out with the fluid lagging
behind its tip (propagation-controlled breakdown), which a coupling where the fluid
enters a bond's pipe the flow step after it breaks does not produce.  Paper 2's digest
gives no pipe law beyond "the aperture grows with the normal opening and is larger once
the bond is broken" and no time scale, so no default was mis-read and none is changed.

A slower way into a fresh crack (Dec 2026, ``--only base "open x0.02" "open x0.02, rate
x3" --time 60``, 2127 discs, seed 0, 8-23 CPU s a run, load 1-3): a broken bond's pipe
opening by a fiftieth of its discs' gap (``PipeAperture.opening_factor`` 0.02, a_max 0.4
mm, the pores merging at a 19 mm gap instead of 2 mm)::

    variant              s2 5.2   7.2    9.2 MPa   dPb/ds2  Pp slope
    base                 7.67    11.89  15.92       +2.06    +1.63
    open x0.02           11.53   14.81  17.85       +1.58    +1.64
    open x0.02, rate x3  12.97   16.52  19.86       +1.72    +1.55

It raises Pb by 3.9, 2.9 and 1.9 MPa: the fluid that is slow to follow the first crack
lets the well overshoot the dry first bond's pressure (7.45, 11.65, 15.75 MPa) by 4.1,
3.2 and 2.1 MPa, most at low s2, so the slope *falls* (2.06 -> 1.58).  At 3x the rate
Pb rises another 11-13 % at every s2 (the base model's rate x3 above: +61 % at s2 5.2,
+2 % and +1 % at 7.2 and 9.2).  It does not make the far field's s2 close the crack the
way the dry cracks' +4.61 does.  Not a way to Eq. 10's c.  (The variant changes a_max
too, 2 -> 0.4 mm; that cap binds only on a crack opened past 19 mm, so it hardly
touches Pb.)
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace

import numpy as np

from dem.lab.injection import COAL_PIPES, MEASURED_TENSILE_STRENGTH, coal_injection_material, injection_test
from fem_check.kirsch import hubbert_willis
from fracnet import WATER

BASE = dict(s1=9.36e6, s2=7.2e6, pore_pressure=4e6)
S2 = (5.2e6, 7.2e6, 9.2e6)

#: name: (what it changes, injection_test keyword changes, rate factor)
VARIANTS = {
    "base": ("defaults (F0 1e7 N, 8.676 m^3/h)", {}, 1.0),
    "F0 x0.1": ("intact pipes closed harder: F0 1e6 N",
                dict(pipes=replace(COAL_PIPES, half_force=1e6, source="F0 1e6 N")), 1.0),
    "F0 x0.01": ("intact pipes closed harder: F0 1e5 N",
                 dict(pipes=replace(COAL_PIPES, half_force=1e5, source="F0 1e5 N")), 1.0),
    "rate x3": ("pressurisation x 3", {}, 3.0),
    "rate x10": ("pressurisation x 10", {}, 10.0),
    "well 6": ("a hole of 6 mean radii (default 2)", dict(well_radius=6.0), 1.0),
    # A fresh crack's hydraulic opening a fiftieth of its mechanical one: a0 + 0.02 gap,
    # capped at 0.4 mm, which it reaches at a gap of 19 mm, where the two pores merge
    # (the default merges them at 2 mm).
    "open x0.02": ("crack opening x 0.02 hydraulic (PipeAperture.opening_factor)",
                   dict(pipes=replace(COAL_PIPES, opening_factor=0.02, a_max=4e-4, source="beta 0.02")), 1.0),
    "open x0.02, rate x3": ("the same, pressurisation x 3",
                            dict(pipes=replace(COAL_PIPES, opening_factor=0.02, a_max=4e-4, source="beta 0.02")), 3.0),
    # Time scale 33: a flow step of 0.13 s of field time, where Pb has converged in the
    # time scale and the flow step (injection_breakdown.py's time-scale rows).
    "S 33": ("time scale 33 (flow step 0.13 s)", dict(time_scale=33.0), 1.0),
}

#: The no-flow runs: name -> hole radius in mean disc radii.
DRY = {"dry": 2.0, "dry, well 6": 6.0}


def haimson_fairhurst(s1, s2, tensile_strength, pore_pressure, eta=0.0):
    """Breakdown pressure of a permeable borehole wall (Pa), ``eta`` the poroelastic
    stress coefficient (0: the pore pressure does not load the rock's frame)."""
    return (tensile_strength + 3 * s2 - s1 - 2 * eta * pore_pressure) / (2 - 2 * eta)


def regime(fluid, centre, well_radius) -> dict:
    """The intact network's permeability (m^2), porosity and diffusivity (m^2/s, of the
    real water: the time scale and beta cancel), and the hole's radius ``a`` (m, of a
    circle of its domain's area), at the start of injection."""
    from dem.fluid.verification import _area, _bounded_area, equivalent_permeability

    pores, sim = fluid.pores, fluid.sim
    k, kx, ky = equivalent_permeability(pores, fluid.fluid, band=2 * float(sim.radius.mean()))
    phi = pores.volume.sum() / (_bounded_area(pores, sim.x) * pores.thickness)
    well = pores.triangles[pores.triangle_domain == fluid.well_domain]
    a = float(np.sqrt(_area(well, sim.x) / np.pi))
    return dict(k=k, kx=kx, ky=ky, phi=float(phi), diffusivity=k * WATER.bulk_modulus / (WATER.viscosity * phi),
                a=a, drilled=float(well_radius))


def front(network, centre, a, pore_pressure, well_pressure) -> float:
    """Mean excess pore pressure ``(p - P0) / (p_well - P0)`` of the domains whose
    centroids lie within one hole radius of the wall (``a < r < 2 a``)."""
    r = np.hypot(*(network["nodes"] - np.asarray(centre)).T)
    ring = (r > a) & (r < 2 * a)
    return float(np.mean(network["pressure"][ring] - pore_pressure) / (well_pressure - pore_pressure))


def run(name, s2, discs, seconds, seed):
    what, change, rate_factor = VARIANTS[name]
    change = dict(change)
    if "well_radius" in change:  # in mean radii
        material = coal_injection_material(50.0, discs)
        change["well_radius"] *= material.r_min * (1 + material.radius_ratio) / 2
    loads = dict(BASE, s2=s2)
    seen = {}

    def monitor(state):
        if not seen:
            seen.update(regime(state["fluid"], state["centre"], state["well_radius"]), centre=state["centre"],
                        flow_step=50 * state["fluid"].sim.dt * state["time_scale"])

    cpu = time.process_time()
    result = injection_test("coal", n=discs, rate=rate_factor * 8.676 / 3600, injection_time=seconds / rate_factor,
                            seed=seed, records=100, monitor=monitor, **loads, **change)
    hw = hubbert_willis(loads["s1"], s2, MEASURED_TENSILE_STRENGTH, loads["pore_pressure"])
    hf = haimson_fairhurst(loads["s1"], s2, MEASURED_TENSILE_STRENGTH, loads["pore_pressure"])
    t_b = result.breakdown_time
    length = float(np.sqrt(4 * seen["diffusivity"] * t_b)) if result.broke_down else float("nan")
    wall = front(result.network_at_breakdown, seen["centre"], seen["a"], loads["pore_pressure"],
                 result.breakdown_pressure) if result.network_at_breakdown is not None else float("nan")
    return dict(name=name, what=what, s2=s2, discs=int(result.counts["n_discs"]), seed=seed,
                breakdown_pressure=result.breakdown_pressure, broke_down=result.broke_down, breakdown_time=t_b,
                propagation_pressure=result.propagation_pressure, propagation_time=result.propagation_time,
                hubbert_willis=hw, haimson_fairhurst=hf, n_cracks=result.n_cracks,
                k=seen["k"], phi=seen["phi"], diffusivity=seen["diffusivity"], a=seen["a"],
                flow_step=seen["flow_step"], diffusion_length=length, wall_excess=wall,
                fluid_mass_error=result.fluid_mass_error, cpu_seconds=time.process_time() - cpu,
                load=os.getloadavg()[0])


def dry_run(name, s2, discs, seed):
    from dem.fluid.verification import hole_in_situ

    cpu = time.process_time()
    n = discs if discs is not None else coal_injection_material(50.0).uniaxial_discs
    loads = dict(BASE, s2=s2)
    out = hole_in_situ(seed, n=n, well_radius=DRY[name], measure_stress=False, runaway=3.0, **loads)
    return dict(name=name, what="no flow: the hole's domain pressurised alone", s2=s2, discs=out["n_discs"],
                seed=seed, first_bond=out["first_crack_pressure"], runaway=out["runaway_pressure"],
                hubbert_willis=hubbert_willis(loads["s1"], s2, MEASURED_TENSILE_STRENGTH, loads["pore_pressure"]),
                cpu_seconds=time.process_time() - cpu, load=os.getloadavg()[0])


def slope(rows, key):
    """dPb/ds2 (Pa per Pa) of a least-squares line through the rows' ``key``."""
    s2 = np.array([r["s2"] for r in rows])
    y = np.array([r[key] for r in rows])
    return float(np.polyfit(s2, y, 1)[0]) if len(rows) >= 2 else float("nan")


def table(rows):
    lines = ["variant       s2 MPa  Pb MPa  /HW   t_b s  Pp MPa  cracks  k m^2     D m^2/s  l/a    wall   CPU s",
             "------------  ------  ------  ----  -----  ------  ------  --------  -------  -----  -----  -----"]
    for r in rows:
        if r["name"] in DRY:
            lines.append(f"{r['name']:12s}  {r['s2'] / 1e6:6.2f}  first bond {r['first_bond'] / 1e6:6.2f}, "
                         f"3 a {r['runaway'] / 1e6:6.2f} (/HW {r['runaway'] / r['hubbert_willis']:4.2f})"
                         f"{'':16s}{r['cpu_seconds']:5.0f}")
        else:
            lines.append(f"{r['name']:12s}  {r['s2'] / 1e6:6.2f}  {r['breakdown_pressure'] / 1e6:6.2f}  "
                         f"{r['breakdown_pressure'] / r['hubbert_willis']:4.2f}  {r['breakdown_time']:5.1f}  "
                         f"{r.get('propagation_pressure', float('nan')) / 1e6:6.2f}  {r['n_cracks']:6d}  {r['k']:8.2e}  {r['diffusivity']:7.1e}  "
                         f"{r['diffusion_length'] / r['a']:5.2f}  {r['wall_excess']:5.2f}  {r['cpu_seconds']:5.0f}")
    lines.append("")
    lines.append("dPb/ds2 (HW 3, HF 1.5 at eta 0):")
    names = list(dict.fromkeys(r["name"] for r in rows))
    for name in names:
        mine = sorted((r for r in rows if r["name"] == name), key=lambda r: r["s2"])
        if name in DRY:
            lines.append(f"  {name}: first bond {slope(mine, 'first_bond'):+.2f}, cracks at 3 a {slope(mine, 'runaway'):+.2f}")
        else:
            pp = slope(mine, "propagation_pressure") if all("propagation_pressure" in r for r in mine) else np.nan
            lines.append(f"  {name}: Pb {slope(mine, 'breakdown_pressure'):+.2f}, Pp {pp:+.2f}  (l/a "
                         f"{min(r['diffusion_length'] / r['a'] for r in mine):.2f}-"
                         f"{max(r['diffusion_length'] / r['a'] for r in mine):.2f}, wall excess "
                         f"{min(r['wall_excess'] for r in mine):.2f}-{max(r['wall_excess'] for r in mine):.2f})")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (default: the paper's radii)")
    parser.add_argument("--s2", type=float, nargs="+", default=[s / 1e6 for s in S2], help="MPa")
    parser.add_argument("--time", type=float, default=120.0, help="field injection time at the base rate, s")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", nargs="+", choices=list(VARIANTS) + list(DRY), help="these variants (default: all)")
    parser.add_argument("--out", default="benchmarks/out/regime.jsonl")
    args = parser.parse_args(argv)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    done = []
    if os.path.exists(args.out):
        with open(args.out) as f:
            done = [json.loads(line) for line in f if line.strip()]
    rows = []
    for name in args.only or ["base", "F0 x0.1", "F0 x0.01", "rate x3", "rate x10", "dry", "well 6", "dry, well 6",
                              "S 33"]:
        for s2 in args.s2:
            s2 = s2 * 1e6
            old = [r for r in done if r["name"] == name and r["s2"] == s2 and r["seed"] == args.seed
                   and (args.discs is None or abs(r["discs"] - args.discs) < 0.1 * args.discs)]
            if old:
                rows.append(old[-1])
                continue
            row = dry_run(name, s2, args.discs, args.seed) if name in DRY else run(name, s2, args.discs, args.time,
                                                                               args.seed)
            rows.append(row)
            with open(args.out, "a") as f:
                f.write(json.dumps(row) + "\n")
            print(table([row]).splitlines()[2], flush=True)
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
