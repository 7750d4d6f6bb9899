"""dem's verification cases, registered in the ``fracrock.verification`` group."""

from __future__ import annotations

import numpy as np

from fracnet.verification import Check

from .contact import LinearContact
from .impact import two_disc_impact
from .simulation import Simulation, Walls


def case_impact() -> list[Check]:
    """Two-disc impact, damping ratio 0.3: restitution exp(-pi b / sqrt(1 - b^2))."""
    r = two_disc_impact(0.3, steps_per_contact=400)
    return [
        Check("two-disc impact (beta 0.3)", "restitution", r.restitution_theory, r.restitution, 1e-2),
        Check("two-disc impact (beta 0.3)", "contact time (s)", r.contact_time_theory, r.contact_time, 1e-2),
    ]


def case_rolling() -> list[Check]:
    """A disc launched sliding on a frictional floor ends rolling at 2/3 of its speed."""
    radius, k, g = 1e-3, 1e6, 9.81
    mass = 2650 * np.pi * radius**2
    sim = Simulation([[0.01, radius - mass * g / k]], [radius], LinearContact(k, k, friction=0.3, damping_ratio=0.3),
                     walls=Walls(np.array([[0.0, 0.0]]), np.array([[0.0, 1.0]])), gravity=(0.0, -g),
                     velocity=[[0.1, 0.0]])
    sim.run(int(0.05 / sim.dt))
    return [Check("sliding disc -> rolling", "final speed / initial", 2.0 / 3.0, sim.v[0, 0] / 0.1, 1e-2)]


def case_free_fall() -> list[Check]:
    sim = Simulation([[0.0, 1.0]], [1e-3], LinearContact(1e6, 1e6), gravity=(0.0, -9.81), dt=1e-5).run(20000)
    return [Check("free fall", "velocity after 0.2 s (m/s)", -9.81 * sim.time, sim.v[0, 1], 1e-9)]


def cases():
    return [case_impact, case_rolling, case_free_fall]
