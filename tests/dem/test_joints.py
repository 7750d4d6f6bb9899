"""The smooth joint and the table of assigned contacts (dem.joints, dem.assigned).

The joint's macroscopic checks (stiffness of a jointed block, direct shear, dilation
rate) are verification cases (dem.verification), run by tests/test_verification.py;
here: one step against a hand calculation, the ledger, breakage, checkpoints, the time
step and bad input.
"""

import numpy as np
import pytest

from dem import LinearContact, Simulation
from dem.assigned import BOND, JOINT
from dem.bonds import ParallelBond
from dem.verification import joint_direct_shear

R = 1e-3


def two_discs(normal=(0.0, 1.0), spin=0.0, velocity=(0.0, 0.0), **joint):
    """Disc 0 fixed at the origin, disc 1 touching it at 60 degrees from x, a joint
    with plane normal ``normal`` between them."""
    angle = np.radians(60.0)
    x = np.array([[0.0, 0.0], [2 * R * np.cos(angle), 2 * R * np.sin(angle)]])
    sim = Simulation(x, [R, R], LinearContact(1e6, 1e6), fixed=[True, False], dt=1e-7,
                     velocity=[[0.0, 0.0], velocity])
    sim.spin[1] = spin
    args = dict(normal_stiffness=1e12, shear_stiffness=4e11, friction=0.5)
    args.update(joint)
    sim.smooth_joints([[0, 1]], normal, **args)
    return sim


def test_one_step_matches_the_hand_calculation():
    # Disc 1 approaches along -y and slides along +x, spinning: after one step the joint
    # holds F_n = k_n A dU_n and F_s = k_s A dU_s on the plane y = const (normal +y),
    # not along the line of centres (60 degrees); torques from the lever arm.
    v, w = np.array([0.3, -0.2]), 50.0
    sim = two_discs(spin=w, velocity=v, friction=10.0)  # no slip in this step
    dt, area = sim.dt, 2 * R
    sim.run(1)
    joint = sim.joints()
    # Contact point velocity of disc 1: v + w x (-R n_c); disc 0 is still.
    nc = np.array([np.cos(np.radians(60)), np.sin(np.radians(60))])
    v_contact = v - w * R * np.array([-nc[1], nc[0]])
    dun, dus = -v_contact[1] * dt, -v_contact[0] * dt  # t = (-n_y, n_x) = (-1, 0)
    assert joint["normal_force"][0] == pytest.approx(1e12 * area * dun, rel=1e-12)
    assert joint["shear_force"][0] == pytest.approx(4e11 * area * dus, rel=1e-12)
    assert sim.listed_pairs()[0].size == 0  # the joint replaces the default contact
    force = sim.pair_forces()
    assert force[3].tolist() == [JOINT]
    on_1 = np.array([0.0, joint["normal_force"][0]]) - joint["shear_force"][0] * np.array([-1.0, 0.0])
    np.testing.assert_allclose(force[1][0], on_1, rtol=1e-12)


def test_coulomb_limit_and_opening():
    sim = two_discs(velocity=(1.0, -0.01), friction=0.3)
    sim.run(50)
    joint = sim.joints()
    assert joint["shear_force"][0] == pytest.approx(-0.3 * joint["normal_force"][0], rel=1e-12)
    assert joint["slip"][0] > 0
    sim.v[1] = [0.0, 1.0]  # pulled apart: an unbonded joint opens and carries nothing
    sim.run(20)
    joint = sim.joints()
    assert not joint["active"][0] and joint["normal_force"][0] == 0 and joint["shear_force"][0] == 0


def test_bonded_joint_breaks_in_tension_and_logs_the_crack():
    sim = two_discs(velocity=(0.0, 0.5), tensile_strength=2e5, cohesion=1e6)  # peak tension 8e5 Pa
    assert sim.joints()["bonded"][0]
    sim.run(1)
    assert sim.joints()["normal_force"][0] < 0  # a bonded joint carries tension
    sim.run(100)
    cracks = sim.cracks()
    assert sim.n_cracks == 1 and cracks["type"].tolist() == [0] and cracks["model"].tolist() == [JOINT]
    assert sim.energy_ledger()["bond_breakage"] > 0 and not sim.joints()["active"][0]


@pytest.fixture(scope="module")
def dilating_shear():
    return joint_direct_shear(friction=0.6, dilation_angle=10.0, records=10, steps=20000)


def test_ledger_closes_with_joint_slip_and_dilation(dilating_shear):
    # The moving block's work goes into joint slip; the dilation's share lifts the
    # upper block against its load (external work).  Every term from its own force.
    *_, sim = dilating_shear
    ledger = sim.energy_ledger()
    work = ledger["boundary_work"]
    # Each term is a large share (leaving one out would break the balance by 25-100 %);
    # the load's work is negative: the dilation lifts the block against it.
    assert ledger["joint_slip"] > 0.5 * work and ledger["joint_dilation"] > 0.2 * work
    assert ledger["external_work"] < -0.2 * work
    assert sim.rebuilds > 0  # the joints' history lives in the table, through rebuilds
    # Measured 3.0e-4 of the work (1.0e-3 at twice the speed, 1.0e-4 at half).
    assert abs(sim.energy_balance()) < 1e-3 * work


def test_save_resume_is_bit_identical_with_bonds_and_joints(tmp_path, dilating_shear):
    *_, sim = dilating_shear
    assert set(sim._table.model.tolist()) == {BOND, JOINT}
    sim.save(tmp_path / "state.npz")
    sim.run(500)
    expected = sim.x.copy(), sim._table.state.copy(), sim.energy.copy()
    sim.resume(tmp_path / "state.npz")
    sim.run(500)
    for a, b in zip(expected, (sim.x, sim._table.state, sim.energy)):
        assert a.tobytes() == b.tobytes()


def test_a_fresh_simulation_resumes_a_checkpoint_with_joints(tmp_path):
    # The joints (and the lower default step their stiffness asked for) come back from
    # the file into a simulation built without them.
    def build():
        return Simulation([[0.0, 0.0], [2 * R, 0.0]], [R, R], LinearContact(1e6, 1e6), velocity=[[0, 0], [-0.1, 0.05]])

    sim = build()
    sim.smooth_joints([[0, 1]], (1.0, 0.2), normal_stiffness=1e13, shear_stiffness=1e13, friction=0.3,
                      dilation_angle=5.0)
    assert sim.dt < build().dt
    sim.run(30)
    sim.save(tmp_path / "joints.npz")
    sim.run(30)
    fresh = build().resume(tmp_path / "joints.npz").run(30)
    assert fresh.x.tobytes() == sim.x.tobytes() and fresh.joints()["slip"][0] > 0
    assert fresh.energy.tobytes() == sim.energy.tobytes()


def test_bonds_and_joints_share_the_table():
    x = np.array([[0.0, 0.0], [2 * R, 0.0], [4 * R, 0.0]])
    sim = Simulation(x, [R] * 3, LinearContact(1e6, 1e6), bond=ParallelBond(1e9, 2.0, 1e9, 1e9))
    assert sim.bond_contacts(gap=1e-9) == 2
    sim.smooth_joints([[2, 1]], (1.0, 0.0), normal_stiffness=1e11, shear_stiffness=1e11)
    assert sim.bond_pairs.tolist() == [[0, 1]] and len(sim.intact) == 1
    assert sim.joints()["pairs"].tolist() == [[1, 2]]
    np.testing.assert_allclose(sim.joints()["normal"], [[1.0, 0.0]])
    assert sim.bond_contacts(gap=1e-9) == 1  # bonds replaced; the joint pair keeps its joint
    assert [tuple(p) for p in zip(*sim.listed_pairs()[:2])] == [(0, 1)]


def test_removed_joints_go_back_to_the_default_contact():
    """remove_joints takes the joints off the pairs named (in either order), keeps the
    bonds and the other joints, and the pair is a default contact again: pushed apart by
    the linear spring k_n delta, not by the joint's."""
    x = np.array([[0.0, 0.0], [2 * R, 0.0], [4 * R, 0.0], [6 * R - 1e-6, 0.0]])
    sim = Simulation(x, [R] * 4, LinearContact(1e6, 1e6), bond=ParallelBond(1e9, 2.0, 1e9, 1e9), dt=1e-8)
    assert sim.bond_contacts(gap=1e-9) == 3
    sim.smooth_joints([[1, 2], [2, 3]], (1.0, 0.0), normal_stiffness=1e11, shear_stiffness=1e11)
    assert sim.remove_joints([[3, 2], [0, 3]]) == 1  # (0, 3) has no joint: ignored
    assert sim.joints()["pairs"].tolist() == [[1, 2]] and sim.bond_pairs.tolist() == [[0, 1]]
    pairs, forces, _, _ = sim.pair_forces()
    default = [k for k, p in enumerate(pairs.tolist()) if sorted(p) == [2, 3]]
    assert len(default) == 1
    np.testing.assert_allclose(np.abs(forces[default[0], 0]), 1e6 * 1e-6, rtol=1e-6)
    with pytest.raises(ValueError, match="remove_joints"):
        sim.remove_joints([[0, 9]])


def test_a_stiff_joint_lowers_the_default_time_step_and_refuses_a_given_one():
    sim = two_discs()
    x = sim.x.copy()
    default = Simulation(x, [R, R], LinearContact(1e6, 1e6))
    before = default.dt
    default.smooth_joints([[0, 1]], (0.0, 1.0), normal_stiffness=1e15, shear_stiffness=1e15)
    assert default.dt < before and default.dt == pytest.approx(0.2 * default.critical_dt)
    given = Simulation(x, [R, R], LinearContact(1e6, 1e6), dt=before)
    with pytest.raises(ValueError, match="critical time step"):
        given.smooth_joints([[0, 1]], (0.0, 1.0), normal_stiffness=1e15, shear_stiffness=1e15)


@pytest.mark.parametrize("pairs, normal, joint, match", [
    ([[0, 5]], (0, 1), {}, "disc indices"),
    ([[1, 1]], (0, 1), {}, "itself"),
    ([[0, 1], [1, 0]], (0, 1), {}, "twice"),
    ([[0, 1]], (0, 0), {}, "zero vector"),
    ([[0, 1]], (0, 1, 2), {}, "normal must be"),
    ([[0, 1]], (0, 1), dict(normal_stiffness=-1.0), "normal_stiffness"),
    ([[0, 1]], (0, 1), dict(dilation_angle=90.0), "dilation_angle"),
    ([[0, 1]], (0, 1), dict(friction=-0.1), "friction"),
])
def test_bad_joint_input(pairs, normal, joint, match):
    sim = Simulation([[0.0, 0.0], [2 * R, 0.0]], [R, R], LinearContact(1e6, 1e6))
    args = dict(normal_stiffness=1e11, shear_stiffness=1e11)
    args.update(joint)
    with pytest.raises(ValueError, match=match):
        sim.smooth_joints(pairs, normal, **args)
