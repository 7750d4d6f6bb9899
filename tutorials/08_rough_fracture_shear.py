# %% [markdown]
# # 08 — Direct shear of a rough granite fracture and its permeability (paper 3)
#
# Paper 3: "Experimental and Numerical Investigations of the Dynamic Permeability
# Evolution of a Fracture in Granite During Shearing Under Different Normal Stress
# Conditions" (Rock Mechanics and Rock Engineering) shears split granite cores along
# their rough fracture and models the test in PFC2D: two bonded blocks whose common
# boundary follows the measured trace, with *smooth joints* across it, sheared at a
# constant normal stress.  The fracture's permeability is followed as it shears.
#
# The steps here:
#
# 1. rough traces of a given JRC (the scans are not public: generated, self-affine), and
#    their Z2 and JRC by the paper's correlation;
# 2. the smooth joint against theory (the verification cases);
# 3. the two-block specimen, its faces mismatched below the disc size, and its contact
#    area as the normal stress closes it;
# 4. shear curves at the paper's normal stresses (1.9, 5, 10, 15, 20 MPa; fast mode two
#    of them) with dilation, cracks, contact area and the permeability along the trace
#    (`fracnet.trace`, the cubic law);
# 5. the peak strength beside Barton's JRC-JCS criterion.

# %%
import os
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np

from dem.materials import GRANITE
from dem.profiles import jrc_from_z2, profile_z2, rough_profile
from dem.lab.rough_shear import PAPER3_CORE_WIDTH, PAPER3_JOINT, contact_areas, normal_load, rough_joint_specimen
from dem.papers import BARTON_TOLERANCE, shear_series
from dem.shear_theory import barton_peak_shear
from dem.verification import case_smooth_joint_direct_shear, case_smooth_joint_stiffness
from fracnet.trace import core_permeability
from tutorial_tools import FAST, comparison_table, figure_path

checks = []   # (what, passed) for the last cell

# %% [markdown]
# ## 1. Rough traces, Z2 and JRC
#
# `Z2` is the root mean square of the trace's slope at 0.5 mm spacing, and paper 3
# correlates `JRC = 32.69 + 32.98 log10(Z2)`.  A self-affine trace (power spectrum
# `~ k^-(1 + 2H)`, Hurst exponent H) is scaled to the Z2 of the JRC asked for.  Paper 3's
# six samples had JRC 12.5-14.6.

# %%
fig, ax = plt.subplots(figsize=(9, 3))
rows = []
for k, jrc in enumerate((5.0, 10.0, 14.62)):
    x, y = rough_profile(0.070, jrc, seed=k)
    z = profile_z2(x, y)
    rows.append((f"JRC {jrc:g}", jrc, None, jrc_from_z2(z)))
    ax.plot(x * 1e3, y * 1e3 + 2 * k, label=f"JRC {jrc:g} (Z2 {z:.3f})")
    checks.append((f"trace of JRC {jrc:g} within 5 %", abs(jrc_from_z2(z) / jrc - 1) < 0.05))
ax.set_xlabel("x (mm)")
ax.set_ylabel("height (mm, offset)")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(figure_path("08_profiles.png"), dpi=110)
print(comparison_table(rows, headers=("trace", "asked", "-", "measured JRC")))

# %% [markdown]
# ## 2. The smooth joint against theory
#
# A smooth joint acts on its own plane, not on the line between the disc centres: its
# normal and shear springs (Pa/m) take the relative displacement along and across the
# joint's normal, slip at `mu F_n` and dilate at `tan(psi)` while slipping.  Two checks
# (they are registered verification cases, `fracrock verify --package dem`): a joint
# through a bonded block adds exactly its own compliance, whatever the disc size; direct
# shear of a planar joint gives peak = residual = `sigma_n mu`.

# %%
joint_checks = case_smooth_joint_stiffness() + case_smooth_joint_direct_shear()
print(comparison_table([(f"{c.case}: {c.quantity}", None, c.expected, c.computed) for c in joint_checks]))
checks.append(("smooth-joint verification cases", all(c.passed for c in joint_checks)))

# %% [markdown]
# ## 3. The two-block specimen
#
# One packing of granite discs (the calibrated `GRANITE`, E 36.6 GPa and UCS 184.9 MPa on
# 1000 discs against paper 3's 36.7 and 184.9), bonded, the discs with no bond inside
# their own block left out (loose grains between the faces roll as bearings); the bonded pairs whose line of centres
# crosses the trace become smooth joints with the trace's local normal and Table 6's
# stiffnesses (k_n 280 GPa/m, k_s 120 GPa/m).  The paper's 70 mm x 38 mm; 1000 discs
# here (400 in fast mode) against the paper's 34,222.
#
# Cut from one packing, the two faces would fit each other down to the last disc: every
# pair across the trace would touch before any load, and the contact area would be the
# same ~80 % at any normal stress.  A split core's faces fit at long wavelengths only;
# below the grain scale each face has roughness of its own.  So each face gets the
# trace's own roughness of wavelengths shorter than a disc (the part the discs cannot
# follow; the upper face's from another stretch of the trace), and every joint starts
# open by the gap those sub-grid faces leave in its section (`faces="mismatched"`, the
# default; `dem.lab.rough_shear.SubgridFaces`).  Nothing is fitted: the gaps are the
# trace's own heights.

# %%
n_discs = 400 if FAST else 1000
spec = rough_joint_specimen(GRANITE, jrc=14.62, n=n_discs, seed=0)
print(f"{len(spec.sim.x)} discs, {spec.bonds} bonds, {spec.joints} smooth joints on a trace of Z2 {spec.z2:.3f} "
      f"(JRC {spec.jrc:.2f})")
from dem.export import draw_discs

fig, ax = plt.subplots(figsize=(9, 5))
draw_discs(spec.sim, ax, cracks=False)
xs = np.linspace(0, spec.length, 400)
ax.plot(xs, spec.trace_y(xs), "C3-", lw=1.5, label="fracture trace")
ax.set_aspect("equal")
ax.legend()
fig.savefig(figure_path("08_specimen.png"), dpi=110)
gaps = -spec.sim.joints()["closure"]
print(f"sub-grid gaps of the joints before load: median {np.median(gaps) * 1e6:.0f} um, largest "
      f"{gaps.max() * 1e6:.0f} um (faces below {spec.subgrid.cutoff * 1e3:.2f} mm)")

# %% [markdown]
# ### Contact area under normal load
#
# Each normal stress closes a fresh specimen (the servo of the shear test, before any
# shear): more stress, more joints closed.  Paper 3: 42.9 % of the length at 1.9 MPa,
# over 80 % at 20 MPa.  The mated faces (`faces="mated"`) beside them.

# %%
area_rows, areas = [], {}
for faces in ("mismatched", "mated"):
    for sigma in (1.9e6, 5e6, 10e6, 20e6):
        loaded = rough_joint_specimen(GRANITE, jrc=14.62, n=n_discs, seed=0, faces=faces)
        normal_load(loaded, sigma)
        areas[faces, sigma] = contact_areas(loaded)[1]
        paper = {1.9e6: 42.9}.get(sigma) if faces == "mismatched" else None
        area_rows.append((f"{faces}: relative contact at {sigma / 1e6:g} MPa (%)", paper, None,
                          100 * areas[faces, sigma]))
print(comparison_table(area_rows))
rising = [areas["mismatched", s] for s in (1.9e6, 5e6, 10e6, 20e6)]
checks.append(("mismatched faces: contact area rises with the normal stress", bool(np.all(np.diff(rising) > 0))))
checks.append(("mismatched faces: less contact at 1.9 MPa than mated ones",
               areas["mismatched", 1.9e6] < 0.6 * areas["mated", 1.9e6]))

# %% [markdown]
# ## 4. Shear at the paper's normal stresses
#
# The lower block is held, the upper block sheared at 0.2 m/s (paper 3's speed) with the
# normal stress held by a servo.  Is 0.2 m/s quasi-static?  Halving the speed
# (`benchmarks/shear_speed_check.py`, fast mode, 1.9 MPa, three specimens) moves the peak
# by -0.7 % (the largest mean over a record interval), the residual (the mean over the
# last 20 % of the displacement) by -0.1 % and the largest dilation by 0.0 %; a 0.1 um
# nudge to every disc moves none of them in the fourth digit, so what moves is the speed's
# doing, and it is small.  It was not, with a gentler servo: while the block rode up at
# 0.2 m/s the normal stress ran up to 27 % high, and the residual moved by 9 %; the ratio
# of shear to normal stress was the same at both speeds all along.  Each record also turns
# the gaps along the trace into a chain of cubic-law pipes on fracnet
# (`fracnet.trace.trace_permeability`).

# %%
# The series is one sweep (`dem.papers.shear_series`, the function `fracrock reproduce
# paper3-shear` runs): WORKERS=2 runs two normal stresses at a time, and the finished
# runs are kept in a record file, so a second run of the tutorial reads them back.
WORKERS = int(os.environ.get("WORKERS", "1"))
stresses, results, series = shear_series(FAST, workers=WORKERS, record=figure_path("08_series.jsonl"))
# Each result: the summary (peak, residual, crack counts, ...) and its records against
# the displacement under "history" (arrays here, as attributes: r.shear_stress).
runs = {sigma: SimpleNamespace(**{k: np.asarray(v) for k, v in r["history"].items()}, summary=r)
        for sigma, r in zip(stresses, results)}
print(f"{len(stresses)} runs ({series.engine}, {series.workers} worker(s), {series.resumed} from the record): "
      f"{series.seconds:.0f} s")
jcs, phi_r = GRANITE.lab["ucs"], np.degrees(np.arctan(PAPER3_JOINT["friction"]))

fig, axes = plt.subplots(2, 2, figsize=(12, 8))
for sigma, r in runs.items():
    u = r.displacement * 1e3
    label = f"{sigma / 1e6:g} MPa"
    axes[0, 0].plot(u, r.shear_stress / 1e6, label=label)
    axes[0, 1].plot(u, r.dilation * 1e3, label=label)
    axes[1, 0].plot(u, 100 * r.relative_contact, label=label)
    axes[1, 1].semilogy(u, r.permeability, label=label)
for ax, what in zip(axes.ravel(), ("shear stress (MPa)", "dilation (mm)", "relative contact (%)",
                                   "fracture permeability (m^2)")):
    ax.set_xlabel("shear displacement (mm)")
    ax.set_ylabel(what)
    ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(figure_path("08_shear_curves.png"), dpi=110)

rows = []
for sigma, r in runs.items():
    summary = r.summary
    barton = barton_peak_shear(sigma, summary["jrc"], jcs, phi_r)
    rows.append((f"peak shear at {sigma / 1e6:g} MPa (MPa)", None, barton / 1e6, summary["peak_shear_stress"] / 1e6))
    print(f"{sigma / 1e6:5.1f} MPa: peak {summary['peak_shear_stress'] / 1e6:.2f} MPa (Barton {barton / 1e6:.2f}), "
          f"residual {summary['residual_shear_stress'] / 1e6:.2f}, dilation {summary['max_dilation'] * 1e3:.2f} mm, "
          f"cracks {summary['n_tensile']} tensile / {summary['n_shear']} shear, "
          f"contact {100 * r.relative_contact[0]:.0f} -> {100 * r.relative_contact[-1]:.0f} %, "
          f"k {r.permeability[0]:.2e} -> max {r.permeability.max():.2e} -> {r.permeability[-1]:.2e} m^2 "
          f"(core {core_permeability(r.hydraulic_aperture[0], PAPER3_CORE_WIDTH):.1e} -> max "
          f"{core_permeability(r.hydraulic_aperture.max(), PAPER3_CORE_WIDTH):.1e}), "
          f"trace balance {r.balance.max():.1e}")
    checks.append((f"peak at {sigma / 1e6:g} MPa within {BARTON_TOLERANCE:.0%} of Barton",
                   abs(summary["peak_shear_stress"] / barton - 1) < BARTON_TOLERANCE))
    checks.append((f"trace solves balance to 1e-8 at {sigma / 1e6:g} MPa", r.balance.max() <= 1e-8))
    checks.append((f"dilation while sheared at {sigma / 1e6:g} MPa", r.dilation.max() > 0))
low, high = runs[stresses[0]], runs[stresses[-1]]
checks.append(("higher normal stress, higher peak",
               high.summary["peak_shear_stress"] > low.summary["peak_shear_stress"]))
checks.append(("higher normal stress, less dilation", high.summary["max_dilation"] < low.summary["max_dilation"]))
checks.append(("higher normal stress, lower initial permeability", high.permeability[0] < low.permeability[0]))
checks.append(("higher normal stress, more initial contact", high.relative_contact[0] > low.relative_contact[0]))

# %% [markdown]
# ## Paper / theory / this code
#
# Where this model and paper 3 part ways, and why:
#
# * **Peak strength** (JCS = the granite's UCS, `phi_r = atan(mu)`: the joints'
#   friction), faces mismatched below the discs: on 930 discs +11 / +13 / +14 / +17 /
#   +15 % against Barton at 1.9 / 5 / 10 / 15 / 20 MPa (3.64 / 7.78 / 13.33 / 18.69 /
#   23.11 MPa, at 1.8-2.2 mm); fast mode (382 discs, 2 mm) -20 / -4 / +7 / +17 % at
#   1.9 / 5 / 10 / 20 MPa (`benchmarks/shear_barton.py`).  Before the servo held the
#   normal stress while the block rode up, the peaks were up to a fifth higher at this
#   speed (+32 % at 1.9 MPa on 930 discs).
# * **Contact area.**  With the faces mismatched below the disc size the joints close
#   one after another: relative contact before shear 36 / 53 / 78 / 82 % at 1.9 / 5 /
#   10 / 20 MPa on 930 discs, 24 / 53 / 76 / 92 % in fast mode, against the paper's
#   42.9 % at 1.9 MPa and over 80 % at 20 MPa (`benchmarks/shear_contact_area.py`).
#   Mated faces (both blocks cut from one packing, `faces="mated"`) stay at 78-81 % at
#   every stress.  The closure that goes with it is 3-8 times Barton-Bandis's for this
#   JRC and JCS (11 / 12 / 13 / 13 um at 1.9 / 5 / 10 / 20 MPa; at most V_m = 13.5 um).
#   Taken apart on 930 discs (`benchmarks/shear_contact_area.py`): the grip moves 40 /
#   64 / 86 / 124 um, of which 3 / 5 / 9 / 17 um are the blocks' own shortening and
#   37 / 58 / 77 / 108 um the fracture's own closure (`fracture_closure`; 3.4 / 4.7 /
#   6.0 / 8.2 times Barton-Bandis's).  That is its joints' springs, 15 / 23 / 32 / 60 um,
#   which close by sigma_n / (k_n A_eff) (14 / 22 / 31 / 59 um) with A_eff the effective
#   contact (48 / 80 / 115 / 122 % of the length: sections overlap where the trace is
#   steep), plus the sub-grid gaps the touching joints closed first, 22 / 35 / 46 / 49 um
#   (the band of a 0.5 mm trace below 1.7 mm discs is one or two samples' wavelengths,
#   the trace's roughest).  Paper 3's linear k_n (280 GPa/m) never stiffens, so its own
#   model closes by at least sigma_n / k_n too (71 um at 20 MPa); Barton-Bandis's joint
#   starts softer (K_ni 31 GPa/m) but stiffens without bound as it closes (secant
#   1.5 TPa/m at 20 MPa), and the mean sub-grid gap alone (49 um) exceeds its V_m.
#   Neither part is a fault: one is the paper's k_n, the other the assumed mismatch of
#   the faces below the discs.  During shear the contact falls to 4 / 10 / 11 / 12 /
#   13 % at 1.9-20 MPa (930 discs), as in the paper (14.3 % at 0.6 mm at 1.9 MPa), and
#   rises again on some records as the faces re-seat.
# * **Permeability.**  Paper 3's stages show at low stress: a small dip, a rise by about
#   an order of magnitude, a fall; at high stress only a fall.  Here, mismatched faces on
#   930 discs (rough_shear procedure 6: the discs broken off are grains in the
#   aperture): at 1.9 MPa 4.2e-13 m^2, a dip to 0.64 of it (0.1 mm), 2.2 times at the
#   peak (1.8 mm), a jump to 14 times at 2.7 mm and back, and 52 times at the end
#   (4 mm); at 5 MPa a dip to 0.61, 3.3 times at the peak, 27 times at 2.9 mm, 3.4 at
#   the end; at 10 / 15 / 20 MPa no dip, the largest rise 3.9 / 3.4 / 3.2 times (2.4-2.8
#   mm) and 3.0 / 2.5 / 2.5 at the end.  The dip and the tenfold rise at low stress
#   appear; the fall below the start does not, and at high stress the permeability
#   rises instead of only falling.
#
#   Why.  A 2D chain along the trace is in series: while any bin is closed (at the
#   residual 1 um) the chain's permeability follows the share f of closed bins, about
#   (a_res^2 / 12) f^(-2/3), and once none is left it jumps by an order of magnitude
#   (the narrowest open bins, about the 10 um of a touching section, then govern): the
#   14-52 times at 1.9-5 MPa are such jumps.  At 10 / 20 MPa
#   (`benchmarks/shear_fragments.py`, 41 records) the closed bins fall from 63 / 78 % to
#   21 / 28 % over 4 mm as the blocks ride up (0.45 / 0.28 mm) and the contact falls
#   from 78-82 % to 12-14 %: the faces come apart almost everywhere.  Of the 8 / 11
#   bins still closed at 4 mm, 7 / 7 are closed by fragments wedged between the faces:
#   gouge filling the aperture, as in paper 3, but too little of it to close the chain
#   (10 / 14 fragments where the faces overlap, against 39 bins; the calibrated
#   granite's bonds, 138 MPa, break in 18-32 places).  With paper 3's printed joint
#   friction of 3.0 at 20 MPa, 160 bonds break (3 in shear) into 116 fragments, the
#   faces ride up 0.89 mm, and 19 of the 39 bins at the end are closed by wedged
#   fragments (none by the faces): the permeability ends 1.3 times its start (2.3 at
#   most).  Nor can it fall much at these stresses: the initial k is 1.4-1.7 times the
#   floor the 1 um residual aperture sets (8.3e-14 m^2, every bin closed), against
#   paper 3's fractures down to 1e-16 m^2.  The initial permeability falls with the
#   normal stress (4.2e-13 to 1.1e-13 m^2 on 930 discs).  The aperture of a touching
#   section (10 um) and the residual aperture (1 um) are assumed.
#
#   Finer discs (`benchmarks/shear_high_stress.py`, seed 0, 4 mm) do not turn the rise at
#   10-20 MPa into a fall.  On 3879 discs (0.32-0.52 mm) the faces start closer, 88 / 92 %
#   of the bins closed at 10 / 20 MPa (63 / 78 % on 930 discs, 96 % on 9642 at 20 MPa),
#   and the initial k is 1.15 / 1.11 times the floor of a chain closed everywhere
#   (a_res^2 / 12): there is almost nothing to fall to.  Shear opens bins (14 / 34 %
#   closed at the end), and k rises to 9.6 / 3.7 times its start (9.6 / 2.3 at the end;
#   930 discs 3.75 / 3.1 and 3.0 / 2.45), with the residual aperture set to 0.1 or 3 um
#   instead of 1 um the ratios move by under 10 %.  Another trace and packing (seed 1,
#   2 mm, 3867 discs) rides up far less (0.16 / 0.00 mm) and breaks more (73 / 91 cracks),
#   and k still rises 2.6 / 2.4 times; 9642 discs at 20 MPa rise 1.6 times by 0.9 mm while
#   the block sinks.  Finer discs do not bring the fall.
#
#   Flow round the closed spots.  Along one trace the aperture is a series chain: one
#   closed bin throttles it.  `dem.lab.slices.shear_slices(sigma_n, 4e-3, slices=8)`
#   shears eight parallel slices of one rough surface (plane strain: the slices do not
#   hold each other) and solves the flow through their aperture map
#   (`fracnet.aperture_map`), so water can go round the contact spots.  On 930 discs per
#   slice (`benchmarks/shear_slices.py`), k at 20 MPa starts 1.3 times the all-closed
#   floor and is 7 times its start after 4 mm (up to 62 times on the way); at 1.9 MPa
#   it climbs 20000 times.  The fall paper 3 reports at high stress does not appear
#   either: the slices ride up independently, and the disc-size holes they open connect
#   once the closed spots no longer cut every path.  What is missing is one upper block
#   across the width and apertures finer than a disc.  (Not run here: 8 slices cost
#   8-10 CPU minutes per stress; `shear_slices(20e6, 1e-3, slices=4, fast=True)` takes
#   about 25 s.)
#
#   The closure law of a pressing pair.  Everything above takes a pressing pair's
#   aperture as `max(a_0 - c, 0)` (`c` its closure, `a_0` = 10 um): paper 3's joints
#   (280 GPa/m) close by 10 um at about 2.8 MPa, so at 10-20 MPa most pressing pairs are
#   shut to the residual aperture after the normal load, and shear can only open them.
#   `closure_law="hyperbolic"` (`python -m dem shear --closure-law hyperbolic`) takes
#   Bandis, Lumsden & Barton's hyperbolic joint closure instead (Int. J. Rock Mech. Min.
#   Sci. 1983), with its initial stiffness the joint's `k_n` and its largest closure
#   `a_0`: `a_0^2 / (a_0 + c)`, the linear law to first order, never shut.  Both laws on
#   the same states (`benchmarks/shear_closure_law.py`, 930 / 943 discs, seeds 0 / 1,
#   4 mm), the largest k / k0 after 0.1 mm, linear -> hyperbolic: 51.6 -> 6.9 / 0.44 ->
#   0.08 at 1.9 MPa, 34.4 -> 7.8 / 1.53 -> 0.21 at 5 MPa, 3.9 -> 0.89 / 2.0 -> 0.38 at
#   10 MPa and 3.3 -> 1.5 / 1.9 -> 0.69 at 20 MPa.  Under the hyperbolic law the
#   permeability only falls in 3 of the 4 runs at 10-20 MPa (the linear law: none), as in
#   paper 3; at 1.9-5 MPa neither law gives the paper's rise then fall: k first falls 5-50
#   times within 0.5 mm as the load moves onto fewer asperities, and rises late or not at
#   all.  The hyperbolic law is an option, not the default: its `V_m = a_0` and `K_ni =
#   k_n` are identifications, and the closure it reads is the discs' geometry, which
#   parts from the joints' own spring closure once the discs slide.
#
#   Absolute values.  A flow test on a split core reports the core's permeability, Darcy's
#   law over its whole section: `a_h^3 / (12 D)` (`fracnet.trace.core_permeability`, D =
#   38 mm), not the fracture's own `a_h^2 / 12`, which is D / a_h (about 2e4) times
#   larger.  Paper 3 (as we have it) does not say which it prints, but its numbers read as
#   a core's: they stand beside its intact granite's 1.7-3.5e-18 m^2, which can only be a
#   core's, and its fractures' 1e-12 .. 1e-16 m^2 are then hydraulic apertures of 77 ..
#   3.6 um, where as `a_h^2 / 12` they would be 3.5 um .. 35 nm.  Set against them (the
#   table below), this model's fracture is far tighter: before shear `a_h` = 2.2 / 1.8 /
#   1.3 / 1.2 / 1.2 um at 1.9 / 5 / 10 / 15 / 20 MPa on 930 discs, a core permeability of
#   2.4e-17 / 1.3e-17 / 5.0e-18 / 4.1e-18 / 3.5e-18 m^2: four and a half orders of
#   magnitude below the paper at 1.9 MPa, one and a half at 20 MPa.  The residual 1 um
#   alone gives 2.2e-18 m^2 (the intact rock's own order): a 2D chain stays within a few
#   times of it while any bin is closed, where in the rock the water goes round the contact
#   spots.  The `a_h^2 / 12` of 4.2e-13 m^2 at 1.9 MPa only looked close to the paper's
#   1e-12.
#
#   Fragments are grains in the aperture (`joint_apertures`): the section past one is
#   its two passages, under and over it, side by side, `(a_below^3 + a_above^3)^(1/3)`.
#   Before (procedure 5) a fragment counted as part of the face of its block, so a
#   grain of the upper block lying on the lower face closed its bin whatever the
#   opening above it.  On the same states (`benchmarks/shear_fragments.py`): at 1.9 /
#   5 / 10 / 20 MPa the largest rise over the start was 38 / 3.4 / 3.1 / 3.3 times and
#   is 52 / 29 / 3.75 / 3.1, the end 38 / 3.4 / 2.2 / 2.8 and now 52 / 3.4 / 3.0 /
#   2.45; with joint friction 3.0 at 20 MPa the end was 2.4 times and is 1.3.
# * **Cracks.**  More with the normal stress, but few: 6 / 9 / 18 / 23 / 32 on 930
#   discs over 4 mm at 1.9-20 MPa, all tensile; the calibrated granite's bonds (138 MPa)
#   and discs of 0.6-1.0 mm, coarse beside the 0.5 mm roughness, ride over the
#   asperities that the paper's 34,222 discs shear off into gouge.  Finer discs shear
#   more of them off: on 3879 discs 34 / 112 cracks at 10 / 20 MPa (3 in shear at
#   20 MPa) into 20 / 96 fragments, against 18 / 32 cracks and 11 / 17 fragments on 930;
#   the peak comes to Barton's (+3 / -3 %, against +14 / +11 %); at 20 MPa the blocks
#   ride up 0.41 mm and settle back to 0.20 mm by 4 mm, into their gouge.

# %%
rows.append(("contact area before shear at 1.9 MPa (%)", 42.9, None, 100 * low.relative_contact[0]))
# Paper 3's permeabilities read as a core's: Darcy's law over the 38 mm core's section,
# a_h^3 / (12 D).  Its 1e-12 .. 1e-16 m^2 are then hydraulic apertures of 77 .. 3.6 um; as a
# fracture's own a_h^2 / 12 they would be 3.5 um .. 35 nm.  The own k is D / a_h (some 2e4)
# times the core's here: it is printed, but not set against the paper's numbers.
ends = {stresses[0]: 1e-12, 20e6: 1e-16}  # the ends of paper 3's range: 1.9 and 20 MPa
for sigma in (stresses[0], stresses[-1]):
    a_h, paper = runs[sigma].hydraulic_aperture[0], ends.get(sigma)
    rows.append((f"core permeability a_h^3/(12 D) before shear at {sigma / 1e6:g} MPa (m^2)", paper, None,
                 core_permeability(a_h, PAPER3_CORE_WIDTH)))
    rows.append((f"hydraulic aperture before shear at {sigma / 1e6:g} MPa (um)",
                 None if paper is None else 1e6 * np.cbrt(12 * PAPER3_CORE_WIDTH * paper), None, 1e6 * a_h))
rows.append((f"fracture's own permeability a_h^2/12 before shear at {stresses[0] / 1e6:g} MPa (m^2)", None, None,
             low.permeability[0]))
print(comparison_table(rows))

# %%
for what, passed in checks:
    print(("ok    " if passed else "FAIL  ") + what)
assert all(passed for _, passed in checks), [what for what, passed in checks if not passed]
print("all checks passed")
