"""dem: a 2D disc DEM (PFC2D-like), state as arrays, hot loops compiled with numba.

So far: linear contacts with friction and dashpots, rigid walls, Verlet lists with a
skin, leapfrog with local damping, critical time step, checkpoints, the granular
benchmark and the two-disc impact (issue 4 continues with bonds, servos, genesis and
the virtual lab tests).
"""

from .contact import LinearContact
from .simulation import Simulation, Walls, critical_time_step

__all__ = ["LinearContact", "Simulation", "Walls", "critical_time_step"]
