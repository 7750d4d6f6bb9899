"""Command line: ``python -m dem bench granular|bonded``, ``impact`` and ``lab uniaxial|brazilian|biaxial``."""

from __future__ import annotations

from dataclasses import asdict

from fracrock.commandline import ArgumentParser, run_command, seed


def build_parser():
    p = ArgumentParser(prog="dem", description="2D disc DEM (SI units).")
    sub = p.add_subparsers(dest="command", required=True)
    bench = sub.add_parser("bench", help="standard benchmarks")
    bench_sub = bench.add_subparsers(dest="case", required=True)
    g = bench_sub.add_parser("granular", help="settled bed under gravity (dem.bench)")
    g.add_argument("--packing", help="packing file (.npz, or text: '# W H' then 'x y r' per disc, m); "
                   "default the bundled 10,000-disc bed")
    g.add_argument("--steps", type=int, default=1000)
    g.add_argument("--tile", type=int, default=1, help="copies side by side (10: 1e5 discs, 100: 1e6)")
    g.add_argument("--threads", type=int, default=None,
                   help="kernel threads (default: all cores; the result is the same bits for any count)")
    g.add_argument("--json", action="store_true")
    b = bench_sub.add_parser("bonded", help="bonded coal sample (paper 2) under uniaxial compression")
    b.add_argument("--n", type=int, default=10_000, help="about this many discs")
    b.add_argument("--steps", type=int, default=1000)
    b.add_argument("--seed", type=seed, default=0)
    b.add_argument("--json", action="store_true")
    i = sub.add_parser("impact", help="two equal discs in head-on collision")
    i.add_argument("--damping-ratio", type=float, default=0.3)
    i.add_argument("--json", action="store_true")
    lab = sub.add_parser("lab", help="virtual lab test of a bonded specimen of a preset material")
    lab.add_argument("test", choices=("uniaxial", "brazilian", "biaxial"))
    lab.add_argument("--preset", default="coal",
                     help="coal (paper 2), granite (paper 3), limestone (paper 4): granite and limestone calibrated "
                          "by this code to their papers' lab figures; granite-paper, limestone-paper: the "
                          "papers' own parameters (see dem.materials)")
    lab.add_argument("--n", type=int, help="about this many discs in the specimen (default: the paper's)")
    lab.add_argument("--fast", action="store_true", help="600 discs and 3x faster platens (see dem.materials)")
    lab.add_argument("--seed", type=seed, default=0)
    lab.add_argument("--confining-stress", type=float, help="biaxial confinement, Pa")
    lab.add_argument("--json", action="store_true")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def compute():
        if args.command == "lab":
            from .lab import run_lab_test

            return run_lab_test(args.test, args.preset, n=args.n, fast=args.fast, seed=args.seed,
                                confining_stress=args.confining_stress)
        if args.command == "bench" and args.case == "bonded":
            from .bench import bonded_benchmark

            if args.steps < 1:
                raise ValueError("--steps must be at least 1")
            return bonded_benchmark(args.n, args.steps, args.seed)
        if args.command == "bench":
            from .bench import STANDARD_PACKING, granular_benchmark

            if args.steps < 1 or args.tile < 1:
                raise ValueError("--steps and --tile must be at least 1")
            return granular_benchmark(args.packing or STANDARD_PACKING, args.steps, args.tile, args.threads)
        from .impact import two_disc_impact

        return asdict(two_disc_impact(args.damping_ratio))

    return run_command("dem", args.command, compute, args.json)
