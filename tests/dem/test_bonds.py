"""Parallel bonds: elastic response, breakage at the strength, the crack log."""

import numpy as np
import pytest

from dem import LinearContact, Simulation
from dem.bonds import SHEAR, TENSILE, ParallelBond

R = 1e-3
BOND = ParallelBond(modulus=2.4e9, stiffness_ratio=2.5, tensile_strength=7e6, cohesion=7e6)
CONTACT = LinearContact(2.4e9, 2.4e9 / 2.5, friction=0.71)


#: Speed, m/s, at which the second disc is driven.  Both discs are fixed (moved
#: rigidly, no inertia) and a bond has no dashpot, so the speed does not enter the bond's
#: forces: it only sets the step's increment of displacement, SPEED * dt = 1 nm, about
#: 1/5800 of the opening that breaks the bond in tension and 1/15000 of the slip that
#: breaks it in shear.  (At 1 mm/s the same tests took 1.7e7 steps, 50-100 CPU s each.)
SPEED = 1.0


def bonded_pair(velocity, bond=BOND, steps_per_mm=None):
    # Two touching discs, both moved rigidly (no rotation): a pure kinematic test.
    sim = Simulation([[0.0, 0.0], [2 * R, 0.0]], [R, R], CONTACT, bond=bond, fixed=[True, True],
                     velocity=[[0.0, 0.0], velocity], dt=1e-9)
    assert sim.bond_contacts(gap=1e-9) == 1
    return sim


def test_bond_in_tension_breaks_at_its_strength():
    sim = bonded_pair([SPEED, 0.0])  # pulled apart
    kn = BOND.modulus / (2 * R)
    area = 2 * R
    breaking_opening = BOND.tensile_strength / kn  # sigma = kn * opening
    steps = int(1.2 * breaking_opening / (SPEED * sim.dt))
    history = []
    for _ in range(20):
        sim.run(steps // 20)
        history.append((sim.x[1, 0] - 2 * R, sim.bond_fn[0], sim.intact[0]))
    opening, force, intact = map(np.array, zip(*history))
    # Elastic while intact: F_n = k_n A opening.
    np.testing.assert_allclose(force[intact], kn * area * opening[intact], rtol=1e-6)
    cracks = sim.cracks()
    assert len(cracks["time"]) == 1 and cracks["type"][0] == TENSILE
    # It broke within two steps' travel of the opening at which sigma = sigma_c, and
    # the crack sits midway between the centres at that time (to the same travel).
    t_break = cracks["time"][0]
    step_travel = SPEED * sim.dt
    assert SPEED * t_break == pytest.approx(breaking_opening, abs=2 * step_travel + 1e-12)
    np.testing.assert_allclose(cracks["position"][0], [R + 0.5 * SPEED * t_break, 0.0], atol=2 * step_travel)
    assert cracks["pair"][0].tolist() == [0, 1]


def test_bond_in_shear_breaks_at_its_shear_strength():
    sim = bonded_pair([0.0, SPEED])  # sliding past each other
    ks = BOND.modulus / (2 * R) / BOND.stiffness_ratio
    breaking_slip = BOND.cohesion / ks
    sim.run(int(1.2 * breaking_slip / (SPEED * sim.dt)))
    cracks = sim.cracks()
    assert len(cracks["time"]) == 1 and cracks["type"][0] == SHEAR
    assert SPEED * cracks["time"][0] == pytest.approx(breaking_slip, rel=2e-3)


def test_friction_angle_raises_the_shear_strength_under_compression():
    bond = ParallelBond(2.4e9, 2.5, tensile_strength=7e6, cohesion=7e6, friction_angle=30.0)
    # Compress by about 2 MPa first (no break), then shear: tau_c = c + sigma tan(phi).
    sim = bonded_pair([-SPEED, 0.0], bond=bond)
    kn = bond.modulus / (2 * R)
    sim.run(int(2e6 / kn / (SPEED * sim.dt)))
    compression = -sim.bond_fn[0] / (2 * R)
    assert compression == pytest.approx(2e6, rel=1e-2) and sim.intact[0]
    sim.v[1] = [0.0, SPEED]
    t0 = sim.time
    strength = 7e6 + compression * np.tan(np.radians(30.0))
    ks = kn / bond.stiffness_ratio
    sim.run(int(1.5 * strength / ks / (SPEED * sim.dt)))
    cracks = sim.cracks()
    assert cracks["type"].tolist() == [SHEAR]
    # Shear stress when it broke: k_s times the slip.  Sliding by ~17 um also opens the
    # gap by s^2 / (2 d) ~ 0.07 um, which relieves ~4 % of the compression and so ~0.6 %
    # of the strength: agreement within 1 %.
    tau = ks * SPEED * (cracks["time"][0] - t0)
    assert tau == pytest.approx(strength, rel=1e-2)
    assert tau > 7e6 * 1.1  # clearly above the cohesion alone


def test_bonds_need_parameters_and_validate():
    sim = Simulation([[0.0, 0.0], [2 * R, 0.0]], [R, R], CONTACT)
    with pytest.raises(ValueError, match="ParallelBond"):
        sim.bond_contacts()
    with pytest.raises(ValueError, match="tensile_strength"):
        ParallelBond(1e9, 2.0, tensile_strength=0.0, cohesion=1e6)


def test_bonds_and_cracks_export(tmp_path):
    import meshio

    from dem.export import write_bonds_vtu, write_cracks_vtu

    sim = bonded_pair([1.0, 0.0])  # 1 m/s apart: breaks after ~5800 steps of 1 ns
    sim.run(100)
    write_bonds_vtu(sim, tmp_path / "bonds.vtu")
    mesh = meshio.read(tmp_path / "bonds.vtu")
    assert mesh.cells[0].data.tolist() == [[0, 1]]
    np.testing.assert_allclose(mesh.cell_data["normal_force"][0], sim.bond_fn[:1])
    sim.run(20000)  # pulled apart: the bond breaks
    write_bonds_vtu(sim, tmp_path / "bonds.vtu")
    write_cracks_vtu(sim, tmp_path / "cracks.vtu")
    assert not sim.intact.any()  # (meshio cannot read back a VTU without cells)
    assert meshio.read(tmp_path / "cracks.vtu").cell_data["type"][0].tolist() == [TENSILE]


def test_bond_openings_follow_the_discs():
    sim = bonded_pair([1.0, 0.0])  # 1 m/s apart
    sim.run(1000)
    out = sim.bond_openings()
    assert out["pairs"].tolist() == [[0, 1]] and out["intact"].tolist() == [True]
    assert out["opening"][0] == pytest.approx(1.0 * sim.time, rel=1e-9)
    sim.run(10000)  # past the breaking opening: the opening is still reported
    out = sim.bond_openings()
    assert out["intact"].tolist() == [False] and out["opening"][0] == pytest.approx(sim.time, rel=1e-9)
