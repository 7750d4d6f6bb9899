"""Paper 1's tables as sweeps: flow through Voronoi joint networks.

Paper 1 (a UDEC study of the permeability of fractured coal; see README for the
citation) cuts a 100 mm x 100 mm sample into ``N`` Voronoi blocks and lets a gas flow
along the joints, aperture 2e-5 m, 0.2 MPa across the sample; each case is averaged
over 5 random block patterns.

* ``paper1-table3``: flow against the block count, both directions (Table 3), and
  the sqrt(N) line of Eq. 7.
* ``paper1-table4``: the aperture and pressure scalings (Table 4).

Each realization is one run of :func:`voronoi_flows` (one network, solved in both
directions; :func:`voronoi_flow` for one direction), seeded by its realization
number, so :func:`fracrock.sweep.sweep` gives the same table on any number of
workers.  The tutorial ``02_voronoi_joint_networks`` calls these functions.
"""

from __future__ import annotations

import numpy as np

from .generators import voronoi_joints
from .laws import Fluid
from .solve import solve

__all__ = ["TABLE3", "GAS_VISCOSITY", "voronoi_flow", "voronoi_flows", "realization_cost", "SECONDS_PER_BLOCK", "table3_flows", "paper1_table3", "paper1_table4", "tables"]

#: Table 3 of paper 1: block size l_a (mm) -> (N, Q_h, Q_v), flow in m^2/s.
TABLE3 = {10: (122, 1.06e-3, 1.06e-3), 7: (236, 1.52e-3, 1.53e-3), 5: (444, 2.19e-3, 2.18e-3),
          3: (1188, 3.74e-3, 3.73e-3), 1: (10212, 1.15e-2, 1.15e-2)}

#: Viscosity of methane near 20 C, Pa s.  The paper does not state its fluid; its
#: numbers are consistent with a gas (tutorial 02 works it out).  The tables below use
#: this value as an input, not a fit to the table.
GAS_VISCOSITY = 1.1e-5

APERTURE, PRESSURE_DROP, SIDE = 2e-5, 0.2e6, 0.1  # m, Pa, m


def _network(width, height, blocks, seed, aperture, relaxation):
    return voronoi_joints(width, height, blocks=blocks, aperture=aperture, seed=seed, relaxation=relaxation)


def _flow(net, direction: str, aperture: float, pressure_drop: float) -> dict:
    """Steady flow across ``net`` from one side to the opposite one: ``q_over_t`` =
    Q / T_i (Pa/m) and the mass balance."""
    inlet, outlet = {"x": ("left", "right"), "y": ("bottom", "top")}[direction]
    result = solve(net, {inlet: pressure_drop, outlet: 0.0}, fluid=Fluid(viscosity=1.0))
    return dict(q_over_t=result.boundary_inflow[inlet] / (aperture**3 / 12.0), balance=result.balance)


def voronoi_flow(width: float, height: float, blocks: int, direction: str, seed: int,
                 aperture: float = APERTURE, pressure_drop: float = PRESSURE_DROP, relaxation: int = 2) -> dict:
    """One realization: steady flow across a Voronoi joint network (``relaxation``
    Lloyd steps regularise the cells, as :func:`fracnet.voronoi_joints`).

    Returns ``q_over_t`` = Q / T_i in Pa/m (Q in m^2/s per unit thickness, T_i =
    a^3 / (12 mu) in m^3/(Pa s)), which does not depend on the viscosity, and the
    network's node and edge counts and mass balance.
    """
    net = _network(width, height, blocks, seed, aperture, relaxation)
    return dict(_flow(net, direction, aperture, pressure_drop), nodes=net.n_nodes, edges=net.n_edges)


def voronoi_flows(width: float, height: float, blocks: int, seed: int, directions=("x", "y"),
                  aperture: float = APERTURE, pressure_drop: float = PRESSURE_DROP, relaxation: int = 2) -> dict:
    """One realization in several directions: the network is built once and solved for
    each direction (Table 3 needs both), the figures of :func:`voronoi_flow` for each.

    Returns ``{direction: {"q_over_t", "balance"}}`` plus ``nodes`` and ``edges``; each
    direction's figures equal those of :func:`voronoi_flow` with the same seed, to the
    last bit (the same network, the same solve).
    """
    for d in directions:
        if d not in ("x", "y"):
            raise ValueError(f"directions must hold 'x' and/or 'y', got {d!r}")
    net = _network(width, height, blocks, seed, aperture, relaxation)
    out = {d: _flow(net, d, aperture, pressure_drop) for d in directions}
    return dict(out, nodes=net.n_nodes, edges=net.n_edges)


def realization_cost(params: dict) -> float:
    """A realization's expected cost (a sweep's ``cost``), in blocks: CPU grows as
    about 9 us a block plus 3 ms (the block count's equivalent of about 300) for the
    generator and two solves (measured, one thread: 4.1 ms at 122 blocks, 11 ms at
    1188, 97 ms at 10212; :data:`SECONDS_PER_BLOCK`)."""
    return float(params["blocks"] + 300)


#: CPU seconds per unit of :func:`realization_cost` on one core (the sweeps'
#: ``seconds_per_cost``): Table 3 in full, 68,510 units, took 0.55-0.61 s of runs.  It
#: lets a sweep predict its length before it starts (a short one is shared out once,
#: and runs serially when starting workers would cost more than they gain).
SECONDS_PER_BLOCK = 9e-6


def warm_kernels() -> None:
    """Load the numba kernels of the Voronoi generator and the solver from their cache
    with a tiny run: called once per worker process before a sweep."""
    voronoi_flow(0.01, 0.01, 30, "x", seed=0)


def table3_flows(block_counts, realizations: int, workers=None, scheduler=None, **common):
    """``Q / T_i`` (Pa/m) of ``realizations`` seeds for each block count and direction,
    one sweep of :func:`voronoi_flows` runs (a run per realization: one network, both
    directions).

    Returns ``({(blocks, direction): array of Q / T_i, one per seed}, sweep_result)``.
    """
    from fracrock.sweep import sweep

    params = [dict(width=SIDE, height=SIDE, blocks=int(n), seed=s, **common)
              for n in block_counts for s in range(realizations)]
    # The largest networks first (cost=): ten times the blocks are ten times the work,
    # and a 10212-block realization left to the end would keep one worker busy alone.
    result = sweep(voronoi_flows, params, workers=workers, scheduler=scheduler, warm=warm_kernels,
                   cost=realization_cost, seconds_per_cost=SECONDS_PER_BLOCK).raise_failures()
    values: dict = {}
    for p, r in zip(params, result.results):
        for d in ("x", "y"):
            values.setdefault((p["blocks"], d), []).append(r[d]["q_over_t"])
    return {key: np.array(v) for key, v in values.items()}, result


def paper1_table3(fast: bool = False, workers=None, scheduler=None, out=None):
    """Table 3 and Eq. 7: Q_h and Q_v against N at the gas viscosity, isotropy, the
    sqrt(N) slope."""
    from fracrock.reproduce import Row, Table

    rows_in = {k: v for k, v in TABLE3.items() if not fast or v[0] <= 444}
    realizations = 2 if fast else 5
    seeds, run = table3_flows([v[0] for v in rows_in.values()], realizations, workers, scheduler)
    flows = {key: (float(v.mean()), float(v.std())) for key, v in seeds.items()}
    t_i = APERTURE**3 / (12 * GAS_VISCOSITY)
    rows = []
    for l_a, (n, q_h, q_v) in rows_in.items():
        rows.append(Row(f"Q_h, N = {n} (m^2/s)", q_h, None, flows[n, "x"][0] * t_i, 0.10,
                        note="mu = 1.1e-5 Pa s (methane) as an input" if n == 122 else ""))
        rows.append(Row(f"Q_v, N = {n} (m^2/s)", q_v, None, flows[n, "y"][0] * t_i, 0.10))
    isotropy = [flows[v[0], "x"][0] / flows[v[0], "y"][0] for v in rows_in.values()]
    rows.append(Row("Q_h / Q_v, mean over N", 1.0, 1.0, float(np.mean(isotropy)), 0.03))
    sqrt_n = np.sqrt([v[0] for v in rows_in.values()])
    q_over_t = np.array([0.5 * (flows[v[0], "x"][0] + flows[v[0], "y"][0]) for v in rows_in.values()]) / 1e6
    slope, intercept = np.polyfit(sqrt_n, q_over_t, 1)
    rows.append(Row("Eq. 7 slope, Q/T_i per sqrt(N) (1e6 Pa/m)", 1.937, None, float(slope), 0.10))
    rows.append(Row("Eq. 7 intercept (1e6 Pa/m)", -4.308, None, float(intercept),
                    note="not checked: it counts the channels lost at the sample's edges, which depend on "
                         "the cells' shapes (UDEC's against Lloyd-regularised ones; tutorial 02)"))
    figures = []
    if out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.plot(sqrt_n, q_over_t, "o", label=f"this code (mean of {realizations} seeds)")
        paper_q = np.array([0.5 * (v[1] + v[2]) for v in rows_in.values()]) / t_i / 1e6
        ax.plot(sqrt_n, paper_q, "s", mfc="none", label="paper Table 3 (at mu = 1.1e-5 Pa s)")
        s = np.linspace(0, sqrt_n.max() * 1.05, 50)
        ax.plot(s, slope * s + intercept, "-", label=f"fit {slope:.3f}$\\sqrt{{N}}$ {intercept:+.2f}")
        ax.plot(s, 1.937 * s - 4.308, "--", label="paper Eq. 7")
        ax.set_xlabel(r"$\sqrt{N}$")
        ax.set_ylabel(r"$Q / T_i$ ($10^6$ Pa/m)")
        ax.legend()
        fig.tight_layout()
        figures.append(out / "paper1-table3.png")
        fig.savefig(figures[-1], dpi=120)
        plt.close(fig)
    return Table("paper1-table3", "Paper 1, Table 3 and Eq. 7: flow through Voronoi joint networks",
                 rows, figures, engine=run.engine, workers=run.workers, engine_note=run.note,
                 notes=f"100 mm x 100 mm, a = 2e-5 m, dP = 0.2 MPa, {realizations} realizations per case.")


def paper1_table4(fast: bool = False, workers=None, scheduler=None, out=None):
    """Table 4: doubling the aperture multiplies Q by 8; 0.2 -> 1 MPa multiplies it by 5."""
    from fracrock.reproduce import Row, Table
    from fracrock.sweep import sweep

    blocks = 444 if fast else 1188
    realizations = 2 if fast else 5
    cases = dict(reference={}, aperture={"aperture": 2 * APERTURE}, pressure={"pressure_drop": 5 * PRESSURE_DROP})
    params = [dict(width=SIDE, height=SIDE, blocks=blocks, direction="x", seed=s, **extra)
              for extra in cases.values() for s in range(realizations)]
    # One direction a run: the cost of a realization (two solves) overestimates it by a
    # solve, which errs on the side of a cluster for a prediction.
    run = sweep(voronoi_flow, params, workers=workers, scheduler=scheduler, warm=warm_kernels,
                cost=realization_cost, seconds_per_cost=SECONDS_PER_BLOCK).raise_failures()
    q = {}
    for p, r in zip(params, run.results):
        # Back from Q / T_i to Q: T_i carries the case's own aperture.
        a = p.get("aperture", APERTURE)
        key = "aperture" if "aperture" in p else "pressure" if "pressure_drop" in p else "reference"
        q.setdefault(key, []).append(r["q_over_t"] * a**3 / (12 * GAS_VISCOSITY))
    mean = {k: float(np.mean(v)) for k, v in q.items()}
    rows = [
        Row("Q(a = 4e-5) / Q(a = 2e-5)", 8.00, 8.0, mean["aperture"] / mean["reference"], 1e-9,
            note="each conductance scales as a^3: exact"),
        Row("Q(0.2 MPa) / Q(1 MPa)", 0.20, 0.2, mean["reference"] / mean["pressure"], 1e-9,
            note="steady flow is linear in the pressure drop: exact"),
        Row(f"Q, N = {blocks}, a = 2e-5 m (m^2/s)", 3.74e-3 if blocks == 1188 else 2.19e-3, None,
            mean["reference"], 0.10),
    ]
    return Table("paper1-table4", "Paper 1, Table 4: aperture and pressure scalings", rows,
                 engine=run.engine, workers=run.workers, engine_note=run.note,
                 notes=f"100 mm x 100 mm, N = {blocks}, {realizations} realizations, mu = 1.1e-5 Pa s.")


def tables() -> dict:
    """fracnet's reproducible tables (the entry point registered in setup.cfg)."""
    return {"paper1-table3": paper1_table3, "paper1-table4": paper1_table4}
