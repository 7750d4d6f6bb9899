"""A bonded-disc hollow cylinder failed by external fluid pressure (paper 4).

The test of Sousani, Eshiet, Ingham et al. (2014), "Modelling of hydraulic fracturing
process by coupled discrete element and fluid dynamic methods", in plane section:

1. an annulus of bonded discs (``inner_radius`` 10.65 mm, ``outer_radius`` 18.9 mm as the
   paper's cylinder) carved from a packing of the material, bonded and released, with no
   walls;
2. the fluid round it (the far field and the boundary domains,
   :class:`~dem.fluid.coupling.PoreFluid`) at the applied pressure ``P``, the cavity held
   at 0 (a :class:`~dem.fluid.coupling.Well` of radius ``0.9 r_i`` at constant
   pressure): the fluid flows through the pore network into the cavity;
3. ``P`` raised in the paper's schedule (:func:`paper_schedule`: 8 MPa held for 25 s,
   then +1.2 MPa every 10 s), reached from 0 in steps of :data:`RISE_STEP` held
   :data:`RISE_STEP_TIME` each, or until the discs are at rest if no bond broke
   (:func:`rise_to`, :data:`RISE_QUIET`); each step ramped over the first
   :data:`RAMP_FRACTION` of its stage (a jump would ring the annulus);
4. at the end of every stage: the stresses in measurement circles at three radii, the
   cracks, the flow into the cavity and the network's permeability; every flow step
   (``flow_every`` mechanical steps) the test looks for failure (:func:`_collapsed`)
   and stops there, recording the stage as it stands.

Stresses.  The contact forces give the *effective* stress ``sigma'``
(:func:`dem.measure.stress_tensor`); the *total* stress that Lamé's thick-walled
cylinder speaks of is ``sigma = sigma' - p I`` (tension positive, ``p`` the pore
pressure of the domains in the circle; Biot's coefficient 1, as a disc assembly whose
pore pressure pushes on the discs' polygons).  With steady radial flow the total stress
is not exactly Lamé's (the pore pressure ``P ln(r / r_i) / ln(r_o / r_i)`` acts like a
steady temperature field, which stresses an annulus), but close: for nu 0.1-0.3 the
poroelastic total stress at the middle radius is within 7 % of Lamé's (radial -0.655 P
against -0.704 P, hoop -2.26 P against -2.23 P at nu 0.21).  Stresses are recorded as the
change from the state before loading (the genesis stress locked in at bonding is not the
test's).

Time scaling, as paper 2's injection (:mod:`dem.lab.injection`): the schedule is in
the paper's seconds; the model runs ``S`` (``time_scale``) times faster with viscosity
``mu / (S beta)``, ``K_f / beta`` (``beta``: the smallest stable fluid stiffness scale,
:func:`~dem.lab.injection.stable_fluid_stiffness_scale`).  Water through a limestone
wall 8 mm thick reaches steady flow within ~1e-3 s (diffusivity ``k K_f / (mu phi)``),
short against every stage, so the flow is steady at each record whatever ``S``; what
``S`` changes is how quasi-static the discs' loading is.  By default ``S`` makes a 10 s
stage :data:`STAGE_STEPS` mechanical steps (~80 wave transits of the cylinder);
``benchmarks/hollow_scaling.py`` checks that the failure pressure changes < 5 % when
``S`` is divided by 3.  Flow rates are reported in the field's units (the flow of the
real water through the network's pipes at the recorded pressures).

Strength (:mod:`dem.lab.hollow_theory`, ``benchmarks/hollow_failure.py``).  The fluid
flows through the wall, so the wall is *drained*: its effective radial stress is 0 at
both surfaces and a perfectly-plastic Mohr-Coulomb wall collapses at ``UCS ln(r_o/r_i)``
whatever its friction angle.  On the ring that carries the load
(:attr:`HollowCylinderResult.effective_radii_at_rest`) and with the UCS this test
measures (``ucs``: the preset's uniaxial sample, 22 discs across), the bonded annulus
fails at 0.95-1.07 x ``UCS ln(r_out/r_in)`` over 191-3126 discs (seed 0; 20.0 MPa
against 19.8 at the default resolution; seeds 1 and 2 fail at 20.0 MPa too, 0.84 and
1.02 x with their own UCS, 54.03 and 45.59 MPa: the 22-across sample's UCS scatters
by 18 % between seeds).  That UCS is not
the material's own: a bonded-disc UCS grows with the sample's width in grains
(``benchmarks/hollow_ucs.py``: 45.8, 52.1, 55.2, 59.0 MPa at 13, 22, 35, 59 discs
across, platens 10x), the weak rows along a free surface being a smaller share of a
wider sample, and the loaded ring has those rows left out already.  Against the
59-across UCS (the annulus's own discs, ~2900 CPU s at this test's platen rate, so not
run here) the failure is 0.78-0.87 of the drained collapse: the brittle wall fails
between its onset and the plastic collapse.  ``jacketed=True`` loads the outline through
an impermeable jacket (:class:`JacketedPoreFluid`, no flow through the wall): 24.8 MPa
at the default resolution, 1.24 x.

Units SI: m, Pa, s, m^3/s per model thickness (1 m).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import numpy as np

from fracnet import WATER, Fluid, Network, cubic_law_conductance, solve

from ..fluid.coupling import PoreFluid, Well
from ..fluid.domains import PipeAperture
from ..materials import Material, preset
from ..measure import Circle, stress_tensor
from .injection import stable_fluid_stiffness_scale

__all__ = ["HollowCylinderResult", "hollow_cylinder_test", "hoop_force", "paper_schedule", "LIMESTONE_PIPES", "hollow_summary",
           "lame_onset_pressure", "radial_darcy_rate", "network_permeability", "FAST_DISCS", "DEFAULT_DISCS",
           "PAPER_FAILURE", "STAGE_STEPS", "with_rise", "rise_to", "annulus_material", "JacketedPoreFluid"]

#: Pipe apertures of the limestone.  Assumed (paper 4 gives a rock permeability, not
#: apertures): a0 = 6 um at zero force, halved at F0 = 1e5 N (~60 MPa over a contact of
#: a 0.85 mm disc and 1 m thickness: the pipes close little below failure, as a stiff
#: limestone's permeability changes little with stress; with F0 = 1e4 N the contacts
#: that carry the hoop stress near the cavity closed so much that the flow at 2 MPa was
#: only 6 % above that at 1 MPa), at most 0.5 mm.  A 2D network of such pipes ~1.7 mm
#: apart has ``k ~ a^3 / (12 d) ~ 1e-14 m^2``, inside the 2e-15 - 4.5e-14 m^2 of the
#: paper's literature range for limestone.
#: Its intact bonds in tension open by their stretch (``bonded_tension="stretch"``), the
#: law paper 4's figures here were measured with (the default became "closed" for
#: paper 2's coal; not yet measured on the hollow cylinder).
LIMESTONE_PIPES = PipeAperture(a0=6e-6, half_force=1e5, a_max=5e-4, bonded_tension="stretch",
                               source="assumed: a0 6 um, F0 1e5 N, a_max 0.5 mm (network permeability ~1e-14 m^2)")

#: The paper's failure pressure of its PFC3D model, Pa (lab: about 35 MPa).
PAPER_FAILURE = (32.3e6, 32.5e6)
PAPER_LAB_FAILURE = 35e6

#: Mechanical steps of a 10 s stage at the default time scale (``fast``: a third).
#: Measured on the limestone annulus (~190 discs, seeds 0 and 1; packings of procedure 3,
#: whose walls had not reached the genesis stress), failure pressure with
#: 3000, 9000, 27000 and 81000 steps per stage: 5.23, 4.00, 3.20, 3.20 MPa and 5.60, 4.40,
#: 4.00, 3.91 MPa: the collapse needs time to develop at a held pressure (a disc pushed
#: into the cavity moves its radius in ~2000 steps under the damping), and a short stage
#: lets the pressure rise past the quasi-static failure.  27000 steps is within 0 and 2 %
#: of three times as many (``benchmarks/hollow_scaling.py``); ``fast`` overestimates the
#: failure pressure by 10-25 % (the first crack by < 5 %).
STAGE_STEPS = 27000
FAST_STAGE_STEPS = 9000

#: Each pressure step is ramped linearly over this fraction of its stage (a jump would
#: ring the annulus).
RAMP_FRACTION = 0.2

#: The first stage's pressure is reached from 0 in steps of RISE_STEP (Pa), each held
#: at most RISE_STEP_TIME (field s), as the paper's steps: a staircase, so that every
#: pressure is held long enough for the discs to settle (with a continuous rise at
#: 0.12 MPa/s the failure pressure changed by 26-31 % when S was divided by 3: the cracks
#: lagged the rising pressure; the first crack by 3-4 %).  Paper 4 does not say how its
#: 8 MPa was reached.
RISE_STEP = 0.4e6
RISE_STEP_TIME = 10.0

#: A rise step ends before RISE_STEP_TIME once its ramp is done, no bond broke in it
#: and the discs are at rest: kinetic energy below RISE_QUIET of the largest it had in
#: the step.  Measured on the default annulus (1698 discs, seed 0), step 0 -> 0.4 MPa
#: of 27000 mechanical steps, ramp 5400: the hoop stress at mid-wall 1350 steps after
#: the ramp within 0.2 % of its value at the stage's end (kinetic energy 9e-3 of the
#: ramp's peak), 2700 steps after within 0.02 % (5e-4): the elastic annulus is settled
#: a third of the way into the stage, and the rest of the hold is cost, not physics.
#: A step in which a bond breaks is held its full time, as the paper's steps are
#: (cracks need time to grow: see STAGE_STEPS).  On the default annulus (seed 0) the
#: rise to 8 MPa cracks nothing and takes 139,150 steps instead of 19 x 27000 = 513,000,
#: and first crack and failure are what they were with full holds (14.54 and 20.00 MPa;
#: the same with the annulus settled first and RISE_BALANCE: 140,200 steps).
RISE_QUIET = 1e-3

#: ... and the contacts carry the hoop force equilibrium asks (:func:`_hoop_balance`):
#: their ratio within this of the one the previous stage ended with (1 before the
#: first).  Why: the ramp's end sets the ring breathing (a period of ~2000 steps on the
#: default annulus) and the kinetic energy is least where the breath turns, the
#: deformation farthest from rest.  With the fast stage (ramp 1800 steps, about one
#: period) the 0 -> 0.4 MPa step overshot to 1.10 x equilibrium and the kinetic energy
#: first fell below RISE_QUIET at the next turn, 0.983 x; held its full time the step
#: ends at 1.0014 x.  That static part is the pore pressure's binning across the wall,
#: the same ratio at every pressure: 1.0007-1.0014 on the default annulus, 1.006-1.008
#: on 279 discs, 1.025-1.029 on the material's radii (191 discs; 0.4-2 MPa held), hence
#: the previous stage's ratio as the reference.  A step that never balances is held its
#: full time.
RISE_BALANCE = 0.01


def rise_to(pressure: float) -> list:
    """The rise from 0 to ``pressure`` (Pa): steps of :data:`RISE_STEP` held at most
    :data:`RISE_STEP_TIME` each, below ``pressure``, as ``[(pressure, duration), ...]``."""
    return [(k * RISE_STEP, RISE_STEP_TIME) for k in range(1, int(np.ceil(pressure / RISE_STEP - 1e-9)))]


def with_rise(stages) -> list:
    """``stages`` with the rise to the first stage's pressure (:func:`rise_to`) put in
    front."""
    return rise_to(stages[0][0]) + list(stages)

#: The default resolution: about this many discs asked for in the annulus (1698 bonded
#: discs kept for seed 0, a wall 12.9 mean diameters thick).  At the material's own radii
#: (~280 bonded discs, a wall 5.7 diameters thick) the ring the fluid loads (from the
#: cavity polygon through the inner discs' centres to the outer boundary domains) is a
#: third of the nominal wall, the hoop stress at mid-wall 1.5-2.1 x Lamé's and the wall
#: fails at 5.6-9.2 MPa; with walls 11-13 diameters thick the hoop stress is 1.21-1.23 x
#: Lamé's on the nominal radii, 0.97-0.99 x Lamé's on the ring the fluid loads
#: (:attr:`HollowCylinderResult.effective_radii`; seeds 0-2, 0.4-2 MPa: the discs centred
#: within a diameter of either surface carry 10-15 % of Lamé's hoop stress,
#: ``benchmarks/hollow_wall_profile.py``), and the first crack comes at the cavity near
#: Lamé's onset (``benchmarks/hollow_resolution.py``).  A full run with the UCS test: 359 CPU s on one
#: core (seed 0, failure at 20.0 MPa: the test 213 s, of which the discs' steps 101, the
#: flow steps 73, the undrained steps 28; the UCS test 138; ``benchmarks/hollow_cost.py``).
#: Finer walls fail only a little higher (seed 0, first crack / failure in MPa, over the
#: Lamé onset 15.65: 191 discs 8.20 / 9.20, 0.59; 1698: 14.54 / 20.00, 1.28; 2340: 11.48 /
#: 20.00, 1.28; 3126: 14.28 / 22.87, 1.46; ``benchmarks/hollow_failure_resolution.py``)
#: at twice the cost and more (3126 discs: 706 CPU s without the UCS test): at each, the
#: drained collapse ``UCS ln(r_out/r_in)`` of the ring that carries the load, within 7 %
#: (:mod:`dem.lab.hollow_theory`; the ring widens slowly with finer discs).
DEFAULT_DISCS = 2000

#: ``fast``: the material's own radii (None) and a third of the steps per stage
#: (:data:`FAST_STAGE_STEPS`).
#: Not fewer discs: the limestone's radii give ~190-280 bonded discs in the annulus (a
#: wall ~5 discs thick); at 150 asked for, carving and pruning left 84, a wall 3 discs
#: thick that shed discs into the cavity at 8 MPa.
FAST_DISCS = None

#: Failure: :data:`COLLAPSE_FRACTION` of the inner-wall discs moved more than
#: :data:`COLLAPSE_DISPLACEMENT` mean radii towards the axis (the wall caves into the
#: cavity; one disc spalling off is not yet collapse), or :data:`BURST_FRACTION` of the
#: bonds broke in one stage (a burst), or the cavity joined the fluid outside (a crack
#: through the wall: no annulus left to hold the pressure).
COLLAPSE_DISPLACEMENT = 1.0
COLLAPSE_FRACTION = 0.1
BURST_FRACTION = 0.1

#: Measurement circles: at these fractions of the wall across it, radius this fraction
#: of the wall, this many round each radius.
SAMPLE_FRACTIONS = (0.25, 0.5, 0.75)
CIRCLE_FRACTION = 0.2
CIRCLES_PER_RADIUS = 16


class JacketedPoreFluid(PoreFluid):
    """The pore fluid of a *jacketed* annulus: the far field's pressure pushes on the
    sample's outline (an impermeable membrane round it) and none of it enters the wall.

    The boundary domains, the pores just inside the outline, are held at 0 with the
    cavity: the wall's pores drain to both, so they stay at ~0 and no fluid flows
    through the wall.  The load is then the classical thick-walled cylinder's, an
    external traction ``P`` with no pore pressure in the wall (a drained, jacketed lab
    test; see :mod:`dem.lab.hollow_theory` for why the difference matters)."""

    def _outside_pore_pressure(self) -> float:
        # Behind the jacket: what enters the pores from outside (the boundary domains,
        # triangles handed over when the domains are rebuilt) is at 0, not at P.
        return 0.0


def paper_schedule(hold_pressure: float = 8e6, hold_time: float = 25.0, step: float = 1.2e6,
                   step_time: float = 10.0, max_pressure: float = 60e6) -> list:
    """Paper 4's schedule as ``[(pressure Pa, duration s), ...]``: ``hold_pressure`` for
    ``hold_time``, then up by ``step`` every ``step_time`` up to ``max_pressure``."""
    stages = [(float(hold_pressure), float(hold_time))]
    p = hold_pressure + step
    while p <= max_pressure * (1 + 1e-12):
        stages.append((float(p), float(step_time)))
        p += step
    return stages


def lame_onset_pressure(ucs: float, inner_radius: float, outer_radius: float) -> float:
    """External pressure (Pa) at which Lamé's hoop stress at the inner wall,
    ``2 P r_o^2 / (r_o^2 - r_i^2)``, reaches the UCS: ``UCS (1 - (r_i / r_o)^2) / 2``."""
    return float(ucs * (1 - (inner_radius / outer_radius) ** 2) / 2)


def radial_darcy_rate(permeability: float, pressure_drop: float, inner_radius: float, outer_radius: float,
                      thickness: float = 1.0, viscosity: float = WATER.viscosity) -> float:
    """Steady radial Darcy flow (m^3/s) through an annulus:
    ``Q = 2 pi k t dP / (mu ln(r_o / r_i))``."""
    log_ratio = np.log(outer_radius / inner_radius)
    return float(2 * np.pi * permeability * thickness * pressure_drop / (viscosity * log_ratio))


@dataclass(eq=False)
class HollowCylinderResult:
    """One hollow-cylinder test (SI units).  Per-stage arrays have one entry per stage
    run (the stage's applied pressure at its end); ``stress`` samples are in
    ``stress_samples`` (a list of dicts)."""

    inner_radius: float               # m (nominal, the carve's)
    outer_radius: float
    pressure: np.ndarray              # Pa, applied, per stage
    time: np.ndarray                  # s, field time at the end of each stage
    n_cracks_history: np.ndarray      # cumulative
    n_tensile_history: np.ndarray
    n_shear_history: np.ndarray
    flow_rate: np.ndarray             # m^3/s into the cavity, per stage
    permeability: np.ndarray          # m^2, the network's radial permeability, per stage
    permeability_mean: np.ndarray     # m^2, its mean (isotropic part), per stage
    hoop_force: np.ndarray            # N, change of the contact hoop force across a radial cut (mean of 8), per stage
    hoop_force_equilibrium: np.ndarray  # N, what equilibrium wants: t (-P r_o + integral of p dr), per stage
    darcy_rate: np.ndarray            # m^3/s, radial Darcy with that permeability
    stress_samples: list              # {pressure, r, sigma_r, sigma_theta, sigma_r_eff, sigma_theta_eff, pore_pressure}
    lame_samples: list                # {pressure, r, sigma_r, sigma_theta}
    first_crack_pressure: float       # Pa; nan if none
    first_crack_radius: float         # m
    failed: bool
    failure_pressure: float           # Pa; nan if the schedule never failed the sample
    failure_reason: str
    crack_radius: np.ndarray          # m, of every crack
    crack_type: np.ndarray            # 0 tensile, 1 shear
    crack_pressure: np.ndarray        # Pa, the applied pressure when it formed
    ucs: float                        # Pa, uniaxial test of the same material (nan if not run)
    lame_onset: float                 # Pa, lame_onset_pressure(ucs)
    effective_radii: tuple            # m: the cavity domain's and the outer boundary domains', at the last stage
    n_discs: int
    n_bonds: int
    time_scale: float
    fluid_stiffness_scale: float
    mechanical_steps: dict            # steps run settling the released annulus, in the rise to the first stage, in the schedule
    seconds: dict
    jacketed: bool = False            # loaded through an impermeable jacket (no flow through the wall)
    effective_radii_at_rest: tuple = (float("nan"), float("nan"))  # m: the same ring before loading
    crack_position: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # m, (x, y) of every crack, axis at 0
    sim: object = field(default=None, repr=False)

    @property
    def n_cracks(self) -> int:
        return int(len(self.crack_type))

    @property
    def n_tensile(self) -> int:
        return int(np.sum(self.crack_type == 0))

    @property
    def n_shear(self) -> int:
        return int(np.sum(self.crack_type == 1))


def annulus_material(material: Material, n: int | None = DEFAULT_DISCS, inner_radius: float = 10.65e-3,
                     outer_radius: float = 18.9e-3) -> Material:
    """The material with its radii scaled so that about ``n`` discs fill the annulus
    (``None`` or 0: its own radii).  Bond and contact moduli and strengths are per unit
    area and the contact stiffness ``k_n = E_c t`` does not depend on the radius, so the
    scaled material is the same rock with finer grains: its lab tests at the annulus's
    radii (``run_lab_test(test, annulus_material(...))``) are the UCS of the same
    material at the disc size the annulus has."""
    if n is None or n == 0:
        return material
    if not (int(n) == n and n >= 50):
        raise ValueError(f"n must be a whole number of at least 50 discs (0: the material's radii), got {n!r}")
    own = material.discs_in(np.pi * (outer_radius**2 - inner_radius**2))
    return replace(material, r_min=float(material.r_min * np.sqrt(own / n)))


def _annulus(material: Material, inner_radius, outer_radius, seed):
    """Pack a square round the annulus, carve it (centred at the origin), keep its bonded
    core (:func:`~dem.lab.specimens.bonded_core`: two bonds or more, the largest piece),
    bond, release with no walls and let it come to rest (:func:`_settle`).  Returns the
    simulation, the bonds made and the steps the settling took."""
    from ..genesis import carve
    from ..simulation import Walls
    from .specimens import BOND_GAP, _bond_and_release, _packing, bonded_core

    side = 2 * outer_radius + 4 * material.r_min * material.radius_ratio
    packed = _packing(material, side, side, seed, 1.0)
    position, radius = carve(packed, (packed.width / 2, packed.height / 2), outer_radius, inner_radius)
    keep = bonded_core(position, radius, BOND_GAP * material.r_min)
    if keep.sum() < 20:
        raise ValueError(f"only {int(keep.sum())} bonded discs fit the annulus: use more discs (n)")
    sim, bonds = _bond_and_release(position[keep], radius[keep], material, Walls.none(), 1.0)
    settle_steps = _settle(sim, outer_radius)
    return sim, bonds, settle_steps


#: The released annulus is at rest (:func:`_settle`) once the mean hoop force across the
#: radial cuts, which equilibrium at zero load puts at 0, is below SETTLE_HOOP of the one
#: the first rise step's pressure puts on (``t RISE_STEP r_o``, N) and its kinetic energy
#: below RISE_QUIET of the largest since the release ended; checked every SETTLE_CHUNK
#: steps, at most SETTLE_MAX_STEPS.  Both, because the ring breathes (a period of ~2000
#: steps on the default annulus): the hoop force passes 0 when the discs move fastest,
#: the kinetic energy when they turn.  Why: the specimen's release (RELEASE_STEPS,
#: velocities zeroed at its end) is 2000 steps, and on the default annulus (1698 discs,
#: seed 0) it stopped mid-breath with a mean hoop force of +378 N (tension) at zero load,
#: 6.7 % of what 0.4 MPa adds (t P r_o: 7560 N).  That state was the test's reference
#: ("before" loading): the hoop force at 0.4 MPa came out 1.057-1.067 x equilibrium's,
#: 1.014 at 2 MPa (an offset of 300-390 N at every pressure, the same as the release's
#: 378 N).  Settled, the ring's mean hoop force is below 10 N after ~5000 steps.
SETTLE_HOOP = 2e-3
SETTLE_CHUNK = 250
SETTLE_MAX_STEPS = 40000


def _settle(sim, outer_radius) -> int:
    """Run the released annulus, unloaded, until it is at rest (:data:`SETTLE_HOOP`,
    :data:`RISE_QUIET`); the velocities are zeroed at the end, as the release's.  Returns
    the steps run (:data:`SETTLE_MAX_STEPS` if it never settled)."""
    from .specimens import run_until_at_rest

    tolerance = SETTLE_HOOP * RISE_STEP * outer_radius * sim.thickness
    peak = {"kinetic": 0.0}

    def at_rest():
        kinetic = sim.kinetic_energy()
        peak["kinetic"] = max(peak["kinetic"], kinetic)
        return kinetic <= RISE_QUIET * peak["kinetic"] and abs(np.mean(hoop_force(sim))) <= tolerance

    return run_until_at_rest(sim, at_rest, SETTLE_CHUNK, SETTLE_MAX_STEPS)[0]


def _polar(s, theta):
    """Radial and hoop components of a 2x2 stress at polar angle ``theta``."""
    n = np.array([np.cos(theta), np.sin(theta)])
    t = np.array([-np.sin(theta), np.cos(theta)])
    return float(n @ s @ n), float(t @ s @ t)


class _Circles:
    """The measurement circles (:data:`SAMPLE_FRACTIONS` across the wall)."""

    def __init__(self, inner_radius, outer_radius):
        wall = outer_radius - inner_radius
        self.radii = np.array([inner_radius + f * wall for f in SAMPLE_FRACTIONS])
        self.size = CIRCLE_FRACTION * wall
        self.angles = np.linspace(0.0, 2 * np.pi, CIRCLES_PER_RADIUS, endpoint=False)

    def effective(self, sim):
        """Effective (contact) radial and hoop stress, (2, radii, angles), Pa."""
        out = np.zeros((2, len(self.radii), len(self.angles)))
        for i, r in enumerate(self.radii):
            for j, th in enumerate(self.angles):
                circle = Circle((r * np.cos(th), r * np.sin(th)), self.size)
                if not circle.contains(sim.x).any():
                    out[:, i, j] = np.nan
                    continue
                out[:, i, j] = _polar(stress_tensor(sim, circle), th)
        return out

    def pore_pressure(self, pore: PoreFluid):
        """Volume-weighted pore pressure of the free domains centred in each circle
        (radii, angles), Pa; where a circle holds no domain centre, the nearest one's."""
        pores = pore.pores
        nodes = pores.network.nodes
        free = np.ones(pores.n_domains, dtype=bool)
        free[pore.well_domain] = False
        out = np.zeros((len(self.radii), len(self.angles)))
        for i, r in enumerate(self.radii):
            for j, th in enumerate(self.angles):
                d = np.hypot(nodes[:, 0] - r * np.cos(th), nodes[:, 1] - r * np.sin(th))
                inside = (d <= self.size) & free
                if inside.any():
                    out[i, j] = np.average(pore.pressure[inside], weights=pores.volume[inside])
                else:
                    out[i, j] = pore.pressure[np.flatnonzero(free)[np.argmin(d[free])]]
        return out


def hoop_force(sim, cuts: int = 8) -> np.ndarray:
    """Hoop force (N, compression negative) the contacts and bonds carry across each of
    ``cuts`` radial cuts from the axis: the sum over the pairs whose two discs lie on
    either side of the cut, contact point on the cut's ray, of the force on the disc
    behind the cut (clockwise) along the cut's normal.  By equilibrium of a half
    annulus this is ``t (integral of sigma'_theta dr)`` (the effective stress): with
    the pore pressure ``p``, ``t (-P r_o + integral of p dr)`` under an external ``P``."""
    pairs, force, points, _ = sim.pair_forces()
    xi, xj = sim.x[pairs[:, 0]], sim.x[pairs[:, 1]]
    out = np.zeros(cuts)
    for k, angle in enumerate(np.linspace(0.0, 2 * np.pi, cuts, endpoint=False)):
        ray = np.array([np.cos(angle), np.sin(angle)])
        normal = np.array([-np.sin(angle), np.cos(angle)])
        side_i, side_j = xi @ normal, xj @ normal
        across = (np.sign(side_i) != np.sign(side_j)) & (points @ ray > 0)
        on_j = force[across] @ normal  # the force on j from i, along the cut's normal
        out[k] = np.sum(np.where(side_j[across] < 0, on_j, -on_j))
    return out


def _hoop_balance(sim, pore: PoreFluid, hoop_before, pressure, inner_radius, outer_radius):
    """The change of the hoop force across the radial cuts since ``hoop_before``
    (mean of :func:`hoop_force`'s cuts, N) and what equilibrium of a half annulus under
    the external ``pressure`` (Pa) asks of it, ``t (-P r_o + integral of p dr)``.

    Jacketed (:class:`JacketedPoreFluid`), ``P`` acts on the outline, through the outer
    discs' centres, and the boundary domains between it and ``r_o`` are at 0, not at
    ``P``: ``r_o`` is then the outline's radius (:func:`_outline_radius`)."""
    hoop = float(np.mean(hoop_force(sim) - hoop_before))
    load_radius = _outline_radius(pore) if isinstance(pore, JacketedPoreFluid) else outer_radius
    equilibrium = pore.pores.thickness * (-pressure * load_radius
                                          + _pore_pressure_integral(pore, inner_radius, outer_radius))
    return hoop, float(equilibrium)


def _outline_radius(pore: PoreFluid) -> float:
    """Mean radius (m) of the discs on the sample's outline (where the far field pushes)."""
    ends = np.unique(pore.pores.outline.ravel())
    return float(np.mean(np.hypot(*pore.sim.x[ends].T)))


def _pore_pressure_integral(pore: PoreFluid, inner_radius, outer_radius, bins: int = 16) -> float:
    """``integral of p dr`` (Pa m) across the wall, from the free domains' pressures
    averaged in radial bins (empty bins interpolated)."""
    pores = pore.pores
    r = np.hypot(*pores.network.nodes.T)
    free = np.ones(pores.n_domains, dtype=bool)
    free[pore.well_domain] = False
    edges = np.linspace(inner_radius, outer_radius, bins + 1)
    index = np.digitize(r[free], edges) - 1
    inside = (index >= 0) & (index < bins)
    total = np.bincount(index[inside], weights=pore.pressure[free][inside], minlength=bins)
    count = np.bincount(index[inside], minlength=bins)
    middle = 0.5 * (edges[1:] + edges[:-1])
    have = count > 0
    mean = np.interp(middle, middle[have], total[have] / count[have]) if have.any() else np.zeros(bins)
    return float(np.sum(mean) * (edges[1] - edges[0]))


def _cavity_inflow(pore: PoreFluid, fluid: Fluid) -> float:
    """Flow into the cavity domain (m^3/s) of ``fluid`` at today's pressures: the sum over
    the pipes at the cavity of ``C (p_other - p_cavity)``, cubic-law conductance."""
    net = pore.pores.network
    well = pore.well_domain
    c = cubic_law_conductance(net.aperture, net.length, fluid.viscosity, net.width)
    e0, e1 = net.edges[:, 0], net.edges[:, 1]
    p = pore.pressure
    into = np.where(e1 == well, c * (p[e0] - p[e1]), 0.0) + np.where(e0 == well, c * (p[e1] - p[e0]), 0.0)
    return float(into.sum())


def _effective_radii(pore: PoreFluid):
    """Radii (m) where the network holds its pressures: the cavity domain's (a circle of
    its triangles' area: the pressure acts on the polygon through its wall discs'
    centres) and the mean radius of the outer boundary domains' centroids (jacketed:
    of the outline, where the load acts, :func:`_outline_radius`)."""
    pores, x = pore.pores, pore.sim.x
    tri = pores.triangles[pores.triangle_domain == pore.well_domain]
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    area = 0.5 * np.sum((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    r_in = float(np.sqrt(area / np.pi))
    if isinstance(pore, JacketedPoreFluid):
        return r_in, _outline_radius(pore)
    r_out = float(np.mean(np.hypot(*pores.network.nodes[pores.boundary].T)))
    return r_in, r_out


def network_permeability(pore: PoreFluid, fluid: Fluid = WATER) -> dict:
    """Permeability (m^2) of the annulus's pore network, measured apart from the radial
    test on the same pipes.

    The cavity node is taken out and a linear pressure ``p = -g . x`` held on every
    domain at the outer outline or at the cavity wall, for ``g`` along x and along y.
    The mean Darcy velocity ``sum_e Q_e (x_head - x_tail) / V`` (exact for a discrete
    divergence-free flow, :mod:`fracnet.upscale`; ``V`` the area between the two rings
    of held domains times the thickness) gives the mean permeability
    ``k_mean = mu (u_x g_x + u_y g_y) / (2 |g|^2)`` summed over the two tests.

    The annulus under external pressure is not isotropic: the hoop stress squeezes the
    contacts whose branch runs round the ring, and it is the pipes *across* those
    contacts that carry the radial flow.  The radial permeability ``k_rr`` weighs every
    pipe's share by its radial part: ``sum_g sum_e Q_e (dx_e . e_r)(g . e_r) / V`` is
    ``k_rr |g|^2 / mu`` for a medium of cylindrical orthotropy (``e_r`` at the pipe's
    middle; the two tests together average ``cos^2 + sin^2``).  Radial Darcy flow wants
    ``k_rr``.

    Returns ``dict(radial=k_rr, mean=k_mean)``.
    """
    pores = pore.pores
    net = pore.pores.network
    well = pore.well_domain
    at_cavity = (net.edges == well).any(axis=1)
    wall = np.unique(net.edges[at_cavity].ravel())
    wall = wall[wall != well]
    keep = ~at_cavity
    # Renumber without the cavity node.
    index = np.full(net.n_nodes, -1)
    others = np.flatnonzero(np.arange(net.n_nodes) != well)
    index[others] = np.arange(len(others))
    width = net.width[keep] if np.ndim(net.width) else net.width
    sub = Network(net.nodes[others], index[net.edges[keep]], net.aperture[keep], width=width,
                  length=net.length[keep])
    held = np.unique(np.concatenate([index[pores.boundary], index[wall]]))
    held = held[held >= 0]
    r_in = float(np.mean(np.hypot(*net.nodes[wall].T)))
    r_out = float(np.mean(np.hypot(*net.nodes[pores.boundary].T)))
    volume = np.pi * (r_out**2 - r_in**2) * pores.thickness
    gradient = 1e5 / (r_out - r_in)
    branch = sub.nodes[sub.edges[:, 1]] - sub.nodes[sub.edges[:, 0]]
    middle = 0.5 * (sub.nodes[sub.edges[:, 1]] + sub.nodes[sub.edges[:, 0]])
    e_r = middle / np.hypot(*middle.T)[:, None]
    mean, radial = 0.0, 0.0
    for g in np.eye(2) * gradient:
        result = solve(sub, [(held, -(sub.nodes[held] @ g))], fluid=fluid)
        mean += fluid.viscosity * float((result.flux @ branch) @ g) / volume / (2 * gradient**2)
        radial += fluid.viscosity * float(np.sum(result.flux * np.einsum("ka,ka->k", branch, e_r) * (e_r @ g))) \
            / volume / gradient**2
    return dict(radial=float(radial), mean=float(mean))


def _collapsed(sim, inner, start, r_mean, broken_in_stage, bonds):
    """Why the sample failed in this stage, or "": an inner-wall disc moved more than
    :data:`COLLAPSE_DISPLACEMENT` mean radii towards the axis, or more than
    :data:`BURST_FRACTION` of the bonds broke in the stage."""
    r0 = np.hypot(*start[inner].T)
    r1 = np.hypot(*sim.x[inner].T)
    moved = np.mean(r0 - r1 > COLLAPSE_DISPLACEMENT * r_mean)
    if moved > COLLAPSE_FRACTION:
        return f"inner wall collapsed into the cavity ({moved:.0%} of its discs moved in)"
    if broken_in_stage > BURST_FRACTION * bonds:
        return f"crack burst ({broken_in_stage} bonds in one stage)"
    if not np.all(np.isfinite(sim.x)):
        return "no equilibrium (positions not finite)"
    return ""


def _check_inputs(inner_radius, outer_radius, schedule, time_scale):
    for name, value in (("inner_radius", inner_radius), ("outer_radius", outer_radius)):
        if not (value > 0 and np.isfinite(value)):
            raise ValueError(f"{name} must be positive (m), got {value!r}")
    if not inner_radius < outer_radius:
        raise ValueError(f"inner_radius ({inner_radius!r} m) must be smaller than outer_radius ({outer_radius!r} m)")
    stages = [(float(p), float(t)) for p, t in schedule]
    if not stages:
        raise ValueError("schedule must hold at least one (pressure, duration) stage")
    for p, t in stages:
        if not (p >= 0 and np.isfinite(p)):
            raise ValueError(f"schedule pressures must be non-negative (Pa, compression positive), got {p!r}")
        if not (t > 0 and np.isfinite(t)):
            raise ValueError(f"schedule durations must be positive (s), got {t!r}")
    if time_scale is not None and not (time_scale > 0 and np.isfinite(time_scale)):
        raise ValueError(f"time_scale must be positive, got {time_scale!r}")
    return stages


def hollow_cylinder_test(material: Material | str = "limestone", n: int | None = None, fast: bool = False,
                         seed: int = 0, schedule=None, inner_radius: float = 10.65e-3,
                         outer_radius: float = 18.9e-3, pipes: PipeAperture = LIMESTONE_PIPES,
                         fluid: Fluid = WATER, time_scale: float | None = None,
                         fluid_stiffness_scale: float | None = None, measure_ucs: bool = True,
                         couple_every: int = 5, flow_every: int = 50, keep: bool = False,
                         progress: bool = False, jacketed: bool = False) -> HollowCylinderResult:
    """The hollow cylinder under external fluid pressure (see the module docstring).

    Parameters
    ----------
    material : Material or preset name
        The rock (paper 4's limestone by default).
    n : int, optional
        About this many discs in the annulus (radii scaled, :func:`annulus_material`);
        0: the material's own radii (~190-280 bonded discs for the limestone).  Default
        :data:`DEFAULT_DISCS` (1698 bonded discs, a wall ~13 diameters thick), with
        ``fast`` :data:`FAST_DISCS` (the material's radii).
    fast : bool
        The material's radii unless ``n`` is given, a third of the steps per stage
        (:data:`FAST_STAGE_STEPS`) and a fast uniaxial test for the UCS.
    schedule : list of (pressure Pa, duration s), optional
        Applied pressure stages in the paper's (field) seconds; default
        :func:`paper_schedule`.  The first pressure is reached in steps
        (:func:`rise_to`: each ends early once the discs are at rest, if no bond broke
        in it); the test stops at failure.
    inner_radius, outer_radius : float
        m, the annulus (paper 4: 10.65 and 18.9 mm).
    time_scale : float, optional
        S; default: a 10 s stage is :data:`STAGE_STEPS` mechanical steps.
    fluid_stiffness_scale : float, optional
        beta (>= 1); default the smallest stable one.
    measure_ucs : bool
        Run the uniaxial test of the same material for the UCS (else NaN).
    jacketed : bool
        Load the outline with ``P`` through an impermeable jacket
        (:class:`JacketedPoreFluid`): no flow through the wall, no pore pressure in it.
        Default False: paper 4's test, the fluid flows through the wall into the cavity.
    """
    t_start = _time.perf_counter()
    stages = _check_inputs(inner_radius, outer_radius, paper_schedule() if schedule is None else schedule, time_scale)
    n_rise = len(rise_to(stages[0][0]))
    stages = rise_to(stages[0][0]) + stages
    if fluid_stiffness_scale is not None and not fluid_stiffness_scale >= 1:
        raise ValueError(f"fluid_stiffness_scale must be >= 1, got {fluid_stiffness_scale!r}")
    if not (couple_every >= 1 and flow_every >= couple_every):
        raise ValueError("need couple_every >= 1 and flow_every >= couple_every")
    base = preset(material) if isinstance(material, str) else material
    if n is None:
        n = FAST_DISCS if fast else DEFAULT_DISCS
    m = annulus_material(base, n, inner_radius, outer_radius)
    sim, bonds, settle_steps = _annulus(m, inner_radius, outer_radius, seed)
    t_specimen = _time.perf_counter()
    r_mean = float(sim.radius.mean())
    stage_steps = FAST_STAGE_STEPS if fast else STAGE_STEPS
    S = 10.0 / (stage_steps * sim.dt) if time_scale is None else float(time_scale)
    # The fluid, first only to measure the stable beta (as paper 2's injection).
    cavity = Well((0.0, 0.0), 0.9 * inner_radius, pressure=0.0)
    probe = PoreFluid(sim, pipes, fluid, far_field_pressure=0.0, well=cavity)
    beta = stable_fluid_stiffness_scale(probe, couple_every) if fluid_stiffness_scale is None \
        else float(fluid_stiffness_scale)
    sim.external -= probe._force
    scaled = Fluid(viscosity=fluid.viscosity / (S * beta), bulk_modulus=fluid.bulk_modulus / beta)
    pore = (JacketedPoreFluid if jacketed else PoreFluid)(sim, pipes, scaled, far_field_pressure=0.0, well=cavity)
    circles = _Circles(inner_radius, outer_radius)
    before = circles.effective(sim)
    hoop_before = hoop_force(sim)
    start = sim.x.copy()
    inner = np.flatnonzero(np.hypot(*start.T) - sim.radius < inner_radius + 2 * r_mean)
    cracks0 = sim.n_cracks
    history = dict(pressure=[], time=[], cracks=[], tensile=[], shear=[], flow=[], k=[], k_mean=[], darcy=[],
                   hoop=[], hoop_eq=[])
    samples, lame = [], []
    crack_pressure = np.zeros(0)
    failed, reason, failure_pressure = False, "", float("nan")
    field_time, applied = 0.0, 0.0
    r_in, r_out = ring_at_rest = _effective_radii(pore)
    from fem_check.lame import lame_stresses

    def to_steps(seconds):
        """Mechanical steps of ``seconds`` of field time, in whole flow steps."""
        return int(round(seconds / S / sim.dt / flow_every)) * flow_every

    mechanical_steps = dict(settle=settle_steps, rise=0, schedule=0)
    balance = 1.0  # hoop force / equilibrium's at the end of the last stage (RISE_BALANCE)
    for index, (p_target, duration) in enumerate(stages):
        rising = index < n_rise
        steps = max(flow_every, to_steps(duration))
        ramp = max(1, int(round(RAMP_FRACTION * steps / flow_every)))
        p_start, cracks_stage, breakthrough = applied, sim.n_cracks, False
        peak_kinetic = 0.0
        for chunk in range(steps // flow_every):
            applied = p_start + (p_target - p_start) * min(1.0, (chunk + 1) / ramp)
            pore.far_field_pressure = applied
            before_chunk = sim.n_cracks
            try:
                pore.advance(flow_every, (), couple_every, flow_every)
            except ValueError as error:  # the cavity's domain is gone: it joined the outside
                if "not inside the sample" not in str(error):
                    raise
                breakthrough = True
            crack_pressure = np.append(crack_pressure, np.full(sim.n_cracks - before_chunk, applied))
            field_time += flow_every * sim.dt * S
            mechanical_steps["rise" if rising else "schedule"] += flow_every
            if breakthrough:
                reason = "the cavity joined the fluid outside (a crack through the wall)"
            else:
                reason = _collapsed(sim, inner, start, r_mean, sim.n_cracks - cracks_stage, bonds)
            if reason:
                failed, failure_pressure = True, applied
                break
            if rising:  # a rise step ends once the discs are at rest (RISE_QUIET, RISE_BALANCE)
                kinetic = sim.kinetic_energy()
                peak_kinetic = max(peak_kinetic, kinetic)
                if chunk + 1 > ramp and sim.n_cracks == cracks_stage and kinetic <= RISE_QUIET * peak_kinetic:
                    hoop, hoop_eq = _hoop_balance(sim, pore, hoop_before, applied, inner_radius, outer_radius)
                    if abs(hoop / hoop_eq - balance) <= RISE_BALANCE:
                        break
        if breakthrough:
            break
        kinds = sim.cracks()["type"][cracks0:]
        permeability = network_permeability(pore, fluid)
        k = permeability["radial"]
        r_in, r_out = _effective_radii(pore)
        history["pressure"].append(applied)
        history["time"].append(field_time)
        history["cracks"].append(len(kinds))
        history["tensile"].append(int(np.sum(kinds == 0)))
        history["shear"].append(int(np.sum(kinds == 1)))
        history["flow"].append(_cavity_inflow(pore, fluid))
        history["k"].append(k)
        history["k_mean"].append(permeability["mean"])
        drop = 0.0 if jacketed else applied  # jacketed: no pressure difference across the wall
        history["darcy"].append(radial_darcy_rate(k, drop, r_in, r_out, pore.pores.thickness, fluid.viscosity))
        hoop, hoop_eq = _hoop_balance(sim, pore, hoop_before, applied, inner_radius, outer_radius)
        history["hoop"].append(hoop)
        history["hoop_eq"].append(hoop_eq)
        balance = hoop / hoop_eq
        effective = circles.effective(sim) - before
        p_pore = circles.pore_pressure(pore)
        lame_r, lame_t, _ = lame_stresses(circles.radii, inner_radius, outer_radius, 0.0, applied)
        for i, r in enumerate(circles.radii):
            s_r, s_t = np.nanmean(effective[0, i]), np.nanmean(effective[1, i])  # nan: an empty circle
            pp = float(p_pore[i].mean())
            samples.append(dict(pressure=applied, r=float(r), sigma_r=float(s_r - pp), sigma_theta=float(s_t - pp),
                                sigma_r_eff=float(s_r), sigma_theta_eff=float(s_t), pore_pressure=pp))
            lame.append(dict(pressure=applied, r=float(r), sigma_r=float(lame_r[i]), sigma_theta=float(lame_t[i])))
        if progress:
            import sys

            print(f"P {applied / 1e6:6.2f} MPa  cracks {len(kinds):4d}  Q {history['flow'][-1]:.3e} m^3/s  "
                  f"k {k:.3e} m^2  ({_time.perf_counter() - t_specimen:.0f} s)", file=sys.stderr, flush=True)
        if failed:
            break
    t_test = _time.perf_counter()
    cracks = sim.cracks()
    xy, kind = cracks["position"][cracks0:], cracks["type"][cracks0:]
    radius_of_crack = np.hypot(*xy.T) if len(xy) else np.zeros(0)
    first_p = float(crack_pressure[0]) if len(crack_pressure) else float("nan")
    first_r = float(radius_of_crack[0]) if len(radius_of_crack) else float("nan")
    ucs = float("nan")
    if measure_ucs:
        from .run import run_lab_test

        ucs = float(run_lab_test("uniaxial", base, fast=fast, seed=seed)["ucs"])
    t_end = _time.perf_counter()
    return HollowCylinderResult(
        inner_radius=float(inner_radius), outer_radius=float(outer_radius),
        pressure=np.array(history["pressure"]), time=np.array(history["time"]),
        n_cracks_history=np.array(history["cracks"]), n_tensile_history=np.array(history["tensile"]),
        n_shear_history=np.array(history["shear"]), flow_rate=np.array(history["flow"]),
        permeability=np.array(history["k"]),
        permeability_mean=np.array(history["k_mean"]), darcy_rate=np.array(history["darcy"]),
        hoop_force=np.array(history["hoop"]), hoop_force_equilibrium=np.array(history["hoop_eq"]), stress_samples=samples,
        lame_samples=lame, first_crack_pressure=first_p, first_crack_radius=first_r, failed=failed,
        failure_pressure=failure_pressure, failure_reason=reason or "the schedule ended before failure",
        crack_radius=radius_of_crack, crack_type=kind, crack_pressure=crack_pressure, ucs=ucs,
        crack_position=np.asarray(xy, dtype=float).reshape(-1, 2),
        lame_onset=lame_onset_pressure(ucs, inner_radius, outer_radius), effective_radii=(r_in, r_out),
        n_discs=int(len(sim.radius)), n_bonds=int(bonds), time_scale=S, fluid_stiffness_scale=beta,
        mechanical_steps=mechanical_steps, jacketed=bool(jacketed), effective_radii_at_rest=ring_at_rest,
        seconds=dict(specimen=t_specimen - t_start, test=t_test - t_specimen, ucs=t_end - t_test,
                     total=t_end - t_start),
        sim=sim if keep else None)


def hollow_summary(result: HollowCylinderResult) -> dict:
    """The command line's JSON (``python -m dem hollow-cylinder --json``)."""
    # Flow and permeability at the last stage before the first crack (cracks open pipes
    # and the network is then no longer the one its permeability was measured on), or
    # at the first stage if it cracked already.
    intact = np.flatnonzero(result.n_cracks_history == 0)
    last = (int(intact[-1]) if len(intact) else 0) if len(result.flow_rate) else None

    def nan_to_none(v):
        return None if v is None or not np.isfinite(v) else float(v)

    return dict(
        inner_radius=result.inner_radius, outer_radius=result.outer_radius,
        failure_pressure=nan_to_none(result.failure_pressure), failed=result.failed,
        failure_reason=result.failure_reason, first_crack_pressure=nan_to_none(result.first_crack_pressure),
        first_crack_radius=nan_to_none(result.first_crack_radius), ucs=nan_to_none(result.ucs),
        lame_onset_pressure=nan_to_none(result.lame_onset), paper_failure_pressure=list(PAPER_FAILURE),
        n_cracks=result.n_cracks, n_tensile=result.n_tensile, n_shear=result.n_shear,
        stress_samples=[{k: s[k] for k in ("pressure", "r", "sigma_r", "sigma_theta")} for s in result.stress_samples],
        lame_samples=result.lame_samples,
        flow_rate_network=None if last is None else float(result.flow_rate[last]),
        flow_rate_darcy=None if last is None else float(result.darcy_rate[last]),
        permeability=None if last is None else float(result.permeability[last]),
        flow_pressure=None if last is None else float(result.pressure[last]),
        loaded_ring=[float(r) for r in result.effective_radii],
        loaded_ring_at_rest=[float(r) for r in result.effective_radii_at_rest],
        n_discs=result.n_discs, n_bonds=result.n_bonds, time_scale=result.time_scale, jacketed=result.jacketed,
        fluid_stiffness_scale=result.fluid_stiffness_scale, seconds=result.seconds["total"])
