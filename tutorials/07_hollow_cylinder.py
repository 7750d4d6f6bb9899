# %% [markdown]
# # 07 — A limestone hollow cylinder failed by external fluid pressure (paper 4)
#
# Paper 4: "Modelling of hydraulic fracturing process by coupled discrete element and
# fluid dynamic methods" (Sousani, Eshiet, Ingham et al., 2014).  A limestone cylinder
# with an axial cavity is loaded by fluid pressure on its outside, the cavity kept at zero
# pressure, until the cavity wall collapses (35 MPa in the lab, 32.3-32.5 MPa in the
# paper's PFC3D model).  The fluid also flows through the rock into the cavity.
#
# Here, in plane section:
#
# 1. Lamé's thick-walled cylinder and its finite-element check (`fem_check`, as in
#    tutorial 04);
# 2. a bonded-disc annulus of the limestone whose pore network (`dem.fluid`) carries the
#    fluid from the outside to the cavity: stresses at three radii against pressure,
#    beside Lamé;
# 3. the paper's schedule (8 MPa held, then +1.2 MPa every 10 s): where cracks start,
#    the failure pressure beside the UCS of the same bonded material;
# 4. the flow into the cavity beside radial Darcy flow with the network's permeability,
#    and what the paper's Kozeny-Carman/Ergun calibration factors mean for a 2D network.
#
# The annulus has about `DEFAULT_DISCS` (2000) discs asked for, ~1700 kept: a wall ~13
# discs thick (coarser walls carry the load on a thinner ring, see below).  Fast mode
# (`FAST=1`) keeps that resolution for the stresses at small pressures, but runs the
# paper's schedule on the material's own radii (~190 discs) with a third of the steps
# per pressure stage (its failure pressure comes out 10-25 % high) and a fast uniaxial
# test.  The full mode takes 6-7 CPU minutes on one core (345 and 405 CPU s, two runs,
# one numba thread, load 4-12); the fast one ~45 CPU s.

# %%
import matplotlib.pyplot as plt
import numpy as np

from dem.lab.hollow import (DEFAULT_DISCS, PAPER_FAILURE, PAPER_LAB_FAILURE, hollow_cylinder_test,
                            lame_onset_pressure, paper_schedule)
from dem.lab import run_lab_test
from fem_check import lame_stresses, lame_study, radial_darcy
from tutorial_tools import FAST, comparison_table, figure_path

r_i, r_o = 10.65e-3, 18.9e-3
checks = []  # (what, passed) for the last cell

# %% [markdown]
# ## Lamé and the finite-element annulus
# With the cavity empty (`P_i = 0`) and `P` outside, `sigma_r = A - B/r^2`,
# `sigma_theta = A + B/r^2` (tension positive), both compressive, the hoop stress largest
# at the cavity wall: `2 P r_o^2 / (r_o^2 - r_i^2)`, 2.93 P here.  The same
# `fem_check.lame_study` as tutorial 04 solves the plane-strain annulus with P2 elements.

# %%
study = lame_study(r_i, r_o, 0.0, 1e6, 34e9, 0.21, "p2", refinements=2 if FAST else 3)
r_fe = np.array(study.samples["r"])
lame_r, lame_t, _ = lame_stresses(r_fe, r_i, r_o, 0.0, 1e6, 0.21)
fe_error = float(np.max(np.abs(np.array(study.samples["sigma_theta"]) - lame_t)) / np.max(np.abs(lame_t)))
print(f"FE hoop stress against Lamé, largest difference / peak: {fe_error:.2e}")
checks.append(("FE annulus within 1 % of Lamé", fe_error < 0.01))

# %% [markdown]
# ## The bonded annulus at small pressures
# The annulus is carved from a packing of the limestone (`dem.materials.LIMESTONE`),
# bonded, and loaded by the fluid round it; the cavity is a well held at 0.  The contact
# forces give the effective stress; the total stress Lamé speaks of is the effective
# stress minus the pore pressure (tension positive).  Three small pressures, before any
# bond breaks: the stresses must grow in proportion.

# %%
small = hollow_cylinder_test("limestone", n=DEFAULT_DISCS, fast=FAST, schedule=[(p, 10.0) for p in (1e6, 1.5e6, 2e6)],
                             measure_ucs=False)
rows = np.array([[s["pressure"], s["r"], s["sigma_r"], s["sigma_theta"]] for s in small.stress_samples])
fig, ax = plt.subplots(figsize=(6, 4))
for k, r in enumerate(np.unique(rows[:, 1])):
    at = rows[:, 1] == r
    p = rows[at, 0]
    lr, lt, _ = lame_stresses(np.full_like(p, r), r_i, r_o, 0.0, p)
    ax.plot(p / 1e6, -rows[at, 3] / 1e6, "o", color=f"C{k}", label=f"hoop, r = {r * 1e3:.1f} mm")
    ax.plot(p / 1e6, -lt / 1e6, "-", color=f"C{k}", lw=0.8)
    ax.plot(p / 1e6, -rows[at, 2] / 1e6, "s", color=f"C{k}", ms=4)
    ax.plot(p / 1e6, -lr / 1e6, "--", color=f"C{k}", lw=0.8)
ax.set_xlabel("applied pressure P (MPa)")
ax.set_ylabel("compressive total stress (MPa)")
ax.set_title(f"{small.n_discs} discs: hoop (o), radial (s); lines: Lamé")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(figure_path("07_stress_against_pressure.png"), dpi=120)
middle = rows[rows[:, 1] == np.unique(rows[:, 1])[1]]
lame_mid_r, lame_mid_t, _ = lame_stresses(middle[:, 1], r_i, r_o, 0.0, middle[:, 0])
radial_ratio = middle[:, 2] / lame_mid_r  # against Lamé on the nominal radii
hoop_ratio = middle[:, 3] / lame_mid_t
# Lamé on the ring that carries the load (see below): from the cavity polygon through the
# inner discs' centres to the outer boundary domains, the radii radial Darcy uses too.
a_in, a_out = small.effective_radii
wall_mid_r, wall_mid_t, _ = lame_stresses(middle[:, 1], a_in, a_out, 0.0, middle[:, 0])
radial_ratio_wall = middle[:, 2] / wall_mid_r
hoop_ratio_wall = middle[:, 3] / wall_mid_t
linear = rows[rows[:, 0] == 2e6][:, 2:] / rows[rows[:, 0] == 1e6][:, 2:]
print(f"middle radius, measured / Lamé on the nominal radii {r_i * 1e3:.2f}-{r_o * 1e3:.2f} mm: "
      f"radial {np.round(radial_ratio, 3)}, hoop {np.round(hoop_ratio, 3)}")
print(f"middle radius, measured / Lamé on the loaded ring {a_in * 1e3:.2f}-{a_out * 1e3:.2f} mm: "
      f"radial {np.round(radial_ratio_wall, 3)}, hoop {np.round(hoop_ratio_wall, 3)}")
# Beside the finite-element annulus of the first cell (nominal radii, solved at 1 MPa;
# elastic, so its stresses scale with P): the same comparison against an independent
# solution, not against a formula.
fe_mid_r = np.interp(middle[:, 1], r_fe, study.samples["sigma_r"]) * middle[:, 0] / 1e6
fe_mid_t = np.interp(middle[:, 1], r_fe, study.samples["sigma_theta"]) * middle[:, 0] / 1e6
print(f"middle radius, measured / FE annulus ({r_i * 1e3:.2f}-{r_o * 1e3:.2f} mm): "
      f"radial {np.round(middle[:, 2] / fe_mid_r, 3)}, hoop {np.round(middle[:, 3] / fe_mid_t, 3)}")
print("stress at 2 MPa / stress at 1 MPa (2 if linear):", np.round(linear.ravel(), 3))
print(f"cracks at 2 MPa: {small.n_cracks}")
hoop_balance = small.hoop_force / small.hoop_force_equilibrium
print("pressures (MPa):", small.pressure / 1e6)
print("hoop force across a radial cut / equilibrium's t (-P r_o + integral of p dr):", np.round(hoop_balance, 4))

# %% [markdown]
# Against Lamé on the nominal radii the hoop stress at the middle of the wall stands about
# a fifth above it (1.20-1.23, seeds 0-2), and the radial stress 5-15 % below.  Not
# because the wall carries too much: the hoop force across a radial cut is the one
# equilibrium of a half annulus asks for (the contacts carry `t (-P r_o + integral of
# p dr)`, the pore pressure `p` the rest; within 1 % at every pressure, the rise's 0.4
# and 0.8 MPa too).  The load sits on a thinner ring than `r_o - r_i`.  Binning the
# discs' own stresses (`dem.measure.disc_stress`) by radius, one disc diameter per bin,
# at 2 MPa on this annulus (seeds 0-2): the discs centred within a diameter of the
# cavity carry 10-14 % of Lamé's effective hoop stress there (they hang on the ring by
# few bonds), and those centred within half a diameter of the outer surface 15 % (seed
# 0; the fluid at `P` surrounds them; `benchmarks/hollow_wall_profile.py`).  The ring
# that carries the load runs between the radii where the network holds its pressures:
# the cavity polygon through the inner discs' centres (`r_in` 11.5 mm) and the outer
# boundary domains (`r_out` 17.7-17.8 mm), the same radii radial Darcy uses below.  From
# 14 mm outwards the binned profile follows Lamé on that ring within ~15 % bin to bin;
# nearer the cavity it stays 10-40 % below it (the peak Lamé puts at the cavity wall is
# spread over the first rows of discs, a granular wall's blunted concentration).  The
# binned profile integrates to the hoop force across a cut within 0.5 %, and the
# middle circle reads the binned stress of the rings it covers: the measurement
# circle's normalisation (the volume of the discs centred in it over `1 - n`, as PFC's)
# is not the cause.  Lamé on that ring gives the middle circle's hoop stress within
# 1.4-3.2 % and its radial stress within 1-12 % (seeds 0-2, 0.4-2 MPa).  The circle at a
# quarter of the wall reaches over the cavity's ragged surface and reads less (0.79-0.85
# of that Lamé).  How thin the ring is depends on how many discs the wall is thick
# (`benchmarks/hollow_resolution.py`, hoop / nominal Lamé at mid-wall: 1.5-2.1 with walls
# 5-6 discs thick, the material's own radii; 1.3-1.5 at 7-8; 1.20-1.23 at 13, this
# annulus).  Paper 4 says the same of its model: the stresses grow linearly with the
# pressure, "magnitudes differ since the medium is not continuous".
#
# ## The paper's schedule: cracks and failure
# 8 MPa held for 25 s (reached at the steps' mean rate), then +1.2 MPa every 10 s, until
# the cavity wall collapses, a crack runs through the wall, or bonds break in a burst.

# %%
run = hollow_cylinder_test("limestone", fast=FAST, schedule=paper_schedule(max_pressure=45e6), measure_ucs=False)
ucs = run_lab_test("uniaxial", "limestone", fast=FAST)["ucs"]
onset = lame_onset_pressure(ucs, r_i, r_o)
print(f"{run.n_discs} discs, {run.n_bonds} bonds; S = {run.time_scale:.3g}, beta = {run.fluid_stiffness_scale:.3g}")
print(f"first crack at {run.first_crack_pressure / 1e6:.2f} MPa, r = {run.first_crack_radius * 1e3:.2f} mm "
      f"(cavity at {r_i * 1e3:.2f}, outside at {r_o * 1e3:.2f})")
print(f"failure at {run.failure_pressure / 1e6:.2f} MPa: {run.failure_reason}")
print(f"cracks {run.n_cracks} ({run.n_tensile} tensile, {run.n_shear} shear)")
print(f"UCS of the same material {ucs / 1e6:.1f} MPa; Lamé onset UCS (1 - (r_i/r_o)^2) / 2 = {onset / 1e6:.1f} MPa")
fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(14, 4))
order = np.argsort(run.crack_pressure)
a1.step(run.crack_pressure[order] / 1e6, np.arange(1, run.n_cracks + 1), where="post")
a1.set_xlabel("applied pressure (MPa)")
a1.set_ylabel("cracks")
a2.hist(run.crack_radius * 1e3, bins=np.linspace(r_i, r_o, 9) * 1e3)
a2.set_xlabel("crack radius (mm)")
a2.set_ylabel("cracks")
# The crack map: where each bond broke, tensile and shear, inside the nominal wall.
for kind, label, colour in ((0, "tensile", "C3"), (1, "shear", "C0")):
    at = run.crack_type == kind
    a3.plot(run.crack_position[at, 0] * 1e3, run.crack_position[at, 1] * 1e3, ".", ms=3, color=colour,
            label=f"{label} ({int(at.sum())})")
angle = np.linspace(0, 2 * np.pi, 200)
for radius in (r_i, r_o):
    a3.plot(radius * 1e3 * np.cos(angle), radius * 1e3 * np.sin(angle), "k-", lw=0.6)
a3.set_aspect("equal")
a3.set_xlabel("x (mm)")
a3.set_ylabel("y (mm)")
a3.set_title("crack map at failure")
a3.legend(fontsize=7, loc="upper right")
fig.tight_layout()
fig.savefig(figure_path("07_cracks.png"), dpi=120)
checks.append(("the sample fails under the paper's schedule", run.failed))
checks.append(("the first crack inside the wall", r_i < run.first_crack_radius < r_o))
checks.append(("failure below the UCS (a stress concentration fails the wall)", run.failure_pressure < ucs))

# %% [markdown]
# In the paper cracks start near the cavity, where Lamé's hoop stress is largest, and grow
# outwards.  Here too, from a wall ~13 discs thick on.  The failure pressure at four
# resolutions (`benchmarks/hollow_failure_resolution.py` and `benchmarks/hollow_cost.py`,
# seed 0, the full stage length; "across": where the first crack is, 0 at the cavity, 1
# outside; "loaded ring": from the cavity polygon through the inner discs' centres to the
# outer boundary domains, before loading, `effective_radii_at_rest`; the last two
# columns are explained below, with the UCS of 45.86 MPa measured at the material's radii):
#
# | asked | kept | wall, diameters | loaded ring, mm | first crack MPa, r (across) | failure MPa | `UCS ln(r_out/r_in)` | failure / it |
# |---|---|---|---|---|---|---|---|
# | material's radii | 191 | 4.8 | 13.18-15.90 | 8.20 at 16.5 mm (0.71) | 9.20 | 8.63 | 1.07 |
# | 2000 (default) | 1698 | 12.9 | 11.51-17.73 | 14.54 at 11.8 mm (0.14) | 20.00 | 19.82 | 1.01 |
# | 2700 | 2340 | 15.0 | 11.34-17.95 | 11.48 at 11.3 mm (0.08) | 20.00 | 21.06 | 0.95 |
# | 3500 | 3126 | 17.1 | 11.28-18.08 | 14.28 at 11.6 mm (0.11) | 22.87 | 21.66 | 1.06 |
#
# Failure is a burst of bonds (312 at 1698 discs, 440 at 2340) in the pressure stage it
# is reported at; the stages are 1.2 MPa apart, so 20.00 means between 18.8 and 20.0
# MPa.  At 3126 discs the inner wall caves in (10 % of its discs moved in) in the ramp to
# 23.6 MPa.  A 3126-disc run costs 706 CPU s on one core (its packing 193 of them).
#
# Seeds at the default resolution (`python -m dem hollow-cylinder --preset limestone
# --seed S --json`, one numba thread; each seed's UCS its own uniaxial sample at the
# material's radii; the ring at rest):
#
# | seed | kept | loaded ring, mm | first crack MPa, r (across) | failure MPa | UCS MPa | failure / `UCS ln(r_out/r_in)` | CPU s |
# |---|---|---|---|---|---|---|---|
# | 0 | 1698 | 11.51-17.73 | 14.54 at 11.8 mm (0.14) | 20.00 burst | 45.86 | 1.01 | 359 |
# | 1 | 1720 | 11.49-17.82 | 15.87 at 12.4 mm (0.21) | 20.00 cave-in | 54.03 | 0.84 | 389 |
# | 2 | 1703 | 11.51-17.73 | 13.59 at 17.7 mm (0.86) | 20.00 cave-in | 45.59 | 1.02 | 345 |
#
# All three fail in the same stage (18.8-20.0 MPa); the first crack comes at 0.86-0.93
# of each seed's Lamé onset, at the cavity on seeds 0 and 1, at the outside on seed 2.
# The ratio's spread is the UCS's: the 22-across sample scatters by 18 % between seeds.
#
# ## Why 20 MPa and not the paper's 32: the strength of a thick-walled cylinder
# The elastic onset (the hoop stress at the cavity reaching the UCS) is a *brittle*
# rock's failure pressure: one that keeps no strength once it has failed.  A rock that
# keeps its strength (elastic-perfectly-plastic, Mohr-Coulomb `sigma_1 = UCS + N
# sigma_3`, `N = (1 + sin phi)/(1 - sin phi)`) holds until the whole wall has yielded
# (`dem.lab.hollow_theory`; compression positive in this paragraph):
#
# * **jacketed** (the pressure a traction on the outside, no fluid in the wall): the
#   radial stress the yielded wall builds up confines the rock behind it, and
#   `P_c = UCS / (N - 1) ((r_o/r_i)^(N - 1) - 1)`, `UCS ln(r_o/r_i)` at `phi = 0`;
# * **drained** (paper 4's test: the fluid flows through the wall to the cavity): the
#   effective radial stress is 0 at *both* surfaces (the pore pressure equals `P`
#   outside), the load comes in as the seepage force `-dp/dr` through the wall, and the
#   wall collapses at `P_c = UCS ln(r_o/r_i)` *whatever* `phi`: the yielded wall sits in
#   uniaxial compression all through, the flow takes away the confinement friction
#   would have worked on.  Its elastic onset is a little higher than Lamé's (the hoop
#   stress at the cavity 2.49 P instead of 2.93 P, nu 0.21).
#
# The limestone's friction angle, measured (`benchmarks/hollow_failure.py lab`, fast
# specimens of ~600 discs, seed 0: peak `sigma_1` 46.3, 54.1, 65.6, 83.1 MPa at
# `sigma_3` = 0, 2, 5, 10 MPa): `phi` = 34.9 degrees, `c` = 12.2 MPa (seed 1: 35.6
# degrees, 13.5 MPa); its UCS / sigma_t is 5.4-6.1 (Brazilian 8.6-8.7 MPa): the low ratio of
# bonded-disc models (the paper's 46/6 = 7.7, rocks' 8-12), but no low friction angle
# (the discs' friction is 1.0).  The figures for this run:

# %%
from dem.lab.hollow_theory import drained_collapse_pressure, drained_onset_pressure, mohr_coulomb_collapse_pressure

FRICTION_ANGLE = np.radians(34.9)  # measured above (biaxial tests, seed 0)
ring_in, ring_out = run.effective_radii_at_rest  # before loading, as the table above
print(f"UCS {ucs / 1e6:.2f} MPa, phi {np.degrees(FRICTION_ANGLE):.1f} deg; MPa on the nominal wall "
      f"{r_i * 1e3:.2f}-{r_o * 1e3:.2f} mm and on the loaded ring {ring_in * 1e3:.2f}-{ring_out * 1e3:.2f} mm:")
theory = [
    ("jacketed onset (Lamé; a brittle rock's collapse)", lambda a, b: lame_onset_pressure(ucs, a, b)),
    ("drained onset (poroelastic, nu 0.21)", lambda a, b: drained_onset_pressure(ucs, a, b, 0.21)),
    ("jacketed collapse, Mohr-Coulomb phi", lambda a, b: mohr_coulomb_collapse_pressure(ucs, FRICTION_ANGLE, a, b)),
    ("drained collapse UCS ln(b/a), any phi", lambda a, b: drained_collapse_pressure(ucs, a, b)),
]
for label, formula in theory:
    print(f"  {label:50s} {formula(r_i, r_o) / 1e6:7.2f} {formula(ring_in, ring_out) / 1e6:7.2f}")
drained_ring = drained_collapse_pressure(ucs, ring_in, ring_out)
print(f"this run: first crack {run.first_crack_pressure / 1e6:.2f}, failure {run.failure_pressure / 1e6:.2f} MPa "
      f"= {run.failure_pressure / drained_ring:.2f} x the drained collapse on the loaded ring")
# Full stages: 0.95-1.07 x over 191-3126 discs (table above); the fast stages read the
# failure 10-25 % high (dem.lab.hollow.STAGE_STEPS).
tolerance = 0.35 if FAST else 0.15
checks.append((f"failure within {tolerance:.0%} of the drained collapse UCS ln(r_out/r_in) on the loaded ring",
               abs(run.failure_pressure / drained_ring - 1) < tolerance))

# %% [markdown]
# At every resolution the annulus fails where a drained perfectly-plastic wall *of the
# ring the fluid loads* collapses (0.95-1.07 x `UCS ln(r_out/r_in)` in the table above,
# one seed each, stages 1.2 MPa apart), and its first crack comes near the onset.  The
# jacketed run says the same from the other side: the same annulus loaded through an
# impermeable jacket (`hollow_cylinder_test(..., jacketed=True)`, the outline pushed by
# `P`, the wall's pores drained at 0; `benchmarks/hollow_failure.py run --jacketed`,
# 1698 discs, seed 0, 240 CPU s) cracks first at 14.0 MPa (the Lamé onset of its ring,
# 11.51-18.03 mm at rest, is 13.6) and collapses at **24.8 MPa, 1.24 x the drained
# 20.0** (4 % of it the wider ring: the jacket loads the outline, the fluid the boundary
# domains inside it).  Against the theory of its ring, 20.6 MPa at `phi` = 0 and 39.8
# MPa for a plastic wall with `phi` = 34.9, the jacketed wall gets a fifth more out of
# friction (1.20 x) where a plastic one would nearly double: the bonded wall is
# brittle, its broken rock carries little, and it holds what a perfectly-plastic wall
# of `phi` = 17 degrees would.
#
# So the gap from the paper's 32.4 MPa to this code's 20.0, factor by factor:
#
# * **The ring that carries the load is thinner than the wall** (19.8 against 26.3 MPa,
#   -24 %): the discs within a diameter of either surface carry 10-15 % of the hoop
#   stress, and the fluid loads the wall at the outer boundary domains, not at `r_o`.
#   Finer discs close it slowly (`ln(r_out/r_in)` 0.43 at 13 discs across, 0.47 at 17,
#   0.57 nominal): the last column of the table follows.
# * **The 3D model is stronger than the plane drained collapse** (32.4 against 26.4 MPa
#   with its own UCS of 46, +23 %).  What differs, none of it in a plane section and
#   none measured here: paper 4's model loads a slice of its cylinder (1/8 of the
#   section) with fixed walls elsewhere, and its axis can confine the wall (the
#   intermediate principal stress).
# * **Not the fluid, not the friction angle, not time**: the paper's test is drained as
#   this one (the fluid flows through the wall to the cavity, the outer pressure on the
#   outside cells, 0 inside; the digest does not say whether the lab cylinder was
#   jacketed), and drained the friction angle does not enter; jacketing would raise
#   the failure by 24 %, friction included.  The time scaling changes it by 0.0 %
#   (`benchmarks/hollow_scaling.py`).
# * **Which UCS.**  A bonded-disc UCS grows with the sample's size in grains
#   (`benchmarks/hollow_ucs.py --sample-discs`: the 37.8 x 100 mm sample in finer or
#   coarser discs, platens 10x, means over seeds): 45.5 and 45.8 MPa at 9 and 13 discs
#   across (seeds 0-5, +-20 % between seeds), 52.1 at 22 (this test's sample, seeds
#   0-5), 55.2 at 35 (seeds 0-2), 59.0 at 59 (the annulus's own discs, 58.5 and 59.5 on
#   seeds 0-1), not levelled off.  It follows `UCS_bulk (1 - w / W)` with `UCS_bulk` 59-62 MPa and
#   `w` 2.4-3.4 diameters: a weak layer along the free surfaces, about what the loaded
#   ring leaves out of the wall (12.9 - 9.7 = 3.2 diameters).  The drained collapse is
#   taken on the loaded ring, the wall with its weak surface rows already left out, so
#   the UCS it asks for is the material's away from free surfaces: the large sample's.
#   A sample as thin as the wall (13 across) would count the weak rows twice, and this
#   test's (22 across) counts part of them: that is why the failure came out at 1.01
#   of `UCS ln(r_out/r_in)`.  With the 59-across UCS at this test's platen rate (ten
#   times slower platens lower the UCS by 0-10 %: 45.86 against 50.76 MPa on seed 0,
#   54.03 against 54.10 on seed 1, 0-9 % at 13 across) the loaded ring collapses at
#   22.9-25.5 MPa, and the failure is 0.78-0.87 of it (seed 0; the nominal wall with
#   the 13-across UCS, the other consistent pair, gives 0.82).  So against the
#   material's own strength the brittle wall fails at ~0.85 of the plastic drained
#   collapse, between its onset and the collapse, as a brittle wall should (the
#   jacketed run above says the same of friction).  The test keeps the 22-across UCS
#   (`ucs` in its JSON): the 59-across sample at its platen rate would cost ~2900 CPU s
#   against the full run's 10-minute budget, and a smaller sample of the annulus's discs
#   is a sample fewer grains across, weaker by the same size effect.
#
# %% [markdown]
# ## Flow into the cavity and the network's permeability
# Radial Darcy flow: `Q = 2 pi k t dP / (mu ln(r_o / r_i))`, with the radii where the
# network holds its pressures (the cavity polygon, the outer boundary domains), and `k`
# the network's radial permeability measured apart (linear pressures on the same pipes,
# `dem.lab.hollow.network_permeability`).

# %%
ratio = small.flow_rate / small.darcy_rate
print("pressure (MPa):                      ", np.array2string(small.pressure / 1e6, precision=2))
print("flow into the cavity (m^3/s per m):  ", " ".join(f"{q:.3e}" for q in small.flow_rate))
print("radial Darcy with k_rr (m^3/s per m):", " ".join(f"{q:.3e}" for q in small.darcy_rate))
print("network / Darcy:", np.round(ratio, 3), " k_rr", np.array2string(small.permeability, precision=3), "m^2")
# The same annulus as a continuum, by finite elements (fem_check), at the last pressure.
a_in, a_out = small.effective_radii
fe = radial_darcy(a_in, a_out, small.permeability[-1], small.pressure[-1], 1e-3)
print(f"FE radial Darcy {fe.Q_fe:.4e}, formula {fe.Q_formula:.4e}, network {small.flow_rate[-1]:.4e} m^3/s per m")
checks.append(("FE radial Darcy within 1 % of the formula", fe.rel_diff < 0.01))
porosity, d = 0.15, 2 * 0.85e-3  # the paper's porosity and mean grain diameter
k_kc = porosity**3 * d**2 / (180 * (1 - porosity) ** 2)
print(f"Kozeny-Carman for the packing (e {porosity}, d {d * 1e3:.2f} mm): {k_kc:.3g} m^2")

# %% [markdown]
# Paper 4 calibrates its packed-bed fluid scheme with factors on viscosity and density
# (`a_mu`, `a_rho`) so that Kozeny-Carman/Ergun give the rock's permeability: a ball
# packing of 1.7 mm grains at 15 % porosity has `k_KC ~ 7e-11 m^2`, three to four orders above
# a limestone's.  A 2D
# pore network needs no such factor: its permeability comes from the pipe apertures
# (assumed here, `LIMESTONE_PIPES`: ~6 um, ~1e-14 m^2), and the flow is then Darcy's with
# that permeability — the check above.
#
# ## Paper / theory / this code

# %%
print(comparison_table([
    ("failure pressure (MPa)", f"{PAPER_FAILURE[0] / 1e6:.1f}-{PAPER_FAILURE[1] / 1e6:.1f} (lab "
     f"{PAPER_LAB_FAILURE / 1e6:.0f})", f"{drained_ring / 1e6:.4g} (UCS ln(r_out/r_in), loaded ring; nominal "
     f"{drained_collapse_pressure(ucs, r_i, r_o) / 1e6:.4g})", run.failure_pressure / 1e6),
    ("first crack (MPa)", 26.0, f"{onset / 1e6:.4g} (Lamé onset)", run.first_crack_pressure / 1e6),
    ("UCS (MPa)", 46.0, None, ucs / 1e6),
    ("radial stress / Lamé, middle (nominal radii)", None, 1.0, float(radial_ratio.mean())),
    ("hoop stress / Lamé, middle (nominal radii)", None, 1.0, float(hoop_ratio.mean())),
    ("radial stress / Lamé, middle (loaded ring)", None, 1.0, float(radial_ratio_wall.mean())),
    ("hoop stress / Lamé, middle (loaded ring)", None, 1.0, float(hoop_ratio_wall.mean())),
    ("flow / radial Darcy", None, 1.0, float(ratio.mean())),
]))

# %% [markdown]
# Tolerances: stresses linear in the pressure within 5 %; at the middle radius the
# radial and the hoop stress within 15 % of Lamé on the loaded ring (the 15 %;
# measured 0.88-0.99 radial, 0.97-0.99 hoop on seeds 0-2; the poroelastic difference
# from Lamé is ~2 % in the hoop stress, 7 % in the radial one); against the nominal
# radii, printed beside, the hoop stress stands 20-23 % above Lamé (see above); the hoop
# force across the wall within 2 % of equilibrium at every pressure (a rise step ends
# once it balances within 1 %, `RISE_BALANCE`; held stages come out within 0.6 %, the
# pore pressure's binning); flow within 10 % of radial Darcy with the network's own
# permeability (the 10 %; measured 0.969-0.979 on seeds 0-2).

# %%
checks.append(("stress linear in pressure within 5 %", bool(np.all(np.abs(linear / 2 - 1) < 0.05))))
checks.append(("radial stress at the middle radius within 15 % of Lamé on the loaded ring",
               bool(np.all(np.abs(radial_ratio_wall - 1) < 0.15))))
checks.append(("hoop stress at the middle radius within 15 % of Lamé on the loaded ring",
               bool(np.all(np.abs(hoop_ratio_wall - 1) < 0.15))))
checks.append(("flow within 10 % of radial Darcy", bool(np.all(np.abs(ratio - 1) < 0.1))))
checks.append(("hoop force across the wall within 2 % of equilibrium", bool(np.all(np.abs(hoop_balance - 1) < 0.02))))
for what, passed in checks:
    print(("ok    " if passed else "FAIL  ") + what)
assert all(passed for _, passed in checks), [what for what, passed in checks if not passed]
print("all checks passed")
