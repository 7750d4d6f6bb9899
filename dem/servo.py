"""Servo-controlled walls: move a wall so that the stress on it reaches a target.

PFC's rule: every control step the wall moves along its inward normal with speed
``u = G (sigma_target - sigma_wall)``, ``G = alpha A / (k_n N_c dt)``, where ``A`` is the
wall's loaded area (length times thickness), ``N_c`` the number of discs touching it and
``alpha`` (< 1) a relaxation factor: the change of wall force in one step is then
``alpha`` times the error.  Stresses compression positive, Pa.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ServoWall", "run_with_servos"]


@dataclass
class ServoWall:
    """Servo on wall ``wall`` of a simulation: target stress (Pa, compression positive),
    loaded ``length`` (m), relaxation ``alpha``, and speed cap ``max_speed`` (m/s; by
    default the wall moves at most 0.1 % of the smallest radius per step, so that it
    cannot run into the discs faster than their contacts answer)."""

    wall: int
    target_stress: float
    length: float
    alpha: float = 0.5
    max_speed: float | None = None

    def stress(self, sim) -> float:
        """Normal stress the discs' springs put on the wall, Pa, compression positive.

        The elastic part only (disc-wall contacts follow the default linear law,
        :attr:`Simulation.wall_law`, whatever models the disc-disc pairs carry): the dashpot force grows with the wall's own speed, and
        feeding it back drives the servo into a limit cycle (measured: +-15 % of the
        target at 10 kPa).
        """
        gap = (sim.x - sim.wall_point[self.wall]) @ sim.wall_normal[self.wall]
        overlap = np.maximum(sim.radius - gap, 0.0)
        return float(sim.wall_law.normal_stiffness * overlap.sum() / (self.length * sim.thickness))

    def update(self, sim, interval: int = 1) -> None:
        """Set the wall's speed for the next ``interval`` steps (the gain divides by the
        time the wall will move, ``interval * dt``, so that alpha keeps its meaning)."""
        gap = (sim.x - sim.wall_point[self.wall]) @ sim.wall_normal[self.wall]
        touching = max(int(np.sum(gap < sim.radius)), 1)
        gain = self.alpha * self.length * sim.thickness / (sim.wall_law.normal_stiffness * touching * sim.dt * interval)
        cap = 1e-3 * sim.radius.min() / sim.dt if self.max_speed is None else self.max_speed
        speed = np.clip(gain * (self.target_stress - self.stress(sim)), -cap, cap)
        sim.wall_velocity[self.wall] = speed * sim.wall_normal[self.wall]


def run_with_servos(sim, steps: int, servos, every: int = 1):
    """Advance ``steps`` steps, updating every servo each ``every`` steps."""
    done = 0
    while done < steps:
        chunk = min(every, steps - done)
        sim.run(chunk)
        for servo in servos:
            servo.update(sim, every)
        done += chunk
    return sim
