"""Calibrate the granite and limestone presets again and print what they reached.

    python benchmarks/calibrate_presets.py [--material limestone|granite] [--workers N] [--record FILE]

Each material starts from its paper's parameters (``dem.materials.LIMESTONE_PAPER``,
``GRANITE_PAPER``) and is calibrated by :func:`dem.lab.calibration.calibrate` (no fits: the
material's own parameters first, paper 2's slopes to steer) to its paper's figures:

* limestone: paper 4's uniaxial and Brazilian figures (E 34 GPa, nu 0.21, UCS 46 MPa,
  sigma_t 6 MPa), on a scaled sample of 700 discs and a 360-disc Brazilian disc (the
  paper's radii put about 1390 and 720 in them; since genesis installs its stress at
  any size the preset gives about the same figures there: benchmarks/preset_sizes.py);
* granite: paper 3 Table 5 (E 36.72 GPa, nu 0.226, UCS 184.91 MPa; no tensile target),
  on a scaled sample of 1000 discs: the paper's radii would put about 30,000 discs in
  the 38 x 76 mm sample.  Finer samples are stiffer, so the presets hold for samples of
  about these sizes.

Platens run ``rate`` times faster than the papers' (limestone 10x, granite 5x): the
samples then reach the peak in about 90 (limestone) and 80 (granite) wave transit times,
above the ~30 that keep a test quasi-static (see ``dem.materials``).

It prints, per material, the rounds, the table target / reached / miss, the calibrated
parameters as they stand in ``dem/materials.py`` and the seconds.  ``--record FILE``
keeps the finished lab tests, so a run that is interrupted resumes.
"""

from __future__ import annotations

import argparse
import os
import time

from dem.lab.calibration import calibrate
from dem.materials import GRANITE_PAPER, LIMESTONE_PAPER

#: What each preset was calibrated with (start, targets, sample, seeds, platen rate).
SETTINGS = {
    # Paper 4 gives no disc friction (0.5 assumed in LIMESTONE_PAPER) and its k_n/k_s
    # are PFC3D's: with them nu stays at 0.33 however low the contacts' k_n/k_s goes
    # (1, the floor).  Friction 1.0 and the bonds' k_n/k_s at the contacts' bring it to
    # 0.25 (measured on the 700-disc sample, seed 0, with round 1's moduli and strengths,
    # on packings whose walls had not reached the genesis stress; with the stress
    # installed, procedure 4, the calibration reaches nu 0.208 at kn/ks 1.42).
    "limestone": dict(start=LIMESTONE_PAPER.scaled(friction=1.0, bond_stiffness_ratio=1.0),
                      targets=dict(LIMESTONE_PAPER.model), n=700, n_brazilian=360,
                      seeds=(0,), rate=10.0, rounds=4),
    "granite": dict(start=GRANITE_PAPER, targets=dict(GRANITE_PAPER.lab), n=1000, n_brazilian=None,
                    seeds=(0,), rate=5.0, rounds=4),
}


def calibrate_preset(name: str, workers: int = 1, record=None):
    """Run the calibration of preset ``name``; the CalibrationResult and the seconds."""
    s = dict(SETTINGS[name])
    start = s.pop("start")
    targets = s.pop("targets")
    t0 = time.perf_counter()
    result = calibrate(start, targets, record=record, workers=workers, **s)
    return result, time.perf_counter() - t0


def preset_fields(result) -> str:
    """The calibrated fields as they are written in dem/materials.py (every digit: a
    bonded sample's failure is chaotic, and rounded parameters give other figures)."""
    m = result.material
    names = ("friction", "contact_modulus", "contact_stiffness_ratio", "bond_modulus", "bond_stiffness_ratio",
             "tensile_strength", "cohesion", "packing_modulus")
    return ",\n".join(f"{name}={getattr(m, name)!r}" for name in names)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--material", choices=sorted(SETTINGS), action="append",
                   help="which preset (repeatable; default both)")
    p.add_argument("--workers", type=int, default=1, help="dask workers for each round's tests (default 1)")
    p.add_argument("--record", help="record file of the lab tests (resume an interrupted run)")
    args = p.parse_args(argv)
    for name in args.material or sorted(SETTINGS):
        record = args.record and f"{os.path.splitext(args.record)[0]}_{name}.jsonl"
        result, seconds = calibrate_preset(name, args.workers, record)
        print(f"== {name}: {result.n} discs, seeds {list(result.seeds)}, platens x{result.rate:g}, "
              f"{args.workers} worker(s), {seconds:.0f} s")
        for i, round_ in enumerate(result.rounds):
            q, m = round_.parameters, round_.measured
            extra = f", sigma_t {m['tensile'] / 1e6:.2f} MPa" if "tensile" in m else ""
            print(f"round {i}: kn/ks {q['stiffness_ratio']:.3f}, E_c {q['contact_modulus'] / 1e9:.3f} GPa, "
                  f"sigma_b {q['bond_strength'] / 1e6:.2f} MPa -> E {m['E'] / 1e9:.2f} GPa, nu {m['nu']:.3f}, "
                  f"UCS {m['ucs'] / 1e6:.2f} MPa{extra}")
        print(result)
        print(preset_fields(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
