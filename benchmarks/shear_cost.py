"""CPU cost of the rough-fracture direct shear (dem.lab.rough_shear) on one core, up to
paper 3's 34,222 discs.

    python benchmarks/shear_cost.py [--discs 400 1000] [--displacement 0.5e-3]
    python benchmarks/shear_cost.py --paper [--checkpoint /tmp/shear_paper] [--displacement 0.1e-3]

For each disc count (JRC 14.62, 1.9 MPa, 0.2 m/s, faces mismatched below the discs), CPU
seconds (``time.process_time``) of

* the specimen: the packing (:func:`dem.lab.specimens._packing`), then the bonds, the
  smooth joints and the stress release (the rest of :func:`rough_joint_specimen`);
* the normal loading (:func:`normal_load`, to 1.9 MPa and settled);
* the shear, per mm: :func:`direct_shear_test` on the loaded specimen (its own
  normal-load stage then settles within ten servo updates), as the CPU seconds of a
  step times the steps of a mm, ``1 mm / (v dt)``, with microseconds per disc-step.

``--paper`` runs the paper-size specimen: ``n = 35,000`` (the packing draws 34,982 discs
of 0.107-0.177 mm, paper 3's 0.11-0.183 mm; the loose grains the specimen drops leave
about 34,000) and a short shear (0.1 mm by default, after the normal loading).  With
``--checkpoint PREFIX`` the specimen and the loaded specimen are pickled to
``PREFIX-specimen.pkl`` and ``PREFIX-loaded.pkl`` with the CPU seconds they took: a
second invocation after a kill starts from the last one written (and reports the
seconds measured when it was made).  These are this benchmark's own files (pickle: load
only files you wrote).

Measured (one core, load 7-10 on two shared cores, Dec 2026): 382 / 930 / 3879 / 9642
discs 4.7 / 15.4 / 146 / 660 s CPU per mm (0.130 / 0.111 / 0.127 / 0.145 us per
disc-step); the paper size, 33,570 discs: specimen 301 s (packing 285, bonds + joints +
release 16), normal loading 305 s (40,300 steps, 0.225 us per disc-step), shear
6762 s CPU per mm = 1.88 h (880,439 steps per mm, 0.229 us per disc-step, from
0.05 mm), against 1.22 h extrapolated by ``N^1.5`` from 9642 discs: a step costs 1.6
times more per disc at 33,570 (its arrays no longer fit the caches).

The extrapolation printed beside each count: the cost of a step grows as the disc count
``N`` and the steps per mm as ``1 / dt ~ 1 / r ~ sqrt(N)`` (the box's size fixed), so the
cost per mm as ``N^1.5``: an estimate, compared with the measured paper-size figure.
"""

from __future__ import annotations

import argparse
import os
import pickle
import time

from dem.lab.rough_shear import PAPER3_JRC, coarse_material, direct_shear_test, normal_load, rough_joint_specimen
from dem.lab.specimens import _packing
from dem.materials import GRANITE
from dem.simulation import set_threads

PAPER_DISCS = 34_222
#: ``n`` of :func:`rough_joint_specimen` for the paper-size run (see the module).
PAPER_N = 35_000
NORMAL_STRESS = 1.9e6


def _save(path, payload):
    """Pickle ``payload`` to ``path`` through a temporary file (a kill mid-write leaves
    the previous file whole)."""
    with open(path + ".tmp", "wb") as f:
        pickle.dump(payload, f, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(path + ".tmp", path)


def _load(path):
    with open(path, "rb") as f:
        return pickle.load(f)


def warm_up() -> None:
    """Load every kernel the test runs (packing, bonds, smooth joints) from numba's cache
    with a small specimen, so that no count's first figure carries it."""
    spec = rough_joint_specimen(jrc=PAPER3_JRC, n=400, seed=1)
    direct_shear_test(spec, NORMAL_STRESS, 1e-6, records=2)


def build_specimen(n: int, seed: int = 0) -> dict:
    """The specimen of about ``n`` discs and the CPU seconds of its packing and of the
    rest (bonds, joints, release)."""
    cpu = time.process_time()
    # The same arguments as rough_joint_specimen's call: it finds the packing cached.
    mat = coarse_material(GRANITE, n, 0.070, 0.038)
    _packing(mat, 0.070, 0.038, seed, 1.0)
    packing = time.process_time() - cpu
    cpu = time.process_time()
    spec = rough_joint_specimen(jrc=PAPER3_JRC, n=n, seed=seed)
    rest = time.process_time() - cpu
    return dict(spec=spec, packing=packing, bonding=rest)


def measure(n: int, displacement: float, checkpoint: str | None = None, records: int = 3) -> dict:
    """Specimen, normal loading and shear of about ``n`` discs; CPU seconds of each."""
    spec_file = loaded_file = None
    if checkpoint:
        spec_file, loaded_file = f"{checkpoint}-specimen.pkl", f"{checkpoint}-loaded.pkl"
    if loaded_file and os.path.exists(loaded_file):
        state = _load(loaded_file)
        print(f"resumed from {loaded_file}", flush=True)
    else:
        if spec_file and os.path.exists(spec_file):
            state = _load(spec_file)
            print(f"resumed from {spec_file}", flush=True)
        else:
            state = build_specimen(n)
            if spec_file:
                _save(spec_file, state)
        spec = state["spec"]
        print(f"{len(spec.sim.x)} discs (r {spec.material.r_min * 1e3:.3f}-"
              f"{spec.material.r_min * spec.material.radius_ratio * 1e3:.3f} mm, dt {spec.sim.dt:.3g} s): "
              f"packing {state['packing']:.1f} s CPU, bonds + joints + release {state['bonding']:.1f} s CPU",
              flush=True)
        cpu = time.process_time()
        state["load_steps"] = normal_load(spec, NORMAL_STRESS)
        state["loading"] = time.process_time() - cpu
        if loaded_file:
            _save(loaded_file, state)
    spec = state["spec"]
    discs = len(spec.sim.x)
    print(f"{discs} discs: normal loading to {NORMAL_STRESS / 1e6} MPa {state['loading']:.1f} s CPU, "
          f"{state['load_steps']} steps ({state['loading'] / state['load_steps'] / discs * 1e6:.3f} us per disc-step)",
          flush=True)
    wall = time.perf_counter()
    r = direct_shear_test(spec, NORMAL_STRESS, displacement, records=records)
    wall = time.perf_counter() - wall
    # Per mm: the cost of a step (joint-set and servo updates and records included) times
    # the steps of a mm at the shear speed, 1 mm / (v dt); r.steps also holds the few
    # hundred steps of the test's own normal-load stage, which settles at once.
    steps_per_mm = 1e-3 / (r.speed * spec.sim.dt)
    per_mm = r.seconds / r.steps * steps_per_mm
    out = dict(discs=discs, packing=state["packing"], bonding=state["bonding"], loading=state["loading"],
               load_steps=state["load_steps"], shear_per_mm=per_mm, steps_per_mm=steps_per_mm,
               us_per_disc_step=r.seconds / r.steps / discs * 1e6, shear_wall=wall, shear_cpu=r.seconds,
               displacement=displacement, dt=spec.sim.dt)
    print(f"{discs} discs: shear {displacement * 1e3:g} mm in {r.seconds:.1f} s CPU ({wall:.1f} s wall): "
          f"{per_mm:.1f} s CPU per mm ({steps_per_mm:.0f} steps per mm, {out['us_per_disc_step']:.3f} us per "
          f"disc-step); N^1.5 to {PAPER_DISCS} discs: {per_mm * (PAPER_DISCS / discs) ** 1.5 / 3600:.2f} h per mm",
          flush=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, nargs="+", default=[400, 1000], help="n of rough_joint_specimen")
    parser.add_argument("--displacement", type=float, default=None,
                        help="shear displacement, m (default 0.5e-3; 0.1e-3 with --paper)")
    parser.add_argument("--paper", action="store_true", help=f"the paper-size specimen (n = {PAPER_N})")
    parser.add_argument("--checkpoint", default=None, help="file prefix for the specimen's pickles")
    args = parser.parse_args(argv)
    set_threads(1)
    warm_up()
    counts = [PAPER_N] if args.paper else args.discs
    displacement = args.displacement or (0.1e-3 if args.paper else 0.5e-3)
    for n in counts:
        measure(n, displacement, checkpoint=args.checkpoint)
    os.system("uptime")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
