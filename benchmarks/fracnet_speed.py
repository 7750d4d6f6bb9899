"""Speed of fracnet: steady solves on every DFN family and a Voronoi network, side by
side with OpenPNM; transient steps; segment splitting.

Run:  python benchmarks/fracnet_speed.py [--families all] [--keep DIR] [--repeat 3]
      [--openpnm-python /path/to/python-with-openpnm] [--no-transient] [--no-segments]
      [--no-cholmod]

The steady table covers the network families of the issue, each built by the public
generator, whose wall time is the "build s" column (``fracnet.random_dfn`` with
``FractureSet``, or ``fracnet.voronoi_joints``): constant lengths (two oriented sets;
uniform orientations from near percolation to dense), power-law lengths (exponent 2.5,
``l_min`` = 0.25 % of the domain, uniform orientations) and lognormal lengths, 1e5 to
1e6 edges, and the 1e6-block Voronoi network.  Each network is cut to its components
that join the left and right sides, dead ends kept (OpenPNM's matrix is singular on a
piece that touches no boundary; fracnet finds such pieces itself), saved, and solved
from that one file by both codes.  ``--keep DIR`` keeps the files (and their build
times) in DIR and reuses them on the next run instead of building them again.

Each steady solve runs in a fresh process through the stable CLI
(``python -m fracnet solve FILE --json``), as a user runs it.  fracnet "auto" and OpenPNM run interleaved on the same file,
``--repeat`` times each; the best of each is reported, and the range of the OpenPNM /
fracnet ratio over the repeats (the machine's timings scatter).  "us/node" divides
fracnet's end-to-end time (the CLI's ``seconds.total``: assembly, dead-end peeling,
setup, solve, mass-balance check) by the number of nodes of the network, the issue's
"us/unknown"; "solved" is the number of unknowns left once dead ends are peeled off and
the pressure nodes removed.  The OpenPNM time is that of ``StokesFlow.run()`` with its
default solver (its assembly and solve; building its network objects is left out).
The "cpu s" columns are the CPU seconds of one ``fracnet.solve`` in this process and of
OpenPNM's ``run()``: on one thread, the work done whatever else loads the machine.
One thread.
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

#: ``--no-cholmod``: scikit-sparse hidden, here and in the CLI processes, as on a plain
#: install (read before fracnet is imported).
NO_CHOLMOD = "--no-cholmod" in sys.argv
if NO_CHOLMOD:
    sys.modules["sksparse"] = sys.modules["sksparse.cholmod"] = None
WITHOUT_CHOLMOD = (
    "import sys; sys.modules['sksparse'] = sys.modules['sksparse.cholmod'] = None; "
    "sys.argv[0] = 'fracnet'; "  # as the console script runs (fracnet.numpy_start)
    "from fracnet.cli import main; sys.exit(main(sys.argv[1:]))"
)

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402
import scipy.sparse.csgraph as csgraph  # noqa: E402

import fracnet as fn  # noqa: E402
from fracnet import FractureSet  # noqa: E402
from fracnet.generators import _clip_to_box  # noqa: E402
from fracnet.io import load_network, save_network  # noqa: E402
from fracnet.segments import segments_to_network  # noqa: E402
from fracnet.transient import TransientFlow  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
UNIT_SQUARE = (0.0, 1.0, 0.0, 1.0)


def uniform(intensity, length, **kw):
    """A set of uniformly oriented fractures (kappa = 0)."""
    return FractureSet(intensity=intensity, length=length, **kw)


def crossing_intensity(crossings_per_trace, length):
    """P21 (1/m) at which a trace of constant ``length`` crosses this many others:
    for uniform orientations a trace meets ``(2/pi) P21 l`` others (Buffon)."""
    return crossings_per_trace * np.pi / (2.0 * length)


#: name -> (generator call, what it is).  Sizes chosen for 1e5 to 1e6 edges.
FAMILIES = {
    "constant 2 sets 1e6": (
        lambda: fn.random_dfn(
            [FractureSet(intensity=590, length=0.0107, orientation=30, kappa=10),
             FractureSet(intensity=590, length=0.0107, orientation=120, kappa=10)],
            UNIT_SQUARE, seed=1),
        "constant length 1.07 % of the domain, two sets (30 and 120 deg, kappa 10)",
    ),
    # Near percolation a trace makes ~4.7 edges: 2.1e4 traces for 1e5 edges.
    "constant sparse 1e5": (
        lambda: fn.random_dfn([uniform(crossing_intensity(4, 0.0173), 0.0173)], UNIT_SQUARE, seed=2),
        "constant length, uniform orientations, 4 crossings per trace (near percolation)",
    ),
    "constant sparse 1e6": (
        lambda: fn.random_dfn([uniform(crossing_intensity(4, 0.0055), 0.0055)], UNIT_SQUARE, seed=3),
        "constant length, uniform orientations, 4 crossings per trace (near percolation)",
    ),
    "constant dense 1e6": (
        lambda: fn.random_dfn([uniform(crossing_intensity(48, 0.061), 0.061)], UNIT_SQUARE, seed=4),
        "constant length, uniform orientations, 48 crossings per trace",
    ),
    "power law 1e5": (
        lambda: fn.random_dfn([uniform(400, 0.0025, length_distribution="powerlaw", length_max=1.0, exponent=2.5)],
                              UNIT_SQUARE, seed=5),
        "power-law lengths, exponent 2.5, l_min 0.25 %, uniform orientations",
    ),
    "power law 1e6": (
        lambda: fn.random_dfn([uniform(1150, 0.0025, length_distribution="powerlaw", length_max=1.0, exponent=2.5)],
                              UNIT_SQUARE, seed=1),
        "power-law lengths, exponent 2.5, l_min 0.25 %, uniform orientations",
    ),
    "lognormal 1e6": (
        lambda: fn.random_dfn([uniform(900, 0.01, length_distribution="lognormal", length_std=0.01)],
                              UNIT_SQUARE, seed=6),
        "lognormal lengths, mean 1 % of the domain, standard deviation 1 %, uniform orientations",
    ),
    "Voronoi 1e6 blocks": (
        lambda: fn.voronoi_joints(1.0, 1.0, blocks=1_000_000, aperture=2e-5, seed=1),
        "Voronoi joints of 1e6 blocks",
    ),
}


def spanning_part(net):
    """The network cut to its components that touch both the left and the right side
    (dead ends kept): every node then has a path to a pressure boundary."""
    net = net.boundary_sets(tol=1e-9)
    e, n = net.edges, net.n_nodes
    graph = sp.csr_matrix((np.ones(len(e), dtype=np.int8), (e[:, 0], e[:, 1])), shape=(n, n))
    _, label = csgraph.connected_components(graph, directed=False)
    touches = [np.zeros(label.max() + 1, dtype=bool) for _ in range(2)]
    touches[0][label[net.node_sets["left"]]] = True
    touches[1][label[net.node_sets["right"]]] = True
    spanning = touches[0] & touches[1]
    return net.subnetwork(spanning[label[e[:, 0]]]).boundary_sets(tol=1e-9)


def solved_unknowns(net):
    """Unknowns left in the linear system (dead ends peeled, pressure nodes removed)."""
    solve_module = sys.modules["fracnet.solve"]
    fixed = np.zeros(net.n_nodes, dtype=bool)
    fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
    _, in_system = solve_module._system_nodes(net, fixed)
    return int(np.sum(in_system & ~fixed))


def built_network(name, keep_dir):
    """``(path, network, build seconds, reused)``: from ``keep_dir`` when it has it."""
    make, _ = FAMILIES[name]
    stem = name.replace(" ", "_")
    folder = keep_dir or tempfile.mkdtemp()
    path, info = os.path.join(folder, stem + ".npz"), os.path.join(folder, stem + ".json")
    if keep_dir and os.path.exists(path) and os.path.exists(info):
        with open(info) as f:
            build = json.load(f)["build_seconds"]
        return path, load_network(path).boundary_sets(tol=1e-9), build, True
    t = time.perf_counter()
    net = make()
    build = time.perf_counter() - t
    net = spanning_part(net)
    save_network(net, path)
    with open(info, "w") as f:
        json.dump(dict(build_seconds=build, n_nodes=net.n_nodes, n_edges=net.n_edges), f)
    return path, net, build, False


def solve_cpu_seconds(net, solver="auto"):
    """CPU seconds of one ``fracnet.solve`` in this process: on one thread the work
    done, whatever else loads the machine (the wall time waits for the cores)."""
    t = time.process_time()
    fn.solve(net, {"left": 1e5, "right": 0.0}, solver=solver)
    return time.process_time() - t


def cli_solve(path, solver="auto"):
    head = [sys.executable, "-c", WITHOUT_CHOLMOD] if NO_CHOLMOD else [sys.executable, "-m", "fracnet"]
    out = subprocess.run(
        head + ["solve", path, "--solver", solver, "--json"],
        capture_output=True, text=True, check=True,
    )
    return json.loads(out.stdout)


def openpnm_solve(python, path):
    out = subprocess.run([python, os.path.join(HERE, "openpnm_compare.py"), path], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip().splitlines()[-1])
    return json.loads(out.stdout[out.stdout.index("{"):])


def steady_table(names, keep_dir, repeat, openpnm_python, solvers):
    from fracnet.direct import default_backend

    # "auto" depends on it: CHOLMOD (optional) moves dense DFNs to the direct solver.
    print(f"\nfracnet's direct backend: {default_backend()}; load {os.getloadavg()[0]:.1f}")
    print(
        f"\n{'family':22s} {'edges':>8s} {'nodes':>8s} {'solved':>8s} {'build s':>8s} | {'fracnet auto':>20s} "
        f"{'us/node':>7s} {'cpu s':>6s} | {'OpenPNM s':>9s} {'ratio':>5s} {'range':>9s} {'cpu s':>6s} {'ratio':>5s}"
        + "".join(f" | {s + ' s':>9s}" for s in solvers),
        flush=True,
    )
    for name in names:
        path, net, build, reused = built_network(name, keep_dir)
        solved = solved_unknowns(net)
        runs, peers = [], []
        for _ in range(repeat):  # interleaved, so that both see the same load
            runs.append(cli_solve(path))
            if openpnm_python:
                peers.append(openpnm_solve(openpnm_python, path))
        best = min(runs, key=lambda r: r["seconds"]["total"])
        cpu = solve_cpu_seconds(net)
        total = best["seconds"]["total"]
        q_rel = None
        line = (
            f"{name:22s} {net.n_edges:8d} {net.n_nodes:8d} {solved:8d} {build:7.1f}{'*' if reused else ' '} | "
            f"{best['solver']:>6s} {best['iterations']:3d} it {total:6.2f} s {total / net.n_nodes * 1e6:7.2f} "
            f"{cpu:6.2f} | "
        )
        if peers:
            ratios = [p["run_seconds"] / r["seconds"]["total"] for r, p in zip(runs, peers)]
            peer = min(p["run_seconds"] for p in peers)
            q_rel = abs(peers[0]["Q_in"] - best["Q_in"]) / abs(best["Q_in"])
            peer_cpu = min(p["run_cpu_seconds"] for p in peers)
            line += (f"{peer:9.2f} {peer / total:5.1f} {min(ratios):4.1f}-{max(ratios):<4.1f} "
                     f"{peer_cpu:6.2f} {peer_cpu / cpu:5.1f}")
        else:
            line += f"{'-':>9s} {'-':>5s} {'-':>9s} {'-':>6s} {'-':>5s}"
        for solver in solvers:
            other = min((cli_solve(path, solver) for _ in range(repeat)), key=lambda r: r["seconds"]["total"])
            line += f" | {other['seconds']['total']:9.2f}"
        if q_rel is not None:
            line += f" | Q_in differs by {q_rel:.1e}"
        print(line, flush=True)
    print("(* build time recorded when the kept file was made)")


def random_traces(n, crossings_per_trace, rng):
    """``n`` traces of one length and uniform orientation, clipped to the unit square."""
    length = np.sqrt(crossings_per_trace * np.pi / (2.0 * n))
    centre = rng.random((n, 2))
    angle = rng.random(n) * np.pi
    half = 0.5 * length * np.column_stack([np.cos(angle), np.sin(angle)])
    a, b, inside = _clip_to_box(centre - half, centre + half, (0, 1, 0, 1))
    return a[inside], b[inside]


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
    parser.add_argument("--families", default="all", help=f"comma-separated names from {list(FAMILIES)}, or all")
    parser.add_argument("--keep", help="folder to keep the network files in and reuse them from")
    parser.add_argument("--also", default="", help="comma-separated solvers (direct, amg) to time as well")
    parser.add_argument("--segments", type=int, default=100_000, help="traces for the splitting benchmark")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--openpnm-python", help="a Python with OpenPNM 3.6 installed, for the comparison")
    parser.add_argument("--no-segments", action="store_true")
    parser.add_argument("--no-transient", action="store_true")
    parser.add_argument("--no-cholmod", action="store_true", help="hide scikit-sparse (a plain install)")
    args = parser.parse_args()
    names = list(FAMILIES) if args.families == "all" else [s.strip() for s in args.families.split(",")]
    unknown = [n for n in names if n not in FAMILIES]
    if unknown:
        parser.error(f"unknown families {unknown}; known: {list(FAMILIES)}")
    if args.keep:
        os.makedirs(args.keep, exist_ok=True)
    rng = np.random.default_rng(0)

    # 1. Splitting 1e5 random traces at their crossings (each crosses ~4 others).
    if not args.no_segments:
        a, b = random_traces(args.segments, 4.0, rng)
        times = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            net = segments_to_network(a, b, 1e-4, domain=(0, 1, 0, 1))
            times.append(time.perf_counter() - t)
        print(f"segments_to_network      {len(a)} traces -> {net.n_nodes} nodes, {net.n_edges} edges in "
              f"{min(times):.2f} s (best of {args.repeat})", flush=True)

    # 2. Steady solves, every family, against OpenPNM.
    steady_table(names, args.keep, args.repeat, args.openpnm_python, [s for s in args.also.split(",") if s])

    # 3. Repeated transient steps on a fixed network.  dt = 1e-5 s is ~1/3 of the
    #    diffusion time of one joint (aperture 2e-5 m, length ~5e-4 m, water).
    if not args.no_transient:
        small = fn.voronoi_joints(1.0, 1.0, blocks=100_000, aperture=2e-5, seed=1)
        transient("Voronoi 1e5", small, "direct", 1e-5)
        transient("Voronoi 1e5", small, "amg", 1e-5)
        if "Voronoi 1e6 blocks" in names:
            _, vor, _, _ = built_network("Voronoi 1e6 blocks", args.keep)
            transient("Voronoi 1e6", vor, "amg", 1e-5)
            transient("Voronoi 1e6", vor, "auto", 1e-5)


if __name__ == "__main__":
    main()
