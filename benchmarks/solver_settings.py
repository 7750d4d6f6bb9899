"""Which linear solver, with which settings, for fracture-network Laplacians.

Run:  python benchmarks/solver_settings.py [--blocks 100000] [--segments 30000]
      python benchmarks/solver_settings.py --auto [--unknowns 400000]
      python benchmarks/solver_settings.py --kept DIR
      python benchmarks/solver_settings.py --regular 125000 250000 500000 [--files F.npz ...]
          [--lattices 700] [--no-cholmod]

``--auto`` measures what ``solver="auto"`` decides on: direct against AMG, end to end
through ``fracnet.solve`` (CPU seconds, robust to a loaded machine), on random DFNs
from sparse (each trace crossing ~4 others, near percolation) to dense (48), DFNs with
power-law and lognormal lengths, a lattice and a Voronoi network of about
``--unknowns`` solved unknowns, with each network's chain fraction
(``fracnet.solve.chain_fraction``).

``--regular BLOCKS ...`` measures the same on regular graphs (Voronoi networks of
those numbers of blocks, and the ``--files``), where the direct solver factorises in
the geometric ordering.

``--kept DIR`` does the same on the network files kept by
``benchmarks/fracnet_speed.py --keep DIR`` (every family of the speed benchmark).

Builds one Voronoi joint network and one random DFN, assembles the reduced system
exactly as ``fracnet.solve`` does (Dirichlet nodes and dead-end trees eliminated), and
times setup + solve to a relative residual of 1e-11 (what plain CG needs for a 1e-8
mass balance) for: qdldl's LDL^T with AMD (fracnet's direct backend), SuperLU with COLAMD (what
``scipy.sparse.linalg.spsolve`` and OpenPNM's default ``ScipySpsolve`` use), SuperLU with
minimum degree on A^T + A, pyamg's SA with default settings, pyamg's SA with the tuned
settings, fracnet's all-CSR SA hierarchy, and what ``fracnet.solve`` runs (that hierarchy
with a lean V-cycle in a CG that stops when the mass balance holds).  One thread.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import pyamg  # noqa: E402
import scipy.sparse.linalg as spla  # noqa: E402

import fracnet as fn  # noqa: E402
from fracnet.amg import laplacian_sa_solver  # noqa: E402
from fracnet.generators import _clip_to_box  # noqa: E402
from fracnet.laws import cubic_law_conductance  # noqa: E402

solve_module = sys.modules["fracnet.solve"]


def reduced_system(net):
    fixed, value, source = solve_module._boundary_arrays(net, {"left": 1.0, "right": 0.0}, None)
    _, active = solve_module._system_nodes(net, fixed)
    c = cubic_law_conductance(net.aperture, net.length, 1e-3, net.width)
    A, b, free = solve_module.assemble(net, fixed, value, source, c, active)
    A, b, _ = solve_module._without_isolated(net, fixed, value, source, A, b, free)
    s = A.diagonal().mean()
    return (A / s).tocsr(), b / s


def random_segments(n, seed=0, crossings=8.0):
    rng = np.random.default_rng(seed)
    length = np.sqrt(crossings * np.pi / (2.0 * n))  # each trace crosses ~8 others
    centre = rng.random((n, 2))
    angle = rng.random(n) * np.pi
    half = 0.5 * length * np.column_stack([np.cos(angle), np.sin(angle)])
    a, b, keep = _clip_to_box(centre - half, centre + half, (0, 1, 0, 1))
    return fn.segments_to_network(a[keep], b[keep], 1e-4, domain=(0, 1, 0, 1))


def time_amg(make, A, b):
    t0 = time.perf_counter()
    ml = make(A)
    t1 = time.perf_counter()
    residuals = []
    ml.solve(b, tol=1e-11, accel="cg", maxiter=2000, residuals=residuals)
    return t1 - t0, time.perf_counter() - t1, len(residuals) - 1


def time_direct(A, b, permc):
    t0 = time.perf_counter()
    options = dict(SymmetricMode=True) if permc == "MMD_AT_PLUS_A" else {}
    lu = spla.splu(A.tocsc(), permc_spec=permc, options=options)
    t1 = time.perf_counter()
    lu.solve(b)
    return t1 - t0, time.perf_counter() - t1, lu.L.nnz + lu.U.nnz


def time_ldlt(A, b):
    """fracnet's direct backend (fracnet/direct.py): LDL^T with AMD, from qdldl."""
    from fracnet.direct import factorize

    t0 = time.perf_counter()
    factor = factorize(A, "qdldl")
    t1 = time.perf_counter()
    factor.solve(b)
    return t1 - t0, time.perf_counter() - t1


def _sides(net):
    x = net.nodes[:, 0]
    return [(np.flatnonzero(x <= x.min() + 1e-9), 1e5), (np.flatnonzero(x >= x.max() - 1e-9), 0.0)]


def _cpu_solve(net, sides, solver):
    """``(result, CPU seconds)`` of one solve: on one thread the CPU time is the work
    done whatever else loads the machine."""
    t = time.process_time()
    r = fn.solve(net, sides, solver=solver)
    return r, time.process_time() - t


def auto_sweep(unknowns, repeat=2):
    """Direct against AMG, best CPU time of ``repeat`` each, on networks of about
    ``unknowns`` solved unknowns."""
    graphs = []
    # Solved unknowns per trace, measured: ~2 at 4 crossings per trace ... ~22 at 48.
    for crossings, per_trace in ((4, 1.85), (6, 3.0), (8, 4.0), (10, 5.0), (16, 7.8), (48, 22.0)):
        graphs.append((f"DFN, {crossings} crossings/trace", random_segments(int(unknowns / per_trace), 1, crossings)))
    # Power-law (exponent 2.5, l_min 0.25 %) and lognormal lengths: P21 for ~4e5 solved
    # unknowns, scaled as sqrt(unknowns) (the crossings grow as P21^2).
    scale = np.sqrt(unknowns / 4e5)
    powerlaw = fn.FractureSet(intensity=1150 * scale, length=0.0025, length_distribution="powerlaw", length_max=1.0)
    lognormal = fn.FractureSet(intensity=900 * scale, length=0.01, length_distribution="lognormal", length_std=0.01)
    graphs.append(("DFN, power-law lengths", fn.random_dfn([powerlaw], (0, 1, 0, 1), seed=1)))
    graphs.append(("DFN, lognormal lengths", fn.random_dfn([lognormal], (0, 1, 0, 1), seed=1)))
    side = int(np.sqrt(unknowns))
    graphs.append(("lattice", fn.gallery.lattice(side, side)))
    graphs.append(("Voronoi", fn.voronoi_joints(1.0, 1.0, blocks=unknowns // 2, seed=1)))
    print(f"{'network':26s} {'unknowns':>9s} {'chain fr.':>9s} {'direct cpu s':>12s} {'amg cpu s':>9s} {'it':>4s}  auto")
    for name, net in graphs:
        sides = _sides(net)
        best = {}
        for solver in ("direct", "amg", "auto"):
            for _ in range(repeat if solver != "auto" else 1):
                r, cpu = _cpu_solve(net, sides, solver)
                if solver not in best or cpu < best[solver][1]:
                    best[solver] = (r, cpu)
        fixed = np.zeros(net.n_nodes, dtype=bool)
        for nodes, _ in sides:
            fixed[nodes] = True
        _, in_system = solve_module._system_nodes(net, fixed)
        free = np.flatnonzero(in_system & ~fixed)
        fraction = solve_module.chain_fraction(net, in_system, free)
        (d, d_cpu), (a, a_cpu) = best["direct"], best["amg"]
        print(
            f"{name:26s} {a.n_unknowns:9d} {fraction:9.3f} {d_cpu:12.2f} {a_cpu:9.2f} "
            f"{a.iterations:4d}  {best['auto'][0].solver}",
            flush=True,
        )


def kept_networks(folder, repeat=2, direct_max=1_000_000):
    """Direct against AMG (CPU seconds, best of ``repeat``) and the choice of "auto" on
    the network files in ``folder``, e.g. those kept by
    ``benchmarks/fracnet_speed.py --keep DIR``: the check that the rule holds on every
    family of the speed benchmark.  The direct solver is skipped above ``direct_max``
    unknowns (memory)."""
    import glob

    from fracnet.io import load_network

    print(f"{'network':24s} {'nodes':>8s} {'solved':>8s} {'chain fr.':>9s} {'direct cpu s':>12s} {'amg cpu s':>9s}  auto")
    for path in sorted(glob.glob(os.path.join(folder, "*.npz"))):
        net = load_network(path).boundary_sets(tol=1e-9)
        sides = {"left": 1e5, "right": 0.0}
        fixed = np.zeros(net.n_nodes, dtype=bool)
        fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
        _, in_system = solve_module._system_nodes(net, fixed)
        free = np.flatnonzero(in_system & ~fixed)
        fraction = solve_module.chain_fraction(net, in_system, free)
        best = {}
        for solver in ("direct", "amg"):
            if solver == "direct" and len(free) > direct_max:
                best[solver] = float("nan")
                continue
            best[solver] = min(_cpu_solve(net, sides, solver)[1] for _ in range(repeat))
        chosen = solve_module._auto_choice(net, in_system, free)
        name = os.path.basename(path)[:-4]
        print(f"{name:24s} {net.n_nodes:8d} {len(free):8d} {fraction:9.3f} {best['direct']:12.2f} {best['amg']:9.2f}  {chosen}",
              flush=True)


def regular_sweep(blocks, files=(), lattices=(), repeat=2):
    """Direct against AMG (CPU seconds of ``fracnet.solve``, best of ``repeat``, in one
    process) on regular graphs, where the direct solver factorises in the geometric
    ordering (:mod:`fracnet.ordering`): Voronoi networks of each number of ``blocks``,
    square lattices of each side in ``lattices`` with lognormal apertures, and the
    network ``files`` (e.g. the dense DFN and the 1e6-block Voronoi network
    kept by ``benchmarks/fracnet_speed.py --keep DIR``).  The growth of the
    resident memory over each first solve (``ru_maxrss``, so each solver's first run
    in a fresh process gives its own peak) is measured by ``fracnet_profile.py``."""
    from fracnet.io import load_network

    graphs = [(f"Voronoi {b} blocks", lambda b=b: fn.voronoi_joints(1.0, 1.0, blocks=b, seed=1)) for b in blocks]
    for side in lattices:
        def lattice(side=side):
            # Lognormal apertures, a = 1e-4 exp(N(0, 1)) m: AMG's hard case.
            net = fn.gallery.lattice(side, side)
            return net.with_aperture(1e-4 * np.exp(np.random.default_rng(1).standard_normal(net.n_edges)))
        graphs.append((f"lattice {side}^2, lognormal a", lattice))
    graphs += [(os.path.basename(f)[:-4], lambda f=f: load_network(f).boundary_sets(tol=1e-9)) for f in files]
    print(f"{'network':28s} {'unknowns':>9s} {'regular':>7s} {'direct cpu s':>12s} {'amg cpu s':>9s} {'it':>4s} "
          f"{'direct/amg':>10s}  auto")
    for name, make in graphs:
        net = make()
        sides = {"left": 1e5, "right": 0.0} if "left" in net.node_sets else _sides(net)
        best = {}
        for _ in range(repeat):
            for solver in ("direct", "amg"):
                r, cpu = _cpu_solve(net, sides, solver)
                if solver not in best or cpu < best[solver][1]:
                    best[solver] = (r, cpu)
        auto = fn.solve(net, sides).solver
        fixed = np.zeros(net.n_nodes, dtype=bool)
        for nodes in (sides if isinstance(sides, list) else [(net.node_sets[k], 0) for k in sides]):
            fixed[nodes[0]] = True
        _, in_system = solve_module._system_nodes(net, fixed)
        free = np.flatnonzero(in_system & ~fixed)
        degree = solve_module._solved_degrees(net, in_system, free)
        regular = fn.direct.common_degree_fraction(degree)
        (d, d_cpu), (a, a_cpu) = best["direct"], best["amg"]
        print(f"{name:28s} {a.n_unknowns:9d} {regular:7.2f} {d_cpu:12.2f} {a_cpu:9.2f} {a.iterations:4d} "
              f"{d_cpu / a_cpu:10.2f}  {auto}", flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--blocks", type=int, default=100_000)
    parser.add_argument("--segments", type=int, default=30_000)
    parser.add_argument("--auto", action="store_true", help="measure the direct/AMG choice of solver='auto'")
    parser.add_argument("--unknowns", type=int, default=400_000)
    parser.add_argument("--kept", metavar="DIR", help="direct, AMG and auto on the .npz networks in DIR")
    parser.add_argument("--regular", nargs="*", type=int, metavar="BLOCKS",
                        help="direct (geometric ordering) against AMG on Voronoi networks of these "
                             "numbers of blocks, and on the --files")
    parser.add_argument("--files", nargs="*", default=[], help="network files for --regular")
    parser.add_argument("--lattices", nargs="*", type=int, default=[], help="lattice sides for --regular")
    parser.add_argument("--no-cholmod", action="store_true", help="hide scikit-sparse (a plain install)")
    args = parser.parse_args()
    if args.no_cholmod:
        sys.modules["sksparse"] = sys.modules["sksparse.cholmod"] = None
    if args.regular is not None:
        regular_sweep(args.regular, args.files, args.lattices)
        return
    if args.kept:
        kept_networks(args.kept)
        return
    if args.auto:
        auto_sweep(args.unknowns)
        return
    tuned = dict(
        strength=("symmetric", {"theta": 0.05}),
        smooth=("jacobi", {"omega": 4.0 / 3.0, "weighting": "local"}),
        presmoother=("gauss_seidel", {"sweep": "forward"}),
        postsmoother=("gauss_seidel", {"sweep": "backward"}),
        improve_candidates=None,
        max_coarse=3000,
        coarse_solver="splu",
    )
    graphs = {
        f"Voronoi {args.blocks} blocks": fn.voronoi_joints(1.0, 1.0, blocks=args.blocks, seed=1),
        f"DFN {args.segments} traces": random_segments(args.segments),
    }
    for name, net in graphs.items():
        A, b = reduced_system(net)
        n = A.shape[0]
        print(f"\n{name}: {n} unknowns, {A.nnz} non-zeros")
        print(f"  {'solver':34s} {'setup s':>8s} {'solve s':>8s} {'it/fill':>9s} {'us/unknown':>11s}")
        rows = [
            ("pyamg SA, defaults", lambda M: pyamg.smoothed_aggregation_solver(M)),
            ("pyamg SA, tuned settings", lambda M: pyamg.smoothed_aggregation_solver(M, **tuned)),
            ("all-CSR SA, pyamg's CG", lambda M: laplacian_sa_solver(M, **solve_module.AMG_SETTINGS)),
        ]
        for label, make in rows:
            setup, solve, its = time_amg(make, A, b)
            print(f"  {label:34s} {setup:8.2f} {solve:8.2f} {its:9d} {(setup + solve) / n * 1e6:11.2f}", flush=True)
        # What fracnet.solve runs: all-CSR SA, lean V-cycle, CG stopped on the mass balance.
        _, _, its, setup, solve = solve_module._amg(A, b, 1e-8)
        label = "fracnet: + lean V-cycle, balance CG"
        print(f"  {label:34s} {setup:8.2f} {solve:8.2f} {its:9d} {(setup + solve) / n * 1e6:11.2f}", flush=True)
        setup, solve = time_ldlt(A, b)
        label = "qdldl LDL^T + AMD (fracnet direct)"
        print(f"  {label:34s} {setup:8.2f} {solve:8.2f} {'':>9s} {(setup + solve) / n * 1e6:11.2f}", flush=True)
        for label, permc in (("SuperLU COLAMD (spsolve, OpenPNM)", "COLAMD"), ("SuperLU MMD(A^T+A), symmetric", "MMD_AT_PLUS_A")):
            setup, solve, fill = time_direct(A, b, permc)
            print(f"  {label:34s} {setup:8.2f} {solve:8.2f} {fill:9.2e} {(setup + solve) / n * 1e6:11.2f}", flush=True)


if __name__ == "__main__":
    main()
