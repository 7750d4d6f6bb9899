# %% [markdown]
# # 05 — Calibrating a bonded-disc model: the coal of paper 2
#
# A bonded-disc model has micro-parameters (contact and bond moduli, their stiffness
# ratio `k_n/k_s`, bond normal and shear strengths `sigma_b`, `tau_b`) and we want
# macro-properties (Young's modulus `E`, Poisson's ratio `nu`, UCS `sigma_c`, tensile
# strength `sigma_t`).  There is no formula from one to the other; PFC users run virtual
# uniaxial and Brazilian tests, fit regressions, and invert them.  Paper 2, *Simulation
# of hydraulic fracturing using particle flow method and application in a coal mine*
# (International Journal of Coal Geology, 2014), does exactly that for a coal in its
# section 3 and reports:
#
# * `E / E_c = 1.652 - 0.395 ln(k_n/k_s)` and `nu = 0.209 ln(k_n/k_s) + 0.111`;
# * `sigma_c / sigma_b = -0.965 r^2 + 2.292 r` and `sigma_t / sigma_b = -0.174 r^2 + 0.463 r`
#   for `r = tau_b / sigma_b <= 1`, constant (1.327 and 0.289) beyond;
# * Table 2: `E_c` 2.4 GPa, `k_n/k_s` 2.5, `sigma_b = tau_b` = 7 MPa, giving E 3.06 GPa,
#   nu 0.31, UCS 10.46 MPa, sigma_t 1.98 MPa against the lab's 2.97, 0.32, 10.30, 2.00.
#
# Those constants belong to PFC2D; ours will differ (packing, contact details), the
# *forms* should not.  You will learn:
# * how to run uniaxial and Brazilian tests (`dem.lab.run_lab_test`, many at once with
#   `dem.lab.lab_sweep`);
# * what each micro-parameter does to the macro-properties;
# * how to invert this code's own regressions to reach the lab's values.
#
# The tests run as sweeps (`dem.lab.lab_sweep`, on dask.distributed with `WORKERS=2`
# or more in the environment, one after another by default), and every
# finished test is kept in a record file, so interrupting the notebook and running it
# again picks up where it stopped.  Units SI; stresses compression positive.
#
# *Running it.*  As a script from `tutorials/`, or in JupyterLab with jupytext installed
# (right-click the file, Open With > Notebook).  `FAST=1` shrinks the runs (about 20 s
# instead of about 2 minutes on one core); it is read once, when `tutorial_tools` is
# imported, so set it before Jupyter starts (`FAST=1 jupyter lab`), or run `%env FAST=1`
# as the first cell of a fresh kernel.

# %%
import os

from fracrock.sweep import start_workers

WORKERS = int(os.environ.get("WORKERS", "1"))
# With WORKERS=2 or more, the worker processes start now, in the background: they
# import the lab and load its numba kernels while this notebook imports the rest and
# sets up, and the first sweep waits only for what is left of their start.  (With
# WORKERS=1 this does nothing.)
start_workers(WORKERS, warm="dem.lab.run.warm_kernels")

import numpy as np
import matplotlib.pyplot as plt

from dem.lab.calibration import calibrate
from dem.lab import lab_sweep
from dem.materials import COAL
from dem.export import draw_discs
from tutorial_tools import FAST, comparison_table, figure_path

record = figure_path("05_lab_runs.jsonl")   # finished tests, one JSON line each
counts = dict(run=0, resumed=0)
# One packing per seed for every trial below (genesis at the Table 2 modulus): the
# sweeps then show what the parameters do, not how packings differ.
coal = COAL.scaled(packing_modulus=COAL.contact_modulus)
n_small = 250 if FAST else 600        # discs in the sweep samples
n_disc = 400 if FAST else 600         # discs in the sweep's Brazilian discs (fewer scatter 2x)
seeds = (0,) if FAST else (0, 1)      # packings averaged per point
lab = COAL.lab                        # E, nu, ucs, tensile of Table 2


def run_tests(jobs):
    """Run lab tests as one sweep (resumed from the record file); their result dicts."""
    sweep = lab_sweep(jobs, record=record, workers=WORKERS)
    counts["resumed"] += sweep.resumed
    counts["run"] += len(jobs) - sweep.resumed
    return sweep.results


def series_jobs(materials, which=("uniaxial", "brazilian")):
    """The small-sample tests of a series: every material, test and seed."""
    return [dict(test=test, material=m, n=n_small if test == "uniaxial" else n_disc, fast=True, seed=s)
            for m in materials for test in which for s in seeds]


def series_means(results, materials, which=("uniaxial", "brazilian")):
    """Mean figures over the seeds, per material, from the results of
    :func:`series_jobs` (taken from the front of the iterator ``results``)."""
    out = []
    for _ in materials:
        figures = {}
        for test in which:
            runs = [next(results) for _ in seeds]
            keys = ("E", "nu", "ucs") if test == "uniaxial" else ("tensile_strength",)
            figures.update({k: float(np.mean([r[k] for r in runs])) for k in keys})
        out.append(figures)
    return out


# %% [markdown]
# ## The coal of Table 2: uniaxial and Brazilian tests
# The paper's samples: 0.05 x 0.1 m (3311 discs in the paper, 3006 here at the same
# radii: our 2D packing reaches porosity 0.17, not 0.15) between platens closing at
# 0.05 m/s, and a Brazilian disc of 0.05 m (1306 discs; here ~1090, with two flats of
# 30 degrees where the platens bear, see `dem.lab.specimens.brazilian_specimen`) squeezed
# at 0.025 m/s.

# All the tests up to the calibration are independent of each other, so they run as
# one sweep: these two at the paper's size, and the small samples of the three series
# in the sections below (stiffness ratio, moduli, strength ratio).  On two or more
# workers the long paper-size tests start first and the small ones fill the other
# workers around them.  `curves=True` brings each test's records and final discs back
# as plain lists, so the figures can be drawn from the record file too.

# %%
n_full = 300 if FAST else None        # None: the paper's sample
ratios = (1.0, 2.5, 6.0) if FAST else (1.0, 1.5, 2.5, 4.0, 6.0)
moduli = (2.4e9, 4.8e9)
strength_ratios = (0.5, 1.0, 2.0) if FAST else (0.25, 0.5, 0.75, 1.0, 1.5, 2.0)
by_ratio_materials = [coal.scaled(contact_stiffness_ratio=k, bond_stiffness_ratio=k) for k in ratios]
by_modulus_materials = [coal.scaled(contact_modulus=e, bond_modulus=e) for e in moduli]
by_strength_materials = [coal.scaled(cohesion=r * COAL.tensile_strength) for r in strength_ratios]
results = iter(run_tests(
    [dict(test="uniaxial", material=COAL, n=n_full, seed=0, curves=True),
     dict(test="brazilian", material=COAL, n=n_full and n_disc, seed=0, curves=True)]
    + series_jobs(by_ratio_materials, ("uniaxial",)) + series_jobs(by_modulus_materials, ("uniaxial",))
    + series_jobs(by_strength_materials)))
uniaxial, brazilian = next(results), next(results)
by_ratio = series_means(results, by_ratio_materials, ("uniaxial",))
by_modulus = series_means(results, by_modulus_materials, ("uniaxial",))
by_strength = series_means(results, by_strength_materials)

# %%
u, b = uniaxial["curves"], brazilian  # the uniaxial records; the Brazilian figures
print(f"uniaxial: {uniaxial['particles']} discs, {uniaxial['bonds']} bonds, E {uniaxial['E'] / 1e9:.3f} GPa, "
      f"nu {uniaxial['nu']:.3f}, UCS {uniaxial['ucs'] / 1e6:.2f} MPa, {uniaxial['cracks']} cracks "
      f"({uniaxial['tensile_cracks']} tensile), {uniaxial['seconds']['total']:.0f} s")
print(f"Brazilian: {b['particles']} discs, peak {b['peak_force'] / 1e3:.1f} kN, sigma_t "
      f"{b['tensile_strength'] / 1e6:.2f} MPa, {100 * b['cracks_near_loaded_diameter']:.0f} % of the cracks within "
      f"D/6 of the loaded diameter, {b['seconds']['total']:.0f} s")

fig, axes = plt.subplots(1, 3, figsize=(13, 4))
ax = axes[0]
strain = np.array(u["axial_strain"])
ax.plot(strain * 1e3, np.array(u["axial_stress"]) / 1e6, label="axial stress")
ax.set_xlabel("axial strain (1e-3)")
ax.set_ylabel("stress (MPa)")
twin = ax.twinx()
twin.plot(strain * 1e3, u["cracks"], "C3--", label="cracks")
twin.set_ylabel("cracks")
ax.set_title("uniaxial compression")
for ax, out, title in ((axes[1], uniaxial, "uniaxial: cracks"), (axes[2], brazilian, "Brazilian: cracks")):
    draw_discs(out["discs"], ax)
    ax.set_title(title + " (red tensile, blue shear)")
fig.tight_layout()
fig.savefig(figure_path("05_coal_tests.png"), dpi=110)

# %% [markdown]
# ## This code's regressions
# Small samples, each point the mean of the seeds.  First the stiffness ratio, the
# same for contacts and bonds as in the paper: shear springs softer than normal ones
# let the discs slide sideways, which lowers `E` and raises `nu`.

# %%
ln_k = np.log(ratios)
e_ratio = np.array([t["E"] for t in by_ratio]) / COAL.contact_modulus
nus = np.array([t["nu"] for t in by_ratio])
e_fit = np.polyfit(ln_k, e_ratio, 1)
nu_fit = np.polyfit(ln_k, nus, 1)
r_e, r_nu = np.corrcoef(ln_k, e_ratio)[0, 1], np.corrcoef(ln_k, nus)[0, 1]
print(f"E/E_c = {e_fit[1]:.3f} {e_fit[0]:+.3f} ln(kn/ks)  (R = {abs(r_e):.3f}; paper 1.652 - 0.395 ln)")
print(f"nu    = {nu_fit[0]:.3f} ln(kn/ks) {nu_fit[1]:+.3f}  (R = {abs(r_nu):.3f}; paper 0.209 ln + 0.111)")

# %% [markdown]
# The moduli: with every stiffness doubled, a linear elastic assembly is twice as stiff
# and `nu` does not move, which is why the paper's regression is for `E / E_c`.

# %%
stiffening = by_modulus[1]["E"] / by_modulus[0]["E"]
nu_shift = by_modulus[1]["nu"] - by_modulus[0]["nu"]
print(f"E(4.8 GPa) / E(2.4 GPa) = {stiffening:.3f} (theory 2), nu changes by {nu_shift:+.4f}")

# %% [markdown]
# The strength ratio `r = tau_b / sigma_b` (here `sigma_b` fixed at 7 MPa): weak shear
# bonds fail in shear first; from `r ~ 1` on, bonds only break in tension and more shear
# strength changes nothing (the paper's plateau).

# %%
rs = np.array(strength_ratios)
sc = np.array([t["ucs"] for t in by_strength]) / COAL.tensile_strength
st = np.array([t["tensile_strength"] for t in by_strength]) / COAL.tensile_strength
rising = rs <= 1.0
# The paper's form through the origin, a r^2 + b r, fitted on r <= 1; the plateau on r >= 1.
quad = lambda y: np.linalg.lstsq(np.column_stack([rs[rising] ** 2, rs[rising]]), y[rising], rcond=None)[0]  # noqa: E731
sc_fit, st_fit = quad(sc), quad(st)
sc_plateau, st_plateau = sc[rs >= 1].mean(), st[rs >= 1].mean()
print(f"sigma_c/sigma_b = {sc_fit[0]:.3f} r^2 {sc_fit[1]:+.3f} r, plateau {sc_plateau:.3f} "
      f"(paper -0.965 r^2 + 2.292 r, 1.327)")
print(f"sigma_t/sigma_b = {st_fit[0]:.3f} r^2 {st_fit[1]:+.3f} r, plateau {st_plateau:.3f} "
      f"(paper -0.174 r^2 + 0.463 r, 0.289)")

fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
grid = np.linspace(0, np.log(6), 50)
axes[0].plot(ln_k, e_ratio, "o", label="E/E_c, this code")
axes[0].plot(grid, np.polyval(e_fit, grid), "C0-")
axes[0].plot(grid, 1.652 - 0.395 * grid, "C0:", label="paper")
axes[0].set_xlabel("ln(kn/ks)")
axes[0].legend()
axes[1].plot(ln_k, nus, "o", color="C1", label="nu, this code")
axes[1].plot(grid, np.polyval(nu_fit, grid), "C1-")
axes[1].plot(grid, 0.209 * grid + 0.111, "C1:", label="paper")
axes[1].set_xlabel("ln(kn/ks)")
axes[1].legend()
rgrid = np.linspace(0, 2, 60)
paper = lambda r, a, b, top: np.where(r <= 1, a * r**2 + b * r, top)  # noqa: E731
axes[2].plot(rs, sc, "o", color="C2", label="sigma_c/sigma_b")
axes[2].plot(rgrid, paper(rgrid, -0.965, 2.292, 1.327), "C2:")
axes[2].plot(rs, st, "s", color="C3", label="sigma_t/sigma_b")
axes[2].plot(rgrid, paper(rgrid, -0.174, 0.463, 0.289), "C3:")
axes[2].set_xlabel("tau_b / sigma_b")
axes[2].legend(fontsize=8)
fig.tight_layout()
fig.savefig(figure_path("05_regressions.png"), dpi=110)

# %% [markdown]
# ## Automatic calibration to the lab values
# Invert the regressions in the order in which the properties depend on the
# parameters: `nu` on `k_n/k_s` only; then `E` on `E_c`; `sigma_t / sigma_c` on `r`
# only; then the level of both strengths on `sigma_b`.
#
# The sweep above shows the catch: `sigma_t / sigma_c` moves little with `r` (printed
# below; in PFC2D, by the paper's regressions, it stays between 0.20 and 0.22), so
# the lab's 2.00 / 10.30 = 0.194 may be out of reach of `r` alone.  The calibration
# takes the `r` whose ratio comes closest, matches E, nu and UCS, and reports how far
# the tensile strength stays.
#
# A first guess from fitted curves misses by the scatter, so the tests are then run
# and each parameter corrected by the measured miss (E is proportional to `E_c`, the
# strengths to `sigma_b` at fixed `r`, nu moves along the fitted slope) until E, nu and
# UCS are within tolerance or the rounds run out.  That loop is
# `dem.lab.calibration.calibrate`: here it starts from the regressions just measured
# (`fits`, `strength_ratio`); without them it starts from the material's own parameters
# and steers by paper 2's slopes, which is how the granite and limestone presets were
# calibrated (`benchmarks/calibrate_presets.py`).

# %%
target_ratio = lab["tensile"] / lab["ucs"]
print("sigma_t/sigma_c against r:", ", ".join(f"{r:g}: {q:.3f}" for r, q in zip(rs, st / sc)),
      f"(lab {target_ratio:.3f})")
r_cal = float(rs[np.argmin(np.abs(st / sc - target_ratio))])
tolerance = dict(E=0.15, nu=0.05, ucs=0.15) if FAST else dict(E=0.05, nu=0.02, ucs=0.05)
# The regressions above start it (inverted at the lab values); the tensile target is
# measured and reported, but has no tolerance: it does not stop the rounds.
calibration = calibrate(coal, dict(E=lab["E"], nu=lab["nu"], ucs=lab["ucs"], tensile=lab["tensile"]),
                        n=n_small, n_brazilian=n_disc, seeds=seeds, tolerance=tolerance, rounds=3 if FAST else 5,
                        strength_ratio=r_cal, fits=dict(E=e_fit, nu=nu_fit, ucs=float(sc[rs == r_cal][0])),
                        record=record, workers=WORKERS)
for i, round_ in enumerate(calibration.rounds):
    p, m = round_.parameters, round_.measured
    print(f"round {i}: kn/ks {p['stiffness_ratio']:.2f}, E_c {p['contact_modulus'] / 1e9:.3f} GPa, tau_b/sigma_b "
          f"{p['strength_ratio']:.2f}, sigma_b {p['bond_strength'] / 1e6:.2f} MPa -> E {m['E'] / 1e9:.3f} GPa, "
          f"nu {m['nu']:.3f}, UCS {m['ucs'] / 1e6:.2f} MPa, sigma_t {m['tensile'] / 1e6:.2f} MPa")
print(calibration)
best = calibration.rounds[calibration.best].parameters
kk, e_c, sigma_b = best["stiffness_ratio"], best["contact_modulus"], best["bond_strength"]
got = calibration.measured

# %% [markdown]
# The calibrated parameters on a sample of the paper's size (in fast mode, a small one).

# %%
final = calibration.material
final_uniaxial, final_brazilian = run_tests([dict(test="uniaxial", material=final, n=n_full, seed=0),
                                            dict(test="brazilian", material=final, n=n_full and n_disc, seed=0)])

# %% [markdown]
# ## Paper / theory / this code

# %%
rows = [
    ("E/E_c slope vs ln(kn/ks)", -0.395, "< 0", e_fit[0]),
    ("E/E_c at kn/ks = 1", 1.652, None, e_fit[1]),
    ("nu slope vs ln(kn/ks)", 0.209, "> 0", nu_fit[0]),
    ("nu at kn/ks = 1", 0.111, None, nu_fit[1]),
    ("E(2 E_c) / E(E_c)", None, 2.0, stiffening),
    ("sigma_c/sigma_b plateau (r >= 1)", 1.327, None, sc_plateau),
    ("sigma_t/sigma_b plateau (r >= 1)", 0.289, None, st_plateau),
    ("Table 2 params: E (GPa)", 3.06, None, uniaxial["E"] / 1e9),
    ("Table 2 params: nu", 0.31, None, uniaxial["nu"]),
    ("Table 2 params: UCS (MPa)", 10.46, None, uniaxial["ucs"] / 1e6),
    ("Table 2 params: sigma_t (MPa)", 1.98, None, b["tensile_strength"] / 1e6),
    ("calibrated kn/ks", 2.5, None, kk),
    ("calibrated E_c (GPa)", 2.4, None, e_c / 1e9),
    ("calibrated tau_b/sigma_b", 1.0, None, r_cal),
    ("calibrated sigma_b (MPa)", 7.0, None, sigma_b / 1e6),
    ("calibrated: E (GPa), lab 2.97", 3.06, None, got["E"] / 1e9),
    ("calibrated: nu, lab 0.32", 0.31, None, got["nu"]),
    ("calibrated: UCS (MPa), lab 10.30", 10.46, None, got["ucs"] / 1e6),
    ("calibrated: sigma_t (MPa), lab 2.00", 1.98, None, got["tensile"] / 1e6),
    ("full size: E (GPa)", None, None, final_uniaxial["E"] / 1e9),
    ("full size: nu", None, None, final_uniaxial["nu"]),
    ("full size: UCS (MPa)", None, None, final_uniaxial["ucs"] / 1e6),
    ("full size: sigma_t (MPa)", None, None, final_brazilian["tensile_strength"] / 1e6),
]
print(comparison_table(rows))

# %% [markdown]
# ## Check
# * The regressions have the paper's signs: E/E_c falls and nu rises with ln(kn/ks).
# * Linear elasticity: doubling every modulus doubles E (within 5 %: the packings
#   differ by the genesis overlaps, which scale as 1/E) and leaves nu (0.02).
# * Strength grows with `r` up to 1 and is flat beyond (no shear breaks left).
# * The Brazilian disc splits along its loaded diameter: more cracks within D/6 of it
#   than the 42 % of cracks spread evenly over the disc, and their spread across it
#   under half their spread along it (1 if even).
# * The calibration lands within 5 % of E and UCS and 0.02 of nu of the lab values on
#   the calibration samples (fast mode: 15 %, 0.05, 15 % on 250-disc samples, which
#   scatter that much); the paper's own model is within 3 % of the lab.
# * Measured in full mode: on the 600-disc samples one round gave E 2.976 GPa, nu 0.310,
#   UCS 10.18 MPa and sigma_t 1.96 MPa against the lab's 2.97, 0.32, 10.30, 2.00 (with
#   r = 0.25, the closest to the lab's sigma_t/sigma_c).  The same parameters on the
#   paper-size sample (3006 discs) give E 3.36, nu 0.29, UCS 10.5, sigma_t 1.6 (a
#   1090-disc Brazilian disc): finer samples are stiffer (Table 2's parameters: E 2.43
#   GPa at 600 discs, 2.77 at 3006), so calibrate on the sample size you will use.
# * The tensile strength it then predicts keeps this code's sigma_t / sigma_c (within
#   30 % of the sweep's value at that `r`): it is what the model can do, not a target it
#   was fitted to.

# %%
assert e_fit[0] < 0 and nu_fit[0] > 0
assert abs(stiffening - 2) < 0.1 and abs(nu_shift) < 0.02
assert np.all(np.diff(sc[rising]) > 0) and np.all(np.diff(st[rising]) > 0)
assert abs(sc[-1] / sc[rs == 1.0][0] - 1) < 0.25
assert b["cracks_near_loaded_diameter"] > 0.5 and b["crack_spread_ratio"] < 0.5
assert abs(got["E"] / lab["E"] - 1) < tolerance["E"] and abs(got["nu"] - lab["nu"]) < tolerance["nu"]
assert abs(got["ucs"] / lab["ucs"] - 1) < tolerance["ucs"]
sweep_ratio = float((st / sc)[rs == r_cal][0])
assert abs(got["tensile"] / got["ucs"] / sweep_ratio - 1) < 0.3
print(f"({counts['run']} tests run now, {counts['resumed']} taken from {record.name}; {WORKERS} worker(s))")
print("all checks passed")
