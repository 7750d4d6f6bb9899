"""Speed of fracnet: steady solve at ~2e6 unknowns, transient steps, segment splitting.

Run:  python benchmarks/fracnet_speed.py [--blocks 1000000] [--segments 100000]

Each steady solve runs in a fresh process through the stable CLI
(``python -m fracnet solve FILE --json``) so that its peak memory (ru_maxrss) is that of
the solve alone, not of the generator.  One thread: OMP/OPENBLAS threads are set to 1.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import fracnet as fn  # noqa: E402
from fracnet.generators import _clip_to_box  # noqa: E402
from fracnet.io import save_network  # noqa: E402
from fracnet.segments import segments_to_network  # noqa: E402
from fracnet.transient import TransientFlow  # noqa: E402


def cli_solve(path, solver, direction="x"):
    out = subprocess.run(
        [sys.executable, "-m", "fracnet", "solve", path, "--solver", solver, "--direction", direction, "--json"],
        capture_output=True, text=True, check=True, env=dict(os.environ),
    )
    return json.loads(out.stdout)


def report_solve(label, net, path, solvers):
    save_network(net, path)
    for solver in solvers:
        r = cli_solve(path, solver)
        unknowns = net.n_nodes - r["n_isolated"]
        print(
            f"{label:28s} {solver:6s} nodes {net.n_nodes:8d} edges {net.n_edges:8d} "
            f"it {r['iterations']:3d} assemble {r['seconds']['assemble']:.2f} setup {r['seconds']['setup']:.2f} "
            f"solve {r['seconds']['solve']:.2f} total {r['seconds']['total']:.2f} s = "
            f"{r['seconds']['total'] / unknowns * 1e6:.2f} us/unknown, balance {r['balance']:.1e}, "
            f"peak RSS {r['peak_memory_mb']:.0f} MB",
            flush=True,
        )


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--blocks", type=int, default=1_000_000)
    parser.add_argument("--dfn-segments", type=int, default=110_000, help="segments of the ~1e6-edge DFN")
    parser.add_argument("--segments", type=int, default=100_000, help="segments for the splitting benchmark")
    parser.add_argument("--direct", action="store_true", help="also time the direct solver at full size")
    args = parser.parse_args()
    tmp = tempfile.mkdtemp()
    solvers = ["amg", "direct"] if args.direct else ["amg"]

    # 1. Segment splitting: random segments in a unit square, mean length such that each
    #    crosses ~4 others.
    rng = np.random.default_rng(0)
    n = args.segments
    length = np.sqrt(4.0 * np.pi / (2.0 * n))
    centre = rng.random((n, 2))
    angle = rng.random(n) * np.pi
    half = 0.5 * length * np.column_stack([np.cos(angle), np.sin(angle)])
    a, b, inside = _clip_to_box(centre - half, centre + half, (0, 1, 0, 1))
    t = time.perf_counter()
    net = segments_to_network(a[inside], b[inside], 1e-4, domain=(0, 1, 0, 1))
    print(f"segments_to_network        {n} segments -> {net.n_nodes} nodes, {net.n_edges} edges in {time.perf_counter() - t:.2f} s", flush=True)

    # 2. Steady solve of a random DFN with ~1e6 edges (same recipe, more segments).
    n = args.dfn_segments
    length = np.sqrt(8.0 * np.pi / (2.0 * n))
    centre = rng.random((n, 2))
    angle = rng.random(n) * np.pi
    half = 0.5 * length * np.column_stack([np.cos(angle), np.sin(angle)])
    a, b, inside = _clip_to_box(centre - half, centre + half, (0, 1, 0, 1))
    t = time.perf_counter()
    dfn = segments_to_network(a[inside], b[inside], 1e-4, domain=(0, 1, 0, 1))
    print(f"DFN build                  {n} segments -> {dfn.n_edges} edges in {time.perf_counter() - t:.1f} s", flush=True)
    report_solve("random DFN", dfn, os.path.join(tmp, "dfn.npz"), solvers)
    del dfn

    # 3. Steady solve of a Voronoi joint network.
    t = time.perf_counter()
    vor = fn.voronoi_joints(1.0, 1.0, blocks=args.blocks, aperture=2e-5, seed=1)
    print(f"Voronoi build              {args.blocks} blocks in {time.perf_counter() - t:.1f} s", flush=True)
    report_solve(f"Voronoi {args.blocks} blocks", vor, os.path.join(tmp, "vor.npz"), solvers)

    # 4. Transient steps on the fixed Voronoi network.
    for solver in ("direct", "amg"):
        sub = vor if solver == "amg" else fn.voronoi_joints(1.0, 1.0, blocks=50_000, aperture=2e-5, seed=1)
        stepper = TransientFlow(sub, {"left": 1e6}, dt=1e-4, solver=solver)
        stepper.step(1)
        t = time.perf_counter()
        steps = 10
        stepper.step(steps)
        per = (time.perf_counter() - t) / steps
        unknowns = len(stepper._free)
        print(
            f"transient {solver:6s}           {unknowns} unknowns: setup {stepper.setup_seconds:.2f} s, "
            f"{per * 1e3:.1f} ms/step = {per / unknowns * 1e6:.3f} us/unknown/step "
            f"({stepper.iterations / (steps + 1):.1f} CG it/step)",
            flush=True,
        )


if __name__ == "__main__":
    main()
