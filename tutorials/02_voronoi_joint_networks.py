# %% [markdown]
# # 02 — Flow through Voronoi joint networks (paper 1, Tables 3 and 4, Eqs. 7-8)
#
# Paper 1 cuts a coal sample into UDEC Voronoi blocks of mean size `l_a` and lets gas
# flow only along the joints between them.  Here the same model is built with
# `fracnet.voronoi_joints` and solved as a graph Laplacian (the steady state the
# paper's domain time-stepping converges to).
#
# You will learn:
# * why the flow grows like `sqrt(N)` (it is carried by about `l_s / l_a` channels);
# * that the network is isotropic, `Q_h = Q_v`;
# * that `Q` scales as `a^3` and as `dP`;
# * which viscosity makes the paper's absolute numbers consistent;
# * how model size enters through `n = l_s / l_a` and `h = dP / l` (Eq. 8).

# %%
import numpy as np
import matplotlib.pyplot as plt

import fracnet as fn
from fracnet.io import plot_network
from tutorial_tools import FAST, comparison_table, figure_path

aperture = 2e-5      # m
dp = 0.2e6           # Pa
realizations = 2 if FAST else 5   # the paper averages 5 random seeds
paper = {  # l_a (mm): (N, Q_h, Q_v) from Table 3, m^2/s
    10: (122, 1.06e-3, 1.06e-3),
    7: (236, 1.52e-3, 1.53e-3),
    5: (444, 2.19e-3, 2.18e-3),
    3: (1188, 3.74e-3, 3.73e-3),
    1: (10212, 1.15e-2, 1.15e-2),
}
if FAST:
    paper = {k: v for k, v in paper.items() if k >= 3}

# %% [markdown]
# ## Table 3: flow against the number of blocks
# We first compute the dimensionless flow `Q / T_i` with `T_i = a^3 / (12 mu)`; it does
# not depend on the viscosity, so we can find the paper's viscosity afterwards.

# %%
def mean_flow(width, height, blocks, direction, a=aperture, pressure=dp, seeds=realizations, mu=1.0):
    inlet, outlet = ("left", "right") if direction == "x" else ("bottom", "top")
    q = []
    for seed in range(seeds):
        net = fn.voronoi_joints(width, height, blocks=blocks, aperture=a, seed=seed)
        result = fn.solve(net, {inlet: pressure, outlet: 0.0}, fluid=fn.Fluid(viscosity=mu))
        q.append(result.boundary_inflow[inlet])
    return np.mean(q), np.std(q)


t_i = aperture**3 / 12.0          # T_i times mu
rows3 = []
for l_a, (blocks, q_h_paper, q_v_paper) in paper.items():
    qh, sh = mean_flow(0.1, 0.1, blocks, "x")
    qv, sv = mean_flow(0.1, 0.1, blocks, "y")
    rows3.append((l_a, blocks, qh / t_i, qv / t_i, sh / qh, q_h_paper, q_v_paper))
    print(f"l_a = {l_a:2d} mm, N = {blocks:5d}: Q_h/T_i = {qh / t_i:.4e}, Q_v/T_i = {qv / t_i:.4e} "
          f"(scatter {sh / qh:.1%})")

sqrt_n = np.sqrt([r[1] for r in rows3])
q_over_t = np.array([0.5 * (r[2] + r[3]) for r in rows3])
slope, intercept = np.polyfit(sqrt_n, q_over_t / 1e6, 1)
print(f"fit: Q/T_i = ({slope:.3f} sqrt(N) {intercept:+.3f}) 1e6   (paper Eq. 7: 1.937 sqrt(N) - 4.308)")

# %% [markdown]
# ## The viscosity behind the paper's numbers
# Table 3 gives `Q` itself.  With our `Q / T_i`, each row implies `mu = a^3 (Q/T_i) / (12 Q)`.

# %%
mu_rows = [aperture**3 * 0.5 * (r[2] + r[3]) / (12 * 0.5 * (r[5] + r[6])) for r in rows3]
mu_paper = float(np.mean(mu_rows))
print("viscosity implied by each row (Pa s):", ", ".join(f"{m:.3e}" for m in mu_rows))
print(f"mean {mu_paper:.3e} Pa s: a gas (methane is 1.1e-5 Pa s at room temperature), not water")

fig, ax = plt.subplots(figsize=(5.5, 4))
ax.plot(sqrt_n, q_over_t / 1e6, "o", label="fracnet (mean of seeds)")
s = np.linspace(0, sqrt_n.max() * 1.05, 50)
ax.plot(s, slope * s + intercept, "-", label=f"fit {slope:.3f}$\\sqrt{{N}}$ {intercept:+.2f}")
ax.plot(s, 1.937 * s - 4.308, "--", label="paper Eq. 7")
ax.set_xlabel(r"$\sqrt{N}$")
ax.set_ylabel(r"$Q / T_i$ ($10^6$ Pa/m)")
ax.legend()
fig.tight_layout()
fig.savefig(figure_path("02_q_against_sqrt_n.png"), dpi=120)

# %% [markdown]
# A picture of one network coloured by flux (pyvista, off-screen): the flow picks a few
# channels through the tangle.

# %%
net = fn.voronoi_joints(0.1, 0.1, blocks=444, aperture=aperture, seed=0)
result = fn.solve(net, {"left": dp, "right": 0.0}, fluid=fn.Fluid(viscosity=mu_paper))
plot_network(net, result, filename=figure_path("02_voronoi_flux.png"), window_size=(600, 600))

# %% [markdown]
# ## Table 4: the aperture and pressure scalings

# %%
blocks = 1188 if not FAST else 444
q_ref, _ = mean_flow(0.1, 0.1, blocks, "x")
q_2a, _ = mean_flow(0.1, 0.1, blocks, "x", a=2 * aperture)
q_5p, _ = mean_flow(0.1, 0.1, blocks, "x", pressure=5 * dp)
print(f"doubling the aperture multiplies Q by {q_2a / q_ref:.4f} (paper 8.00)")
print(f"0.2 -> 1 MPa: Q ratio {q_ref / q_5p:.4f} (paper 0.20)")

# %% [markdown]
# ## Model size: Eq. 8
# The flow is carried by about `n = l_s / l_a` channels, each with gradient
# `h = dP / l`: the paper's combined fit is `Q0 / T_i = (0.954 n h - 2.554) 1e6` with `h`
# in MPa/m.  A 100 x 50 mm model (flow along the 100 mm side) has the same `h` as the
# square and half its `n`; a 50 x 50 mm one has twice the `h`.

# %%
sizes = {"100x100": (0.1, 0.1), "100x50": (0.1, 0.05), "50x50": (0.05, 0.05)}
block_sizes = [0.005, 0.003] if FAST else [0.01, 0.007, 0.005, 0.003, 0.002]
rows8 = []
for name, (length, section) in sizes.items():
    for l_a in block_sizes:
        blocks = int(round(length * section / l_a**2))
        q, _ = mean_flow(length, section, blocks, "x")
        n, h = section / l_a, dp / length / 1e6
        rows8.append((name, l_a, n, h, q / t_i / 1e6, 0.954 * n * h - 2.554))
        print(f"{name:8s} l_a = {l_a * 1e3:4.1f} mm: n h = {n * h:7.2f} MPa/m, "
              f"Q/T_i = {q / t_i / 1e6:7.3f}e6, Eq. 8 {0.954 * n * h - 2.554:7.3f}e6")
nh = np.array([r[2] * r[3] for r in rows8])
q8 = np.array([r[4] for r in rows8])
slope8, intercept8 = np.polyfit(nh, q8, 1)
print(f"fit over all sizes: Q/T_i = ({slope8:.3f} n h {intercept8:+.3f}) 1e6 (paper 0.954 n h - 2.554)")

fig, ax = plt.subplots(figsize=(5.5, 4))
for name in sizes:
    sel = [r for r in rows8 if r[0] == name]
    ax.plot([r[2] * r[3] for r in sel], [r[4] for r in sel], "o", label=name)
x = np.linspace(0, nh.max() * 1.05, 20)
ax.plot(x, 0.954 * x - 2.554, "--", label="paper Eq. 8")
ax.set_xlabel("n h (MPa/m)")
ax.set_ylabel(r"$Q / T_i$ ($10^6$)")
ax.legend()
fig.tight_layout()
fig.savefig(figure_path("02_model_size.png"), dpi=120)

# %% [markdown]
# ## Paper / theory / this code

# %%
rows = [(f"Q_h, l_a = {r[0]} mm (m^2/s)", r[5], None, r[2] * t_i / mu_paper) for r in rows3]
rows += [
    ("Eq. 7 slope (1e6 Pa/m)", 1.937, None, slope),
    ("Eq. 7 intercept (1e6 Pa/m)", -4.308, None, intercept),
    ("Q_h / Q_v (mean over N)", 1.0, 1.0, float(np.mean([r[2] / r[3] for r in rows3]))),
    ("Q(2a) / Q(a)", 8.00, 8.0, q_2a / q_ref),
    ("Q(0.2 MPa) / Q(1 MPa)", 0.20, 0.2, q_ref / q_5p),
    ("Eq. 8 slope", 0.954, None, slope8),
    ("viscosity (Pa s)", None, 1.1e-5, mu_paper),
]
print(comparison_table(rows))

# %% [markdown]
# ## Check
# * Exact scalings: `a^3` and `dP` to round-off (the model is linear in `dP` and every
#   conductance scales as `a^3`).
# * Isotropy to within the scatter of the seeds (a few %).
# * The paper's Table 3 within 10 % at the paper's viscosity (our blocks are
#   Lloyd-regularised Voronoi cells, UDEC's are its own; 5 seeds scatter by 1-3 %).
# * The `sqrt(N)` slope within 10 % of Eq. 7, and the implied viscosity that of a gas.

# %%
assert abs(q_2a / q_ref - 8.0) < 1e-9 and abs(q_ref / q_5p - 0.2) < 1e-12
assert all(abs(r[2] / r[3] - 1) < 0.06 for r in rows3)
assert all(abs(r[2] * t_i / mu_paper / r[5] - 1) < 0.10 for r in rows3)
assert abs(slope / 1.937 - 1) < 0.10
assert 0.8e-5 < mu_paper < 1.4e-5
assert abs(slope8 / 0.954 - 1) < 0.15
print("all checks passed")
