"""Direct shear of a rough rock fracture (paper 3): two bonded blocks on a rough trace.

The specimen
------------
One packing of the ``length x height`` box (70 mm x 38 mm, paper 3) is bonded
throughout; a rough trace (:func:`dem.profiles.rough_profile`, or a measured one) runs
through it at mid-height.  Every disc lies on one side of the trace: the *upper* or the
*lower* block.  The bonded pairs whose line of centres crosses the trace lose their bond
and become smooth joints (:mod:`dem.joints`) whose normal is the trace's local normal at
the crossing point: the two blocks meet on a fracture that follows the profile.

Faces mismatched below the discs (the default)
----------------------------------------------
Cut from one packing, the two faces would be congruent down to the discs: every pair
across the trace touches before any load (its locked-in 0.5-1.5 um of overlap), and the
contact area is the same 78-81 % at any normal stress.  A split core's faces mate at
long wavelengths only; below the grain scale each has roughness of its own.  So each
face gets the trace's own roughness of wavelengths shorter than a disc (the part the
discs cannot follow), the upper face from another stretch of the trace
(:class:`SubgridFaces`), and each joint is opened by the gap those sub-grid faces leave
in its section (``faces="mismatched"``): under normal load the joints close one after
another, and every pair across the trace that comes to touch joins the joint set,
open or closed.  Measured on JRC 14.62 (``benchmarks/shear_contact_area.py``), relative
contact at 1.9 / 5 / 10 / 20 MPa: 36 / 53 / 78 / 82 % on 930 discs (n=1000), 24 / 53 / 76 /
92 % on the fast 400 (paper 3: 42.9 % at 1.9 MPa, over 80 % at 20 MPa); mated faces:
78 % and 81 % at every stress.  Nothing is fitted: the gaps are the trace's own
heights.

The closure that comes with them is 3-8 times Barton-Bandis's for this JRC and JCS
(11-13 um at 1.9-20 MPa, ``V_m`` 13.5 um).  Taken apart on 930 discs at 1.9 / 20 MPa
(``benchmarks/shear_contact_area.py``): the upper grip moves 40 / 124 um, of which
the blocks' own shortening between grips and fracture is 3 / 17 um (elastic estimate
1.3 / 13 um) and the fracture's own closure (:func:`fracture_closure`, the joints'
mean gap change) 37 / 108 um; that is the closure of the joints' springs, 15 / 60 um
(``sigma_n / (k_n A_eff)``, 14 / 59 um, with ``A_eff`` the effective contact, 48 / 122 %
of the length: a linear joint of paper 3's ``k_n`` = 280 GPa/m closes by ``sigma_n /
k_n`` = 6.8 / 71 um where it all touches, whatever its faces; Barton-Bandis's joint
stiffens without bound as it closes, to 1.5 TPa/m secant at 20 MPa, 5 times the
joints' 280 GPa/m, and never closes by more than ``V_m``), plus the sub-grid gaps the touching joints
closed first, 22 / 49 um (the band below the discs' diameter of a trace sampled at
0.5 mm is of one or two samples' wavelengths, its roughest; 102 um on the fast
specimen's coarser discs; on paper 3's 0.15 mm discs there would be no band below
the sampling at all).  Neither part is a fault of the code: the first is paper 3's
linear ``k_n`` (its own model closes by at least ``sigma_n / k_n`` too), the second
the faces' mismatch below the discs, an assumption (:class:`SubgridFaces`) whose mean
gap, 49 um, alone exceeds Barton-Bandis's largest closure ``V_m``.

Loading (a shear box, as paper 3's PFC model)
----------------------------------------------
Each block sits in a rigid U-shaped *grip*: a band of discs along its outer face and
its two ends, moved as one body (fixed discs with prescribed velocities), the rest of
the block free.  The lower grip is held still.  The upper grip moves along +x at the
shear speed, and its vertical speed is servo-controlled so that the normal force across
the fracture stays ``sigma_n L t`` (``L`` the nominal length of the fracture, the
packing's width; ``t`` the thickness; a PI servo, see :class:`_NormalServo`): a servo
wall, as in paper 3, but one that holds the block from the sides too.  Why a grip and not a distributed external force (as
:func:`dem.verification.joint_direct_shear` uses for its planar joint): on a rough
fracture the upper block must be pushed from the side to ride over the asperities, and
a force spread over every disc would load the asperities from inside.

Contact across the fracture (the joint set)
-------------------------------------------
When the blocks slide by more than a disc, discs that were never neighbours meet and
pairs that were part.  As PFC's joint sets do, the code keeps the contacts across the
fracture smooth joints: every ``servo_interval`` steps, pairs of an upper and a lower
disc that touch get a smooth joint (normal: the lower face's trace at the contact
point; the lower block does not move), and joints whose discs have moved apart by more
than ``0.2 r_min`` (beyond their own dilation) are taken away (their forces are already
zero unless the discs slid past each other along the joint plane, where a smooth
joint, which has no notion of where its discs are, would otherwise keep pushing).  A joint made during shear starts
with the history of the fracture where it forms (:func:`inherited_slip`: the slip its
two nearest joints have seen, and on a dilatant fracture the dilation ``tan(psi)`` of
it): the blocks have ridden apart by that dilation, and a new contact must see the gap
its neighbours see.

What is recorded (against the shear displacement ``u`` of the upper grip)
-------------------------------------------------------------------------
* shear stress ``tau = -F_x / (L t)`` and normal stress ``F_y / (L t)`` from the forces
  the lower block's discs put on the upper block's (every model), compression positive;
* normal displacement: the upper grip's rise since the start of shear (dilation > 0);
* cracks (broken parallel bonds) by type, tensile and shear;
* contact area (paper 3): *effective* = the sum of the sections ``2 R t`` of the active
  smooth joints over ``L t``; *relative* = their sections projected on the shear
  direction (x), overlapping projections counted once (:func:`dem.profiles.union_length`),
  over ``L``;
* the fracture's permeability along the trace: the mechanical aperture in bins of
  ``2 face_radius`` along x (the mean radius of the discs on the faces,
  :class:`RoughJointSpecimen`; over the length where the faces overlap, ``[u, L]``),
  each the aperture of its narrowest cross-section (:func:`joint_apertures`): between the
  faces ``max(a_0 + g, 0)``, ``g`` the gap between a disc of the lower block's body and
  one of the upper's (negative where they press on each other: about minus a joint's
  closure) and ``a_0`` the aperture of the mated faces at zero normal load
  (``zero_stress_aperture``, 10 um, assumed); past a fragment (a disc broken off,
  in neither block's bonded body: the model's gouge) the two passages under and over
  it side by side, ``(a_below^3 + a_above^3)^(1/3)``, so that a grain wedged between
  the faces closes the section and one lying on a face leaves the opening over it.
  :func:`fracnet.trace.trace_permeability` turns the apertures into a permeability
  ``a_h^2 / 12`` (cubic law along the trace; closed parts at the residual aperture,
  1 um), with its mass balance.  A 2D chain is in series: one closed spot throttles it
  to about the residual aperture, so once the faces touch on a few asperities only,
  the permeability is the residual aperture's whatever the opening elsewhere (in the
  rock the fluid goes around the spots).  It follows the share ``f`` of closed bins,
  ``k ~ (a_res^2 / 12) f^(-2/3)`` (within a factor 1.07-1.38 in ``a_h`` on 930 discs
  at 10-20 MPa, ``benchmarks/shear_high_stress.py``): the permeability rises during
  shear wherever the faces come apart on more bins than fragments close, which at
  10-20 MPa they do (930 discs, ``benchmarks/shear_fragments.py``): the blocks ride up
  0.45 / 0.28 mm at 10 / 20 MPa, the closed bins fall from 63 / 78 % to 21 / 28 % over
  4 mm, and 7 of the 8 / 11 still closed are closed by fragments wedged between the
  faces: gouge filling the aperture, but too little (11-17 fragments) to close the
  chain.  With the joint friction 3.0 of paper 3's Table 6, 116 fragments at 20 MPa
  close 19 of the 39 bins and the permeability ends 1.3 times its start.  (The
  benchmark compares procedure 5's rule, which counted a fragment as part of its
  block's face, on the same states.)

  Finer discs do not turn the rise at 10-20 MPa into a fall
  (``benchmarks/shear_high_stress.py``, seed 0, 4 mm): on 3879 discs (r 0.32-0.52 mm)
  the bonds break in 34 / 112 places at 10 / 20 MPa (18 / 32 on 930), 3 of them in shear
  at 20 MPa, into 20 / 96 fragments (11 / 17): more gouge, as in paper 3.  But the faces
  start closer: 88 / 92 % of the bins closed after the normal load (63 / 78 % on 930
  discs; 96 % on 9642 at 20 MPa), and the initial k is 1.15 / 1.11 times the floor of a
  chain with every bin closed (``a_res^2 / 12``; 1.02 on 9642): it has almost nothing to
  fall to.  While any bin is closed ``k`` follows the share ``f`` of closed bins, about
  ``(a_res^2 / 12) f^(-2/3)``, whatever ``a_res`` (the ratios recomputed with 0.1 and 3
  um move by under 10 %), and it rises as shear opens bins: largest 9.6 / 3.7 times the
  initial k (930 discs: 3.75 / 3.1), 9.6 / 2.3 at the end. The peak comes to Barton's
  (+3 / -3 %, against +14 / +11 % on 930 discs).  A fall needs a flow path that goes
  round the closed spots (a 3D aperture field), not finer discs.  :mod:`dem.lab.slices`
  gives the flow that path (parallel slices of one rough surface, their aperture map
  solved as a lattice): it does not bring the fall either; k rises more (at 20 MPa, 8
  slices: 7 times by 4 mm and up to 62 times on the way, where the slices' own chains
  rise 4 times at most), and under one upper block over the slices (:class:`UpperGrip`)
  117 times by 4 mm.  Seed 1 (2 mm, 943 ->
  3867 discs) agrees: 73 / 91 cracks, 86 / 97 fragments, the blocks barely ride up (159 /
  3 um), and k still rises 2.6 / 2.4 times (1.6 / 1.7 on 943); 9642 discs at 20 MPa (0.9
  mm, 96 % of the bins closed at first) rise 1.6 times with the block sinking 33 um.

  Paper-size discs along the fracture only (``rough_joint_specimen(..., band=B)``, as a
  run option ``shear_run(..., band=B, band_r_min=R, profile_dx=DX)`` and ``python -m dem
  shear --band B [--band-r-min R] [--profile-dx DX]``; ``benchmarks/shear_band.py``):
  discs of 0.12-0.20 mm (paper 3: 0.11-0.18 mm) within ``B`` beyond the trace's
  amplitude, the coarse discs elsewhere, layers graded in size between them
  (:func:`dem.genesis.graded_layers`), one packing bonded throughout, and density
  scaling (:func:`dem.genesis.mass_scaled_density`: every fine disc as heavy as a coarse
  ``r_min`` disc) so that the critical step stays the coarse specimen's.  With
  ``B`` = 2 mm on the 930-disc specimen: 7145 discs, 6600 of them finer than the coarse
  discs' ``r_min`` (the band's and the graded layers'), 281 joints on the trace (49 on
  930), the step 3.359e-8 s as on 930 discs.  The faces' roughness below the discs
  (:class:`SubgridFaces`) is zero there: a trace sampled at 0.5 mm has no wavelength
  shorter than 1 mm, and the cutoff is the fine discs' 0.32 mm diameter, so the faces
  are mated down to the discs whatever ``faces`` asks (the specimen says ``faces ==
  "mated"`` and warns).  Band against coarse therefore changes two things at once, the
  disc size and mismatched -> mated faces, and the band's aperture at low stress is the
  assumed ``ZERO_STRESS_APERTURE``'s.  Seed 0, 4 mm, 0.2 m/s, beside the 930-disc run:
  at 20 MPa 94 % of the bins are closed after the normal load (78 %), k0 8.9e-14 m^2,
  1.07 times the floor of a chain closed everywhere; shear grinds gouge (720 cracks, 20
  of them in shear, 657 fragments; 42 / 18 on 930 discs), the block sinks by up to 121
  um (the coarse one rises up to 287 um), the contact falls 91 -> 40 % and the closed
  bins 94 -> 53 %; k rises at most 1.58 times (3.25) and ends 1.53 times k0 (2.42): **it
  does not fall**, it rises less.  Peak 21.91 MPa, Barton 20.06 (+9 %; +11 % on 930).
  At 1.9 MPa the mated faces leave every bin open after the load (k0 2.2e-12 m^2, a_h
  5.1 um: ``a_0`` less the fracture's closure, 4.9 um, about ``sigma_n / (k_n A_eff)`` =
  5.3 um with the effective contact ``A_eff`` 1.27); within 0.1 mm of shear the faces
  leave register, the load goes onto 32 % of the length (88 % before) and the joints
  there close by more than ``a_0``: k falls 12-fold (57 % of the bins closed) and ends
  at 0.24 k0, never above k0: **no rise by an order of magnitude** (930 discs: 0.78 k0
  at 0.5 mm, then up to 52 times).  Peak 3.10 MPa against Barton's 3.30 (-6 %; +10 %).
  Like for like, the 930-disc specimen with ``faces="mated"`` (same seed): at 20 MPa its
  k rises 4.55 times at most (ends 2.58; mismatched 3.25 / 2.42), so the band's smaller
  rise is the finer discs'; at 1.9 MPa it falls 21-fold in 0.1 mm too and stays at
  0.05-0.25 k0 to 2.6 mm (then 0.24-5.3 k0 as the block rides up to 1 mm; ends 1.42):
  **the band's fall is the mated faces'**, and what is the band's own is that k does not
  come back (0.08-0.24 k0 to 4 mm; at 4 mm 5.2e-13 m^2 against 5.3e-12 coarse mated and
  2.1e-11 coarse mismatched).  The speed check of density scaling covers one case only:
  the fast banded specimen (7039 discs) at 20 MPa over 0.5 mm, where halving the speed
  moves the largest shear stress (the last record: no peak within 0.5 mm) by +0.1 %, the
  residual by -0.2 %, k by 0.0 %, and leaves 0.6 % less compaction (-57.78 -> -57.43 um;
  neither run dilates); the 1.9 MPa runs and the shear beyond 0.5 mm are not checked.
  At 1.9 MPa the records' normal stress wanders by 5.1 % rms (-12 / +10.8 %; 4.7 %, -26
  / +6.9 %, on 930 discs), against 0.6 % at 20 MPa (1.6 %): the coarse specimen wanders
  as much at the low stress, so it is not the mass-scaled band's alone (not isolated
  further).  Cost: 1325 / 1512 CPU s the 4 mm at 1.9 / 20 MPa (normal load included; the
  packing, 140 s, kept), against 126-142 s on 930 discs (one thread, load 4-8).

  The law of a pressing pair's aperture (``closure_law``, :func:`contact_aperture`;
  ``benchmarks/shear_closure_law.py`` evaluates both on the same states, its docstring
  has the table).  Under the linear ``max(a_0 - c, 0)`` (the default) a joint is shut
  once it closes by ``a_0``, at ``k_n a_0`` = 2.8 MPa: after the normal load 7-32 % of
  the bins sit at the residual aperture at 1.9-5 MPa and 54-80 % at 10-20 MPa, and at
  high stress ``k`` has nothing to fall to.  The hyperbolic ``a_0^2 / (a_0 + c)``
  (Bandis, Lumsden & Barton 1983's closure with ``K_ni = k_n``, ``V_m = a_0``: no new
  parameter) shuts 0-12 % of them, and the chain feels how hard each spot is pressed.
  On 930 / 943 discs (seeds 0 / 1), JRC 14.62, 4 mm: at 10-20 MPa ``k`` now falls
  (largest ``k / k_0`` after 0.1 mm 0.38-0.89 in three runs of four, against 1.86-3.93
  linear; 20 MPa seed 0 falls to 0.68 within 0.2 mm and comes back to 1.48 at 2.7 mm):
  paper 3's high-stress stage.  It does not bring the low-stress stage, a rise by an
  order of magnitude then a fall: at 1.9-5 MPa ``k`` falls 5-50 fold within 0.5 mm, as
  the load goes onto fewer asperities (relative contact 30-53 % -> 14-30 % at 0.5 mm)
  and their closure grows (median ``U_n`` 11-31 um after the load, 60-200 um over the
  shear: local stresses ``k_n U_n`` of 17-56 MPa, where the hyperbola leaves 1.4-0.5 um), and
  rises only late, when a throttling bin opens (seed 0: to 6.9 / 7.8 ``k_0`` at 4 mm),
  or not at all (seed 1: 0.08 / 0.21 at most).  Its ``k_0`` is 2.2-8.7 times the linear
  one's (core ``a_h^3 / (12 D)`` 3.9e-15 .. 1.2e-17 m^2 at 1.9 .. 20 MPa, against
  2.7e-16 .. 3.2e-18).  The default stays linear (both stages were the condition).

  The permeability ``a_h^2 / 12`` is the fracture's own.  A laboratory test on a split
  core reports Darcy's law over the core's section, ``a_h^3 / (12 D)``
  (:meth:`ShearResult.core_permeability`, D the specimen's height, 38 mm), D / a_h (about
  2e4) times less: paper 3's 1e-12 .. 1e-16 m^2 read so (hydraulic apertures of 77 ..
  3.6 um), against this model's 2.4e-17 .. 3.5e-18 m^2 before shear at 1.9 .. 20 MPa
  on 930 discs (``a_h`` 2.2 .. 1.2 um).  The ratios ``k / k_0`` here are those of
  ``a_h^2 / 12``.

Units SI; stresses compression positive, Pa.
"""

from __future__ import annotations

import time as _time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..materials import GRANITE, Material
from ..profiles import Z2_SPACING, jrc_from_z2, profile_z2, rough_profile, union_length
from ..simulation import Simulation
from .specimens import BOND_GAP, RELEASE_STEPS, _packing, bonded_core

__all__ = ["RoughJointSpecimen", "ShearResult", "rough_joint_specimen", "direct_shear_test", "PAPER3_JOINT",
           "shear_run", "shear_sweep", "PROCEDURE_VERSION", "PAPER3_JRC", "FACES", "SubgridFaces",
           "subgrid_faces", "normal_load", "UpperGrip", "coupled_shear_test", "common_datum", "release_specimen",
           "fracture_closure", "face_pairs", "aperture_bins",
           "fragments", "fragment_passages", "pair_gaps", "bonded_bodies", "aperture_sections",
           "PAPER3_CORE_WIDTH", "CLOSURE_LAWS", "contact_aperture", "contact_gap", "binned_apertures"]

#: Paper 3's Table 6: smooth-joint stiffness per area (Pa/m); friction and dilation are
#: options (the paper's "3.0" friction is taken as a typo; 0.6 is a granite joint's).
PAPER3_JOINT = dict(normal_stiffness=280e9, shear_stiffness=120e9, friction=0.6, dilation_angle=0.0)

#: JRC of paper 3's sample 1 (Z2 0.283), the trace the series is sheared on.
PAPER3_JRC = 14.62

#: Width (m) of paper 3's cores across the fracture (38 mm; the specimen's height): the
#: ``D`` of the core permeability ``a_h^3 / (12 D)`` (:meth:`ShearResult.core_permeability`).
PAPER3_CORE_WIDTH = 0.038

#: Disc count of the specimen by default (the granite preset was calibrated on about
#: 1000 discs in a sample of about the same area: finer samples are stiffer) and in
#: fast mode.
DEFAULT_DISCS, FAST_DISCS = 1000, 400

#: Aperture of the mated faces at zero normal load (m, assumed): 10 um puts the
#: fracture at 1.9 MPa near paper 3's initial 1e-12 m^2 (a_h ~ 3 um after the joints'
#: closure of sigma_n / k_n = 6.8 um).
ZERO_STRESS_APERTURE = 10e-6


#: How the two faces meet: "mated" (congruent down to the discs: every pair across the
#: trace touches before any load) or "mismatched" (congruent above the disc size, each
#: face with its own roughness below it: :class:`SubgridFaces`).
FACES = ("mated", "mismatched")

#: How a pressing pair's hydraulic aperture follows its closure (:func:`contact_aperture`):
#: "linear" ``max(a_0 - c, 0)`` or "hyperbolic" ``a_0^2 / (a_0 + c)``.
CLOSURE_LAWS = ("linear", "hyperbolic")


def _check_closure_law(closure_law) -> str:
    if closure_law not in CLOSURE_LAWS:
        raise ValueError(f"closure_law must be one of {CLOSURE_LAWS}, got {closure_law!r}")
    return closure_law


def contact_aperture(gap, zero_stress_aperture: float = ZERO_STRESS_APERTURE, closure_law: str = "linear"):
    """Aperture (m) of a cross-section between two solids of the two blocks whose gap is
    ``gap`` (m, array; negative where they press on each other: ``c = -g`` the closure).

    An open gap (``g >= 0``) leaves ``a_0 + g`` under both laws (``a_0`` the mated
    faces' aperture at zero load, ``zero_stress_aperture``).  A pressing pair (``c > 0``):

    * ``"linear"``: ``max(a_0 - c, 0)``, the joint closes by its full closure and is shut
      from ``c = a_0`` on (about ``sigma = k_n a_0`` = 2.8 MPa for paper 3's joints);
    * ``"hyperbolic"``: ``a_0^2 / (a_0 + c)``.  A rock joint closes hyperbolically under
      normal stress, ``c_h = V_m sigma / (K_ni V_m + sigma)``, never more than ``V_m``
      (Goodman, "Methods of geological engineering", 1976; Bandis, Lumsden & Barton,
      "Fundamentals of rock joint deformation", Int. J. Rock Mech. Min. Sci. 20, 1983).
      With the model's own two parameters, ``K_ni = k_n`` (the smooth joint's normal
      stiffness, so that the hydraulic closure starts as the mechanical one) and
      ``V_m = a_0``, and the pair's stress ``sigma = k_n c``, the aperture ``a_0 - c_h``
      is ``a_0 sigma_0 / (sigma_0 + sigma) = a_0^2 / (a_0 + c)`` with ``sigma_0 = k_n
      a_0``: the form of :class:`dem.fluid.PipeAperture`'s ``a0 F0 / (F + F0)``, with no
      parameter of its own.  ``a_0 - c + O(c^2)`` at small closure, ``a_0 / 2`` at ``c =
      a_0``, positive at any load, so the flow feels how hard each spot is pressed.

    The hyperbolic aperture is never below the linear one (``a_0^2 / (a_0 + c) >= max(a_0
    - c, 0)``, the difference ``c^2 / (a_0 + c)`` while ``c < a_0``, the whole ``a_0^2 /
    (a_0 + c)`` from ``c = a_0`` on, where the linear law is shut), and the two are equal
    where nothing presses.  A NaN gap gives a NaN aperture under both laws.

    What ``c`` is here: minus the gap of :func:`pair_gaps`, the discs' overlap on their
    line of centres plus the faces' sub-grid gap at the present shear offset (the gap
    the linear law has always used), not the smooth joint's own spring closure ``U_n``
    (``F_n = k_n A U_n``, on the joint's normal, its sub-grid gap fixed when the joint
    was made).  They agree only roughly under the normal load and not at all once the
    discs slide past each other along the joint plane: on 930 discs, JRC 14.62, seed 0
    (``benchmarks/shear_closure_law.py``), ``|c - U_n|`` over the pressing joints has a
    median of 7 / 14 um (90th percentile 29 / 65 um) after the normal load at 1.9 / 20
    MPa, against a median ``U_n`` of 11 / 56 um, and of 26-700 um at the records of the
    shear (170-330 um over a run).  The benchmark evaluates the hyperbolic law on
    ``U_n`` too: the same stage in seven runs of eight (10 MPa, seed 0: largest ``k /
    k_0`` 1.28 after 0.1 mm instead of 0.89); ``k`` falls less (smallest 0.06-0.83 ``k_0``
    against 0.02-0.68).
    """
    _check_closure_law(closure_law)
    a0 = float(zero_stress_aperture)
    g = np.asarray(gap, dtype=float)
    if closure_law == "linear":
        return np.maximum(a0 + g, 0.0)
    closure = np.maximum(-g, 0.0)
    pressed = a0 * a0 / np.where(closure > 0, a0 + closure, 1.0)  # a0 = 0: every pressing pair shut
    return np.where(g < 0, pressed, a0 + g)  # not g >= 0: a NaN gap stays NaN, as under the linear law


def contact_gap(aperture, zero_stress_aperture: float = ZERO_STRESS_APERTURE, closure_law: str = "linear"):
    """The gap (m) whose :func:`contact_aperture` is ``aperture`` (m, >= 0): the inverse
    of the law, ``a - a_0`` (linear; and hyperbolic where ``a >= a_0``), ``a_0 - a_0^2 /
    a`` (hyperbolic below ``a_0``; an aperture of 0 is taken as ``1e-6 a_0``, a
    closure of a million ``a_0``: a finite gap, so that bins can be interpolated)."""
    _check_closure_law(closure_law)
    a0 = float(zero_stress_aperture)
    a = np.asarray(aperture, dtype=float)
    if closure_law == "linear" or a0 == 0.0:
        return a - a0
    return np.where(a >= a0, a - a0, a0 - a0 * a0 / np.maximum(a, 1e-6 * a0))


@dataclass(eq=False)
class SubgridFaces:
    """The two faces' roughness finer than the discs, which the discs cannot follow.

    A fracture that opened in one piece is *mated*: its faces are the same surface
    where its wavelengths are long, but below some mismatch length (the grains that
    crushed or came loose as it split) each face has roughness of its own (Brown 1995's
    model of a fracture's aperture; measured mismatch lengths of granite fractures are
    of the order of its grains, millimetres).  Here the mismatch length is the disc
    diameter ``cutoff = 2 face_radius`` (:class:`RoughJointSpecimen`: the mean radius of
    the discs on the faces), the scale the discs resolve: the lower face's
    sub-grid heights ``lower`` are the trace's own roughness of wavelengths shorter
    than ``cutoff`` (a Fourier high-pass of the trace as sampled), and the upper face's
    ``upper`` the same roughness from another stretch of the trace (a circular shift by
    ``shift``, seeded: of the trace's own amplitudes and spectrum, but uncorrelated
    with the lower face's at the disc scale).  Nothing is fitted: the amplitudes are
    the trace's.

    A smooth joint of section ``[x_c - R, x_c + R]`` is a flat chord through both faces'
    sub-grid heights; the faces touch where ``lower - upper`` is largest, so with its
    discs at their geometric overlap its sub-grid surfaces interpenetrate by
    ``p = max (lower(x) - upper(x - u))`` over its section (``u`` the upper block's
    shear offset).  The specimen's discs keep their mated packing; the joint with the
    largest ``p`` is the first to touch at zero load (``datum``), and every joint is
    set back by its gap ``datum - p`` (:meth:`Simulation.smooth_joints`' ``gap``):
    closing the fracture closes them one after the other, and its contact area grows
    with the normal stress.

    Attributes: ``x`` (m,) m, the fine grid (periodic, spacing ``dx``), ``lower``,
    ``upper`` (m,) m, ``cutoff``, ``shift``, ``datum`` m.
    """

    x: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    cutoff: float
    shift: float
    datum: float = 0.0

    @property
    def dx(self) -> float:
        return float(self.x[1] - self.x[0])

    @property
    def period(self) -> float:
        return float(len(self.x) * self.dx)

    def interpenetration(self, centre, half_width, offset: float = 0.0) -> np.ndarray:
        """``p`` (k,) m of sections ``centre +- half_width`` (k,) m with the upper face
        shifted by ``offset`` m along +x."""
        centre = np.atleast_1d(np.asarray(centre, dtype=float))
        half_width = np.broadcast_to(np.asarray(half_width, dtype=float), centre.shape)
        if len(centre) == 0:
            return np.zeros(0)
        h = self.dx
        first = np.ceil((centre - half_width) / h).astype(int)
        count = np.floor((centre + half_width) / h).astype(int) - first + 1
        width = int(max(count.max(), 1))
        index = first[:, None] + np.arange(width)[None, :]
        inside = np.arange(width)[None, :] < np.maximum(count, 1)[:, None]
        at = index * h
        lower = np.interp(at, self.x, self.lower, period=self.period)
        upper = np.interp(at - offset, self.x, self.upper, period=self.period)
        return np.where(inside, lower - upper, -np.inf).max(axis=1)

    def gaps(self, centre, half_width, offset: float = 0.0) -> np.ndarray:
        """Sub-grid gap (k,) m of the sections, ``datum - p`` (negative where they
        interpenetrate more than the first joint did at zero load)."""
        return self.datum - self.interpenetration(centre, half_width, offset)


def subgrid_faces(profile, cutoff: float, seed=0, refine: int = 4) -> SubgridFaces:
    """:class:`SubgridFaces` of the trace ``profile`` ((x, y) m, uniform or not) below
    the wavelength ``cutoff`` (m, > 0), on a grid ``refine`` times finer than the
    trace's mean spacing (the heights are the trace's, linearly interpolated: the
    discs' faces see the trace as a polyline)."""
    if not (cutoff > 0 and np.isfinite(cutoff)):
        raise ValueError(f"cutoff must be a positive wavelength (m), got {cutoff!r}")
    px, py = (np.asarray(a, dtype=float) for a in profile)
    span = float(px[-1] - px[0])
    m = len(px) - 1
    x = px[0] + np.arange(m) * (span / m)  # periodic: the last point is the first
    y = np.interp(x, px, py)
    y = y - (py[0] + (py[-1] - py[0]) * (x - px[0]) / span)  # ends level: no jump at the wrap
    spectrum = np.fft.rfft(y)
    wavelength = np.full(len(spectrum), np.inf)
    wavelength[1:] = span / np.arange(1, len(spectrum))
    spectrum[wavelength >= cutoff] = 0.0
    rough = np.fft.irfft(spectrum, n=m)
    fine = x[0] + np.arange(m * refine) * (span / (m * refine))
    lower = np.interp(fine, x, rough, period=span)
    rng = np.random.default_rng([int(seed), 3])  # its own stream: the trace's stays as it was
    shift = float(rng.uniform(0.25, 0.75) * span)
    upper = np.interp(fine + shift, x, rough, period=span)
    return SubgridFaces(fine - x[0], lower, upper, float(cutoff), shift)


@dataclass(eq=False)
class RoughJointSpecimen:
    """Two bonded blocks meeting on a rough fracture, ready for :func:`direct_shear_test`.

    Attributes
    ----------
    sim : Simulation
    material : Material
        The material as used (radii scaled to the disc count).
    profile : (x, y) arrays, m
        The fracture's trace, ``x`` from 0 to ``length``, heights about y = 0.
    trace_height : float
        Height of the trace's mean line in the specimen (``y = trace_height + y(x)``), m.
    upper : (n,) bool
        Discs of the upper block.
    upper_grip, lower_grip : (n,) bool
        Discs moved as one body (fixed discs) with each block.
    joint : dict
        The smooth joints' parameters (keyword arguments of :meth:`Simulation.smooth_joints`).
    length, height : float
        The box, m.
    z2, jrc : float
        Of the trace (Z2 at 0.5 mm, paper 3's correlation).
    bonds, joints : int
        Parallel bonds inside the blocks and smooth joints on the fracture at creation.
    faces : str
        ``"mated"`` or ``"mismatched"`` (see :data:`FACES`): what the faces are, which
        is ``"mated"`` where the sub-grid roughness came out zero whatever was asked.
    subgrid : SubgridFaces or None
        The faces' roughness below the disc size (``"mismatched"``).
    upper_x0 : float
        Mean x of the upper grip at creation, m (its shear offset is measured from it).
    across_pairs, across_normals : (k, 2) arrays
        The pairs of discs across the trace at creation (the first joints) and the
        trace's unit normal at each crossing (up); with ``reference_x`` (n, 2) m, the
        positions after the release (None until :func:`release_specimen`), they give
        :func:`fracture_closure`.
    initial_gaps : (k,) array
        The joints' sub-grid gaps at creation, m (zeros on mated faces).
    band : float or None
        Half-width (m) beyond the trace's amplitude of the band of fine discs along the
        fracture (``rough_joint_specimen(..., band=...)``), None for one disc size.
    face_r_min, face_radius : float
        Smallest and mean radius (m) of the discs that make the faces: the band's
        (``band_r_min`` and the mean of the discs on the pairs across the trace), or the
        specimen's (``material.r_min`` and the mean of all radii) without a band.
    transit_time : float
        Time (s) a compression wave takes across the height, ``sum_l h_l / c_l`` over
        the layers (the wave speed ``c = sqrt(E / rho)`` slowed by ``r / r_coarse`` in
        the mass-scaled fine layers); the servo's response time is four of them.
    """

    sim: Simulation
    material: Material
    profile: tuple
    trace_height: float
    upper: np.ndarray
    upper_grip: np.ndarray
    lower_grip: np.ndarray
    joint: dict
    length: float
    height: float
    z2: float
    jrc: float
    bonds: int
    joints: int
    faces: str = "mated"
    subgrid: SubgridFaces | None = None
    upper_x0: float = 0.0
    across_pairs: np.ndarray | None = field(default=None, repr=False)
    across_normals: np.ndarray | None = field(default=None, repr=False)
    reference_x: np.ndarray | None = field(default=None, repr=False)
    initial_gaps: np.ndarray | None = field(default=None, repr=False)
    band: float | None = None
    face_r_min: float | None = None
    face_radius: float | None = None
    transit_time: float | None = None

    def shear_offset(self) -> float:
        """How far the upper block has moved along +x since creation (its grip's mean), m."""
        return float(self.sim.x[self.upper_grip, 0].mean() - self.upper_x0)

    def trace_y(self, x) -> np.ndarray:
        """Height of the fracture trace at ``x`` (m), in the specimen's frame (the lower
        block's, which does not move)."""
        return self.trace_height + np.interp(x, *self.profile)

    def trace_normal(self, x) -> np.ndarray:
        """Unit normal (k, 2) of the trace at ``x`` (m), pointing up (into the upper block)."""
        px, py = self.profile
        seg = np.clip(np.searchsorted(px, x) - 1, 0, len(px) - 2)
        slope = (py[seg + 1] - py[seg]) / (px[seg + 1] - px[seg])
        normal = np.column_stack([-slope, np.ones_like(slope)])
        return normal / np.hypot(normal[:, 0], normal[:, 1])[:, None]


def _check_profile(profile, length):
    x, y = (np.asarray(a, dtype=float) for a in profile)
    if x.ndim != 1 or x.shape != y.shape or len(x) < 2:
        raise ValueError(f"profile must be two 1D arrays (x, y) of the same length, at least 2 points; "
                         f"got shapes {x.shape} and {y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))) or np.any(np.diff(x) <= 0):
        raise ValueError("profile: x and y must be finite and x must increase strictly")
    span = float(x[-1] - x[0])
    if length is not None and abs(span - length) > 1e-6 * length:
        raise ValueError(f"profile spans {span!r} m but length = {length!r} m; give one or the other "
                         "(the specimen is as long as the profile)")
    # The mean plane y = 0 (a least-squares line taken out: a tilted scan is not rough).
    fit = np.polyfit(x, y, 1)
    return x - x[0], y - np.polyval(fit, x)


def _section_half_width(spec, pairs) -> np.ndarray:
    """Half-width ``R = lambda min(r_i, r_j)`` (m) of the smooth-joint sections of ``pairs``."""
    r = spec.sim.radius
    return spec.joint.get("radius_multiplier", 1.0) * np.minimum(r[pairs[:, 0]], r[pairs[:, 1]])


def _crossing_normals(specimen_like, xi, xj, iterations=40):
    """Point where the segment ``xi -> xj`` (k, 2) crosses the trace (bisection on the
    height above it: the two ends lie on opposite sides) and the trace's normal there."""
    trace_y, trace_normal = specimen_like
    below_i = xi[:, 1] < trace_y(xi[:, 0])
    lo, hi = np.zeros(len(xi)), np.ones(len(xi))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        p = xi + mid[:, None] * (xj - xi)
        below = p[:, 1] < trace_y(p[:, 0])
        same = below == below_i
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    p = xi + (0.5 * (lo + hi))[:, None] * (xj - xi)
    return p, trace_normal(p[:, 0])


def rough_joint_specimen(material: Material = GRANITE, jrc: float | None = 10.0, profile=None,
                         length: float | None = None, height: float = 0.038, n: int | None = None,
                         fast: bool = False, seed=0, joint: dict | None = None, hurst: float = 0.8,
                         grip: float | None = None, thickness: float = 1.0,
                         faces: str = "mismatched", release: bool = True, band: float | None = None,
                         band_r_min: float | None = None, mass_scaling: bool = True,
                         profile_dx: float | None = None) -> RoughJointSpecimen:
    """Two bonded blocks of ``material`` meeting on a rough fracture (see the module).

    Parameters
    ----------
    material : Material
        Bonded-disc material of both blocks (default the calibrated granite).
    jrc : float
        JRC (0 to 20) of the synthetic trace (:func:`dem.profiles.rough_profile`, Hurst
        exponent ``hurst``, seeded by ``seed``); 0 is a planar fracture.  Ignored when
        ``profile`` is given.
    profile : (x, y) arrays, optional
        A measured trace, m (e.g. :func:`dem.profiles.read_profile`); its mean line is
        taken out and the specimen is as long as it is.
    length, height : float
        The box, m (paper 3: 0.070 x 0.038; ``length`` defaults to 0.070 or the
        profile's span).
    n : int, optional
        About this many discs (radii scaled, :meth:`Material.scaled`); default 1000 (the
        count the granite preset was calibrated on), 400 with ``fast``.  Paper 3 had
        34,222 discs of 0.11-0.18 mm.
    seed : int
        Packing (and synthetic trace) seed.
    joint : dict, optional
        Smooth-joint parameters (keyword arguments of :meth:`Simulation.smooth_joints`),
        by default :data:`PAPER3_JOINT` (k_n 280e9, k_s 120e9 Pa/m, friction 0.6,
        dilation 0 degrees); given keys replace the defaults.
    grip : float, optional
        Thickness of the grips' bands, m (default the larger of 3 r_max and
        ``height / 6``).
    faces : {"mismatched", "mated"}
        ``"mismatched"`` (default): each joint set back by the gap that the faces'
        roughness below the disc size leaves there (:class:`SubgridFaces`, seeded by
        ``seed``), so that the joints close one after another under normal load and
        the contact area grows with the normal stress, as on a split core.
        ``"mated"``: every pair across the trace touches at zero load (both blocks are
        cut from one packing: faces congruent down to the discs), and the contact area
        is the same 78-81 % at any normal stress.  A planar trace has no sub-grid
        roughness: both give the same specimen, ``faces == "mated"``.  Neither has a
        trace sampled at half the face discs' diameter or coarser (no wavelength below
        the cutoff ``2 face_radius``: the band's discs on a trace at 0.5 mm): the
        specimen says ``"mated"`` and warns.
    release : bool
        Run the stress release against the bonds (``RELEASE_STEPS``, grips holding;
        default).  ``False`` hands the specimen back before it, its joints assigned,
        for :func:`common_datum`; :func:`release_specimen` then releases it.
    band : float, optional
        Fine discs along the fracture: within ``band`` (m) beyond the trace's largest
        height about its mean line (``|y - trace_height| <= amplitude + band``), discs of
        ``band_r_min`` (default the ``material``'s own ``r_min`` before the scaling to
        ``n``: paper 3's 0.12-0.20 mm for the granite presets), the coarse discs of ``n``
        elsewhere, and between them layers graded in size (:func:`dem.genesis.graded_layers`:
        the fewest equal steps of at most 2x in ``r_min``, each layer two of its largest
        diameters thick).  One packing, bonded throughout with the same micro-parameters
        (the contact stiffness ``E_c t``, the bonds' moduli and strengths are stresses,
        the joints' stiffnesses per area: none depends on the disc size).  What does not
        carry over: a bonded-disc material's strength depends on its disc size (the
        preset was calibrated on the coarse discs; finer discs are usually stronger).
        ``n`` counts the coarse discs as before (the disc count of the box without a band).
    mass_scaling : bool
        With ``band``: each disc finer than the coarse ``r_min`` gets the mass (and
        inertia ``m r^2 / 2``) of a disc of the coarse ``r_min``
        (:func:`dem.genesis.mass_scaled_density`), so that the critical step is the
        coarse specimen's and a shear costs its steps per mm, not ``r_coarse / r_fine``
        (about 5) times more.  It changes no static state; the slower waves in the band
        were checked on one case only (the fast banded specimen at 20 MPa over 0.5 mm:
        results move by under 1 % when the speed halves, ``benchmarks/shear_band.py``).
    profile_dx : float, optional
        Sampling interval (m) of the synthetic trace (``dx`` of
        :func:`dem.profiles.rough_profile`; default Z2's 0.5 mm).  Its JRC and Z2 at 0.5 mm
        stay those asked for; a finer sampling adds roughness at shorter wavelengths (it
        is another trace of the same seed).  A band's faces need it to be mismatched: a
        trace has no wavelength below twice its spacing, so on one sampled at 0.5 mm the
        band's 0.32 mm discs see none below them (mated faces, with a warning); 0.1 mm
        leaves them some.  Not with ``profile`` (a measured trace has its own sampling).
    """
    if not isinstance(material, Material):
        raise ValueError(f"material must be a dem.materials.Material, got {type(material).__name__}")
    if faces not in FACES:
        raise ValueError(f"faces must be one of {FACES}, got {faces!r}")
    if not (height > 0 and np.isfinite(height)):
        raise ValueError(f"height must be positive (m), got {height!r}")
    if length is not None and not (length > 0 and np.isfinite(length)):
        raise ValueError(f"length must be positive (m), got {length!r}")
    if band is None and band_r_min is not None:
        raise ValueError(f"band_r_min ({band_r_min!r} m) is the radius of the band's discs: give band too")
    if profile is None:
        if jrc is None:
            raise ValueError("give jrc (0 to 20) or a profile")
        length = 0.070 if length is None else float(length)
        dx = Z2_SPACING if profile_dx is None else profile_dx
        try:
            px, py = rough_profile(length, jrc, hurst=hurst, dx=dx, seed=seed)  # validates jrc (0-20) and dx
        except ValueError as error:
            # rough_profile's own words ("dx must be positive ...") name its argument,
            # not the option the user gave.
            if profile_dx is None or not str(error).startswith("dx"):
                raise
            raise ValueError(f"profile_dx: {error}") from None
    else:
        if profile_dx is not None:
            raise ValueError("profile_dx samples the synthetic trace of jrc: a measured profile has its own sampling")
        px, py = _check_profile(profile, length)
        length = float(px[-1])
    count = (FAST_DISCS if fast else DEFAULT_DISCS) if n is None else n
    if isinstance(count, bool) or not (int(count) == count and count >= 50):
        raise ValueError(f"n must be a whole number of at least 50 discs, got {n!r}")
    mat = coarse_material(material, count, length, height)
    r_max = mat.r_min * mat.radius_ratio
    grip = max(3 * r_max, height / 6) if grip is None else float(grip)
    amplitude = float(np.max(np.abs(py)))
    if amplitude + grip + 2 * r_max > height / 2:
        raise ValueError(f"the trace's heights (up to {amplitude:.3g} m about its mean line) leave no room for "
                         f"the grips ({grip:.3g} m) in a specimen {height!r} m high")
    joint = {**PAPER3_JOINT, **(joint or {})}

    layers = None
    if band is not None:
        from ..genesis import graded_layers

        fine = float(material.r_min if band_r_min is None else band_r_min)
        if not (band > 0 and np.isfinite(band)):
            raise ValueError(f"band must be a positive half-width (m), got {band!r}")
        if band_r_min is None and not fine < mat.r_min:
            # The default (the preset's own r_min) is finer only while the coarse discs
            # are scaled up from it: not for limestone at 1000 discs, nor granite at
            # ~28,000.  Name what the user gave, not an option they never set.
            raise ValueError(f"the preset's r_min {fine:.4g} m is not finer than the coarse discs' r_min "
                             f"{mat.r_min:.4g} m at n={count}; give band_r_min (--band-r-min) or fewer discs")
        if not (0 < fine < mat.r_min):
            raise ValueError(f"band_r_min must be positive and finer than the coarse discs' r_min "
                             f"{mat.r_min:.4g} m, got {fine!r}")
        layers = graded_layers(height, (height / 2 - amplitude - band, height / 2 + amplitude + band), fine,
                               mat.r_min, mat.radius_ratio)
        if layers[0][1] < grip or layers[-1][0] > height - grip:  # the grips hold coarse discs
            raise ValueError(f"the band ({band!r} m beyond the trace's {amplitude:.3g} m) and its graded "
                             f"transition reach into the grips ({grip:.3g} m) of a specimen {height!r} m high")
    r_small = mat.r_min if band is None else fine

    packed = _packing(mat, length, height, seed, thickness, layers)
    # The packed box differs from the asked one by a percent or so (its walls were
    # servo-controlled): the specimen is the packing, and the trace keeps its own
    # length (stretching it would change its Z2 measured at 0.5 mm), its end heights
    # held beyond its ends.
    length = float(packed.width)
    trace_height = packed.height / 2
    trace_y = lambda q: trace_height + np.interp(q, px, py)  # noqa: E731
    # Discs with no bond inside their own block are loose grains: between the faces
    # they rolled as bearings, which smooth joints (no moment) cannot stop (measured on
    # the planar 400-disc specimen with the stress installed: 26 of 405, up to 580
    # rad/s, and tau / sigma fell from 0.60 to 0.27 over 1 mm).  Intact rock has none.
    upper = packed.position[:, 1] > trace_y(packed.position[:, 0])
    keep = bonded_core(packed.position, packed.radius, BOND_GAP * r_small, min_bonds=1, block=upper,
                       largest=False)
    position, radius = packed.position[keep], packed.radius[keep]
    density = mat.density
    if band is not None and mass_scaling:
        from ..genesis import mass_scaled_density

        density = mass_scaled_density(radius, mat.density, mat.r_min)
    sim = Simulation(position, radius, mat.contact(thickness), density=density, bond=mat.bond(),
                     local_damping=0.7, thickness=thickness, overlap_tolerance=np.inf)
    bonds = sim.bond_contacts(gap=BOND_GAP * r_small)

    x = sim.x
    upper = x[:, 1] > trace_y(x[:, 0])
    pairs = sim.bond_pairs
    across = upper[pairs[:, 0]] != upper[pairs[:, 1]]
    z2 = profile_z2(px, py)
    spec = RoughJointSpecimen(sim, mat, (px, py), trace_height, upper, None, None, joint, length,
                              float(packed.height), z2, float(jrc_from_z2(z2)), 0, 0, faces=faces, band=band)
    youngs = mat.lab.get("E", mat.contact_modulus)
    spec.transit_time = float(packed.height / np.sqrt(youngs / mat.density))
    if band is None:
        spec.face_r_min, spec.face_radius = float(mat.r_min), float(np.mean(sim.radius))
    else:
        spec.face_r_min = r_small
        spec.face_radius = float(np.mean(sim.radius[np.unique(pairs[across])]))
        # Through a mass-scaled layer the wave is slower by r / r_coarse (the same mass
        # per disc, more discs per metre).
        slowness = sum((y1 - y0) * max(1.0, mat.r_min / r_l) for y0, y1, r_l in layers) / height
        spec.transit_time *= float(slowness) if mass_scaling else 1.0
    crossing, normal = _crossing_normals((spec.trace_y, spec.trace_normal), x[pairs[across, 0]],
                                         x[pairs[across, 1]])
    gap = None
    if faces == "mismatched":
        sub = subgrid_faces((px, py), cutoff=2 * spec.face_radius, seed=seed)
        if not (np.any(sub.lower) or np.any(sub.upper)):
            # The trace has no wavelength shorter than the face discs' diameter (its
            # spacing is at least half of it): nothing is left below the discs, so the
            # faces are congruent down to them, whatever was asked.  The joint set is
            # still kept up as on mismatched faces (update_joint_set), with zero gaps.
            # (A planar trace has none either: both give the same specimen, no warning.)
            if np.any(py):
                warnings.warn(f"faces='mismatched': the trace (spacing {np.min(np.diff(px)):.3g} m) has no "
                              f"roughness below the face discs' diameter {2 * spec.face_radius:.3g} m, so the "
                              "faces are mated; give a trace sampled finer than the discs' radius for mismatched "
                              "faces", stacklevel=2)
            spec.faces = "mated"
        half = _section_half_width(spec, pairs[across])
        reach = sub.interpenetration(crossing[:, 0], half)
        # At zero load the upper block rests on the joint whose sub-grid faces reach
        # furthest into each other; every other joint is that much short of touching.
        sub.datum = float(reach.max())
        spec.subgrid = sub
        gap = sub.datum - reach
    joints = sim.smooth_joints(pairs[across], normal, gap=gap, **joint)

    # The grips: a band along each block's outer face and its two ends, kept clear of
    # the trace by a band's width.
    above = x[:, 1] - trace_y(x[:, 0])
    ends = (x[:, 0] < grip) | (x[:, 0] > length - grip)
    spec.upper_grip = upper & ((x[:, 1] > packed.height - grip) | ends) & (above > grip)
    spec.lower_grip = ~upper & ((x[:, 1] < grip) | ends) & (-above > grip)
    sim.fixed = spec.upper_grip | spec.lower_grip
    spec.upper_x0 = float(x[spec.upper_grip, 0].mean())
    spec.bonds, spec.joints = int(bonds - joints), int(joints)
    spec.across_pairs, spec.across_normals = pairs[across].copy(), normal
    spec.initial_gaps = np.zeros(len(normal)) if gap is None else np.asarray(gap, dtype=float)
    return release_specimen(spec) if release else spec


def coarse_material(material: Material, count: int, length: float, height: float) -> Material:
    """``material`` with its radii scaled so that a box ``length`` x ``height`` (m) holds
    about ``count`` discs: the coarse discs of :func:`rough_joint_specimen` (its
    ``material``; their ``r_min`` is the faces' without a band).  :meth:`Material.scaled`
    counts discs in the uniaxial sample, so the count is scaled by the ratio of the areas."""
    uniaxial_area = material.uniaxial_size[0] * material.uniaxial_size[1]
    return material.scaled(n=max(10, int(round(count * uniaxial_area / (length * height)))))


def release_specimen(spec: RoughJointSpecimen) -> RoughJointSpecimen:
    """The stress release of a specimen made with ``release=False``
    (:func:`rough_joint_specimen`): ``RELEASE_STEPS`` steps against the bonds, grips
    holding, then at rest; its positions become ``reference_x``.  Returns ``spec``."""
    if spec.reference_x is not None:
        raise ValueError("release_specimen: the specimen has been released already")
    spec.sim.run(RELEASE_STEPS)
    spec.sim.v[:] = 0.0
    spec.sim.spin[:] = 0.0
    spec.reference_x = spec.sim.x.copy()
    return spec



def common_datum(specs) -> float:
    """Set the joints of specimens cut from one fracture (the slices of one core,
    :mod:`dem.lab.slices`) back from one datum, and return it (m).

    A specimen alone rests, at zero load, on its own first contact: the joint whose
    sub-grid faces reach furthest into each other (:class:`SubgridFaces`' ``datum``),
    every other joint set back from it.  Under one rigid upper block
    (:class:`UpperGrip`) the block rests on the first contact of the whole fracture,
    the largest of the specimens' datums: every other specimen's joints start that much
    further open (their gaps raised by the difference, the joints assigned afresh on
    the pairs across the trace), and the gaps of the joints made later are read from
    the same datum.  Mated faces (no sub-grid roughness) touch everywhere at zero load:
    nothing to set back, and the datum is 0.

    The specimens must not have been released yet (``rough_joint_specimen(...,
    release=False)``, then :func:`release_specimen`): each then releases on its final
    joints, and assigning them afresh loses nothing (after a release they would carry
    the closure and shear force it built).  A specimen whose shift is 0 is left as it
    is."""
    specs = list(specs)
    if any(spec.reference_x is not None for spec in specs):
        raise ValueError("common_datum: the specimens must not be released yet (rough_joint_specimen(..., "
                         "release=False)), so that each releases on its final joints")
    if any(spec.subgrid is None for spec in specs):
        if any(spec.subgrid is not None for spec in specs):
            raise ValueError("common_datum: the specimens must all have mismatched faces or all mated ones")
        return 0.0
    datum = max(spec.subgrid.datum for spec in specs)
    for spec in specs:
        shift = datum - spec.subgrid.datum
        if shift > 0:
            gaps = spec.initial_gaps + shift
            spec.sim.smooth_joints(spec.across_pairs, spec.across_normals, gap=gaps, **spec.joint)
            spec.subgrid.datum = datum
            spec.initial_gaps = gaps
    return float(datum)

@dataclass(eq=False)
class ShearResult:
    """Records of a direct shear test (arrays against the shear displacement).

    ``displacement`` (m), ``shear_stress``, ``normal_stress`` (Pa, on the fracture's
    nominal area, compression positive), ``dilation`` (m, the upper grip's rise since
    shear started), ``n_tensile``, ``n_shear`` (cracks so far, since the specimen was
    made), ``effective_contact``, ``relative_contact`` (fractions of the length, see the
    module), ``hydraulic_aperture`` (m), ``permeability`` (m^2, ``a_h^2/12``),
    ``balance`` (mass balance of each trace solve, relative), ``joint_closure`` (m,
    the mean closure ``U_n`` of the active smooth joints, :func:`mean_closure`), and
    the run's ``seconds`` and ``steps``.

    ``sampled_displacement`` (m), ``sampled_shear_stress``, ``sampled_normal_stress``
    (Pa): the force across the fracture as the servo read it, every
    ``servo_interval`` steps (hundreds of samples between two records).  The records
    are snapshots of a curve that stick-slips; the residual is the mean of these
    samples, not of a few snapshots.  ``normal_closure`` (m): the fracture's own
    closure under the normal load, before shear (:func:`fracture_closure`).
    ``closure_law``: the law of a pressing pair's aperture that the apertures and
    permeabilities were taken with (:func:`contact_aperture`).
    """

    displacement: np.ndarray
    shear_stress: np.ndarray
    normal_stress: np.ndarray
    dilation: np.ndarray
    n_tensile: np.ndarray
    n_shear: np.ndarray
    effective_contact: np.ndarray
    relative_contact: np.ndarray
    hydraulic_aperture: np.ndarray
    permeability: np.ndarray
    balance: np.ndarray
    normal_stress_target: float
    speed: float
    seconds: float = 0.0
    steps: int = 0
    specimen: RoughJointSpecimen | None = field(default=None, repr=False)
    joint_closure: np.ndarray | None = None
    sampled_displacement: np.ndarray | None = field(default=None, repr=False)
    sampled_shear_stress: np.ndarray | None = field(default=None, repr=False)
    sampled_normal_stress: np.ndarray | None = field(default=None, repr=False)
    normal_closure: float = float("nan")
    closure_law: str = "linear"

    @property
    def peak_index(self) -> int:
        return int(np.argmax(self.shear_stress))

    @property
    def peak_shear_stress(self) -> float:
        return float(self.shear_stress.max())

    @property
    def residual_shear_stress(self) -> float:
        """Mean shear stress over the last 20 % of the displacement, Pa."""
        return self.mean_shear_stress(0.8)

    def mean_shear_stress(self, start: float = 0.8) -> float:
        """Mean shear stress (Pa) over the displacement from ``start`` (a fraction, 0 to
        1) of the total to its end: the mean of the servo's samples
        (``sampled_shear_stress``, equally spaced in displacement), or of the records
        where there are none."""
        if not 0.0 <= start < 1.0:
            raise ValueError(f"start must be a fraction in [0, 1), got {start!r}")
        if self.sampled_shear_stress is not None and len(self.sampled_shear_stress):
            u, tau = self.sampled_displacement, self.sampled_shear_stress
        else:
            u, tau = self.displacement, self.shear_stress
        last = u >= start * self.displacement[-1]
        return float(tau[last].mean())

    def core_permeability(self, core_width: float | None = None) -> np.ndarray:
        """Permeability (m^2) of the core the fracture crosses, at every record:
        ``a_h^3 / (12 D)`` (:func:`fracnet.trace.core_permeability`; the matrix
        impermeable), what a flow test on a split core reports (Darcy's law over the
        core's section), against ``permeability``, ``a_h^2 / 12``, the fracture's own.
        ``core_width`` ``D`` (m) defaults to the specimen's height (paper 3: 38 mm)."""
        from fracnet.trace import core_permeability

        if core_width is None:
            core_width = self.specimen.height if self.specimen is not None else PAPER3_CORE_WIDTH
        return core_permeability(self.hydraulic_aperture, core_width)

    def summary(self) -> dict:
        """The figures of ``python -m dem shear --json`` (``core_permeability_*``: the
        core's ``a_h^3 / (12 D)``, D the specimen's height, beside the fracture's own
        ``permeability_*``; the specimen's ``discs``, ``faces`` as it holds them and
        :func:`specimen_facts`)."""
        core = self.core_permeability()
        spec = self.specimen
        i = self.peak_index
        return dict(
            z2=spec.z2 if spec else None, jrc=spec.jrc if spec else None,
            normal_stress=self.normal_stress_target, discs=len(spec.sim.x) if spec else None,
            peak_shear_stress=self.peak_shear_stress, residual_shear_stress=self.residual_shear_stress,
            peak_displacement=float(self.displacement[i]), max_dilation=float(self.dilation.max()),
            contact_area_initial=float(self.relative_contact[0]), contact_area_final=float(self.relative_contact[-1]),
            effective_contact_initial=float(self.effective_contact[0]),
            effective_contact_final=float(self.effective_contact[-1]),
            permeability_initial=float(self.permeability[0]), permeability_peak=float(self.permeability[i]),
            permeability_final=float(self.permeability[-1]), permeability_max=float(self.permeability.max()),
            core_permeability_initial=float(core[0]), core_permeability_final=float(core[-1]),
            core_permeability_max=float(core.max()),
            n_cracks=int(self.n_tensile[-1] + self.n_shear[-1]), n_tensile=int(self.n_tensile[-1]),
            n_shear=int(self.n_shear[-1]), mass_balance=float(np.max(np.abs(self.balance))),
            steps=self.steps, seconds=self.seconds, faces=spec.faces if spec else None,
            normal_closure=self.normal_closure, closure_law=self.closure_law, **specimen_facts(spec),
        )


def specimen_facts(spec: RoughJointSpecimen | None) -> dict:
    """What a reader of a shear result needs to know of its specimen beside ``discs``
    and ``faces``: ``band`` (m beyond the trace's amplitude, None without one),
    ``fine_discs`` (discs finer than the coarse discs' ``r_min``: the band's and its
    graded layers'), ``face_r_min`` and ``face_radius`` (m: the smallest and mean radius
    of the discs on the faces, :class:`RoughJointSpecimen`) and ``trace_spacing`` (m,
    the smallest spacing of the trace's points).  The faces are mismatched only where the
    trace has roughness below ``2 face_radius``: a spacing of at least ``face_radius``
    leaves none (mated)."""
    if spec is None:
        return dict(band=None, fine_discs=None, face_r_min=None, face_radius=None, trace_spacing=None)
    return dict(band=spec.band, fine_discs=int(np.sum(spec.sim.radius < spec.material.r_min * (1 - 1e-9))),
                face_r_min=spec.face_r_min, face_radius=spec.face_radius,
                trace_spacing=float(np.min(np.diff(spec.profile[0]))))


# ----------------------------------------------------------------- measurements
def fracture_forces(spec: RoughJointSpecimen) -> np.ndarray:
    """Total force (2,) N that the lower block's discs put on the upper block's (every
    contact model)."""
    pairs, forces, _, _ = spec.sim.pair_forces()  # force on j from i
    up_i, up_j = spec.upper[pairs[:, 0]], spec.upper[pairs[:, 1]]
    return forces[~up_i & up_j].sum(axis=0) - forces[up_i & ~up_j].sum(axis=0)


def contact_areas(spec: RoughJointSpecimen) -> tuple[float, float]:
    """Paper 3's effective and relative contact area of the fracture, as fractions of
    its length: the active smooth joints' sections ``2 R`` summed, and projected on x
    with overlaps counted once."""
    j = spec.sim.joints()
    active = j["active"]
    half = 0.5 * j["area"][active] / spec.sim.thickness  # R
    i_, k_ = j["pairs"][active, 0], j["pairs"][active, 1]
    x = spec.sim.x
    r = spec.sim.radius
    d = x[k_] - x[i_]
    dist = np.hypot(d[:, 0], d[:, 1])
    centre = x[i_, 0] + d[:, 0] / dist * (r[i_] + 0.5 * (dist - r[i_] - r[k_]))
    tangent_x = np.abs(j["normal"][active, 1])  # |t_x| = |n_y|
    effective = float(2 * half.sum() / spec.length)
    relative = union_length(centre - half * tangent_x, centre + half * tangent_x) / spec.length
    return effective, float(relative)


def mean_closure(spec: RoughJointSpecimen) -> float:
    """Mean closure ``U_n`` (m) of the fracture's active smooth joints (0 if none).

    On a planar joint the upper block's rise is ``tan(psi) s - Delta U_n`` (``s`` the
    slip): when the joints carrying the load change, the closure of those that carry
    it changes, and the block with it."""
    j = spec.sim.joints()
    active = j["active"]
    return float(j["closure"][active].mean()) if active.any() else 0.0


def fracture_closure(spec: RoughJointSpecimen) -> float:
    """The fracture's own closure since the specimen was made, m (> 0 closing).

    For each pair of discs across the trace at creation (``spec.across_pairs``), the
    approach of its two discs along the trace's normal there, ``-Delta((x_up - x_low) .
    n)``; their mean, weighted by the joints' sections ``2 R``.  It is the mean change
    of the joints' gaps, the quantity a Barton-Bandis closure curve describes: unlike
    the grip's displacement, it leaves out the blocks' own shortening between the grips
    and the fracture.  Meaningful under normal load, before shear moves the discs of a
    pair apart along the trace."""
    pairs, normal = spec.across_pairs, spec.across_normals
    if pairs is None or len(pairs) == 0:
        return 0.0
    up = np.where(spec.upper[pairs[:, 1]], pairs[:, 1], pairs[:, 0])
    low = np.where(spec.upper[pairs[:, 1]], pairs[:, 0], pairs[:, 1])
    now = np.einsum("kd,kd->k", spec.sim.x[up] - spec.sim.x[low], normal)
    then = np.einsum("kd,kd->k", spec.reference_x[up] - spec.reference_x[low], normal)
    weight = _section_half_width(spec, pairs)
    return float(np.sum(weight * (then - now)) / np.sum(weight))


def bonded_bodies(spec: RoughJointSpecimen):
    """Which bonded piece every disc belongs to: ``(label, upper_body, lower_body)``,
    the component label (n,) of each disc in the graph of intact parallel bonds and the
    labels of the upper and the lower block's main bodies (the pieces that hold their
    grips)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    sim = spec.sim
    n = len(sim.x)
    pairs = sim.bond_pairs[sim.intact]
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    upper_body = np.bincount(label[spec.upper_grip]).argmax()
    lower_body = np.bincount(label[spec.lower_grip]).argmax()
    return label, upper_body, lower_body


def fragments(spec: RoughJointSpecimen) -> np.ndarray:
    """Discs broken off the blocks, bool (n,): those in neither block's main bonded
    body (:func:`bonded_bodies`): a disc with no intact bond left, or a bonded cluster
    cut off both blocks.  They are the model's gouge: solid grains that may sit in the
    aperture, not part of either face."""
    label, upper_body, lower_body = bonded_bodies(spec)
    return (label != upper_body) & (label != lower_body)


def pair_gaps(spec: RoughJointSpecimen, i, j) -> np.ndarray:
    """Gap (k,) m between the surfaces of discs ``i`` and ``j`` (k,): ``|x_j - x_i| -
    r_i - r_j`` (negative where they press on each other), plus, for mismatched faces
    and a pair across the fracture (one disc of each block's label), the sub-grid gap
    of its section (:meth:`SubgridFaces.gaps`, with the upper face's offset by the
    shear), as the smooth joint between them sees it."""
    x, r = spec.sim.x, spec.sim.radius
    i, j = np.asarray(i, dtype=int), np.asarray(j, dtype=int)
    gap = np.hypot(*(x[j] - x[i]).T) - r[i] - r[j]
    if spec.subgrid is not None and len(i):
        across = spec.upper[i] != spec.upper[j]
        if across.any():
            mid = 0.5 * (x[i[across], 0] + x[j[across], 0])
            half = np.minimum(r[i[across]], r[j[across]])
            gap[across] += spec.subgrid.gaps(mid, half, spec.shear_offset())
    return gap


def _overlap(spec: RoughJointSpecimen) -> tuple[float, float]:
    """The stretch ``[start, stop]`` of x (m) where the two faces overlap."""
    offset = spec.shear_offset()
    return max(offset, 0.0), min(spec.length, spec.length + offset)


def _nearest(spec: RoughJointSpecimen, points, among, k: int = 3):
    """The ``k`` discs of ``among`` (indices) nearest to each disc of ``points``
    (indices): (len(points), k) indices (fewer columns if ``among`` is short)."""
    from scipy.spatial import cKDTree

    k = min(k, len(among))
    _, near = cKDTree(spec.sim.x[among]).query(spec.sim.x[points], k=k)
    return among[np.reshape(near, (len(points), k))]


def face_pairs(spec: RoughJointSpecimen):
    """The pairs across the fracture that :func:`joint_apertures` bins between the two
    faces: every disc of the lower block's body with its three nearest discs of the
    upper block's body (fragments, :func:`fragments`, belong to neither face), kept
    where the faces overlap.  Returns ``(gap, mid, lower, upper, (start, stop))``: each
    pair's gap (m, :func:`pair_gaps`: the sub-grid gap of mismatched faces included),
    the x of its mid-point (m), its two discs, and the overlapping stretch ``[start,
    stop]`` of x (m)."""
    x = spec.sim.x
    loose = fragments(spec)
    upper = np.flatnonzero(spec.upper & ~loose)
    lower = np.flatnonzero(~spec.upper & ~loose)
    near = _nearest(spec, lower, upper)
    low = np.repeat(lower, near.shape[1])
    up = near.ravel()
    gap = pair_gaps(spec, low, up)
    mid = 0.5 * (x[low, 0] + x[up, 0])
    start, stop = _overlap(spec)
    covered = (mid >= start) & (mid <= stop)
    return gap[covered], mid[covered], low[covered], up[covered], (start, stop)


def fragment_passages(spec: RoughJointSpecimen, zero_stress_aperture: float = ZERO_STRESS_APERTURE,
                      closure_law: str = "linear"):
    """The two passages past each fragment (:func:`fragments`) where the faces overlap:
    ``(fragment, below, above)``, the fragments' indices and the apertures (m) between
    each and the nearest solid under it (a disc of the lower face, or another fragment
    whose centre lies lower along the trace's normal) and over it (the upper face, or a
    fragment higher up).

    A passage's aperture is its gap ``g`` (:func:`pair_gaps`) where it is open, and
    where the two touch: between solids of the two blocks (a fragment's label is the
    block it broke from) ``max(a_0 + g, 0)``, as between the faces (their mismatch below
    the discs leaves ``a_0`` at a touching contact; :func:`contact_aperture` under
    ``closure_law``); between a fragment and its own
    block, or two fragments of one block, ``max(g, 0)``: a crack's two faces fit, and a
    fragment still nested against its block leaves no passage there (the gaps between
    a block's discs are its pores, not the fracture's aperture).  A fragment inside a
    block, far from the other face, has one wide passage: it narrows nothing."""
    a0 = zero_stress_aperture
    _check_closure_law(closure_law)
    x = spec.sim.x
    loose = fragments(spec)
    frag = np.flatnonzero(loose)
    start, stop = _overlap(spec)
    frag = frag[(x[frag, 0] >= start) & (x[frag, 0] <= stop)]
    if len(frag) == 0:
        return frag, np.zeros(0), np.zeros(0)

    def passage(f, other):
        g = pair_gaps(spec, f, other)
        return np.where(spec.upper[f] != spec.upper[other], contact_aperture(g, a0, closure_law),
                        np.maximum(g, 0.0))

    passages = []
    for face in (~spec.upper & ~loose, spec.upper & ~loose):
        near = _nearest(spec, frag, np.flatnonzero(face))
        passages.append(passage(np.repeat(frag, near.shape[1]), near.ravel()).reshape(near.shape).min(axis=1))
    below, above = passages
    others = np.flatnonzero(loose)
    if len(others) > 1:
        # The fragments next to each one (a cluster, or grains stacked in the gap), on
        # either side of it along the trace's normal there.
        near = _nearest(spec, frag, others, k=8)
        f = np.repeat(frag, near.shape[1])
        a = passage(f, near.ravel()).reshape(near.shape)
        side = np.einsum("kd,kd->k", x[near.ravel()] - x[f], spec.trace_normal(x[f, 0])).reshape(near.shape)
        a = np.where(near == frag[:, None], np.inf, a)
        below = np.minimum(below, np.where(side < 0, a, np.inf).min(axis=1))
        above = np.minimum(above, np.where(side > 0, a, np.inf).min(axis=1))
    return frag, below, above


def aperture_bins(spec: RoughJointSpecimen, mid, start: float, stop: float):
    """The bins of :func:`joint_apertures` over ``[start, stop]`` (m), ``2 face_radius``
    wide: their centres (m) and the bin of each pair's mid-point x ``mid``."""
    width = 2 * spec.face_radius
    bins = max(int((stop - start) / width), 2)
    edges = np.linspace(start, stop, bins + 1)
    which = np.clip(np.searchsorted(edges, mid) - 1, 0, bins - 1)
    return 0.5 * (edges[1:] + edges[:-1]), which


def joint_apertures(spec: RoughJointSpecimen, zero_stress_aperture: float = ZERO_STRESS_APERTURE,
                    closure_law: str = "linear"):
    """Mechanical aperture along the fracture, m: ``(x (m,), aperture (m,))`` at the
    centres of bins ``2 face_radius`` wide along x.

    A bin's aperture is that of its narrowest cross-section (the narrowest constriction
    governs the flow past it in series), with ``a_0`` the aperture of two surfaces that
    just touch (the mated faces' at zero normal load, ``zero_stress_aperture``):

    * between the faces: every disc of the lower block's body is paired with its three
      nearest discs of the upper block's body (:func:`face_pairs`); a pair's gap ``g``
      (:func:`pair_gaps`: negative where they press on each other; under the normal
      load about a smooth joint's closure ``U_n``, during shear not, see
      :func:`contact_aperture`) at the pair's mid-point gives the section ``max(a_0 +
      g, 0)`` (``closure_law="linear"``) or ``a_0^2 / (a_0 - g)`` where it presses
      (``"hyperbolic"``, :func:`contact_aperture`);
    * past a fragment (a disc broken off, :func:`fragments`): the aperture between the
      faces is partly solid there.  The fragment splits it into a passage below it and
      one above it (:func:`fragment_passages`), side by side, so by the cubic law their
      section is ``(a_below^3 + a_above^3)^(1/3)``: a fragment wedged between the faces
      closes the section, one lying on a face leaves the passage over it, one still
      nested in its block leaves the passage past it to the other face, one inside a
      block leaves the aperture as it was.

    Bins with no section are interpolated from their neighbours (their gaps under the
    linear law, their apertures under the hyperbolic one).  The bins cover the
    part of the trace where the two faces overlap, ``[u, L]`` for the upper block moved
    by ``u > 0`` along +x (``[0, L + u]`` for ``u < 0``): the lower face's first ``u``
    has no upper face above it any more, and the gap its discs see to the nearest
    upper discs (millimetres away along x) is the open end of the specimen, not an
    aperture of the fracture (the flow along a sheared fracture runs between its
    overlapping faces, as in a sealed shear-flow cell).
    """
    sections = aperture_sections(spec, zero_stress_aperture, closure_law)
    return binned_apertures(spec, sections, zero_stress_aperture, closure_law)


def binned_apertures(spec: RoughJointSpecimen, sections, zero_stress_aperture: float = ZERO_STRESS_APERTURE,
                     closure_law: str = "linear"):
    """:func:`joint_apertures` from given sections (:class:`ApertureSections`, their
    gaps under ``closure_law``): each bin's narrowest section, empty bins interpolated
    from their neighbours.  ``(x (m,), aperture (m,))``."""
    centres, which = aperture_bins(spec, sections.mid, sections.start, sections.stop)
    smallest = np.full(len(centres), np.inf)
    np.minimum.at(smallest, which, sections.gap)  # the law is monotonic: the narrowest gap
    full = np.isfinite(smallest)
    if closure_law == "linear":
        # The linear law's path, kept bit for bit: interpolating the gaps (interpolating
        # its apertures would differ in rounding and where a neighbour is shut).
        g = np.interp(centres, centres[full], smallest[full])
        return centres, contact_aperture(g, zero_stress_aperture, closure_law)
    # The hyperbolic law's gap of a passage narrower than a0 is a0 - a0^2 / a (down to
    # -1e6 a0 for a shut one, contact_gap): interpolated, it would make an empty bin
    # beside it far narrower than the linear law does.  Its apertures are interpolated
    # instead, never below the linear law's (each full bin is not, and the linear law's
    # interpolated gaps give no more than its interpolated apertures, max(a0 + g, 0)
    # being convex).
    aperture = contact_aperture(smallest[full], zero_stress_aperture, closure_law)
    return centres, np.interp(centres, centres[full], aperture)


@dataclass(frozen=True)
class ApertureSections:
    """The cross-sections :func:`joint_apertures` bins (one row each): ``gap`` (m,) m,
    the gap ``g`` whose :func:`contact_aperture` (``max(a_0 + g, 0)`` under the linear
    law) is the section's aperture; ``mid`` (m,) m,
    its x; ``lower``, ``upper`` (m,) the discs of a section between the faces and
    ``fragment`` (m,) the fragment of a section past a fragment (-1 where not that
    kind); ``start``, ``stop`` m, the stretch where the faces overlap."""

    gap: np.ndarray
    mid: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    fragment: np.ndarray
    start: float
    stop: float


def aperture_sections(spec: RoughJointSpecimen, zero_stress_aperture: float = ZERO_STRESS_APERTURE,
                      closure_law: str = "linear") -> ApertureSections:
    """Every cross-section of the aperture that :func:`joint_apertures` bins: between
    the faces (:func:`face_pairs`) and past each fragment (:func:`fragment_passages`, the
    two passages side by side, ``(a_below^3 + a_above^3)^(1/3)``, given as the gap
    ``g`` whose :func:`contact_aperture` under ``closure_law`` is that aperture,
    :func:`contact_gap`)."""
    a0 = zero_stress_aperture
    gap, mid, lower, upper, (start, stop) = face_pairs(spec)
    frag, below, above = fragment_passages(spec, a0, closure_law)
    passage = contact_gap(np.cbrt(below**3 + above**3), a0, closure_law)
    none_f, none_p = np.full(len(frag), -1), np.full(len(gap), -1)
    return ApertureSections(np.concatenate([gap, passage]), np.concatenate([mid, spec.sim.x[frag, 0]]),
                            np.concatenate([lower, none_f]), np.concatenate([upper, none_f]),
                            np.concatenate([none_p, frag]), float(start), float(stop))


def fracture_permeability(spec: RoughJointSpecimen, zero_stress_aperture: float = ZERO_STRESS_APERTURE,
                          closure_law: str = "linear"):
    """:class:`fracnet.trace.TracePermeability` of the fracture's aperture now
    (:func:`joint_apertures` under ``closure_law``, the pipes following the trace)."""
    from fracnet.trace import trace_permeability

    xc, aperture = joint_apertures(spec, zero_stress_aperture, closure_law)
    return trace_permeability(xc, aperture, y=spec.trace_y(xc), width=spec.sim.thickness)


def inherited_slip(spec: RoughJointSpecimen, points: np.ndarray, neighbours: int = 2) -> np.ndarray:
    """Slip (m) that the fracture has seen at ``points`` (k, 2): the mean accumulated
    slip of the ``neighbours`` nearest active joints (by contact point), 0 where there
    are none.  A joint formed there during shear starts with it (its history)."""
    sim = spec.sim
    joints = sim.joints()
    active = joints["active"]
    if len(points) == 0 or not active.any():
        return np.zeros(len(points))
    from scipy.spatial import cKDTree

    i, j = joints["pairs"][active].T
    where = 0.5 * (sim.x[i] + sim.x[j])
    k = min(neighbours, len(where))
    _, near = cKDTree(where).query(points, k=k)
    return joints["slip"][active][np.reshape(near, (len(points), k))].mean(axis=1)


def update_joint_set(spec: RoughJointSpecimen, keep_gap: float | None = None) -> tuple[int, int]:
    """Keep the contacts across the fracture smooth joints (see the module).

    A pair of an upper and a lower disc becomes a joint when its surfaces touch *on the
    joint plane*: its overlap along the trace's normal plus the dilation ``tan(psi) s``
    of the slip ``s`` the fracture has seen there (:func:`inherited_slip`) is positive,
    and the joint starts with that slip as its history (:meth:`Simulation.smooth_joints`):
    on a dilatant fracture the blocks have ridden apart by the dilation, and a new
    contact must see the same gap as its neighbours, or the joint set dilates at less
    than ``tan(psi)``.  A joint goes when its discs are further apart than
    ``keep_gap`` (default 0.2 r_min) beyond its own dilation.  Returns ``(added,
    removed)``."""
    sim = spec.sim
    keep_gap = 0.2 * spec.face_r_min if keep_gap is None else keep_gap
    tan_psi = float(np.tan(np.radians(spec.joint.get("dilation_angle", 0.0))))
    joints = sim.joints()
    i, j = joints["pairs"].T
    d = sim.x[j] - sim.x[i]
    apart = np.hypot(d[:, 0], d[:, 1]) > sim.radius[i] + sim.radius[j] + keep_gap + tan_psi * joints["slip"]
    gone = apart & ~joints["bonded"]
    if gone.any():
        sim.remove_joints(joints["pairs"][gone])
    i, j, overlap = sim.listed_pairs()
    across = spec.upper[i] != spec.upper[j]
    i, j, overlap = i[across], j[across], overlap[across]
    point = sim.x[i] + 0.5 * (sim.x[j] - sim.x[i])
    normal = spec.trace_normal(point[:, 0])
    d = sim.x[j] - sim.x[i]
    cos = np.abs(np.einsum("kd,kd->k", d, normal)) / np.hypot(d[:, 0], d[:, 1])
    slip = inherited_slip(spec, point) if tan_psi > 0 else np.zeros(len(i))
    gap = np.zeros(len(i))
    if spec.subgrid is not None and len(i):
        # Mismatched faces: the sub-grid gap where the pair meets, with the upper
        # face's fine roughness carried along by the shear (a pair whose sub-grid
        # faces reach further into each other than the first joint did is taken as
        # touching at its discs' overlap: a joint cannot start closed beyond it).
        half = _section_half_width(spec, np.column_stack([i, j]))
        gap = np.maximum(spec.subgrid.gaps(point[:, 0], half, spec.shear_offset()), 0.0)
    if spec.subgrid is None:
        new = overlap * cos + tan_psi * slip > 0
    else:
        # Every pair across that touches joins the joint set (PFC's joint sets take
        # every contact across the plane), open by its gap if its sub-grid faces do not
        # reach each other yet: otherwise it would press with the default linear law,
        # some 30 times stiffer than a joint.
        new = overlap > 0
    if new.any():
        sim.smooth_joints(np.column_stack([i[new], j[new]]), normal[new], slip=slip[new], gap=gap[new],
                          **spec.joint)
    return int(new.sum()), int(gone.sum())


# ------------------------------------------------------------------ the test
def _check_loading(normal_stress, displacement, speed, records):
    if normal_stress is None or not (normal_stress > 0 and np.isfinite(normal_stress)):
        raise ValueError(f"normal_stress must be a positive compressive stress (Pa), got {normal_stress!r}")
    if displacement is None or not (displacement > 0 and np.isfinite(displacement)):
        raise ValueError(f"displacement must be positive (m), got {displacement!r}")
    if not (speed > 0 and np.isfinite(speed)):
        raise ValueError(f"speed must be positive (m/s), got {speed!r}")
    if isinstance(records, bool) or not (int(records) == records and records >= 2):
        raise ValueError(f"records must be a whole number >= 2, got {records!r}")


class UpperGrip:
    """The upper block's grip as one rigid body over one or more specimens.

    A specimen is a plane-strain slice of a core; its upper grip (fixed discs, moved
    with a prescribed velocity) is the shear box's upper half.  Over ``N`` slices of
    one core (:mod:`dem.lab.slices`) the upper half is still one rigid body: it cannot
    rise more over one strip of the fracture than over another.  So this object moves
    the upper grips of all ``specs`` together: the same velocity ``(v_x, v_y)`` for the
    same number of steps of the same time step (the smallest of the specimens' own, set
    in all of them before every move), each specimen's DEM stepped in turn.  What it
    holds is the *total* normal force across the fracture, ``sum_j F_y,j``, at the
    target ``sigma_n sum_j L_j t`` (the mean normal stress over the slices, total force
    over total area): a strip whose asperities ride up bears more than ``sigma_n``, one
    whose faces part bears less, as under one loading plate.  With one specimen it is
    the specimen's own grip, and the test is :func:`direct_shear_test`.

    Each specimen keeps its own packing, trace, joint set and records.
    """

    def __init__(self, specs):
        self.specs = list(specs)
        if not self.specs:
            raise ValueError("UpperGrip needs at least one specimen")
        for k, spec in enumerate(self.specs):
            if not isinstance(spec, RoughJointSpecimen):
                raise ValueError(f"specs[{k}] must be a RoughJointSpecimen, got {type(spec).__name__}")
        thickness = {spec.sim.thickness for spec in self.specs}
        if len(thickness) != 1:
            raise ValueError(f"the specimens must have one thickness (m), got {sorted(thickness)}")

    @property
    def dt(self) -> float:
        """The common time step, s: the smallest of the specimens' own.

        A specimen's own step is the one it was given, or else ``0.2`` of its critical
        step now (:attr:`Simulation.critical_dt`), not its ``dt``: :meth:`move` sets
        every ``dt`` to the common step, which would keep an earlier, smaller minimum
        after the specimen that set it has had its joints changed (safe but slower)."""
        return min(spec.sim.dt if spec.sim._dt_given else 0.2 * spec.sim.critical_dt for spec in self.specs)

    def forces(self) -> np.ndarray:
        """Force (N, 2) N across each specimen's fracture (:func:`fracture_forces`, on
        its upper block; ``[:, 1] > 0`` pressing)."""
        return np.array([fracture_forces(spec) for spec in self.specs])

    def update_joint_sets(self) -> None:
        """Keep each fracture's contacts smooth joints (:func:`update_joint_set`)."""
        for spec in self.specs:
            update_joint_set(spec)

    def move(self, velocity, steps: int) -> float:
        """Move every upper grip at ``velocity`` ((2,) m/s) for ``steps`` steps of the
        common time step; returns that time step (s)."""
        dt = self.dt
        for spec in self.specs:
            spec.sim.dt = dt  # a specimen's own step, raised again if its contacts change
            spec.sim.v[spec.upper_grip] = velocity
            spec.sim.run(steps)
        return dt

    def hold(self) -> None:
        """Stop the grips."""
        for spec in self.specs:
            spec.sim.v[spec.upper_grip] = 0.0


class _NormalServo:
    """Vertical speed of the upper grip (m/s), set every ``interval`` steps so that the
    normal force across the fracture stays ``target`` (N).

    It reads the force across the fracture (:func:`fracture_forces`), not the force on
    the grip: the grip is bonded to its block, and the first steps after it moves load
    only its own bonds (some 1e12 N/m, against 1e10 N/m for the specimen as a whole), so
    the force on it jumps with every change of speed and a servo on it chatters.  The
    fracture feels the grip a wave transit or so later: the proportional term closes
    ``alpha = 4`` times the error over ``T``, the longer of the interval and four
    transit times ``H / c`` (``c = sqrt(E / rho)``), with the specimen's stiffness ``K``
    (the joint plane's ``k_n L t`` in series with the block's ``E L t / H``); an
    integral term (time constant ``3 T``) follows the dilation.  A servo trails a
    dilation rate ``v_y`` by a force ``v_y K T / alpha`` (proportional alone) and
    changes of it by about as much (the integral takes its time constant to follow):
    an error that grows with the shear speed, so the gains set how quasi-static the
    test is.  Measured on the fast specimen at 1.9 MPa, JRC 14.62, 0.2 m/s, over the
    first 0.6 mm: the normal stress off by 18 % rms (up to 27 % too high while the
    block rides up) with the former ``alpha = 0.3`` and ``10 T``, and by 5.0 % at
    0.1 m/s, so the shear stress over 0.2-0.6 mm was 2.66 against 2.39 MPa (+11 %);
    by 5.1 % with ``alpha = 1, 10 T``, 2.3 % with ``1, 3 T``, 0.66 % with ``4, 3 T``
    (shear stress 2.360 MPa; 2.359 at 0.1 m/s with ``1, 3 T``), still stable at 8 (the
    fracture's force follows the grip well within the four transits); the shear over
    normal stress was the same within 1 % in every run: the speed acted through the
    normal stress alone (``benchmarks/shear_speed_check.py``).

    On an :class:`UpperGrip` of several specimens it holds their total force: ``K`` is
    the sum of theirs (springs side by side under one grip) and ``T`` the longest, so
    that the gains keep their meaning per slice.
    """

    def __init__(self, grip, target, interval, cap, alpha=4.0, integral_time=3.0):
        self.grip, self.target, self.interval, self.cap, self.alpha = grip, target, interval, cap, alpha
        self.integral_time = integral_time  # in units of the response time T
        self.stiffness, self.response = 0.0, 0.0
        for spec in grip.specs:
            sim = spec.sim
            kn_joint = spec.joint["normal_stiffness"] * spec.length * sim.thickness
            youngs = spec.material.lab.get("E", spec.material.contact_modulus)
            k_block = youngs * spec.length * sim.thickness / spec.height
            self.stiffness += 1.0 / (1.0 / kn_joint + 1.0 / k_block)
            self.response = max(self.response, interval * sim.dt, 4 * spec.transit_time)
        self.integral = 0.0  # m/s

    def speed(self):
        """The speed for the next interval, m/s (> 0 up), and the total force read, N.
        ``last_forces`` (N, 2) N: each specimen's force across its fracture."""
        self.last_forces = self.grip.forces()  # [:, 1] > 0: the blocks press on each other
        force = self.last_forces[:, 1].sum()
        error = self.target - force
        proportional = -self.alpha * error / (self.stiffness * self.response)
        self.integral += proportional * self.interval * self.grip.dt / (self.integral_time * self.response)
        self.integral = float(np.clip(self.integral, -self.cap, self.cap))
        return float(np.clip(proportional + self.integral, -self.cap, self.cap)), force


def _load(grip, servo, max_steps):
    """Bring the fracture's normal force to the servo's target and let it settle: until
    it has stayed within 1 % of it for ten servo updates.  With mismatched faces the
    joint set is kept up as the faces close (:func:`update_joint_set`): closing by tens
    of um, discs side by side across the trace that were not neighbours come to touch."""
    done, settled = 0, 0
    while done < max_steps:
        for spec in grip.specs:
            if spec.subgrid is not None:
                update_joint_set(spec)
        vy, force = servo.speed()
        grip.move([0.0, vy], servo.interval)
        done += servo.interval
        settled = settled + 1 if abs(force - servo.target) < 0.01 * servo.target else 0
        if settled >= 10:
            break
    return done


def _loading_target(grip, normal_stress):
    """``sigma_n`` (Pa) times the fracture's nominal area, summed over the grip's
    specimens, N."""
    return sum(normal_stress * spec.length * spec.sim.thickness for spec in grip.specs)


def normal_load(spec, normal_stress: float, servo_interval: int = 50, max_updates: int | None = None) -> int:
    """Close the fracture under ``normal_stress`` (Pa, > 0): the upper grip's servo
    brings the normal force across it to ``sigma_n L t`` and lets it settle (within 1 %
    for ten servo updates, at most ``max_updates`` of them), the first stage of
    :func:`direct_shear_test`.  The grip closes at most at 0.5 m/s (60 transit times of
    the block for its ~10 um of closure per MPa).  ``max_updates`` defaults to 400 on
    mated faces (about 10 um of closure per MPa) and 2000 on mismatched ones (they
    close by 90-180 um at 1.9-20 MPa, and the servo, tuned to the closed fracture's
    stiffness, approaches slowly while few joints touch: measured 10,900-11,300 steps
    on the fast specimen, 13,500-14,900 on 930 discs; 31,000-43,000 with the former
    gentler gains).  ``spec`` may be an :class:`UpperGrip` of several specimens: their
    total force is brought to ``sigma_n sum L_j t``, all moving together.  Returns
    the steps run."""
    if normal_stress is None or not (normal_stress > 0 and np.isfinite(normal_stress)):
        raise ValueError(f"normal_stress must be a positive compressive stress (Pa), got {normal_stress!r}")
    grip = spec if isinstance(spec, UpperGrip) else UpperGrip([spec])
    interval = int(servo_interval)
    if max_updates is None:
        max_updates = 400 if all(s.subgrid is None for s in grip.specs) else 2000
    servo = _NormalServo(grip, _loading_target(grip, normal_stress), interval, cap=0.5)
    return _load(grip, servo, max_steps=int(max_updates) * interval)


def direct_shear_test(spec: RoughJointSpecimen, normal_stress: float, displacement: float, speed: float = 0.2,
                      records: int = 40, servo_interval: int = 50,
                      zero_stress_aperture: float = ZERO_STRESS_APERTURE, on_record=None,
                      closure_law: str = "linear") -> ShearResult:
    """Shear ``spec`` at constant speed under a constant normal stress (see the module).

    Parameters
    ----------
    normal_stress : float
        ``sigma_n``, Pa (> 0, compression), held on the upper block by its grip's servo.
    displacement : float
        Total shear displacement of the upper grip, m (> 0).
    speed : float
        Shear speed, m/s (> 0; paper 3: 0.2).  ``benchmarks/shear_speed_check.py``
        measures how much the results move when it halves: at 1.9 MPa in fast mode
        (three specimens) the peak by -0.7 %, the residual by -0.1 %, the dilation by
        0.0 % (quasi-static; see :class:`_NormalServo` for what moved them before).
    records : int
        Number of records (>= 2), equally spaced in displacement; the first is taken
        after the normal load, before shear.
    servo_interval : int
        Steps between servo updates (and joint-set updates).
    zero_stress_aperture : float
        ``a_0`` of :func:`joint_apertures`, m.
    on_record : callable, optional
        ``on_record(spec, u)``, called at every record once its figures are taken (``u``
        the shear displacement, m): a caller's own measurements of the state (e.g.
        :mod:`dem.lab.slices` keeps the apertures along the trace).
    closure_law : str
        How a pressing pair's aperture follows its closure (:data:`CLOSURE_LAWS`,
        :func:`contact_aperture`): ``"linear"`` (the default) or ``"hyperbolic"``.  It
        changes the recorded apertures and permeabilities only, not the mechanics.
    """
    hook = None if on_record is None else (lambda j, spec_, u: on_record(spec_, u))
    (result,) = coupled_shear_test([spec], normal_stress, displacement, speed=speed, records=records,
                                   servo_interval=servo_interval, zero_stress_aperture=zero_stress_aperture,
                                   on_record=hook, closure_law=closure_law)
    return result


def coupled_shear_test(specs, normal_stress: float, displacement: float, speed: float = 0.2, records: int = 40,
                       servo_interval: int = 50, zero_stress_aperture: float = ZERO_STRESS_APERTURE,
                       on_record=None, closure_law: str = "linear") -> list[ShearResult]:
    """Shear the specimens ``specs`` under one rigid upper block (:class:`UpperGrip`):
    normal load and shear as :func:`direct_shear_test`, but one servo on their total
    normal force (the target ``sigma_n sum_j L_j t``) sets one vertical speed for all
    the grips, and they shear at one speed, so at every record every specimen has the
    same shear and normal displacement.  Arguments as :func:`direct_shear_test`;
    ``on_record(j, spec, u)`` is called for each specimen ``j`` at every record.
    Returns one :class:`ShearResult` per specimen (its own forces and stresses, on its
    own area ``L_j t``; ``seconds`` the CPU time of the whole test, every specimen's
    the same).  With one specimen it *is* :func:`direct_shear_test`.
    """
    _check_loading(normal_stress, displacement, speed, records)
    if not (zero_stress_aperture >= 0 and np.isfinite(zero_stress_aperture)):
        raise ValueError(f"zero_stress_aperture must be >= 0 (m), got {zero_stress_aperture!r}")
    _check_closure_law(closure_law)
    grip = UpperGrip(specs)
    specs = grip.specs
    start = _time.process_time()
    steps0 = [spec.sim.steps for spec in specs]
    areas = [spec.length * spec.sim.thickness for spec in specs]
    target = sum(normal_stress * area for area in areas)
    interval = int(servo_interval)
    normal_load(grip, normal_stress, interval)
    closure = [fracture_closure(spec) for spec in specs]
    y0 = [spec.sim.x[spec.upper_grip, 1].mean() for spec in specs]
    total_steps = int(np.ceil(displacement / (speed * grip.dt)))
    per_record = interval * max(int(round(total_steps / (records - 1) / interval)), 1)  # whole servo intervals
    keys = ("u", "tau", "sigma", "dil", "nt", "ns", "eff", "rel", "ah", "k", "bal", "cl")
    rec = [{k: [] for k in keys} for _ in specs]

    def record(u):
        for j, spec in enumerate(specs):
            sim, area = spec.sim, areas[j]
            force = fracture_forces(spec)
            cracks = sim.cracks()["type"]
            eff, rel = contact_areas(spec)
            flow = fracture_permeability(spec, zero_stress_aperture, closure_law)
            for key, value in zip(keys, (u, -force[0] / area, force[1] / area, sim.x[spec.upper_grip, 1].mean()
                                         - y0[j], np.sum(cracks == 0), np.sum(cracks == 1), eff, rel,
                                         flow.hydraulic_aperture, flow.permeability, flow.flow.balance,
                                         mean_closure(spec))):
                rec[j][key].append(value)
            if on_record is not None:
                on_record(j, spec, u)

    record(0.0)
    u = 0.0
    # The servo reads the force across the fracture every update: that series (one
    # sample per `interval` steps, a few hundred per record) is the shear curve without
    # the records' aliasing of its stick-slip, and the residual is its mean.
    fine = [{"u": [], "tau": [], "sigma": []} for _ in specs]
    servo = _NormalServo(grip, target, interval, cap=2.0 * speed)  # dilation up to tan(63 deg) of the speed
    for _ in range(records - 1):
        done = 0
        while done < per_record:
            chunk = interval
            grip.update_joint_sets()
            vy, _ = servo.speed()
            for j, area in enumerate(areas):
                fine[j]["u"].append(u)
                fine[j]["tau"].append(-servo.last_forces[j, 0] / area)
                fine[j]["sigma"].append(servo.last_forces[j, 1] / area)
            dt = grip.move([speed, vy], chunk)
            u += speed * chunk * dt
            done += chunk
        record(u)
    grip.hold()
    seconds = _time.process_time() - start
    results = []
    for j, spec in enumerate(specs):
        arrays = {k: np.array(v) for k, v in rec[j].items()}
        results.append(ShearResult(
            arrays["u"], arrays["tau"], arrays["sigma"], arrays["dil"], arrays["nt"], arrays["ns"], arrays["eff"],
            arrays["rel"], arrays["ah"], arrays["k"], arrays["bal"], float(normal_stress), float(speed),
            seconds=seconds, steps=spec.sim.steps - steps0[j], specimen=spec, joint_closure=arrays["cl"],
            sampled_displacement=np.array(fine[j]["u"]), sampled_shear_stress=np.array(fine[j]["tau"]),
            sampled_normal_stress=np.array(fine[j]["sigma"]), normal_closure=closure[j], closure_law=closure_law))
    return results


def shear_command(jrc=None, profile=None, normal_stress=None, displacement=None, discs=None, joint_friction=0.6,
                  dilation=0.0, speed=0.2, fast=False, seed=0, records=40, preset="granite",
                  profile_scale=1.0, faces="mismatched", band=None, band_r_min=None, profile_dx=None,
                  closure_law="linear") -> dict:
    """What ``python -m dem shear`` runs: a specimen (:func:`rough_joint_specimen`) and
    its direct shear test; returns :meth:`ShearResult.summary` with ``seconds`` the CPU
    time of both.  ``profile`` is a two-column file (:func:`dem.profiles.read_profile`,
    units of ``profile_scale`` m); without it a synthetic trace of ``jrc`` (default 10),
    sampled at ``profile_dx`` (m, default 0.5 mm).  ``band``, ``band_r_min`` (m): fine
    discs along the fracture (:func:`rough_joint_specimen`); ``closure_law``: the
    apertures' law (:func:`contact_aperture`)."""
    from ..materials import preset as material_preset
    from ..profiles import read_profile

    start = _time.process_time()
    if profile is not None and jrc is not None:
        raise ValueError("give --jrc or --profile, not both")
    if discs is not None and fast:
        raise ValueError("--fast sets the disc count: give --fast or --discs, not both")
    if band_r_min is not None and band is None:
        raise ValueError("--band-r-min is the radius of the band's discs: give --band too")
    if profile_dx is not None and profile is not None:
        raise ValueError("--profile-dx samples the synthetic trace of --jrc: a measured --profile has its own")
    _check_loading(normal_stress, displacement, speed, records)  # before the specimen is built
    _check_closure_law(closure_law)
    trace = read_profile(profile, profile_scale) if profile is not None else None
    joint = dict(friction=joint_friction, dilation_angle=dilation)
    spec = rough_joint_specimen(material_preset(preset), jrc=10.0 if jrc is None else jrc, profile=trace, n=discs,
                                fast=fast, seed=seed, joint=joint, faces=faces, band=band, band_r_min=band_r_min,
                                profile_dx=profile_dx)
    result = direct_shear_test(spec, normal_stress, displacement, speed=speed, records=records,
                               closure_law=closure_law)
    summary = result.summary()
    summary["seconds"] = _time.process_time() - start
    return summary


# ------------------------------------------------------------ the series as a sweep
#: Version of the specimen and shear procedure; part of every sweep run's parameters,
#: so that a record file never hands back figures of an older procedure.
PROCEDURE_VERSION = 6  # 6: fragments are grains in the aperture, not part of a face; 5: the aperture
#                        over the faces' overlap only; 4: the servo's gains 4 / 3 T, the
#                        residual from the servo's samples; 3: faces mismatched below the discs by
#                        default; 2: the records under "history"

#: The histories a sweep run returns beside the summary (ShearResult attributes).
HISTORIES = ("displacement", "shear_stress", "normal_stress", "dilation", "n_tensile", "n_shear",
             "effective_contact", "relative_contact", "hydraulic_aperture", "permeability", "balance",
             "joint_closure")


def shear_run(normal_stress: float, displacement: float, jrc: float = PAPER3_JRC, n: int | None = None,
              fast: bool = False, seed: int = 0, speed: float = 0.2, records: int = 40, joint_friction: float = 0.6,
              dilation: float = 0.0, hurst: float = 0.8, preset: str = "granite", faces: str = "mismatched",
              band: float | None = None, band_r_min: float | None = None, profile_dx: float | None = None,
              closure_law: str = "linear", procedure: int = PROCEDURE_VERSION) -> dict:
    """One direct shear test from JSON-like parameters (the run function of
    :func:`shear_sweep`): the specimen (:func:`rough_joint_specimen`, trace and packing
    from ``seed``; ``band``, ``band_r_min`` in m: fine discs along the fracture;
    ``profile_dx``, m: the trace's sampling), the test (:func:`direct_shear_test`, its
    apertures under ``closure_law``, :func:`contact_aperture`), and
    the result as a dict: :meth:`ShearResult.summary` (with the specimen's ``discs``,
    ``faces``, ``band``, ``fine_discs``, ``face_r_min``, ``face_radius``,
    ``trace_spacing``) and, under ``history``, the records against the displacement
    (lists, see :data:`HISTORIES`).  A result recorded before the band options and
    resumed by :func:`shear_sweep` lacks ``face_radius`` (the sweep fills in the rest).

    Everything random (trace, packing) comes from ``seed``, a parameter, so a run gives
    the same numbers on any worker and in any order.  ``seconds`` in the result is the
    run's CPU time (the one field that differs between two runs of the same parameters).
    """
    from ..materials import preset as material_preset

    if procedure != PROCEDURE_VERSION:
        raise ValueError(f"procedure version {procedure} asked for, this code runs {PROCEDURE_VERSION}")
    start = _time.process_time()
    _check_loading(normal_stress, displacement, speed, records)  # before the specimen is built
    _check_closure_law(closure_law)
    spec = rough_joint_specimen(material_preset(preset), jrc=jrc, n=n, fast=fast, seed=seed, hurst=hurst,
                                joint=dict(friction=joint_friction, dilation_angle=dilation), faces=faces,
                                band=band, band_r_min=band_r_min, profile_dx=profile_dx)
    result = direct_shear_test(spec, normal_stress, displacement, speed=speed, records=records,
                               closure_law=closure_law)
    out = result.summary()
    out["history"] = {name: getattr(result, name).tolist() for name in HISTORIES}
    out["seconds"] = _time.process_time() - start
    return out


def _recorded_before_the_band(params: dict, result: dict | None) -> dict | None:
    """A :func:`shear_run` result recorded before the ``band`` and ``profile_dx``
    options (no ``band`` key: a summary without :func:`specimen_facts`), with the facts
    its parameters tell without building the packing: such a run had no band
    (``band`` None, ``fine_discs`` 0, ``face_r_min`` the coarse discs' ``r_min``,
    :func:`coarse_material`) and a synthetic trace at Z2's 0.5 mm fitted to the box
    (``trace_spacing``).  ``face_radius``, the mean radius of the packed discs, stays
    out.  A result without ``closure_law`` (recorded before that option) gets the
    linear law's; any other result is handed back as it is."""
    if result is not None and "closure_law" not in result:
        result = dict(result, closure_law="linear")  # recorded before the option: the linear law
    if result is None or "band" in result:
        return result
    from ..materials import preset as material_preset

    # shear_run's specimen: rough_joint_specimen's default box, 0.070 x 0.038 m.
    length, height = 0.070, 0.038
    count = params.get("n")
    if count is None:
        count = FAST_DISCS if params.get("fast", False) else DEFAULT_DISCS
    filled = dict(result, band=None, fine_discs=0)
    filled["face_r_min"] = coarse_material(material_preset(params.get("preset", "granite")), count, length,
                                           height).r_min
    if params.get("profile_dx") is None:
        px, _ = rough_profile(length, params.get("jrc", PAPER3_JRC), hurst=params.get("hurst", 0.8),
                              seed=params.get("seed", 0))
        filled["trace_spacing"] = float(np.min(np.diff(px)))
    return filled


def shear_sweep(jobs, record=None, workers: int | None = None, scheduler: str | None = None,
                progress: bool | None = None):
    """Many direct shear tests (dicts of :func:`shear_run`'s arguments, e.g. paper 3's
    normal stresses) as one sweep (:func:`fracrock.sweep.sweep`): one after another with
    ``workers=1``, on a local dask cluster of ``workers`` processes, or on the cluster
    at ``scheduler``; resumes from the JSON-lines ``record``.  The procedure version
    joins every run's parameters, and so do ``band``, ``band_r_min`` and ``profile_dx``
    where a job gives them (a banded run and an unbanded one are two runs of the
    record); given as None they are left out, so a job without a band resumes the runs
    recorded before these options (and so is ``closure_law`` given as ``"linear"``,
    the law of the runs before it; a resumed result without it gets ``closure_law``
    ``"linear"``).  Those old results lack the specimen's figures
    (:func:`specimen_facts`): the sweep fills in what the parameters tell (``band``
    None, ``fine_discs`` 0, ``face_r_min`` the coarse discs' ``r_min``,
    ``trace_spacing`` Z2's 0.5 mm fitted to the trace), not ``face_radius`` (the mean
    radius of the packed discs: absent from them).  Returns the
    :class:`~fracrock.sweep.SweepResult` (``.results`` in the order of ``jobs``); a
    failed run raises ``RuntimeError`` naming it after the others have finished."""
    from fracrock.sweep import sweep

    from .run import warm_kernels

    jobs = list(jobs)
    for k, job in enumerate(jobs):
        if not isinstance(job, dict):
            raise ValueError(f"jobs[{k}] must be a dict of shear_run's arguments, got {type(job).__name__}")
        if "normal_stress" not in job or "displacement" not in job:
            raise ValueError(f"jobs[{k}] must give normal_stress (Pa) and displacement (m), got keys {sorted(job)}")
    # The options added after records were made: their defaults (None; "linear" for
    # the closure law) are left out of the parameters, so the run's key is the one
    # recorded before them.
    later = {"band": None, "band_r_min": None, "profile_dx": None, "closure_law": "linear"}
    params = [dict({k: v for k, v in job.items() if not (k in later and v == later[k])}, procedure=PROCEDURE_VERSION)
              for job in jobs]
    done = sweep(shear_run, params, record=record, workers=workers, scheduler=scheduler, progress=progress,
                 warm=warm_kernels).raise_failures()
    # Runs recorded before the band options: one shape of result for the whole sweep.
    runs = [replace(run, result=_recorded_before_the_band(run.params, run.result)) for run in done.runs]
    return replace(done, runs=runs)
