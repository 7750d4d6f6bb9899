"""The disc DEM against theory: collisions, energy, free fall, rolling, kernels."""

import numpy as np
import pytest

from dem import LinearContact, Simulation, Walls, critical_time_step
from dem.contact import pair_forces_reference
from dem.impact import two_disc_impact
from dem.neighbours import build_verlet_list, build_verlet_list_threads, verlet_pairs
from dem.simulation import _disc_forces


@pytest.mark.parametrize("beta", [0.0, 0.3, 0.6])
def test_two_disc_impact_restitution_and_contact_time(beta):
    r = two_disc_impact(beta, steps_per_contact=400)
    # The dashpot sees half-step velocities: first order in dt, ~2 beta / steps.
    assert r.restitution == pytest.approx(r.restitution_theory, rel=1e-2)
    assert r.contact_time == pytest.approx(r.contact_time_theory, rel=1e-2)


def test_impact_error_is_first_order_in_dt():
    coarse, fine = (two_disc_impact(0.3, steps_per_contact=s) for s in (200, 400))
    ratio = (coarse.restitution - coarse.restitution_theory) / (fine.restitution - fine.restitution_theory)
    assert ratio == pytest.approx(2.0, rel=0.05)


def random_gas(n=60, seed=0, speed=0.2):
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n]
    x = (grid + 0.5) * 3e-3 + rng.uniform(-3e-4, 3e-4, (n, 2))
    r = rng.uniform(0.8e-3, 1.2e-3, n)
    v = rng.normal(0, speed, (n, 2))
    return x, r, v, side * 3e-3


def test_energy_is_conserved_without_damping_or_friction():
    x, r, v, size = random_gas()
    contact = LinearContact(1e5, 1e5, friction=0.0, damping_ratio=0.0)
    sim = Simulation(x, r, contact, walls=Walls.box(size, size), velocity=v)
    e0 = sim.energy_balance()
    history = []
    for _ in range(100):
        sim.run(100)
        history.append(sim.energy_balance())
    # Leapfrog is symplectic: the energy oscillates but does not drift.  Taken
    # time-centred (energy_balance), over 1e4 steps with many collisions at a fifth of
    # the critical step: within 5e-3 (measured 2e-3; the drift's dt^2 convergence is
    # in test_energy.py).
    assert sim.rebuilds > 0 and sim.contacts() >= 0
    assert np.max(np.abs(np.array(history) / e0 - 1)) < 5e-3
    assert np.all(sim.energy == 0.0)  # nothing was dissipated, nothing worked on the discs


def test_free_fall():
    contact = LinearContact(1e6, 1e6)
    sim = Simulation([[0.0, 1.0]], [1e-3], contact, gravity=(0.0, -9.81), dt=1e-5)
    sim.run(20000)
    t = sim.time
    # Leapfrog starting from v(0) as v(-dt/2): position error g dt t / 2 at most.
    assert sim.x[0, 1] == pytest.approx(1.0 - 0.5 * 9.81 * t**2, abs=9.81 * sim.dt * t)
    assert sim.v[0, 1] == pytest.approx(-9.81 * t, rel=1e-9)


def test_sliding_disc_ends_rolling_at_two_thirds_of_its_speed():
    radius, k, g = 1e-3, 1e6, 9.81
    mass = 2650 * np.pi * radius**2
    y0 = radius - mass * g / k  # resting on the floor
    contact = LinearContact(k, k, friction=0.3, damping_ratio=0.3)
    sim = Simulation([[0.01, y0]], [radius], contact, walls=Walls(np.array([[0.0, 0.0]]), np.array([[0.0, 1.0]])),
                     gravity=(0.0, -g), velocity=[[0.1, 0.0]])
    sim.run(int(0.05 / sim.dt))
    # Friction brakes the slide and spins the disc up until v = omega r: for a solid
    # disc (I = m r^2 / 2) that happens at 2/3 of the initial speed.
    assert sim.v[0, 0] == pytest.approx(0.1 * 2 / 3, rel=1e-2)
    assert -sim.spin[0] * radius == pytest.approx(sim.v[0, 0], rel=1e-2)
    # On a frictionless (lubricated) wall the same disc slides on at its speed, unspun.
    slick = Simulation([[0.01, y0]], [radius], contact, walls=Walls(np.array([[0.0, 0.0]]), np.array([[0.0, 1.0]])),
                       gravity=(0.0, -g), velocity=[[0.1, 0.0]], wall_friction=0.0)
    slick.run(int(0.05 / slick.dt))
    assert slick.v[0, 0] == pytest.approx(0.1, rel=1e-12) and slick.spin[0] == 0.0


def test_kernel_matches_numpy_reference():
    rng = np.random.default_rng(4)
    n = 40
    x = rng.random((n, 2)) * 0.02
    r = rng.uniform(1e-3, 2e-3, n)
    v = rng.normal(0, 0.1, (n, 2))
    spin = rng.normal(0, 50, n)
    mass = 2650 * np.pi * r**2
    start, neighbour, _ = build_verlet_list(x, r, 1e-3, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
    shear = rng.normal(0, 1e-2, len(neighbour))
    contact = LinearContact(1e5, 4e4, friction=0.4, damping_ratio=0.2)
    dt = 1e-6
    force, torque, energy = np.zeros((n, 2)), np.zeros(n), np.zeros(3)
    kernel_shear = shear.copy()
    _disc_forces(x, v, spin, r, 1 / mass, start, neighbour, kernel_shear, 1e5, 4e4, 0.4, 0.2, dt, force, torque, energy)
    pairs = verlet_pairs(start, neighbour)
    ref_force, ref_torque, ref_shear = pair_forces_reference(x, v, spin, r, mass, pairs, shear, contact, dt)
    assert np.abs(ref_force).max() > 0  # the case has contacts
    np.testing.assert_allclose(force, ref_force, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(torque, ref_torque, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(kernel_shear, ref_shear, rtol=1e-12, atol=1e-18)


def test_verlet_list_holds_every_close_pair_and_keeps_history():
    rng = np.random.default_rng(2)
    x = rng.random((300, 2)) * 0.05
    r = rng.uniform(5e-4, 1e-3, 300)
    skin = 3e-4
    empty = np.zeros(0, np.int64)
    start, neighbour, shear = build_verlet_list(x, r, skin, empty, empty, np.zeros(0))
    listed = {tuple(p) for p in verlet_pairs(start, neighbour)}
    assert listed == _close_pairs(x, r, skin)
    # Rebuilding with the same positions carries every shear force over.
    history = rng.random(len(neighbour))
    _, neighbour2, shear2 = build_verlet_list(x, r, skin, start, neighbour, history)
    np.testing.assert_array_equal(neighbour2, neighbour)
    np.testing.assert_array_equal(shear2, history)
    # Each row sorted (the carry-over and drop_pairs merge sorted rows).
    i = verlet_pairs(start, neighbour)[:, 0]
    assert np.all((np.diff(neighbour) > 0) | (np.diff(i) > 0))
    # The threaded step's form (the discs' rows scanned on threads) gives the same list,
    # and carries a moved list's history over as the serial one does.
    moved = x + rng.normal(0, 2e-4, x.shape)
    serial = build_verlet_list(moved, r, skin, start, neighbour, history)
    threaded = build_verlet_list_threads(moved, r, skin, start, neighbour, history)
    assert 0 < np.count_nonzero(serial[2]) < len(serial[2])  # pairs kept and pairs new
    for a, b in zip(serial, threaded):
        np.testing.assert_array_equal(a, b)


def _close_pairs(x, r, skin):
    """The pairs within the Verlet distance ``r_i + r_j + skin``, by brute force."""
    d = np.hypot(*(x[:, None] - x[None]).transpose(2, 0, 1))
    n = len(x)
    return {(i, j) for i in range(n) for j in range(i + 1, n) if d[i, j] < r[i] + r[j] + skin}


def test_threaded_verlet_list_is_the_brute_force_list_at_every_thread_count():
    # Checked against pairs found in Python, not against the serial form (the same
    # source): the moved discs' list holds exactly the close pairs; a pair listed
    # before keeps its shear force, a new pair starts at 0, a pair no longer close is
    # gone.  At every thread count, since each thread fills rows of its own.
    import numba

    rng = np.random.default_rng(5)
    n, skin = 300, 3e-4
    x = rng.random((n, 2)) * 0.05
    r = rng.uniform(5e-4, 1e-3, n)
    empty = np.zeros(0, np.int64)
    start, neighbour, _ = build_verlet_list(x, r, skin, empty, empty, np.zeros(0))
    before = [tuple(p) for p in verlet_pairs(start, neighbour).tolist()]
    history = rng.uniform(1.0, 2.0, len(before))  # none is 0: a kept pair is told from a new one
    old = dict(zip(before, history))
    moved = x + rng.normal(0, 2e-4, x.shape)
    close = _close_pairs(moved, r, skin)
    assert close - old.keys() and old.keys() - close and close & old.keys()  # new, dropped and kept pairs
    threads = numba.get_num_threads()
    try:
        for count in range(1, numba.config.NUMBA_NUM_THREADS + 1):
            numba.set_num_threads(count)
            new_start, new_neighbour, shear = build_verlet_list_threads(moved, r, skin, start, neighbour, history)
            listed = [tuple(p) for p in verlet_pairs(new_start, new_neighbour).tolist()]
            assert len(listed) == len(set(listed)) and set(listed) == close, count
            expected = [old.get(pair, 0.0) for pair in listed]
            np.testing.assert_array_equal(shear, expected, err_msg=f"{count} threads")
    finally:
        numba.set_num_threads(threads)


def test_checkpoint_resume_is_bit_identical(tmp_path):
    x, r, v, size = random_gas(40, seed=3)
    contact = LinearContact(1e5, 5e4, friction=0.5, damping_ratio=0.2)
    make = lambda: Simulation(x, r, contact, walls=Walls.box(size, size), velocity=v, gravity=(0, -9.81))  # noqa: E731
    straight = make().run(3000)
    first = make().run(1500)
    first.save(tmp_path / "state.npz")
    second = make().resume(tmp_path / "state.npz").run(1500)
    np.testing.assert_array_equal(second.x, straight.x)
    np.testing.assert_array_equal(second.v, straight.v)
    np.testing.assert_array_equal(second.spin, straight.spin)
    assert second.steps == 3000 and second.rebuilds == straight.rebuilds


def test_critical_time_step_and_bad_input():
    contact = LinearContact(1e6, 1e6)
    m = 2650 * np.pi * 1e-6
    assert critical_time_step([m], [1e-3], contact) == pytest.approx(np.sqrt(m / 3 / 1e6))
    with pytest.raises(ValueError, match="critical time step"):
        Simulation([[0, 0]], [1e-3], contact, dt=1.0)
    with pytest.raises(ValueError, match="radius"):
        Simulation([[0, 0], [1, 1]], [1e-3, np.nan], contact)
    with pytest.raises(ValueError, match="radius"):
        Simulation([[0, 0], [1, 1]], [1e-3, -1e-3], contact)
    with pytest.raises(ValueError, match="overlap"):
        Simulation([[0, 0], [1e-3, 0]], [1e-3, 1e-3], contact)
    with pytest.raises(ValueError, match="unknown contact model"):
        Simulation([[0, 0]], [1e-3], contact, model="hertz")
    with pytest.raises(ValueError, match="density"):
        Simulation([[0, 0]], [1e-3], contact, density=0.0)
    with pytest.raises(ValueError, match="damping_ratio"):
        LinearContact(1e6, 1e6, damping_ratio=1.0)
    with pytest.raises(ValueError, match="wall_friction"):
        Simulation([[0, 0]], [1e-3], contact, wall_friction=-0.1)


def test_energy_ledger_balances_with_friction_and_damping():
    # A dissipative gas under gravity: what is stored plus what was dissipated stays
    # equal to the initial energy.  The dissipated work is summed with time-centred
    # velocities (second order in dt): at a fifth of the critical step, within 5e-3
    # after 80 % of the energy is gone (tighter at smaller steps: test_energy.py).
    x, r, v, size = random_gas(40, seed=5, speed=0.3)
    sim = Simulation(x, r, LinearContact(1e5, 5e4, friction=0.4, damping_ratio=0.2), walls=Walls.box(size, size),
                     velocity=v, gravity=(0.0, -9.81), local_damping=0.1)
    total = lambda e: e["kinetic"] + e["strain"] + e["potential"] + e["friction"] + e["dashpots"] + e["local_damping"]  # noqa: E731
    e0, b0 = total(sim.energy_ledger()), sim.energy_balance()
    assert b0 == pytest.approx(e0, rel=1e-12)  # the same sum before the first step
    sim.run(20000)
    ledger = sim.energy_ledger()
    assert ledger["friction"] > 0 and ledger["dashpots"] > 0 and ledger["local_damping"] > 0
    assert sim.energy_balance() == pytest.approx(b0, rel=5e-3)
    assert ledger["kinetic"] + ledger["strain"] + ledger["potential"] < 0.5 * e0  # it did dissipate


def test_export_and_picture(tmp_path):
    import meshio

    from dem.export import plot_discs, write_cracks_vtu, write_discs_vtu

    x, r, v, size = random_gas(30, seed=6)
    sim = Simulation(x, r, LinearContact(1e5, 1e5), walls=Walls.box(size, size), velocity=v).run(10)
    write_discs_vtu(sim, tmp_path / "discs.vtu")
    mesh = meshio.read(tmp_path / "discs.vtu")
    np.testing.assert_allclose(mesh.point_data["radius"], sim.radius)
    assert {"stress_xx", "stress_yy", "stress_xy", "velocity"} <= set(mesh.point_data)
    write_cracks_vtu(sim, tmp_path / "cracks.vtu")
    image = plot_discs(sim, filename=tmp_path / "discs.png", window_size=(300, 300))
    assert image.shape[:2] == (300, 300) and image.std() > 0


@pytest.mark.parametrize("inside", [True, False])
def test_disc_rests_on_a_circular_wall(inside):
    # A disc under gravity settles on the bottom of a circular container, or on top of
    # a circular cavity, at the elastic overlap m g / k_n.
    radius, big, k, g = 1e-3, 0.01, 1e6, 9.81
    mass = 2650 * np.pi * radius**2
    y0 = -big + radius + 1e-4 if inside else big + radius + 1e-4
    sim = Simulation([[0.0, y0]], [radius], LinearContact(k, k, friction=0.5, damping_ratio=0.5),
                     walls=Walls.circles([[0.0, 0.0]], [big], [inside]), gravity=(0.0, -g), local_damping=0.3)
    sim.run(20000)
    rest = -big + radius - mass * g / k if inside else big + radius - mass * g / k
    assert sim.x[0, 1] == pytest.approx(rest, abs=1e-3 * mass * g / k + 1e-12)
    assert sim.circle_force[0, 1] == pytest.approx(-mass * g, rel=1e-3)  # the wall carries the weight


def test_chunked_run_equals_one_run():
    x, r, v, size = random_gas(30, seed=8)
    contact = LinearContact(1e5, 5e4, friction=0.5, damping_ratio=0.1)
    a = Simulation(x, r, contact, walls=Walls.box(size, size), velocity=v).run(1000)
    b = Simulation(x, r, contact, walls=Walls.box(size, size), velocity=v).run(1000, progress=True, chunk=37)
    np.testing.assert_array_equal(a.x, b.x)
    assert b.steps == 1000 and b.time == pytest.approx(a.time)


def test_set_threads_refuses_bad_counts():
    from dem.simulation import set_threads

    for bad in (0, -1, 10**6, 1.5):
        with pytest.raises(ValueError, match="threads"):
            set_threads(bad)
    assert set_threads(1) == 1
    set_threads(None)  # back to all of numba's threads


def test_threaded_steps_run_on_numba_workqueue():
    # TBB builds a task arena for each of a step's parallel loops: on a loaded
    # two-core machine that made a 1436-disc step 20-80x slower than one thread (such
    # small steps now run on one thread anyway: threads pay from about 2e4 discs).
    # dem picks numba's workqueue layer unless the user chose one; a fresh process with
    # 2 threads must report it after a threaded run (a square lattice of THREADED_MIN_DISCS discs).
    import os
    import subprocess
    import sys

    code = ("import numba, numpy as np\n"
            "from dem import LinearContact, Simulation, Walls\n"
            "from dem.simulation import THREADED_MIN_DISCS\n"
            "m = int(np.ceil(THREADED_MIN_DISCS ** 0.5)); side = 0.1 * m\n"
            "x = 0.05 + 0.1 * np.stack(np.meshgrid(np.arange(m), np.arange(m)), -1).reshape(-1, 2)\n"
            "sim = Simulation(x, np.full(m * m, 0.04), LinearContact(1e6, 1e6), walls=Walls.box(side, side))\n"
            "sim.run(5)\n"
            "print(numba.threading_layer(), numba.get_num_threads())\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}
    env["NUMBA_NUM_THREADS"] = "2"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["workqueue", "2"]
