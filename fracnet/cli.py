"""Command line of fracnet: ``python -m fracnet {voronoi, solve, dfn, verify}``.

The JSON field names are a stable interface (other tools and the tutorials read them).
Bad input gives a one-line message on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from fracrock.commandline import ArgumentParser, number, positive, require_memory, run_command, seed

from .generators import FractureSet, random_dfn, voronoi_joints
from .io import check_output_path, load_network, save_network
from .laws import Fluid
from .memory import reuse_freed_memory, small_pages
from .solve import solve

_SIDES = {"x": ("left", "right"), "y": ("bottom", "top")}

#: Peak memory of ``voronoi`` (generation and solve) per Voronoi block, bytes.  Measured
#: with ``/usr/bin/time -f %M python -m fracnet voronoi --blocks N``: 87 MB at 2,000
#: blocks, 176 MB at 80,000, 470 MB at 400,000, a slope of 1.0-1.2 kB per block; 1.6 kB
#: leaves a margin for other numpy/scipy versions.  Used to refuse, before any work, a
#: sample that cannot fit in memory (10^8 blocks: about 150 GB).
VORONOI_BYTES_PER_BLOCK = 1600


def _check_flow_options(args) -> None:
    """The options every flow command shares: a non-zero pressure difference, a positive
    viscosity and (voronoi) a positive aperture and sample size."""
    if not (args.dp != 0 and math.isfinite(args.dp)):
        raise ValueError(f"--dp must be non-zero and finite (it drives the flow), got {number(args.dp)} Pa")
    positive("--viscosity", args.viscosity, "Pa s")
    if hasattr(args, "aperture"):
        positive("--aperture", args.aperture, "m")
    if hasattr(args, "size"):
        for name, value in zip(("W", "H"), args.size):
            positive(f"--size {name}", value, "m")


def _check_voronoi_memory(args) -> None:
    """Refuse, before any work, a Voronoi sample too large for the memory available."""
    width, height = args.size
    if args.blocks is not None:
        blocks = args.blocks
    elif args.block_size > 0:
        blocks = round(width * height / args.block_size**2)  # as voronoi_joints counts them
    else:
        return  # voronoi_joints reports the bad block size
    require_memory(blocks * VORONOI_BYTES_PER_BLOCK, f"a sample of {blocks:,} Voronoi blocks",
                   "use fewer --blocks (or a larger --block-size)")


def _flow_length_and_section(bounds, direction):
    xmin, xmax, ymin, ymax = bounds
    return (xmax - xmin, ymax - ymin) if direction == "x" else (ymax - ymin, xmax - xmin)


def cmd_voronoi(args) -> dict:
    width, height = args.size
    _check_flow_options(args)
    if args.realizations < 1:
        raise ValueError(f"--realizations must be at least 1, got {args.realizations}")
    _check_voronoi_memory(args)
    seeds = np.random.SeedSequence(args.seed).spawn(args.realizations)
    inlet, outlet = _SIDES[args.direction]
    fluid = Fluid(viscosity=args.viscosity)
    q, k, n_nodes, n_edges, balance = [], [], [], [], []
    for child in seeds:
        net = voronoi_joints(
            width, height, blocks=args.blocks, block_size=args.block_size,
            aperture=args.aperture, relaxation=args.relaxation, seed=np.random.default_rng(child),
        )
        r = solve(net, {inlet: args.dp, outlet: 0.0}, fluid=fluid)
        length, section = _flow_length_and_section(net.bounds, args.direction)
        q.append(r.boundary_inflow[inlet])
        k.append(r.boundary_inflow[inlet] * args.viscosity * length / (section * args.dp))
        n_nodes.append(net.n_nodes)
        n_edges.append(net.n_edges)
        balance.append(r.balance)
    return dict(
        Q=q,
        Q_mean=float(np.mean(q)),
        Q_std=float(np.std(q, ddof=1)) if len(q) > 1 else 0.0,
        k_mean=float(np.mean(k)),
        n_nodes=int(round(np.mean(n_nodes))),
        n_edges=int(round(np.mean(n_edges))),
        n_nodes_each=n_nodes,
        n_edges_each=n_edges,
        balance_max=float(max(balance)),
    )


def cmd_solve(args) -> dict:
    _check_flow_options(args)
    # Reading a large file allocates large arrays, as the solve does (fracnet.memory);
    # numpy asks for huge pages only from 4 MiB, so a small file is read as before.
    with small_pages():
        net = load_network(args.file).boundary_sets(tol=1e-9)
    inlet, outlet = _SIDES[args.direction]
    r = solve(net, {inlet: args.dp, outlet: 0.0}, fluid=Fluid(viscosity=args.viscosity), solver=args.solver)
    import resource

    return dict(
        Q_in=r.boundary_inflow[inlet],
        Q_out=-r.boundary_inflow[outlet],
        balance=r.balance,
        local_balance=r.local_balance,
        converged=r.converged,
        refinements=r.refinements,
        n_nodes=net.n_nodes,
        n_edges=net.n_edges,
        n_isolated=r.n_isolated,
        solver=r.solver,
        iterations=r.iterations,
        seconds={key: r.seconds[key] for key in ("assemble", "setup", "solve", "total")},
        peak_memory_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    )


def _parse_set(text: str) -> FractureSet:
    """``key=value,key=value`` with FractureSet's field names, e.g.
    ``intensity=20,length=0.05,length_distribution=powerlaw,length_max=1,orientation=30``."""
    fields = {}
    for item in filter(None, text.split(",")):
        if "=" not in item:
            raise ValueError(f"--set item {item!r} is not key=value")
        key, value = item.split("=", 1)
        key = key.strip()
        if key not in FractureSet.__dataclass_fields__:
            raise ValueError(f"--set has unknown field {key!r}; known: {sorted(FractureSet.__dataclass_fields__)}")
        if key == "length_distribution":
            fields[key] = value.strip()
        else:
            try:
                fields[key] = float(value)
            except ValueError:
                raise ValueError(f"--set {key}={value.strip()!r} is not a number") from None
    return FractureSet(**fields)


def cmd_dfn(args) -> dict:
    width, height = args.size
    check_output_path(args.output)  # before generating: a bad path should not cost a run
    specs = args.set or ["intensity=40,length=0.1,orientation=30,kappa=10", "intensity=40,length=0.1,orientation=120,kappa=10"]
    sets = [_parse_set(s) for s in specs]
    net = random_dfn(sets, (0.0, width, 0.0, height), seed=args.seed, backbone=args.backbone)
    save_network(net, args.output)
    return dict(file=args.output, n_nodes=net.n_nodes, n_edges=net.n_edges, sets=len(sets))


def cmd_verify(args) -> int:
    from .verification import cases, report

    return report(cases(), args.json)


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(prog="fracnet", description="Flow in fracture networks (cubic law on graphs), SI units.")
    sub = parser.add_subparsers(dest="command", required=True)

    v = sub.add_parser("voronoi", help="flow across seeded Voronoi joint networks")
    v.add_argument("--size", nargs=2, type=float, metavar=("W", "H"), default=(0.1, 0.1), help="sample size, m")
    group = v.add_mutually_exclusive_group(required=True)
    group.add_argument("--blocks", type=int, help="number of Voronoi blocks N")
    group.add_argument("--block-size", type=float, help="mean block size l_a, m")
    v.add_argument("--aperture", type=float, default=2e-5, help="joint aperture, m")
    v.add_argument("--dp", type=float, default=2e5, help="pressure difference across the sample, Pa")
    v.add_argument("--viscosity", type=float, default=1e-3, help="fluid viscosity, Pa s")
    v.add_argument("--direction", choices=("x", "y"), default="x")
    v.add_argument("--seed", type=seed, default=0)
    v.add_argument("--realizations", type=int, default=1)
    v.add_argument("--relaxation", type=int, default=2, help="Lloyd iterations regularising the blocks")
    v.add_argument("--json", action="store_true")

    s = sub.add_parser("solve", help="solve flow across a network file (.npz or a meshio line mesh)",
                       description="Solve flow across a network file (.npz or a meshio line mesh).  Run as a "
                       "program, it keeps freed memory for reuse (glibc): fewer page faults, peak memory "
                       "about 10 % higher (Voronoi 1e6 blocks: 970 -> 1080 MB).")
    s.add_argument("file")
    s.add_argument("--direction", choices=("x", "y"), default="x")
    s.add_argument("--dp", type=float, default=1e5, help="inlet pressure (outlet 0), Pa")
    s.add_argument("--viscosity", type=float, default=1e-3, help="Pa s")
    s.add_argument("--solver", choices=("auto", "direct", "amg"), default="auto")
    s.add_argument("--json", action="store_true")

    d = sub.add_parser("dfn", help="generate a random DFN and save it")
    d.add_argument("--size", nargs=2, type=float, metavar=("W", "H"), default=(1.0, 1.0), help="domain, m")
    d.add_argument("--set", action="append", help="a fracture set as key=value,... (FractureSet fields); repeat for more")
    d.add_argument("--seed", type=seed, default=0)
    d.add_argument("--backbone", action="store_true", help="keep only the flowing backbone")
    d.add_argument("-o", "--output", required=True, help="output file: .npz or a meshio format (.vtu)")
    d.add_argument("--json", action="store_true")

    verify = sub.add_parser("verify", help="run fracnet's verification cases")
    verify.add_argument("--json", action="store_true")
    return parser


def main(argv=None) -> int:
    """Run one command; ``argv`` defaults to the process's own arguments (``sys.argv``).

    With ``argv`` not given (``python -m fracnet``, the ``fracnet`` program) the process
    is the command's and ends with it, so ``solve`` keeps freed memory for reuse
    (:func:`fracnet.memory.reuse_freed_memory`, process-wide and not undone).  Called
    with a list of arguments from Python (tests, a user's program), it leaves the
    caller's ``malloc`` settings alone.
    """
    args = build_parser().parse_args(argv)
    if argv is None and args.command == "solve":
        # One solve, then the process exits: freed arrays are served again from the
        # process's memory rather than mapped and paged in afresh.
        reuse_freed_memory()

    def compute():
        if args.command == "verify":
            return cmd_verify(args)
        return {"voronoi": cmd_voronoi, "solve": cmd_solve, "dfn": cmd_dfn}[args.command](args)

    return run_command("fracnet", args.command, compute, args.json)
