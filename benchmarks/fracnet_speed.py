"""Speed of fracnet: steady solves near 2e6 unknowns, transient steps, segment splitting.

Run:  python benchmarks/fracnet_speed.py [--blocks 1000000] [--dfn-segments 110000]
      [--openpnm-python /path/to/python-with-openpnm]

Each steady solve runs in a fresh process through the stable CLI
(``python -m fracnet solve FILE --json``), so that its peak memory (ru_maxrss) is that of
the solve alone, not of the generator; the best of ``--repeat`` runs is reported (the
machine's timings scatter by 20 %).  "us/node" divides the end-to-end time (assembly,
setup, solve, mass-balance check) by the number of nodes, the unknowns of the flow
problem; "us/solved" by the unknowns left after dead ends are peeled off.  One thread.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")  # OpenPNM's default solver is MKL Pardiso

import numpy as np  # noqa: E402

import fracnet as fn  # noqa: E402
from fracnet.generators import _clip_to_box  # noqa: E402
from fracnet.io import save_network  # noqa: E402
from fracnet.segments import segments_to_network  # noqa: E402
from fracnet.transient import TransientFlow  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def random_traces(n, crossings_per_trace, rng):
    """``n`` traces of one length and uniform orientation, clipped to the unit square."""
    length = np.sqrt(crossings_per_trace * np.pi / (2.0 * n))
    centre = rng.random((n, 2))
    angle = rng.random(n) * np.pi
    half = 0.5 * length * np.column_stack([np.cos(angle), np.sin(angle)])
    a, b, inside = _clip_to_box(centre - half, centre + half, (0, 1, 0, 1))
    return a[inside], b[inside]


def cli_solve(path, solver, repeat):
    best = None
    for _ in range(repeat):
        out = subprocess.run(
            [sys.executable, "-m", "fracnet", "solve", path, "--solver", solver, "--json"],
            capture_output=True, text=True, check=True,
        )
        r = json.loads(out.stdout)
        if best is None or r["seconds"]["total"] < best["seconds"]["total"]:
            best = r
    return best


def report_solve(label, net, path, solvers, repeat, solved_unknowns):
    save_network(net, path)
    for solver in solvers:
        r = cli_solve(path, solver, repeat)
        s = r["seconds"]
        print(
            f"{label:24s} {solver:6s} ({r['solver']}) nodes {net.n_nodes:8d} edges {net.n_edges:8d} "
            f"it {r['iterations']:3d} | assemble {s['assemble']:.2f} setup {s['setup']:.2f} "
            f"solve {s['solve']:.2f} total {s['total']:.2f} s | {s['total'] / net.n_nodes * 1e6:.2f} us/node, "
            f"{s['total'] / solved_unknowns * 1e6:.2f} us/solved | balance {r['balance']:.1e} | "
            f"peak RSS {r['peak_memory_mb']:.0f} MB",
            flush=True,
        )


def openpnm(python, path, label):
    out = subprocess.run([python, os.path.join(HERE, "openpnm_compare.py"), path], capture_output=True, text=True)
    if out.returncode != 0:
        print(f"{label:24s} OpenPNM failed: {out.stderr.strip().splitlines()[-1]}")
        return
    r = json.loads(out.stdout[out.stdout.index("{"):])
    print(f"{label:24s} OpenPNM {r['openpnm']} StokesFlow default solver: run() {r['run_seconds']:.2f} s, "
          f"end to end {r['total_seconds']:.2f} s, Q_in {r['Q_in']:.6e}, peak RSS {r['peak_memory_mb']:.0f} MB", flush=True)


def transient(label, net, solver, dt, steps=10):
    stepper = TransientFlow(net, {"left": 1e6}, dt=dt, solver=solver)
    solver = f"{solver}->{stepper.solver}" if solver == "auto" else solver
    stepper.step(2)
    iterations = stepper.iterations
    t = time.perf_counter()
    stepper.step(steps)
    per = (time.perf_counter() - t) / steps
    unknowns = len(stepper._free)
    print(
        f"transient {label:14s} {solver:6s} {unknowns:8d} unknowns, dt {dt:.0e} s: setup {stepper.setup_seconds:.2f} s, "
        f"{per * 1e3:.1f} ms/step = {per / unknowns * 1e6:.3f} us/unknown/step "
        f"({(stepper.iterations - iterations) / steps:.1f} CG it/step)",
        flush=True,
    )


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--blocks", type=int, default=1_000_000)
    parser.add_argument("--dfn-segments", type=int, default=110_000, help="traces of the ~1e6-edge DFN")
    parser.add_argument("--segments", type=int, default=100_000, help="traces for the splitting benchmark")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--openpnm-python", help="a Python with OpenPNM 3.6 installed, for the comparison")
    args = parser.parse_args()
    tmp = tempfile.mkdtemp()
    rng = np.random.default_rng(0)

    # 1. Splitting 1e5 random traces at their crossings (each crosses ~4 others).
    a, b = random_traces(args.segments, 4.0, rng)
    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        net = segments_to_network(a, b, 1e-4, domain=(0, 1, 0, 1))
        times.append(time.perf_counter() - t)
    print(f"segments_to_network      {len(a)} traces -> {net.n_nodes} nodes, {net.n_edges} edges in {min(times):.2f} s (best of {args.repeat})", flush=True)

    # 2. A random DFN with ~1e6 edges (each trace crosses ~8 others).
    a, b = random_traces(args.dfn_segments, 8.0, rng)
    dfn = segments_to_network(a, b, 1e-4, domain=(0, 1, 0, 1))
    solved = solve_unknowns(dfn)
    report_solve("random DFN", dfn, os.path.join(tmp, "dfn.npz"), ["auto", "amg", "direct"], args.repeat, solved)
    if args.openpnm_python:
        backbone = fn.remove_dead_ends(dfn, keep_sets=("left", "right"))
        path = os.path.join(tmp, "dfn_backbone.npz")
        report_solve("random DFN backbone", backbone, path, ["auto", "direct"], args.repeat, solve_unknowns(backbone))
        openpnm(args.openpnm_python, path, "random DFN backbone")
    del dfn

    # 3. A Voronoi joint network of 1e6 blocks (~2e6 nodes).
    t = time.perf_counter()
    vor = fn.voronoi_joints(1.0, 1.0, blocks=args.blocks, aperture=2e-5, seed=1)
    print(f"voronoi_joints           {args.blocks} blocks -> {vor.n_nodes} nodes in {time.perf_counter() - t:.1f} s", flush=True)
    path = os.path.join(tmp, "voronoi.npz")
    report_solve(f"Voronoi {args.blocks} blocks", vor, path, ["auto"], args.repeat, solve_unknowns(vor))
    if args.openpnm_python:
        openpnm(args.openpnm_python, path, f"Voronoi {args.blocks} blocks")

    # 4. Repeated transient steps on a fixed network.  dt = 1e-5 s is ~1/3 of the
    #    diffusion time of one joint (aperture 2e-5 m, length ~5e-4 m, water).
    small = fn.voronoi_joints(1.0, 1.0, blocks=100_000, aperture=2e-5, seed=1)
    transient("Voronoi 1e5", small, "direct", 1e-5)
    transient("Voronoi 1e5", small, "amg", 1e-5)
    transient(f"Voronoi {args.blocks:.0e}", vor, "amg", 1e-5)
    transient(f"Voronoi {args.blocks:.0e}", vor, "auto", 1e-5)


def solve_unknowns(net):
    return fn.solve(net, {"left": 1.0, "right": 0.0}, solver="direct" if net.n_nodes < 5e4 else "amg").n_unknowns


if __name__ == "__main__":
    main()
