"""Two equal discs in a head-on collision: restitution and contact time against theory.

For the linear spring-dashpot with damping ratio ``beta``: the overlap is a damped
oscillation of frequency ``omega_d = omega_0 sqrt(1 - beta^2)``, ``omega_0 = sqrt(k /
m_eff)``, the contact lasts ``pi / omega_d`` and the restitution coefficient is
``exp(-pi beta / sqrt(1 - beta^2))``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import LinearContact
from .simulation import Simulation

__all__ = ["ImpactResult", "two_disc_impact"]


@dataclass(frozen=True)
class ImpactResult:
    restitution: float
    contact_time: float
    restitution_theory: float
    contact_time_theory: float


def two_disc_impact(damping_ratio: float = 0.3, radius: float = 1e-3, speed: float = 0.1,
                    stiffness: float = 1e6, density: float = 2650.0, steps_per_contact: int = 400) -> ImpactResult:
    """Collide two discs at ``+-speed`` (m/s); measure restitution and contact time."""
    contact = LinearContact(stiffness, stiffness, friction=0.0, damping_ratio=damping_ratio)
    gap = 0.0  # touching at t = 0: the contact starts on a step boundary
    x = np.array([[0.0, 0.0], [2 * radius + gap, 0.0]])
    mass = density * np.pi * radius**2
    m_eff = mass / 2
    omega_d = np.sqrt(stiffness / m_eff) * np.sqrt(1 - damping_ratio**2)
    t_contact = np.pi / omega_d
    dt = t_contact / steps_per_contact
    sim = Simulation(x, [radius, radius], contact, dt=dt, density=density,
                     velocity=[[speed, 0.0], [-speed, 0.0]], skin=2 * radius)
    touching_steps = 0
    approach = 2 * speed
    for _ in range(int((gap / approach + 3 * t_contact) / dt)):
        sim.run(1)
        if np.hypot(*(sim.x[1] - sim.x[0])) < 2 * radius:
            touching_steps += 1
    separation = sim.v[1, 0] - sim.v[0, 0]
    return ImpactResult(
        restitution=float(separation / approach),
        contact_time=float(touching_steps * dt),
        restitution_theory=float(np.exp(-np.pi * damping_ratio / np.sqrt(1 - damping_ratio**2))),
        contact_time_theory=float(t_contact),
    )
