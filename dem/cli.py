"""Command line: ``python -m dem bench granular|bonded``, ``impact``, ``lab uniaxial|brazilian|biaxial``,
``injection`` (hydraulic fracturing, :mod:`dem.lab.injection`), ``hollow-cylinder`` (paper 4,
:mod:`dem.lab.hollow`) and ``shear`` (direct shear of a rough fracture, :mod:`dem.lab.rough_shear`)."""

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
    inj = sub.add_parser("injection", help="hydraulic fracturing: injection into a borehole (paper 2, dem.fluid)",
                         description="Prints breakdown_pressure (Pa: the peak before the first drop, the wall's first "
                                     "bond) and propagation_pressure (Pa: the highest pressure after it while the "
                                     "fracture grows, until it reaches the outline or the well drains), their times, the fracture's "
                                     "half-length and angle, crack and network counts, the fluid ledger "
                                     "(dem.lab.injection.injection_summary).")
    inj.add_argument("--preset", default="coal", help="material preset (coal: paper 2)")
    inj.add_argument("--size", type=float, nargs="+", default=[50.0], metavar="L",
                     help="side of the square sample, or its width and height, m (paper: 50; field model: 150 75)")
    inj.add_argument("--discs", type=int, help="about this many discs (default: the paper's radii, ~2100 at 50 m)")
    inj.add_argument("--s1", type=float, required=True, help="in-situ stress along x, Pa, compression positive")
    inj.add_argument("--s2", type=float, required=True, help="in-situ stress along y, Pa, compression positive")
    inj.add_argument("--pore-pressure", type=float, required=True, help="initial pore pressure P0, Pa")
    inj.add_argument("--tensile-strength", type=float, help="macroscopic tensile strength, Pa (scales the bonds)")
    inj.add_argument("--rate", type=float, required=True, help="injection rate, m^3/h per m of thickness (paper: 8.676)")
    inj.add_argument("--time", type=float, required=True, help="injection time, s (paper: 400)")
    inj.add_argument("--time-scale", type=float, default=100.0,
                     help="run S times faster with rate x S and viscosity / S (default 100, see dem.lab.injection)")
    inj.add_argument("--propagation-time-scale", type=float, default=None, metavar="S'",
                     help="a smaller time scale S' from breakdown until the fracture reaches the outline or the "
                          "well drains (33: the propagation pressure converged at about S's cost; default: S "
                          "throughout)")
    inj.add_argument("--well-radius", type=float, default=None, metavar="M",
                     help="radius of the borehole drilled at the centre, m (default two mean disc radii); 0: a point "
                          "well, the pore that holds the centre, no disc taken out")
    inj.add_argument("--stop-after-breakdown", type=float, default=None, metavar="S",
                     help="end the run S field seconds after the breakdown drop (the breakdown pressure and time "
                          "are the full run's to the bit; the half-length, angle and cracks are then the stop's); "
                          "default: run the whole --time")
    inj.add_argument("--seed", type=seed, default=0)
    inj.add_argument("--fast", action="store_true", help="a small model (300 discs), under 30 s")
    inj.add_argument("--save", help="write the domain network at breakdown (.npz) and VTU files beside it")
    inj.add_argument("--json", action="store_true")
    sh = sub.add_parser("shear", help="direct shear of a rough granite fracture (paper 3, dem.lab.rough_shear)")
    trace = sh.add_mutually_exclusive_group()
    trace.add_argument("--jrc", type=float, help="JRC of a synthetic self-affine trace, 0-20 (0: planar; default 10)")
    trace.add_argument("--profile", help="measured trace, a two-column text file 'x y' (m, see --profile-scale)")
    sh.add_argument("--profile-scale", type=float, default=1.0, help="metres per file unit (1e-3 for mm)")
    sh.add_argument("--normal-stress", type=float, required=True, help="normal stress held on the fracture, Pa")
    sh.add_argument("--displacement", type=float, required=True, help="shear displacement, m")
    sh.add_argument("--discs", type=int, help="about this many discs (default 1000: the granite preset's calibration)")
    sh.add_argument("--joint-friction", type=float, default=0.6, help="smooth-joint friction coefficient")
    sh.add_argument("--dilation", type=float, default=0.0, help="smooth-joint dilation angle, degrees")
    sh.add_argument("--speed", type=float, default=0.2, help="shear speed, m/s (paper 3: 0.2)")
    sh.add_argument("--records", type=int, default=40, help="records along the displacement")
    sh.add_argument("--preset", default="granite", help="material preset of the blocks")
    sh.add_argument("--fast", action="store_true", help="400 discs (under 60 s of CPU for a few mm)")
    sh.add_argument("--faces", choices=("mismatched", "mated"), default="mismatched",
                    help="mismatched (default): each face with its own roughness below the disc size, so contact "
                         "grows with the normal stress; mated: every pair across the trace touches at zero load")
    sh.add_argument("--seed", type=seed, default=0)
    sh.add_argument("--band", type=float, default=None, metavar="M",
                    help="fine discs along the fracture, within M (m) beyond the trace's amplitude, coarse ones "
                         "elsewhere, graded between and mass-scaled (paper 3's 0.12-0.20 mm with the granite "
                         "presets; 2e-3 at JRC 14.62 on the 1000-disc specimen: 7145 discs, a packing of about "
                         "140 s CPU)")
    sh.add_argument("--band-r-min", type=float, default=None, metavar="M",
                    help="with --band: the band discs' smallest radius, m (default the preset's own, unscaled r_min: "
                         "0.12e-3 for granite; it works only where the coarse discs are coarser than that, e.g. not "
                         "for limestone at 1000 discs nor granite beyond about 28,000)")
    sh.add_argument("--profile-dx", type=float, default=None, metavar="M",
                    help="sample the synthetic trace of --jrc every M m (default Z2's 0.5e-3; same JRC and Z2). "
                         "A band's faces are mismatched only on a trace finer than the band discs' mean radius (about "
                         "0.16 mm for granite; e.g. 1e-4): "
                         "otherwise mated, with a warning")
    sh.add_argument("--closure-law", choices=("linear", "hyperbolic"), default="linear",
                    help="a pressing pair's hydraulic aperture: linear max(a0 - c, 0) (default) or hyperbolic "
                         "a0^2 / (a0 + c) (Bandis et al. 1983 with K_ni = k_n, V_m = a0); the permeability only")
    sh.add_argument("--slices", type=int, default=None,
                    help="shear N parallel slices of a rough surface of --jrc (each its own plane-strain test) and "
                         "solve the flow through their aperture map (dem.lab.slices); N times the cost")
    sh.add_argument("--coupled", action="store_true",
                    help="with --slices: one rigid upper block over the slices (one servo on their mean normal "
                         "stress, one normal and shear displacement) instead of N independent tests")
    sh.add_argument("--json", action="store_true")
    hol = sub.add_parser("hollow-cylinder", help="hollow cylinder failed by external fluid pressure (paper 4, dem.fluid)")
    hol.add_argument("--preset", default="limestone", help="material preset (limestone: paper 4)")
    hol.add_argument("--discs", type=int,
                     help="about this many discs in the annulus (default 2000: a wall ~13 discs thick; "
                          "0: the material's radii)")
    hol.add_argument("--fast", action="store_true",
                     help="the material's radii (~190 discs), a third of the steps per stage and a fast "
                          "uniaxial test for the UCS")
    hol.add_argument("--seed", type=seed, default=0)
    hol.add_argument("--jacketed", action="store_true",
                     help="load the outside through an impermeable jacket (no flow through the wall; "
                          "default: the paper's test, the fluid flows into the cavity)")
    hol.add_argument("--json", action="store_true")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def compute():
        if args.command == "shear" and args.slices is not None:
            from .lab.slices import slices_command

            given = [flag for flag, value in (("--band", args.band), ("--band-r-min", args.band_r_min),
                                              ("--profile-dx", args.profile_dx)) if value is not None]
            if args.closure_law != "linear":
                given.append("--closure-law")
            if given:
                raise ValueError(f"{', '.join(given)}: options of one trace's specimen, not of --slices "
                                 "(a rough surface cut into slices)")

            return slices_command(args.slices, args.jrc, args.profile, args.normal_stress, args.displacement,
                                  args.discs, args.joint_friction, args.dilation, args.speed, args.fast, args.seed,
                                  args.records, args.preset, args.faces, coupled=args.coupled)
        if args.command == "shear" and args.coupled:
            raise ValueError("--coupled couples the slices of --slices N: give --slices too")
        if args.command == "shear":
            from .lab.rough_shear import shear_command

            return shear_command(args.jrc, args.profile, args.normal_stress, args.displacement, args.discs,
                                 args.joint_friction, args.dilation, args.speed, args.fast, args.seed,
                                 args.records, args.preset, args.profile_scale, args.faces, band=args.band,
                                 band_r_min=args.band_r_min, profile_dx=args.profile_dx,
                                 closure_law=args.closure_law)
        if args.command == "injection":
            from .lab.injection import FAST_DISCS, injection_summary, injection_test, save_injection

            if args.rate <= 0:
                raise ValueError(f"--rate must be a positive injection rate (m^3/h), got {args.rate!r}")
            if args.discs is not None and args.fast:
                raise ValueError("--fast sets the disc count: give --fast or --discs, not both")
            if len(args.size) > 2:
                raise ValueError(f"--size takes one side or a width and a height (m), got {args.size!r}")
            result = injection_test(args.preset, size=tuple(args.size), n=FAST_DISCS if args.fast else args.discs,
                                    s1=args.s1, s2=args.s2, pore_pressure=args.pore_pressure,
                                    tensile_strength=args.tensile_strength, rate=args.rate / 3600.0,
                                    injection_time=args.time, seed=args.seed, time_scale=args.time_scale,
                                    propagation_time_scale=args.propagation_time_scale,
                                    well_radius=args.well_radius, stop_after_breakdown=args.stop_after_breakdown,
                                    keep=args.save is not None)
            summary = injection_summary(result)
            if args.save:
                summary["saved"] = save_injection(result, args.save)
            return summary
        if args.command == "hollow-cylinder":
            from .lab.hollow import hollow_cylinder_test, hollow_summary

            return hollow_summary(hollow_cylinder_test(args.preset, n=args.discs, fast=args.fast, seed=args.seed,
                                                       jacketed=args.jacketed))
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
