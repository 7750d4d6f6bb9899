"""The standard granular benchmark: a settled bed of discs under gravity in a box.

Physics (fixed, so that codes can be compared): unit-thickness discs of density 2650,
linear contacts k_n = k_s = 1e6 N/m, friction 0.5 with discs and walls, viscous damping
ratio 0.3 (normal and tangential, for the pair's effective mass), gravity 9.81 along -y,
walls at x = 0, x = W, y = 0, y = H, dt = 0.2 sqrt(m_min / k_n), skin 0.5 r_min.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .contact import LinearContact
from .simulation import Simulation, Walls

__all__ = ["read_packing", "tile_packing", "granular_benchmark"]


def read_packing(path):
    """``(width, height, x (n, 2), r (n,))`` from a packing file: first line ``# W H``,
    then ``x y r`` per disc (m)."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"packing file {str(path)!r} does not exist")
    with open(path) as f:
        header = f.readline().split()
    if len(header) != 3 or header[0] != "#":
        raise ValueError(f"{path.name}: the first line must be '# W H', got {' '.join(header)!r}")
    width, height = float(header[1]), float(header[2])
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[1] != 3:
        raise ValueError(f"{path.name}: every disc line must be 'x y r'")
    return width, height, data[:, :2].copy(), data[:, 2].copy()


def tile_packing(width, x, r, copies: int):
    """``copies`` beds side by side, every second one mirrored in x (dense seams)."""
    xs, rs = [], []
    for k in range(copies):
        xk = x.copy()
        if k % 2 == 1:
            xk[:, 0] = width - xk[:, 0]
        xk[:, 0] += k * width
        xs.append(xk)
        rs.append(r)
    return copies * width, np.vstack(xs), np.concatenate(rs)


def granular_benchmark(packing, steps: int = 1000, copies: int = 1) -> dict:
    """Run the benchmark; returns the JSON fields of ``python -m dem bench granular``."""
    width, height, x, r = read_packing(packing)
    if copies > 1:
        width, x, r = tile_packing(width, x, r, copies)
    contact = LinearContact(1e6, 1e6, friction=0.5, damping_ratio=0.3)
    mass_min = 2650.0 * np.pi * r.min() ** 2
    dt = 0.2 * np.sqrt(mass_min / contact.normal_stiffness)
    # JIT compile (cached on disk after the first process) on a tiny copy of the problem.
    t0 = time.perf_counter()
    Simulation(x[:50], r[:50], contact, dt=dt, walls=Walls.box(width, height), gravity=(0, -9.81)).run(2)
    compile_s = time.perf_counter() - t0
    sim = Simulation(x, r, contact, dt=dt, walls=Walls.box(width, height), gravity=(0.0, -9.81),
                     skin=0.5 * r.min(), overlap_tolerance=0.5)
    wall, cpu = time.perf_counter(), time.process_time()
    sim.run(steps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    n = len(r)
    return dict(
        n=n,
        steps=steps,
        particle_steps_per_s=n * steps / wall,
        particle_steps_per_cpu_s=n * steps / cpu,
        contacts_per_particle=2.0 * sim.contacts() / n,  # each contact counts for both discs
        neighbour_rebuilds=sim.rebuilds,
        compile_s=compile_s,
        kinetic_energy=sim.kinetic_energy(),
        dt=dt,
    )
