"""The energy ledger closes: stored + dissipated + released - work in stays constant.

Every term is summed in the kernels from its own force and the time-centred velocity
``(v(n-1/2) + v(n+1/2)) / 2``; none is computed as what the others leave over, so
each test below fails if a term is missing or wrong (leaving one out breaks the
balance by the size of that term, 10-100 % here).  What remains is the integrator's
own error, second order in ``dt``.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from dem import LinearContact, Simulation, Walls
from dem.bonds import ParallelBond

from .test_mechanics import random_gas

R = 1e-3


def gas(fraction, n=400, friction=0.5, damping_ratio=0.2, local_damping=0.3, **kw):
    """The 400-disc gas in a box of the issue (no gravity), at ``fraction`` of the
    critical time step."""
    x, r, v, size = random_gas(n, seed=1, speed=0.3)
    contact = LinearContact(1e5, 5e4, friction=friction, damping_ratio=damping_ratio)
    critical = Simulation(x, r, contact, walls=Walls.box(size, size)).critical_dt
    return Simulation(x, r, contact, walls=Walls.box(size, size), velocity=v, local_damping=local_damping,
                      dt=fraction * critical, **kw), size


def drift(sim, steps, scale, samples=10):
    """Largest ``|balance - balance(0)| / scale`` over ``samples`` points of the run."""
    e0, worst = sim.energy_balance(), 0.0
    for _ in range(samples):
        sim.run(steps // samples)
        worst = max(worst, abs(sim.energy_balance() - e0) / scale)
    return worst


@pytest.fixture(scope="module")
def gas_drifts():
    """Drift with friction, dashpots and local damping all on, over the simulated time
    of 2e4 steps at 0.2 of the critical step, for three time steps."""
    result = {}
    for fraction in (0.2, 0.1, 0.05):
        sim, _ = gas(fraction)
        k0 = sim.kinetic_energy()
        result[fraction] = drift(sim, int(20000 * 0.2 / fraction), k0), sim.energy_ledger(), k0
    return result


def test_gas_ledger_closes_with_friction_dashpots_and_local_damping(gas_drifts):
    worst, ledger, k0 = gas_drifts[0.05]
    # Each mechanism took a real share (so a wrong one would show), and most of the
    # energy is gone.
    assert min(ledger["friction"], ledger["dashpots"], ledger["local_damping"]) > 0.02 * k0
    assert ledger["kinetic"] + ledger["strain"] < 0.01 * k0
    assert worst < 1e-3  # measured 1.4e-4


def test_gas_ledger_error_is_second_order_in_dt(gas_drifts):
    # Measured 2.7e-3, 6.2e-4, 1.4e-4: a factor 4.3 per halving.  First order
    # (the old half-step sums) would give 2.
    coarse, middle, fine = (gas_drifts[f][0] for f in (0.2, 0.1, 0.05))
    assert coarse / middle > 3.0 and middle / fine > 3.0


def bonded_lattice(fraction, strength=1e9, speed=0.05, friction=0.0):
    """A 10 x 10 square lattice of touching discs, all bonded, shaken by random
    velocities and spins: it vibrates, bonds storing much of the energy."""
    grid = np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2)
    x, r = grid * 2.0 * R, np.full(100, R)
    rng = np.random.default_rng(0)
    bond = ParallelBond(modulus=1e9, stiffness_ratio=2.0, tensile_strength=strength, cohesion=strength)
    contact = LinearContact(1e9, 5e8, friction=friction)
    critical = Simulation(x, r, contact, bond=bond).critical_dt
    sim = Simulation(x, r, contact, bond=bond, velocity=rng.normal(0, speed, (100, 2)), dt=fraction * critical)
    assert sim.bond_contacts(gap=1e-6 * R) == 180
    sim.spin[:] = rng.normal(0, speed / R, 100)
    return sim


def test_bonded_lattice_ledger_counts_bond_strain_energy():
    sim = bonded_lattice(0.05)
    e0 = sim.energy_balance()
    bond_share = 0.0
    worst = 0.0
    for _ in range(20):
        sim.run(4000)
        bond_share = max(bond_share, sim.bond_energy() / e0)
        worst = max(worst, abs(sim.energy_balance() - e0) / e0)
    assert sim.n_cracks == 0 and bond_share > 0.2  # the bonds hold a large share
    assert worst < 1e-3


def test_breaking_bonds_release_their_strain_energy():
    # Weak bonds shaken hard: some break; their strain energy at break is logged.
    sim = bonded_lattice(0.05, strength=2e6, speed=0.5, friction=0.5)
    e0 = sim.energy_balance()
    worst = drift(sim, 80000, e0, samples=20)
    ledger = sim.energy_ledger()
    assert sim.n_cracks > 0 and ledger["bond_breakage"] > 1e-3 * e0
    assert worst < 1e-3


def test_moving_wall_work_enters_the_ledger():
    # The top wall comes down and compresses the gas: its work is energy in.
    sim, size = gas(0.05, n=100)
    sim.wall_velocity[3] = [0.0, -0.05]  # m/s: 10 % of the box in the run
    k0 = sim.kinetic_energy()
    worst = drift(sim, 20000, k0)
    ledger = sim.energy_ledger()
    assert ledger["boundary_work"] > 0.1 * k0
    assert worst < 1e-3


def test_prescribed_disc_and_external_force_work_enter_the_ledger():
    # A fixed disc driven through the gas, and a steady external force on every disc
    # (as a fluid's drag would be), both do work on the discs.
    x, r, v, size = random_gas(100, seed=2, speed=0.3)
    fixed = np.zeros(100, dtype=bool)
    fixed[0] = True
    v[0] = [0.05, 0.03]  # m/s: about 8 mm through the 3 cm box in the run
    contact = LinearContact(1e5, 5e4, friction=0.5, damping_ratio=0.2)
    critical = Simulation(x, r, contact, walls=Walls.box(size, size)).critical_dt
    sim = Simulation(x, r, contact, walls=Walls.box(size, size), velocity=v, fixed=fixed, local_damping=0.1,
                     dt=0.05 * critical)
    sim.external[1:] = [5e-2, -2e-2]  # N, about the discs' weight
    k0 = sim.kinetic_energy()
    worst = drift(sim, 20000, k0)
    ledger = sim.energy_ledger()
    # Both larger than the tolerance (leaving one out would fail the balance).
    assert abs(ledger["boundary_work"]) > 3e-3 * k0 and abs(ledger["external_work"]) > 0.05 * k0
    assert worst < 1e-3


def test_threads_give_the_same_bits():
    # Two copies of the bundled bed side by side (2e4 discs, enough to run on threads)
    # settle for 200 steps; the final positions must be the same bytes for 1, 2 and 3
    # threads.
    from dem.simulation import THREADED_MIN_DISCS

    env = dict(os.environ, NUMBA_NUM_THREADS="3")
    sums = set()
    for threads in (1, 2, 3):
        out = subprocess.run([sys.executable, "-m", "dem", "bench", "granular", "--tile", "2",
                              "--steps", "200", "--threads", str(threads), "--json"],
                             capture_output=True, text=True, env=env, check=True)
        result = json.loads(out.stdout)
        assert result["threads"] == threads and result["n"] == 20000 >= THREADED_MIN_DISCS
        sums.add(result["state_checksum"])
    assert len(sums) == 1
