# %% [markdown]
# # 06 — Hydraulic fracturing of coal with bonded discs and a pore network (paper 2)
#
# Paper 2: "Simulation of hydraulic fracturing using particle flow method and application
# in a coal mine" (Wang et al., International Journal of Coal Geology, 2014) couples a
# PFC2D bonded-disc coal to a fluid in its pores: *domains* (pores closed by a loop of
# contacts) joined by *pipes* (one per contact, cubic law).  Fluid injected into a borehole
# raises the pressure there until the bonds at the wall break — the breakdown pressure —
# and a fracture runs out along the largest in-situ stress.
#
# Here the same model is built from this project's two halves: the discs of `dem`, and
# their pore network as a `fracnet.Network` (`dem.fluid`).  The steps:
#
# 1. the pore network of a disc assembly, and the checks it passes;
# 2. paper 2's base run: 50 m x 50 m of coal, 8.676 m^3/h for 400 s;
# 3. the orthogonal design of Table 4 and its regression (the paper's Eq. 10) beside
#    Hubbert-Willis;
# 4. the fracture's half-length against injection rate and time;
# 5. the field case of Table 5.
#
# Fast mode (`FAST=1`) runs every step on 300-disc models.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from dem.export import draw_discs
from dem.fluid import PipeAperture, pore_network
from dem.lab.injection import (COAL_PIPES, FAST_DISCS, MEASURED_TENSILE_STRENGTH, injection_sweep,
                                 injection_test, propagation_peak)
from dem.papers import FAST_RUNS, FIELD, HUBBERT_WILLIS, PAPER_FIT, TABLE4, orthogonal_design, regression
from tutorial_tools import FAST, comparison_table, figure_path

WORKERS = int(os.environ.get("WORKERS", "1"))
n_discs = FAST_DISCS if FAST else None          # None: the paper's radii (~2100 discs at 50 m)
record = figure_path("06_injections.jsonl")     # finished runs, resumed from here
checks = []                                     # (what, passed) for the last cell


def hubbert_willis(st, s1, s2, p0):
    """Breakdown pressure of a borehole wall without fluid in the rock (Eq. 11), Pa."""
    return st - s1 + 3 * s2 - p0


# %% [markdown]
# ## 1. The pore network of a disc assembly
#
# Triangulate the disc centres (the regular triangulation, whose edges include every
# contact), merge triangles across every edge that is not a contact: what remains are the
# faces of the contact graph, the domains.  Euler's formula for a planar graph counts them,
# `domains = contacts - discs + components`.  Each contact between two different domains
# is a pipe, with the aperture `a = a0 F0 / (F + F0)` when compressed by the force `F`
# and `a0 + gap` once open: a broken bond, or a contact whose discs have parted.  An
# intact bond pulled in tension keeps `a0` until it breaks (`PipeAperture.bonded_tension
# = "closed"`, the default; why, in the section on the arrest below).

# %%
from dem.lab.injection import coal_injection_material
from dem.lab.specimens import rectangular_specimen

small = rectangular_specimen(coal_injection_material(10.0, n=150), seed=1, confined=True)
pores = pore_network(small.sim, COAL_PIPES)
print(f"{pores.n_discs} discs, {pores.n_contacts} contacts, {pores.n_components} components -> "
      f"{pores.n_domains} domains (Euler: {pores.n_contacts - pores.n_discs + pores.n_components}), "
      f"{pores.n_pipes} pipes, {len(pores.boundary)} boundary domains")
checks.append(("Euler's count of the domains", pores.n_domains == pores.n_contacts - pores.n_discs + pores.n_components))

fig, ax = plt.subplots(figsize=(6, 6))
draw_discs(small.sim, ax, cracks=False)
net = pores.network
for (u, v) in net.edges:
    ax.plot(*net.nodes[[u, v]].T, color="C0", lw=0.8)
ax.plot(*net.nodes.T, ".", color="C3", ms=3)
ax.set_title("domains (red) and pipes (blue) over the discs")
fig.savefig(figure_path("06_pipe_network.png"), dpi=110)

# %% [markdown]
# ## 2. Paper 2's base run
#
# 50 m x 50 m of the coal of Table 2, in-situ stresses `s1` 9.36 MPa (x) and `s2` 7.2 MPa
# (y) held by servo walls, initial pore pressure 4 MPa, then water injected at the centre
# at 8.676 m^3/h (per metre of seam) for 400 s.  The run is time-scaled (100x faster
# with the viscosity 100x lower: exactly the same flow, see `dem.lab.injection`), and
# the fluid's stiffness is scaled down by the least factor that keeps the coupling
# stable (printed).

# %%
s1, s2, p0 = 9.36e6, 7.2e6, 4e6
base = injection_test(n=n_discs, s1=s1, s2=s2, pore_pressure=p0, keep=True)
hw_base = hubbert_willis(MEASURED_TENSILE_STRENGTH, s1, s2, p0)
print(f"{base.counts['n_discs']} discs, {base.counts['n_domains']} domains, {base.counts['n_pipes']} pipes; "
      f"fluid stiffness scale {base.fluid_stiffness_scale:.1f}")
print(f"breakdown pressure {base.breakdown_pressure / 1e6:.2f} MPa at {base.breakdown_time:.0f} s "
      f"(Hubbert-Willis {hw_base / 1e6:.2f} MPa with this coal's sigma_t {MEASURED_TENSILE_STRENGTH / 1e6:.2f} MPa); "
      f"{base.n_cracks} cracks ({base.n_tensile} tensile), half-length {base.fracture_half_length:.1f} m at "
      f"{base.fracture_angle:.0f} degrees from s1; fluid ledger {base.fluid_mass_error:.1e}; "
      f"{base.seconds['total']:.0f} s")
print(f"propagation pressure (the highest after breakdown while the fracture grows) "
      f"{base.propagation_pressure / 1e6:.2f} MPa at {base.propagation_time:.0f} s; the fracture reached the "
      f"outline (or the well drained) at {base.outline_time:.0f} s")
print(f"fluid step: the explicit scheme's limit {base.fluid.explicit_time_step():.2e} s against the mechanical "
      f"step {base.fluid.sim.dt:.2e} s (scaled time)")
explicit = injection_test(n=n_discs, s1=s1, s2=s2, pore_pressure=p0, scheme="explicit")
print(f"explicit (PFC2D) scheme: breakdown {explicit.breakdown_pressure / 1e6:.2f} MPa, "
      f"{explicit.n_cracks} cracks, ledger {explicit.fluid_mass_error:.1e}")
checks.append(("implicit and explicit schemes agree on Pb within 5 %",
               abs(explicit.breakdown_pressure / base.breakdown_pressure - 1) < 0.05))
checks.append(("base run breaks down", base.broke_down))
# The watch sees every coupling step, the records every 2 s: the records' highest in the
# watch's window is at most the watch's, and short of it by no more than the sawtooth (the
# largest change from one record to the next in the window).
_window = (base.time > base.breakdown_time) & (base.time <= np.nan_to_num(base.outline_time, nan=np.inf) + np.diff(base.time).max())
_records = propagation_peak(base.time, base.well_pressure, base.breakdown_time, base.breakdown_pressure,
                            base.outline_time)[0]
checks.append(("the watched propagation pressure is the records' within the sawtooth",
               0 <= base.propagation_pressure - _records <= np.abs(np.diff(base.well_pressure[_window])).max()))
checks.append(("fluid ledger closes to 1e-6", base.fluid_mass_error < 1e-6))
checks.append(("fracture within 30 degrees of s1", abs(base.fracture_angle) < 30))

fig, axes = plt.subplots(1, 2, figsize=(12, 5))
ax = axes[0]
ax.plot(base.time, base.well_pressure / 1e6, label="well pressure")
ax.axhline(base.breakdown_pressure / 1e6, color="C3", ls=":", label="breakdown")
ax.axhline(base.propagation_pressure / 1e6, color="C1", ls="-.", label="propagation")
ax.axhline(hw_base / 1e6, color="k", ls="--", lw=1, label="Hubbert-Willis")
ax.set_xlabel("time (s)")
ax.set_ylabel("pressure (MPa)")
twin = ax.twinx()
twin.plot(base.time, base.cracks, "C2-", label="cracks")
twin.set_ylabel("cracks")
ax.legend(loc="lower right")
draw_discs(base.fluid.sim, axes[1])
axes[1].set_title("cracks at the end (red tensile, blue shear)")
fig.tight_layout()
fig.savefig(figure_path("06_base_run.png"), dpi=110)

# %% [markdown]
# ## 3. The orthogonal design (Table 4) and Eq. 10
#
# Five factors of the paper's design: stress ratio `s1/s2`, `s2`, tensile strength `st`
# (bond strengths scaled, `dem.lab.injection.bond_strength_scale`), pore pressure `P0`.
# All 25 runs (fast: 5) as one sweep (`WORKERS=2` runs two at a time), then the paper's
# regression form `Pb = a st - s1 + c s2 - P0`.

# %%
rows, results, _ = orthogonal_design(FAST, n=n_discs, workers=WORKERS, record=record)
pb = np.array([r["breakdown_pressure"] for r in results]) / 1e6
pp = np.array([r["propagation_pressure"] for r in results]) / 1e6
st, s2s, s1s, p0s = (np.array(v, dtype=float) for v in zip(*[(r[3], r[2], r[1] * r[2], r[4]) for r in rows]))
a, c, R = regression(st, s1s, s2s, p0s, pb)
print(comparison_table([(f"run {row[0]}", row[5], hubbert_willis(row[3], row[1] * row[2], row[2], row[4]), v, w)
                        for row, v, w in zip(rows, pb, pp)],
                       headers=("Pb (MPa)", "paper", "Hubbert-Willis", "this code: Pb", "propagation")))
print(f"Eq. 10 fit: a {a:.3f} (paper {PAPER_FIT['a']}, Hubbert-Willis 1), c {c:.3f} (paper {PAPER_FIT['c']}, "
      f"Hubbert-Willis 3), R {R:.3f}")
a_p, c_p, R_p = regression(st, s1s, s2s, p0s, pp)
print(f"Eq. 10 fit on the propagation pressure: a {a_p:.3f}, c {c_p:.3f}, R {R_p:.3f}")
checks.append(("a > 0 (Pb rises with st)", a > 0))
checks.append(("c > 0 (Pb rises with s2)", c > 0))

# Eq. 10 fixes the slopes on s1 and P0 at -1.  A free fit, Pb = a st + b s1 + c s2 + d P0
# + e, says what each model responds to; the paper's own 25 breakdown pressures are fitted
# the same way.  (Fast mode's 5 runs would fit 5 unknowns exactly: full mode only.)
def free_fit(st, s1, s2, p0, pb):
    design = np.column_stack([st, s1, s2, p0, np.ones_like(st)])
    coefficients, *_ = np.linalg.lstsq(design, pb, rcond=None)
    return coefficients


# The field's loads (Table 5), MPa.
st_f, s1_f, s2_f, p0_f = (FIELD[k] / 1e6 for k in ("tensile_strength", "s1", "s2", "pore_pressure"))
paper_pb = np.array([row[5] for row in rows])
if len(rows) >= 10:
    for who, values in (("this code", pb), ("paper's PFC2D", paper_pb)):
        ca, cb, cc, cd, ce = free_fit(st, s1s, s2s, p0s, values)
        print(f"free fit, {who}: Pb = {ca:.2f} st {cb:+.2f} s1 {cc:+.2f} s2 {cd:+.2f} P0 {ce:+.1f} MPa "
              f"(Hubbert-Willis: 1, -1, +3, -1, 0); at the field's loads "
              f"{ca * st_f + cb * s1_f + cc * s2_f + cd * p0_f + ce:.1f} MPa")

# What each Eq. 10 fit says for the field's loads, and how much of the gap between our
# fit and the paper's each coefficient makes: (a_paper - a) st and (c_paper - c) s2.
ours_f = a * st_f - s1_f + c * s2_f - p0_f
paper_f = PAPER_FIT["a"] * st_f - s1_f + PAPER_FIT["c"] * s2_f - p0_f
print(f"field loads (Table 5): our fit {ours_f:.1f} MPa, Eq. 10 {paper_f:.1f} (field 45.10); of the "
      f"{paper_f - ours_f:.1f} MPa between them, a gives {(PAPER_FIT['a'] - a) * st_f:.1f} and c "
      f"{(PAPER_FIT['c'] - c) * s2_f:.1f}")

fig, ax = plt.subplots(figsize=(5, 4.5))
hw_pb = np.array([hubbert_willis(row[3], row[1] * row[2], row[2], row[4]) for row in rows])
ax.plot(paper_pb, pb, "o", label=f"this code (a {a:.2f}, c {c:.2f})")
ax.plot(paper_pb, hw_pb, "s", mfc="none", label="Hubbert-Willis (a 1, c 3)")
top = 1.1 * max(paper_pb.max(), pb.max())
ax.plot([0, top], [0, top], "k:", lw=1)
ax.set_xlabel("paper 2's PFC2D Pb (MPa)")
ax.set_ylabel("Pb (MPa)")
ax.set_title("Table 4: breakdown pressures")
ax.legend()
fig.tight_layout()
fig.savefig(figure_path("06_design.png"), dpi=110)

# %% [markdown]
# Measured in full mode (25 runs on 2127 discs, seed 0, 400 s each, 30-51 CPU s a run
# on one thread, median 38; `WORKERS=1`, load 4-5 on two cores; injection procedure 7,
# the breakdown watched after every coupling step as under 6, the same Pb to the last
# digit; half-lengths 12.4-25.6 m under 7's rule): every run breaks down, at 9.8-24.6
# MPa (1.1-3.2x Hubbert-Willis; the paper's PFC2D 28.2-69.7 MPa, 2.8-10.2x), fluid
# ledgers 7.4e-13 or better.  The Eq. 10 fit gives a 5.51 (paper 6.985, Hubbert-Willis
# 1) and c 2.59 (paper 5.713, Hubbert-Willis 3), R 0.82 (paper 0.945): both positive, as
# in the paper.  (Procedure 4, whose watch missed the first crack's drop at the default
# time scale: 12.9-25.5 MPa, a 5.21, c 2.90, R 0.87.)
#
# Which of our pressures is the paper's Pb?  The paper reads Pb as "the peak" of the
# injection curve, where the first cracks open, before it drops and saw-tooths.  Ours has
# two: the peak before the first drop (Pb here: the wall's first bond breaks and its pore
# joins the well's, an initiation pressure) and, in 22 of the 25 runs, a higher second
# peak while the fracture runs (the propagation pressure Pp, `PropagationWatch`: the
# highest pressure after breakdown until the fracture reaches the outline or the well
# drains), 0.98-1.51 Pb (median 1.17).  Read as a PFC2D user reads the curve, the peak is
# the higher of the two, Pp.  Procedure 7's design (the same 25 runs, 961 CPU s in all,
# load 4.3): Pp 12.9-26.0 MPa, Eq. 10 a 5.48, c 2.88, R 0.87 (max(Pb, Pp): a 5.51, c 2.88,
# R 0.87); fitted freely `Pp = 3.59 st - 0.19 s1 + 1.59 s2 - 0.35 P0 + 0.8` MPa.  So Pp
# rises with s2 about as Pb does (Eq. 10's c 2.88 against 2.59; fitted freely 1.59
# against 1.70 per MPa), and neither comes near the paper's 5.71.  Pp is not converged in the time scale at the default S 100 (7-8 % above
# its value at S 33, `benchmarks/injection_breakdown.py`); with S' 33 while the fracture
# grows (`orthogonal_design(propagation_time_scale=33)`'s runs, from breakdown until the
# window closes, 80 s a run, 388 CPU s for the 25, load 2.2-2.6; every window closed by
# 53 s) the design gives the same Pb and Pp 12.6-25.2 MPa, a 5.13, c 2.88, R 0.86:
# 0-7.8 % lower run by run (mean 4.0 %), the same slope on s2.  At the field's loads the
# Pp fits say 16.4-17.1 MPa (the paper's Eq. 10: 46.3).
#
# Eq. 10 fixes the slopes on s1 and P0 at -1; fitted freely, this code's breakdown
# pressure is `Pb = 1.27 st - 0.50 s1 + 1.70 s2 + 0.38 P0 + 1.8` MPa: it falls only a
# little with s1 and not with P0.  Table 4's st spans only 1.7-2.3 MPa, so `a st` is
# nearly a constant, and it takes up much of the ~20 MPa of `s1 + P0` that the form
# subtracts.  (Procedure 4: `3.13 st - 0.18 s1 + 1.60 s2 - 0.23 P0 + 0.6`; until then
# the box walls carried the coal's friction, whose shear kept ~0.27 of s - P0 from the
# rock, and the same design gave a 6.60, c 2.495, R 0.76.)
#
# At the field's loads (Table 5) our Eq. 10 fit predicts 14.4 MPa (the free fit 15.6),
# against 46.3 from the paper's Eq. 10 and 45.1 in the field.  Of the 31.9 MPa between
# the two Eq. 10 fits, c makes 28.9 (`(5.713 - 2.588) x 9.25`) and a 2.9: the gap is
# the sensitivity to the least stress.  The paper's c alone puts 52.8 MPa on the field's
# s2 of 9.25 MPa.
#
# Why ours is small (`benchmarks/injection_regime.py`: s2 at 5.2, 7.2 and 9.2 MPa on the
# base case, 2127 discs, procedure 5, whose Pb at S 100 was the curve's later peak).  Not because the fluid has soaked the wall
# (Haimson-Fairhurst's permeable borehole, 1.5 per MPa of s2): by breakdown the pressure
# front has gone a quarter of the hole's radius into the rock (`sqrt(4 D t_b) / a` 0.21-0.27),
# and with the intact rock 40-50,000 times less permeable (F0 x0.1, x0.01) the slope
# stays 1.60-1.66 against 1.68.  It is the wall's first bond: with no flow at all it breaks
# at 7.45, 11.65 and 15.75 MPa (+2.07 per MPa: the discrete wall of a hole two discs wide
# carries two thirds of Kirsch's `3 s2 - s1`), and the injection breaks down at that
# same pressure: under procedure 6 at 11.89 and 15.95 MPa at s2 7.2 and 9.2
# (`benchmarks/injection_breakdown.py`: +2.03 per MPa of s2, against +2.05 dry).  Pb is
# the pressure at which the first bond at the wall breaks and its pore, joined to the
# well's, takes the fluid faster than it comes; the curve's later peak, when the
# fracture runs (14.20 MPa on the base case, now recorded as the propagation pressure),
# moves +1.62 per MPa of s2 (`benchmarks/injection_regime.py`, procedure 7; +1.60 to
# +1.65 at every rate, F0 and time scale), and is converged only at S 33 or with S' 33
# while the fracture grows (under procedure 5 the watch read that peak at S 100: c 1.68).  The only pressure
# here that rises faster than Kirsch's 3 with s2 is the one that drives dry cracks (no
# fluid in them) 3 radii out: +4.61.  The paper's own 25 breakdown pressures, fitted
# freely the same way, give `6.5 st - 0.53 s1 + 5.0 s2 - 3.4 P0 + 15.9`: a slope on s2
# beyond every borehole theory (at most 3), which only a crack driven several radii out
# with the fluid lagging behind its tip shows here.  PFC2D's peak is a propagation
# pressure; ours is an initiation pressure.
#
# A fluid lag behind the crack's tip, as in hydraulic-fracture mechanics (Garagash and
# Detournay, J. Appl. Mech. 2000)?  Here a bond that breaks opens its pipe by its whole
# gap at once, and the gap it breaks at is the bond's elastic stretch at its strength
# lumped at one contact: 0.5-2.8 mm on these discs (median 1.6 mm), through which the
# cubic law fills the pore behind in microseconds.  `injection_test(fluid_lag=True)`
# counts a broken bond's opening from the gap it broke at (`PoreFluid`'s `fluid_lag`):
# right after the base run's first break the pore behind it holds 4.64 MPa against the
# well's 11.90.  But within the next flow step (50 mechanical steps) the discs open the
# crack by another 2.4 mm, past the pipe law's reach, and the two pores merge: the lag
# lasts less than a flow step (`benchmarks/injection_lag.py`).  Pb moves +0.8 to +2.3 %
# on the base case at s2 5.2-9.2 MPa (+2.05 per MPa of s2 against +2.06, seed 1 +1.53
# against +1.54; Pp +1.67 against +1.63); over the 25 runs of Table 4 (60 s each, 486
# CPU s for the 25 with the lag and 487 without, load 3-7) +0.2 to +1.4 % in 22 runs,
# and in three the watch
# reads another peak (run 4 10.83 -> 14.49, run 8 15.20 -> 13.05, run 24 16.87 -> 17.80
# MPa): Eq. 10 a 5.66, c 2.58, R 0.82 (without: 5.50, 2.59, 0.83), Pp's a 5.53, c 2.88,
# and 14.7 MPa at the field's loads (without: 14.4).  The field model at the paper's size
# breaks down at 21.42 MPa with the lag, 21.31 without (`benchmarks/injection_field.py
# --fluid-lag`).  Only a crack the fluid never enters (the sealed bound of the benchmark)
# keeps the pressure climbing, to 33-37 MPa in 60 s with 85-188 dry cracks and no
# breakdown at all.  The paper's slope is not a lag at the scale of a disc; the default
# stays without it.

# %% [markdown]
# ## 4. Fracture half-length against injection rate and time
#
# The paper fits `L = 0.98 q + 0.013 t` (q in m^3/h, t in s) over 5.1-17.7 m^3/h and
# 400-700 s.  (On fast mode's coarse discs the fracture soon reaches the pores at the
# drained boundary and stops: see the last section.)

# %%
rates = (5.076, 17.676) if FAST else (5.076, 8.676, 12.676, 17.676)
times = (400.0,) if FAST else (400.0, 550.0, 700.0)
jobs = [dict(s1=s1, s2=s2, pore_pressure=p0, rate_m3_per_h=q, time=t, n=n_discs) for q in rates for t in times]
lengths = injection_sweep(jobs, record=record, workers=WORKERS).results
radius_rows = [(f"q {j['rate_m3_per_h']:.1f} m3/h, t {j['time']:.0f} s", 0.98 * j["rate_m3_per_h"] + 0.013 * j["time"],
                r["fracture_half_length"]) for j, r in zip(jobs, lengths)]
print(comparison_table(radius_rows, headers=("run", "paper's fit L (m)", "this code L (m)")))

# %% [markdown]
# ## Why the fracture stops growing, and the aperture of an intact bond in tension
#
# In every run the cracks stop soon after breakdown while the injection goes on.  Four
# candidates: (a) the fluid leaks off into the intact coal, (b) it leaves through the
# drained boundary, (c) the servo walls give way and the sample inflates, (d) the
# pressure at the tips falls below what opens them.  `benchmarks/injection_arrest.py`
# splits the fluid ledger by where the fluid is, against time, beside the walls'
# movement and the pressure at the tips.
#
# It is (b), and at first it went through a pipe that should not have been there.  At
# the end of each run one pipe carries 99 % of what leaves the sample.  With the law
# of issue 9 as first written, an intact bond in tension opens `a0 + gap` like a broken
# one (`bonded_tension="stretch"`), and that pipe was the last *intact* bond between the
# fracture's pores and a pore on the drained outline, stretched to 169-235 um (a0 is
# 20 um).  The stretch of a bond is the elastic strain of the rock lumped at one contact:
# a tensile stress `sigma` opens it by `sigma (r_i + r_j) / E_b`, 0.47 mm per MPa on
# paper 2's discs of 0.56 m (`E_b` 2.4 GPa) and 0.55 um per MPa on the coal's lab discs.
# So on metre-sized discs the stretched rock ahead of a tip, and the wall of the well
# before breakdown, are drains that finer discs of the same rock would not make: the
# intact rock's permeability grows with the disc size and the tension.  Yade's coupled
# code for bonded rock (`DFNFlowEngine` with `JCFpm`) gives a crack's cubic-law aperture
# only to bonds that are broken (or lie on a joint); an intact bond keeps the matrix's
# conductance.  That is `bonded_tension="closed"`: `a0` (the law at zero force) until
# the bond breaks, then `a0 + gap`.  Paper 2 says only that the aperture grows with the
# contact's opening and is larger once the bond breaks.
#
# Both laws side by side (seed 0 unless said; 100 records; fluid in m^3 of the scaled
# model fluid; CPU on one thread, load 11-14 on two cores; injection procedure 3, box
# walls with the coal's friction: under procedure 4's frictionless walls the base run
# breaks down at 13.70 MPa, seed 1 at 14.66, half-lengths 21.0 and 14.3 m; under
# procedure 6 the base run at 11.89 MPa, 45 cracks, half-length 21.0 m):
#
# | run | law | Pb (MPa) | last crack | half-length | of the fluid after the last crack | the pipe it leaves by | CPU |
# |---|---|---|---|---|---|---|---|
# | base, 50 m, 2127 discs, 400 s | stretch | 10.51 | 183 s, 46 cracks | 16.3 m | out 98 %, matrix 2 % | intact bond at the left wall, 169 um, 99.0 % | 91 s |
# | | closed | 12.74 | 39 s, 46 cracks | 19.8 m | out 98 %, matrix 2 % | broken bond at the right wall, 175 um, 99.5 % | 91 s |
# | base, seed 1, 2125 discs | stretch | 10.92 | 52 s, 55 cracks | 23.6 m | out 96 %, matrix 2 % | the fracture reaches a boundary pore | 48 s |
# | | closed | 12.61 | 35 s, 57 cracks | 23.1 m | out 95 %, matrix 3 % | broken bond at the right wall, 136 um, 98.5 % | 48 s |
# | field, 150 m x 75 m, 2404 discs, 600 s | stretch | 15.63 | 196 s, 70 cracks | 40.0 m | out 104 % (the fracture gives some back) | intact bond at the left wall, 229 um, 99.6 % | 49 s |
# | | closed | 20.97 | 222 s, 71 cracks | 35.7 m | out 95 %, fracture 4 % | broken bond at the right wall, 219 um, 99.6 % | 51 s |
#
# With the bonds kept shut the breakdown pressure rises by 15-34 %: on the field model
# under "stretch" the well's pressure stalled at 14.3-15.6 MPa for 25 s before the
# first crack, leaking through the stretched bonds of its own wall, while under
# "closed" it climbs on to 21.0 MPa until they break.  The fracture still stops by
# draining to the outline, but now through a crack at the outline (the fracture, or the
# cracks its pressure drives ahead, reach the drained boundary), not through an intact
# bond; from then on the well holds a plateau near `s2` and the pressure never climbs
# back: (d) is how (b) acts.  Leak-off into the matrix (a) takes 0-3 %.  The walls (c)
# do move out, by 0.8-1.6 times the open-crack volume while the fracture opens and not after:
# a sample held at constant stresses makes room for a crack inside it mostly by moving
# its boundary out, so this is not a servo artefact, and it does not stop the fracture.
# What caps the length is the distance from the well to the drained outline; the field
# case's 60-70 m need a model well beyond 150 m x 75 m.

# %%
ledger = base.fluid.ledger()
outflow = -(ledger["boundary"] + ledger["exchange"])
# The fluid injected after breakdown, in the same model fluid (the records hold field
# volumes, the model's divided by the fluid stiffness scale).
at_breakdown = int(np.searchsorted(base.time, base.breakdown_time))
after = (base.injected[-1] - base.injected[at_breakdown]) * base.fluid_stiffness_scale
print(f"base run's fluid (m^3 of model fluid): injected {ledger['injected']:.2f}, {after:.2f} of it after "
      f"breakdown; out through the drained boundary {outflow:.2f} ({outflow / after:.0%} of what came after "
      f"breakdown), stored in the pores {ledger['stored_change']:.2f}")
checks.append(("after breakdown most of the fluid leaves through the drained boundary", outflow > 0.5 * after))

# %% [markdown]
# ## 5. The field case (Table 5)
#
# Face N3704 of the Yuyang coal mine: `s1` 13.88, `s2` 9.25, `P0` 6.64 MPa, tensile
# strength 2.0 MPa, 10.48 m^3/h.  The paper's field model is 150 m x 75 m; here a square
# of 50 m (fast: 300 discs) for 400 s, long enough to reach breakdown.

# %%
field = injection_test(n=n_discs, s1=13.88e6, s2=9.25e6, pore_pressure=6.64e6, tensile_strength=2.0e6,
                       rate=10.48 / 3600, injection_time=400.0)
hw_field = hubbert_willis(2.0e6, 13.88e6, 9.25e6, 6.64e6)
print(f"field case: breakdown {field.breakdown_pressure / 1e6:.2f} MPa (field 45.10, PFC2D 46.43, Eq. 10 46.3, "
      f"Hubbert-Willis {hw_field / 1e6:.2f}), propagation {field.propagation_pressure / 1e6:.2f} MPa; "
      f"half-length {field.fracture_half_length:.1f} m (field 60-70 m)")
checks.append(("field case breaks down", field.broke_down))

# %% [markdown]
# ### The same loads from a point well, over twenty packings
#
# The runs above inject into a drilled hole two mean radii wide, whose wall is a ring of
# some twenty bonds.  PFC2D users often inject into one domain instead: no disc is
# taken out, and the well is the one pore that holds the centre (`well_radius=0`).
# Then the fluid pushes on three to nine discs, each with `p` times the short chord
# of the pore between its two contacts, while the bonds it must break are `2 R` wide
# and carry the in-situ compression: a lever of several times against the fluid.  How
# long the lever is depends on the shape of that one pore, so one run's breakdown
# pressure is a property of one pore, not of the rock.  The model's prediction for the
# rock is the distribution over packings (seeds), reported as its mean and standard
# error, as a lab reports several specimens.
#
# Full mode runs `paper2-field`'s ensemble (`dem.papers.field_point_wells`): the field's
# loads on the paper's 150 m x 75 m at the paper's radii, 20 seeds.  Breakdown comes in
# the first seconds, so every run stops 2 s after its breakdown drop
# (`stop_after_breakdown`): nothing before the stop changes, and the breakdown pressure
# is that of the run that goes on, to the bit.  Fast mode: three seeds of the 300-disc
# square above (at most 400 s each).

# %%
from dem.papers import FIELD_PB, WITHIN, ensemble_statistics, field_point_wells

if FAST:
    seeds, points, _ = field_point_wells(seeds=(0, 1, 2), n=n_discs, size=50.0, time=400.0, workers=WORKERS,
                                         record=record)
else:
    seeds, points, _ = field_point_wells(workers=WORKERS, record=record)
pb_points = [r["breakdown_pressure"] / 1e6 for r in points]
ensemble = ensemble_statistics(pb_points, FIELD_PB)
print(comparison_table([(seed, r["n_discs"], r["breakdown_pressure"] / 1e6, r["breakdown_time"], r["broke_down"])
                        for seed, r in zip(seeds, points)],
                       headers=("seed", "discs", "Pb (MPa)", "at (s)", "broke down")))
print(f"point well, {ensemble['n']} seeds: Pb {ensemble['mean']:.2f} +- {ensemble['se']:.2f} MPa (mean +- s.e.), "
      f"sd {ensemble['sd']:.2f}, median {ensemble['median']:.2f}, {ensemble['min']:.2f}-{ensemble['max']:.2f}; "
      f"{100 * ensemble['error']:+.1f} +- {100 * ensemble['error_se']:.1f} % of the field's {FIELD_PB}, "
      f"{ensemble['within']}/{ensemble['n']} seeds within {WITHIN:.0%}")
print(f"beside: the drilled hole {field.breakdown_pressure / 1e6:.2f} MPa (the run above: {field.counts['n_discs']} "
      f"discs, 50 m x 50 m), the field {FIELD_PB}, PFC2D 46.43, "
      f"Eq. 10 46.3, Hubbert-Willis {hw_field / 1e6:.2f} MPa")
checks.append(("every point well broke down", all(r["broke_down"] for r in points)))
checks.append(("point wells' ledgers closed", max(r["fluid_mass_error"] for r in points) < 1e-6))
checks.append(("point-well mean above the drilled hole's Pb", ensemble["mean"] > field.breakdown_pressure / 1e6))
if FAST:  # seed 0's packing is the drilled run's (the same 300-disc square): the hole's discs are still there
    checks.append(("point well: no disc drilled out", points[list(seeds).index(0)]["n_discs"] > field.counts["n_discs"]))
else:
    checks.append(("ensemble mean within 20 % of the field's 45.10", abs(ensemble["error"]) <= WITHIN))

# %% [markdown]
# Measured in full mode's set-up (`benchmarks/injection_field_seeds.py --case field
# --seeds 0 ... 19 --well-radius 0 --time 60 --stop-after-breakdown 2`, 9503-9610 discs,
# 87-127 CPU s a run): Pb 23.46-59.14 MPa, **mean 36.42 +- 2.40 MPa** (s.e.; sd 10.73,
# median 36.03), -19.2 +- 5.3 % of the field's 45.10: inside the 20 % goal, but by
# 0.14 s.e. (the line is 36.08 MPa), so another twenty seeds could as well put it
# outside.  Only 7 of the 20 seeds lie within 20 % themselves.  The pore decides: three
# seeds whose well is a three-disc pore break down at 55.8-59.1 MPa, the nine four-disc
# pores at 25.1-44.0 (mean 36.9), the five-disc ones at 29.3 on average and the one
# nine-disc pore at 23.5 (Pb against the pore's log area: r -0.78).  Breakdown comes at
# 0.4-3.9 s.  The drilled hole on the same model breaks down at 21.3 MPa
# (`benchmarks/injection_field.py`, seed 0), 0.47 of the field's: a ring of some twenty
# bonds spreads the fluid's push that the point well's three to nine discs lever.  On
# fast mode's coarse 300 discs (r ~ 1.5 m) the pores are other pores, so its three
# seeds (21.24, 38.15 and 59.05 MPa, 288-305 discs, at 19.8, 7.6 and 2.7 s; mean 39.5 +-
# 10.9 against the drilled hole's 18.42; 0.9-1.5 CPU s a run) are a check of the
# machinery, not of the 20 % goal.  Seed 0's 21.24 MPa at 19.8 s is what the same point
# well gave run for 60 s, before the stop existed.

# %% [markdown]
# ## Paper / theory / this code
#
# Where this 2D model and the paper's part ways, and why:
#
# * **Breakdown pressure.**  The paper's PFC2D breakdown pressures stand 4-5 times above
#   Hubbert-Willis (48 MPa for run 1, where Hubbert-Willis gives 10.5; 2.8-10.2x over
#   Table 4); this model's 9.8-24.6 MPa over Table 4 sit 1.1-3.2x above it, the most
#   where Hubbert-Willis is least (base run 11.89 MPa against 9.61, procedure 6; the
#   field's loads on the 50 m model 14.3 against 9.2, its propagation pressure 17.9), since intact bonds
#   in tension stay shut (the base run was 1.1x while their stretch opened pipes round
#   the well).  Leak-off into the
#   intact coal is not what holds it there: `benchmarks/injection_breakdown.py` changes
#   one parameter the paper leaves open at a time (pipe apertures a0 5-80 um, F0, closed
#   pipes, the well's radius 1.5-6 mean radii, rate, time scale, viscosity x1e5) and
#   every Pb stayed within 1.2-1.7x Hubbert-Willis (procedure 6: base 11.89 MPa, 1.24x).
#   The verification case of a drilled block under in-situ stresses shows why: the
#   first bond breaks at 1.58-1.66x Hubbert-Willis and moves little with s2 (+0.63 MPa
#   per MPa against Kirsch's 3), because the fluid in the one-disc wall's pores pries
#   the bonds behind it open.  From the drilled hole the field goal (45 MPa within 20 %)
#   is not reached: on the paper's 150 m x 75 m (`benchmarks/injection_field.py`, 9560
#   discs, 600 s, procedure 6) Pb is 21.3 MPa at 12.5 s (procedure 4: 20.6), 0.47 of the
#   field's.  From a point well, as PFC2D users inject (section 5), the same field model
#   over 20 packings breaks down at 36.42 +- 2.40 MPa (mean +- s.e.; sd 10.73, 23.5-59.1),
#   -19.2 +- 5.3 % of the field's: inside 20 % by a fraction of its standard error, and
#   only 7 of the 20 seeds are themselves within 20 %.  The pore at the centre decides
#   each one (three-disc pores 57 MPa, nine-disc 23), so one run is one pore's figure:
#   the paper's 46.43 MPa is one PFC2D run's.
# * **The regression.**  Both coefficients come out positive, as in the paper (Pb rises
#   with tensile strength and with the least stress): a 5.51 (paper 6.985), c 2.59 (paper
#   5.713), R 0.82, on the 25 runs of full mode (procedure 6; fast mode's 5 on 284 discs,
#   procedure 4: a 3.25, c 3.11, R 0.92).  Fitted freely, Pb = 1.27 st - 0.50 s1 + 1.70 s2
#   + 0.38 P0 + 1.8 MPa.  The field gap is mostly c's: (5.713 - 2.588) x 9.25 = 28.9 of
#   the 31.9 MPa between the fits at the field's loads (ours 14.4 MPa, Eq. 10 46.3).  With
#   the fluid following the cracks, Pb moves with the total least stress at 1.7 per MPa
#   (2.0 one change at a time); kept out of them (no
#   flow) the cracks needed 2x Hubbert-Willis and 3.35 per MPa of s2; PFC2D's own Table 4
#   says 5.0 per MPa of s2 and -3.4 per MPa of P0.
# * **Fracture length.**  On the coarse discs of fast mode (r ~ 1.5 m) the fracture
#   reaches the pores that touch the sample's drained boundary within a few discs and
#   stops growing: its length then no longer depends on rate or time.  At the paper's
#   radii (r ~ 0.56 m) the base run's fracture has a half-length of 21 m along s1 (the
#   paper: 18-21 m whatever the strengths) and it breaks through to the 50 m sample's
#   drained edge within 40 s, so there too the boundary caps it: the 12 runs of section
#   4 (5.1-17.7 m^3/h, 400-700 s; procedures 6 and 7 alike) all end at 18.0 m (5.1 m^3/h) or 21.0 m,
#   the same at every time for a given rate, where the paper's fit gives 10.2-26.4 m.  On the field model at
#   the paper's size (150 m x 75 m, 9560 discs, procedure 6) it grows to a half-length
#   of 44.3 m at -1.4 degrees from s1 (a wing not grown yet counting 0: 9.2 m at 20 s,
#   18.9 m at 31 s, 23.1 m at 40 s, 28.0 m at 51 s, 42.4 m from 76 s, 44.3 m from 251 s
#   to 600 s, `benchmarks/injection_propagation.py field`; 162 cracks, the last at 331 s), short of the field's
#   60-70 m; procedure 4 gave the same 44.3 m and 162 cracks.  The model's sample caps
#   it: one wing reaches the drained outline and the well drains through it (at 73.8 s),
#   so the other wing stops growing, where the field's rock has no drained edge 75 m from
#   the well.  The point wells' fractures reached 7.8-38.8 m in 60 s of injection (seeds
#   3-9, 60 s runs of `benchmarks/injection_field_seeds.py` in an earlier session); the
#   ensemble's runs stop 2 s after breakdown and measure no fracture length.
#   With procedure 3's walls,
#   whose friction kept ~0.27 of s - P0 from the rock, it had reached 63.8 m by 138 s
#   (168 cracks; 42.6 m with the stretched bonds open).
# * **What is assumed**: the pipe aperture law's a0, F0 and a_max
#   (`dem.lab.injection.COAL_PIPES`), and the two scalings that make 400 s affordable
#   (time x 1/100, fluid stiffness / ~40; at the paper's radii, procedure 6, Pb moves
#   -1.8 % for S 33 and +4.0 % for S 300, `benchmarks/injection_breakdown.py`;
#   `benchmarks/injection_scaling.py`, 300 discs, before procedure 6: breakdown
#   pressure +0.2 % from S = 33 to 100, -5 % for beta x 3).

# %%
print(comparison_table([
    ("base run Pb (MPa)", None, hw_base / 1e6, base.breakdown_pressure / 1e6),
    ("base run propagation pressure (MPa)", None, None, base.propagation_pressure / 1e6),
    ("Eq. 10 a", PAPER_FIT["a"], HUBBERT_WILLIS["a"], a),
    ("Eq. 10 c", PAPER_FIT["c"], HUBBERT_WILLIS["c"], c),
    ("Eq. 10 a, propagation pressure", PAPER_FIT["a"], HUBBERT_WILLIS["a"], a_p),
    ("Eq. 10 c, propagation pressure", PAPER_FIT["c"], HUBBERT_WILLIS["c"], c_p),
    ("field Pb, drilled hole (MPa)", 45.10, hw_field / 1e6, field.breakdown_pressure / 1e6),
    (f"field Pb, point well, mean of {ensemble['n']} seeds (MPa)", 45.10, hw_field / 1e6, ensemble["mean"]),
    ("field Pb, point well, s.e. of the mean (MPa)", None, None, ensemble["se"]),
    ("field propagation pressure (MPa)", 45.10, None, field.propagation_pressure / 1e6),
    ("field half-length (m)", 65.0, None, field.fracture_half_length),
    ("fluid ledger, base run", None, 0.0, base.fluid_mass_error),
]))

# %%
for what, passed in checks:
    print(("ok    " if passed else "FAIL  ") + what)
assert all(passed for _, passed in checks), [what for what, passed in checks if not passed]
print("all checks passed")
