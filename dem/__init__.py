"""dem: a 2D bonded-disc DEM (PFC2D-like), state as arrays, hot loops compiled with numba.

Modules, from the core outwards:

* ``contact`` — the linear contact law (springs, Coulomb friction, dashpots);
* ``bonds`` — parallel bonds that break in tension and shear, with a crack log;
* ``joints`` — the smooth joint (PFC2D smoothjoint): forces on a joint plane, Coulomb
  slip with dilation, optional bonded strength;
* ``assigned`` — the table of assigned contacts (model code, parameters, history);
* ``neighbours`` — cell list and Verlet list with a skin;
* ``simulation`` — :class:`Simulation`: discs, walls (lines and circles), leapfrog with
  local damping, critical time step, checkpoints;
* ``servo``, ``genesis``, ``measure`` — servo walls, sample packing and carving, stress /
  porosity / coordination;
* ``materials`` — the papers' rocks (contact and bond parameters, presets);
* ``fluid`` — the pore network of a disc assembly on fracnet (domains and pipes),
  pore pressure in time, its forces on the discs;
* ``lab`` — the virtual laboratory: specimens, uniaxial / biaxial / Brazilian tests,
  calibration, injection and hydraulic fracturing, the hollow cylinder, direct shear
  of a rough fracture;
* ``profiles``, ``shear_theory`` — rough fracture traces (Z2, JRC, self-affine
  synthesis, profile files), the gap and contact of two faces; Barton's peak shear
  strength;
* ``bench``, ``impact``, ``verification``, ``export``, ``cli`` — benchmarks, checks
  against theory, VTU and pictures, ``python -m dem``.
"""

from .contact import LinearContact
from .joints import SmoothJoint
from .simulation import Simulation, Walls, critical_time_step

__all__ = ["LinearContact", "SmoothJoint", "Simulation", "Walls", "critical_time_step"]
