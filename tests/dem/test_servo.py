"""A servo-controlled wall holds its target stress."""

import numpy as np
import pytest

from dem import LinearContact, Simulation, Walls
from dem.servo import ServoWall, run_with_servos


def test_servo_wall_reaches_and_holds_its_target():
    rng = np.random.default_rng(0)
    radius = 1e-3
    cols, rows = 10, 10
    x, y = np.meshgrid(np.arange(cols) + 0.5, np.arange(rows) + 0.5)
    positions = np.column_stack([x.ravel(), y.ravel()]) * 2.1 * radius
    width = cols * 2.1 * radius
    walls = Walls.box(width, rows * 2.1 * radius + 0.5 * radius)
    r = rng.uniform(0.95, 1.0, len(positions)) * radius
    sim = Simulation(positions, r, LinearContact(1e6, 1e6, friction=0.3, damping_ratio=0.2), walls=walls,
                     local_damping=0.7)
    servo = ServoWall(wall=3, target_stress=1e4, length=width)  # the top wall, 10 kPa
    run_with_servos(sim, 6000, [servo])
    history = []
    for _ in range(20):
        run_with_servos(sim, 50, [servo])
        history.append(servo.stress(sim))
    # Within 1 % of the target, and the bottom wall carries the same force (no gravity).
    assert np.mean(history) == pytest.approx(1e4, rel=1e-2)
    assert max(abs(np.array(history) / 1e4 - 1)) < 2e-2
    bottom = -(sim.wall_force[2] @ sim.wall_normal[2]) / width
    assert bottom == pytest.approx(1e4, rel=2e-2)
