"""Calibration of a bonded-disc material to lab values: the procedure of tutorial 05.

A bonded-disc model has micro-parameters (contact modulus ``E_c``, stiffness ratio
``k_n/k_s``, bond normal strength ``sigma_b`` and the strength ratio
``r = tau_b / sigma_b``) and we want macro-properties (Young's modulus ``E``, Poisson's
ratio ``nu``, UCS ``sigma_c``, tensile strength ``sigma_t``).  :func:`calibrate` runs
virtual uniaxial (and Brazilian) tests and corrects the parameters by the measured
misses, in the order in which the properties depend on them:

* ``nu`` depends on ``k_n/k_s`` only: move ``ln(k_n/k_s)`` along the slope of
  ``nu`` against ``ln(k_n/k_s)``;
* ``E`` is proportional to ``E_c`` (a linear elastic assembly with every stiffness
  doubled is twice as stiff) times ``E/E_c = a + b ln(k_n/k_s)``: scale ``E_c`` by the
  miss and by the change of that factor when ``k_n/k_s`` moved;
* at a fixed ``r`` both strengths are proportional to ``sigma_b``: scale ``sigma_b``
  (and ``tau_b = r sigma_b``) by the UCS miss.

``r`` itself stays where it is: ``sigma_t / sigma_c`` moves little with it (tutorial 05
measures it; in PFC2D, by paper 2's regressions, it stays between 0.20 and 0.22), so a
tensile target is matched only as well as the model's own ``sigma_t / sigma_c`` allows,
and its miss is reported.

The slopes come either from the caller's own regressions (``fits``, e.g. tutorial 05's
sweeps) or, by default, from paper 2's PFC2D regressions
``E/E_c = 1.652 - 0.395 ln(k_n/k_s)`` and ``nu = 0.209 ln(k_n/k_s) + 0.111``; without
fits the first round runs the material's own parameters.  The contact and bond keep the
material's ratios of their moduli and of their stiffness ratios, and the packing stays
the one of the starting material (``packing_modulus``), so that the rounds differ by the
parameters, not by the packings.

``k_n/k_s`` stays within :data:`STIFFNESS_RATIO_RANGE` (1 to 8); a ``nu`` that needs
more is out of reach, and reported as a miss, as is anything else the rounds do not
reach (``converged=False``).

All tests of a round run as one :func:`dem.lab.lab_sweep`: with ``record`` they are kept
in a file (an interrupted calibration resumes), with ``workers`` > 1 they run on dask.
Units SI; stresses compression positive (Pa).  Example (the granite preset, ~20 s)::

    from dem.lab.calibration import calibrate
    from dem.materials import GRANITE_PAPER

    result = calibrate(GRANITE_PAPER, dict(E=36.72e9, nu=0.226, ucs=184.91e6), n=1000, rate=5)
    print(result)          # the best round's parameters; target / reached / miss
    result.material        # the calibrated Material; result.rounds: every round
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..materials import Material
from .run import FAST_RATE, lab_sweep

__all__ = ["calibrate", "CalibrationResult", "CalibrationRound", "trial_material", "miss", "PAPER2_FITS",
           "DEFAULT_TOLERANCE", "TARGET_KEYS"]

#: The properties a calibration can aim at: Young's modulus (Pa), Poisson's ratio,
#: uniaxial compressive strength (Pa), Brazilian tensile strength (Pa).
TARGET_KEYS = ("E", "nu", "ucs", "tensile")

#: Paper 2's PFC2D regressions against ``ln(k_n/k_s)``, as ``numpy.polyfit``
#: coefficients (slope, intercept): ``E/E_c`` and ``nu``.
PAPER2_FITS = dict(E=(-0.395, 1.652), nu=(0.209, 0.111))

#: Misses accepted by default: relative for E, UCS and sigma_t, absolute for nu.
DEFAULT_TOLERANCE = dict(E=0.05, nu=0.02, ucs=0.05, tensile=0.10)

#: Range of ``k_n/k_s`` the calibration may move in (below 1 the shear springs are
#: stiffer than the normal ones, which no rock calibration uses).
STIFFNESS_RATIO_RANGE = (1.0, 8.0)

_NAMES = dict(E="E (GPa)", nu="nu", ucs="UCS (MPa)", tensile="sigma_t (MPa)")
_SCALE = dict(E=1e-9, nu=1.0, ucs=1e-6, tensile=1e-6)


def miss(key: str, reached: float, target: float) -> float:
    """How far ``reached`` is from ``target``: relative (``reached/target - 1``) for
    moduli and strengths, absolute (``reached - target``) for Poisson's ratio."""
    return reached - target if key == "nu" else reached / target - 1.0


@dataclass(frozen=True)
class CalibrationRound:
    """One round: the parameters tried and the figures measured with them.

    ``parameters``: ``stiffness_ratio`` (contact ``k_n/k_s``), ``contact_modulus``
    (Pa), ``strength_ratio`` (``tau_b/sigma_b``), ``bond_strength`` (``sigma_b``, Pa).
    ``measured``: mean over the seeds of ``E`` (Pa), ``nu``, ``ucs`` (Pa) and, when a
    tensile target is set, ``tensile`` (Pa).  ``misses``: see :func:`miss`.
    """

    parameters: dict
    measured: dict
    misses: dict


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """What :func:`calibrate` found.

    ``material`` is the calibrated material (the best round's parameters, the starting
    material's platen speeds); ``rounds`` every round in order; ``converged`` whether
    every target with a tolerance was met; ``best`` the index of the round that met them
    or, if none did, of the one with the smallest sum of squared misses in units of the
    tolerances; ``misses`` and ``measured`` that round's (relative misses, absolute for nu).
    """

    material: Material
    targets: dict
    tolerance: dict
    rounds: tuple
    converged: bool
    best: int
    n: int
    seeds: tuple
    rate: float

    @property
    def misses(self) -> dict:
        return self.rounds[self.best].misses

    @property
    def measured(self) -> dict:
        return self.rounds[self.best].measured

    def table(self) -> str:
        """Target / reached / miss of the best round, one property a line."""
        lines = [f"{'':16s}{'target':>10s}{'reached':>10s}{'miss':>9s}{'tolerance':>11s}"]
        for key in TARGET_KEYS:
            if key not in self.targets:
                continue
            s = _SCALE[key]
            if key == "nu":
                m, t = f"{self.misses[key]:+.3f}", f"{self.tolerance[key]:.3f}" if key in self.tolerance else "-"
            else:
                m = f"{100 * self.misses[key]:+.1f} %"
                t = f"{100 * self.tolerance[key]:.0f} %" if key in self.tolerance else "-"
            lines.append(f"{_NAMES[key]:16s}{self.targets[key] * s:10.3f}{self.measured[key] * s:10.3f}{m:>9s}{t:>11s}")
        return "\n".join(lines)

    def __str__(self) -> str:
        state = "converged" if self.converged else "NOT converged"
        p = self.rounds[self.best].parameters
        return (f"CalibrationResult of {self.material.name}: {state} in round {self.best + 1} of {len(self.rounds)} "
                f"({self.n} discs, seeds {list(self.seeds)}, platens x{self.rate:g})\n"
                f"  kn/ks {p['stiffness_ratio']:.3f}, E_c {p['contact_modulus'] / 1e9:.3f} GPa, "
                f"tau_b/sigma_b {p['strength_ratio']:.3f}, sigma_b {p['bond_strength'] / 1e6:.3f} MPa\n"
                + self.table())


# ------------------------------------------------------------------ input checks
def _check_targets(targets) -> dict:
    if not isinstance(targets, dict) or not targets:
        raise ValueError(f"targets must be a non-empty dict with keys from {list(TARGET_KEYS)}, got {targets!r}")
    for key, value in targets.items():
        if key not in TARGET_KEYS:
            raise ValueError(f"unknown target {key!r}; expected keys from {list(TARGET_KEYS)}")
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"target {key} must be a positive number (Pa for E, ucs, tensile), got {value!r}")
        if key == "nu" and not value < 0.5:
            raise ValueError(f"target nu must be below 0.5, got {value!r}")
    return {k: float(v) for k, v in targets.items()}


def _check_tolerance(tolerance, targets) -> dict:
    if tolerance is None:
        return {k: DEFAULT_TOLERANCE[k] for k in targets}
    if not isinstance(tolerance, dict) or not tolerance:
        raise ValueError(f"tolerance must be a dict naming at least one target, got {tolerance!r}")
    for key, value in tolerance.items():
        if key not in TARGET_KEYS:
            raise ValueError(f"unknown tolerance key {key!r}; expected keys from {list(TARGET_KEYS)}")
        if key not in targets:
            raise ValueError(f"tolerance for {key!r} given, but no target {key!r}")
        if not (isinstance(value, (int, float)) and value > 0):
            raise ValueError(f"tolerance {key} must be positive, got {value!r}")
    return {k: float(v) for k, v in tolerance.items()}


def _check_fits(fits) -> dict:
    out = dict(PAPER2_FITS)
    if fits is None:
        return out
    for key, value in fits.items():
        if key not in ("E", "nu", "ucs"):
            raise ValueError(f"unknown fit {key!r}; expected 'E', 'nu' (slope, intercept against ln(kn/ks)) "
                             "or 'ucs' (sigma_c/sigma_b at the strength ratio)")
        if key == "ucs":
            if not (isinstance(value, (int, float)) and value > 0):
                raise ValueError(f"fit ucs (sigma_c / sigma_b) must be positive, got {value!r}")
            out[key] = float(value)
            continue
        if len(value) != 2 or not all(math.isfinite(float(c)) for c in value):
            raise ValueError(f"fit {key} must be (slope, intercept), got {value!r}")
        out[key] = (float(value[0]), float(value[1]))
    if out["nu"][0] <= 0:
        raise ValueError(f"fit nu must rise with ln(kn/ks) (slope > 0), got slope {out['nu'][0]!r}")
    return out


# ------------------------------------------------------------------ the procedure
def trial_material(material: Material, stiffness_ratio: float, contact_modulus: float, strength_ratio: float,
                   bond_strength: float) -> Material:
    """``material`` with the four calibrated parameters; the bond keeps the material's
    ratios ``bond_modulus / contact_modulus`` and of the two stiffness ratios, and the
    packing the material's (``packing_modulus``)."""
    packing = material.contact_modulus if material.packing_modulus is None else material.packing_modulus
    modulus_ratio = material.bond_modulus / material.contact_modulus
    ratio_ratio = material.bond_stiffness_ratio / material.contact_stiffness_ratio
    return material.scaled(packing_modulus=float(packing),
                           contact_modulus=float(contact_modulus), bond_modulus=float(modulus_ratio * contact_modulus),
                           contact_stiffness_ratio=float(stiffness_ratio),
                           bond_stiffness_ratio=float(ratio_ratio * stiffness_ratio),
                           tensile_strength=float(bond_strength), cohesion=float(strength_ratio * bond_strength))


def _first_guess(material, targets, fits, fitted, strength_ratio):
    """Parameters of the first round: the fits inverted where they were measured for
    this material (``fitted``), else the material's own."""
    kk = material.contact_stiffness_ratio
    e_c = material.contact_modulus
    sigma_b = material.tensile_strength
    if "nu" in targets and "nu" in fitted:
        slope, intercept = fits["nu"]
        kk = float(np.exp(np.clip((targets["nu"] - intercept) / slope, *np.log(STIFFNESS_RATIO_RANGE))))
    if "E" in targets and "E" in fitted:
        e_c = targets["E"] / float(np.polyval(fits["E"], np.log(kk)))
    if "ucs" in targets and "ucs" in fitted:
        sigma_b = targets["ucs"] / fits["ucs"]
    return kk, e_c, strength_ratio, sigma_b


def _measure(trial, targets, n, n_brazilian, seeds, rate, record, workers):
    """Mean figures over the seeds, all tests of the round in one sweep."""
    run = trial.scaled(rate=rate)
    tests = ("uniaxial", "brazilian") if "tensile" in targets else ("uniaxial",)
    jobs = [dict(test=test, material=run, n=n if test == "uniaxial" else n_brazilian, fast=False, seed=s)
            for test in tests for s in seeds]
    results = lab_sweep(jobs, record=record, workers=workers, progress=False).results
    uniaxial = [r for r in results if r["test"] == "uniaxial"]
    measured = {k: float(np.mean([r[k] for r in uniaxial])) for k in ("E", "nu", "ucs")}
    if "tensile" in targets:
        measured["tensile"] = float(np.mean([r["tensile_strength"] for r in results if r["test"] == "brazilian"]))
    return measured


def _correct(kk, e_c, sigma_b, targets, measured, fits):
    """The next round's parameters: each corrected by its measured miss."""
    new_kk = kk
    if "nu" in targets:
        new_kk = float(np.clip(kk * np.exp((targets["nu"] - measured["nu"]) / fits["nu"][0]), *STIFFNESS_RATIO_RANGE))
    if "E" in targets:
        # E = E_c (a + b ln kk): the miss, and the shift of (a + b ln kk) as kk moved.
        shift = np.polyval(fits["E"], np.log(kk)) / np.polyval(fits["E"], np.log(new_kk))
        e_c = e_c * targets["E"] / measured["E"] * float(shift)
    if "ucs" in targets:
        sigma_b = sigma_b * targets["ucs"] / measured["ucs"]
    elif "tensile" in targets:
        sigma_b = sigma_b * targets["tensile"] / measured["tensile"]
    return new_kk, e_c, sigma_b


def calibrate(material: Material, targets: dict, n: int = 600, n_brazilian: int | None = None,
              seeds=(0,), tolerance: dict | None = None, rounds: int = 5, rate: float = FAST_RATE,
              strength_ratio: float | None = None, fits: dict | None = None, record=None,
              workers: int | None = None) -> CalibrationResult:
    """Calibrate ``material``'s micro-parameters to lab ``targets`` by virtual lab tests.

    Parameters
    ----------
    material : Material
        The starting point (and everything that is not calibrated: disc sizes, density,
        friction, bond friction angle, samples).
    targets : dict
        Any of ``E`` (Pa), ``nu``, ``ucs`` (Pa), ``tensile`` (Pa, Brazilian).  A tensile
        target adds Brazilian tests and, at the fixed strength ratio, only corrects
        ``sigma_b`` when there is no UCS target.
    n, n_brazilian : int
        About this many discs in the uniaxial sample and the Brazilian disc (default: ``n``).
        Finer samples are stiffer: calibrate on the size you will use.
    seeds : sequence of int
        Packings averaged per round.
    tolerance : dict, optional
        Accepted misses (relative; absolute for nu) for the targets that must be met;
        default :data:`DEFAULT_TOLERANCE` for every target.  A target without a
        tolerance is measured and reported, but does not stop the rounds.
    rounds : int
        At most this many rounds of tests.
    rate : float
        Platens this many times faster than the material's (quasi-static while the
        platens take ~30 wave transit times to the peak, see :mod:`dem.materials`).
    strength_ratio : float, optional
        ``tau_b / sigma_b`` held through the calibration (default: the material's).
    fits : dict, optional
        This code's own regressions: ``E`` and ``nu`` as (slope, intercept) of ``E/E_c``
        and ``nu`` against ``ln(k_n/k_s)``, ``ucs`` as ``sigma_c/sigma_b`` at the
        strength ratio.  Given ones are inverted for the first guess; the slopes also
        steer the corrections.  Default: the material's own parameters first, paper 2's
        slopes (:data:`PAPER2_FITS`).
    record : path, optional
        Record file of :func:`dem.lab.lab_sweep` (resume).
    workers : int, optional
        dask workers for each round's tests (default: one after another here).

    Returns
    -------
    CalibrationResult
        The calibrated material, every round, ``converged`` and the misses.
    """
    if not isinstance(material, Material):
        raise ValueError(f"material must be a dem.materials.Material, got {type(material).__name__}")
    targets = _check_targets(targets)
    tolerance = _check_tolerance(tolerance, targets)
    if isinstance(rounds, bool) or not isinstance(rounds, (int, np.integer)) or rounds < 1:
        raise ValueError(f"rounds must be a whole number of at least 1, got {rounds!r}")
    for name, value in (("n", n), ("n_brazilian", n if n_brazilian is None else n_brazilian)):
        if not (isinstance(value, (int, np.integer)) and value >= 10):
            raise ValueError(f"{name} must be a whole number of at least 10 discs, got {value!r}")
    seeds = tuple(seeds)
    if not seeds:
        raise ValueError("seeds must hold at least one seed, got none")
    if not (rate > 0 and math.isfinite(rate)):
        raise ValueError(f"rate must be positive, got {rate!r}")
    if strength_ratio is None:
        strength_ratio = material.cohesion / material.tensile_strength
    if not (strength_ratio > 0 and math.isfinite(strength_ratio)):
        raise ValueError(f"strength_ratio (tau_b / sigma_b) must be positive, got {strength_ratio!r}")
    fitted = set(fits or ())
    fits = _check_fits(fits)
    n_brazilian = n if n_brazilian is None else n_brazilian

    kk, e_c, r, sigma_b = _first_guess(material, targets, fits, fitted, float(strength_ratio))
    history = []
    for _ in range(rounds):
        trial = trial_material(material, kk, e_c, r, sigma_b)
        measured = _measure(trial, targets, n, n_brazilian, seeds, rate, record, workers)
        misses = {k: miss(k, measured[k], targets[k]) for k in targets}
        history.append((trial, CalibrationRound(
            dict(stiffness_ratio=kk, contact_modulus=e_c, strength_ratio=r, bond_strength=sigma_b),
            measured, misses)))
        if all(abs(misses[k]) <= tolerance[k] for k in tolerance):
            break
        kk, e_c, sigma_b = _correct(kk, e_c, sigma_b, targets, measured, fits)

    # The best round: the one that met every tolerance (the rounds stop there), else the
    # one with the smallest sum of squared misses in units of their tolerances.
    def badness(entry):
        m = entry[1].misses
        return sum((m[k] / tolerance[k]) ** 2 for k in tolerance)

    converged = all(abs(history[-1][1].misses[k]) <= tolerance[k] for k in tolerance)
    best = len(history) - 1 if converged else min(range(len(history)), key=lambda i: badness(history[i]))
    return CalibrationResult(material=history[best][0], targets=targets, tolerance=tolerance,
                             rounds=tuple(entry[1] for entry in history), converged=converged, best=best,
                             n=int(n), seeds=seeds, rate=float(rate))
