"""dem's verification cases, registered in the ``fracrock.verification`` group."""

from __future__ import annotations

import numpy as np

from fracrock.verification import Check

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


def case_hexagonal_lattice() -> list[Check]:
    """Bonded triangular lattice, affine uniaxial strain: sigma_xx = (lambda + 2 mu) eps,
    lambda = sqrt(3)/4 (K_n - K_t), mu = sqrt(3)/4 (K_n + K_t); and its porosity."""
    from .bonds import ParallelBond
    from .gallery import hexagonal_packing
    from .measure import Circle, porosity, stress_tensor

    x, radius, _ = hexagonal_packing(rows=24, cols=24)
    ratio = 2.5
    sim = Simulation(x, radius, LinearContact(1e6, 1e6), bond=ParallelBond(1e9, ratio, 1e12, 1e12),
                     fixed=np.ones(len(x), bool), velocity=np.column_stack([10.0 * x[:, 0], np.zeros(len(x))]), dt=1e-8)
    sim.bond_contacts(gap=1e-9)
    sim.run(1000)
    eps = 10.0 * 1000 * sim.dt
    kn, kt = 1e9, 1e9 / ratio
    lam, mu = np.sqrt(3) / 4 * (kn - kt), np.sqrt(3) / 4 * (kn + kt)
    circle = Circle(tuple(x[len(x) // 2 + 12]), 7e-3)
    sigma = stress_tensor(sim, circle)
    return [
        Check("bonded hexagonal lattice", "sigma_xx / eps (Pa)", lam + 2 * mu, sigma[0, 0] / eps, 5e-3),
        Check("bonded hexagonal lattice", "sigma_yy / eps (Pa)", lam, sigma[1, 1] / eps, 1e-2),
        Check("bonded hexagonal lattice", "sigma_xy / eps (Pa)", 0.0, sigma[0, 1] / eps, 0.0, absolute=1e-3 * mu),
        Check("hexagonal packing", "porosity", 1 - np.pi / (2 * np.sqrt(3)), porosity(sim, circle), 2e-2),
    ]


def case_square_lattice() -> list[Check]:
    """Bonded square lattice in uniaxial compression between platens: E = K_n / t,
    nu = 0 along its axes; E = 2 K_n K_s / (t (K_n + K_s)), nu = (K_n - K_s) / (K_n + K_s)
    at 45 degrees (K per bond: the bond's springs plus the touching contact's)."""
    from .bonds import ParallelBond
    from .gallery import square_packing
    from .lab.procedures import platens, uniaxial_compression

    checks = []
    bond_modulus, ratio, k_contact = 1e10, 2.5, 1e8
    kn, ks = bond_modulus + k_contact, bond_modulus / ratio + k_contact
    for angle, size, tol in ((0.0, 20, 1e-2), (45.0, 50, 2.5e-2)):
        x, r, _ = square_packing(size, size, angle=angle)
        sim = Simulation(x, r, LinearContact(k_contact, k_contact, friction=0.0), local_damping=0.7,
                         bond=ParallelBond(bond_modulus, ratio, 1e12, 1e12),
                         walls=platens(x[:, 1].min() - r[0], x[:, 1].max() + r[0]))
        sim.bond_contacts(gap=1e-9)
        result = uniaxial_compression(sim, platen_speed=0.01, max_strain=2e-4, records=20, fit_range=(0.3, 0.95))
        youngs = kn if angle == 0 else 2 * kn * ks / (kn + ks)
        nu = 0.0 if angle == 0 else (kn - ks) / (kn + ks)
        label = f"bonded square lattice, {angle:g} deg"
        checks.append(Check(label, "E (Pa)", youngs, result.youngs_modulus, tol))
        # nu = 0 along the axes has no relative error: an absolute tolerance of 0.01.
        checks.append(Check(label, "nu", nu, result.poisson_ratio, 0.0 if nu == 0 else 1e-2,
                            absolute=1e-2 if nu == 0 else 0.0))
    return checks


def case_patton_sawtooth() -> list[Check]:
    """Rigid mated sawtooth faces (asperity angle i = 20 deg, wavelength 10 mm, 7 periods)
    sheared by u = 2 mm ride up the rising flanks: dilation u tan(i) (Patton), contact on
    (wavelength / 2 - u) of each period."""
    from .profiles import fracture_gap, touching_offset

    wavelength, angle, u, periods = 10e-3, 20.0, 2e-3, 7
    x = np.linspace(0.0, periods * wavelength, 40 * periods + 1)
    phase = (x / wavelength) % 1.0
    face = (x, np.tan(np.radians(angle)) * wavelength * np.minimum(phase, 1 - phase))
    v = touching_offset(face, face, u)
    gap = fracture_gap(face, face, u, v)
    return [
        Check("Patton sawtooth, rigid faces", "dilation (m)", u * np.tan(np.radians(angle)), v, 1e-9),
        Check("Patton sawtooth, rigid faces", "contact length (m)", periods * (wavelength / 2 - u),
              gap.contact_length, 1e-9),
    ]


def case_rough_profile_jrc() -> list[Check]:
    """A synthetic self-affine trace (H = 0.8, 70 mm) has the JRC asked for, measured by
    paper 3's Z2 at 0.5 mm from a trace sampled every 0.1 mm."""
    from .profiles import jrc_from_z2, profile_z2, rough_profile

    checks = []
    for jrc in (5.0, 14.62):
        x, y = rough_profile(0.07, jrc, hurst=0.8, dx=0.1e-3, seed=1)
        checks.append(Check("rough profile, 70 mm", f"JRC (asked {jrc:g})", jrc, jrc_from_z2(profile_z2(x, y)), 0.05))
    return checks


def cases():
    from .fluid import verification as fluid

    return [case_impact, case_rolling, case_free_fall, case_hexagonal_lattice, case_square_lattice,
            case_smooth_joint_stiffness, case_smooth_joint_direct_shear,
            case_patton_sawtooth, case_rough_profile_jrc] + fluid.cases()


# ----------------------------------------------------------------- smooth joints
def _jointed_square_block(radius, rows, cols, joint_row, joint, fixed_rows, wall_left=False, bond_modulus=1e10,
                          local_damping=0.7):
    """A bonded square lattice of ``rows`` x ``cols`` equal discs (spacing ``2 r``) cut
    by a horizontal smooth joint between rows ``joint_row - 1`` and ``joint_row``
    (``joint``: keyword arguments of :meth:`Simulation.smooth_joints`).  Rows in
    ``fixed_rows`` are fixed (moved by prescribed velocities).  Returns ``(sim, row)``
    with ``row`` (n,) the row of every disc."""
    from .bonds import ParallelBond
    from .gallery import square_packing

    x, r, _ = square_packing(rows, cols, radius=radius)
    row = np.rint(x[:, 1] / (2 * radius)).astype(int)
    walls = Walls(np.array([[-radius, 0.0]]), np.array([[1.0, 0.0]])) if wall_left else None
    contact = LinearContact(1e9, 1e9 / 2.5, friction=0.5)
    sim = Simulation(x, r, contact, bond=ParallelBond(bond_modulus, 2.5, 1e12, 1e12), fixed=np.isin(row, fixed_rows),
                     local_damping=local_damping, walls=walls, wall_friction=0.0)
    sim.bond_contacts(gap=1e-9 * radius)
    pairs = sim.bond_pairs
    across = (row[pairs[:, 0]] == joint_row - 1) & (row[pairs[:, 1]] == joint_row)
    sim.smooth_joints(pairs[across], (0.0, 1.0), **joint)
    return sim, row


def _section_force(sim, row, joint_row):
    """Total force (2,) N on the discs of row ``joint_row`` from those of the row below
    (every model), and the section length ``L`` (m)."""
    pairs, forces, _, _ = sim.pair_forces()
    across = (row[pairs[:, 0]] == joint_row - 1) & (row[pairs[:, 1]] == joint_row)
    length = 2 * sim.radius[0] * np.sum(row == joint_row)
    return forces[across].sum(axis=0), length


def joint_block_compliance(radius, kn, ks, direction, displacement=1e-4, rows=6, cols=8):
    """Compliance ``delta / sigma`` (m/Pa) of a bonded square block of ``rows`` x ``cols``
    discs of radius ``radius`` with a bonded horizontal smooth joint at mid-height
    (``kn``, ``ks`` Pa/m), its top row moved by ``displacement * radius`` along
    ``direction`` ("normal": down, "shear": along x) and its bottom row held."""
    joint_row = rows // 2
    sim, row = _jointed_square_block(radius, rows, cols, joint_row,
                                     dict(normal_stiffness=kn, shear_stiffness=ks, tensile_strength=1e12,
                                          cohesion=1e12), fixed_rows=[0, rows - 1])
    top = row == rows - 1
    move = 200
    delta = displacement * radius
    velocity = np.array([0.0, -1.0] if direction == "normal" else [1.0, 0.0]) * delta / (move * sim.dt)
    sim.v[top] = velocity
    sim.run(move)
    sim.v[top] = 0.0
    sim.run(4000)  # relax (local damping): the force changes by < 1e-6 in the last 1000 steps
    force, length = _section_force(sim, row, joint_row)
    stress = force[1] if direction == "normal" else -force[0]
    return delta / (stress / (length * sim.thickness))


def case_smooth_joint_stiffness() -> list[Check]:
    """A planar joint through a bonded block: the block's extra compliance over the same
    block with a joint 1000x stiffer is the joint's ``1 / k_n`` (``1 / k_s``), whatever
    the disc size (radius 1 and 2 mm; the reference joint adds 0.1 %)."""
    kn, ks = 2.8e11, 1.2e11  # Pa/m, paper 3's Table 6
    checks = []
    for radius in (1e-3, 2e-3):
        for direction, k in (("normal", kn), ("shear", ks)):
            soft = joint_block_compliance(radius, kn, ks, direction)
            stiff = joint_block_compliance(radius, 1e3 * kn, 1e3 * ks, direction)
            checks.append(Check(f"smooth joint in a bonded block, r = {radius * 1e3:g} mm",
                                f"k_{direction[0]} (Pa/m)", k, 1.0 / (soft - stiff), 5e-2))
    return checks


def joint_direct_shear(friction=0.6, dilation_angle=0.0, normal_stress=1e6, radius=1e-3, cols=10,
                       shear=0.3, records=30, steps=30000):
    """Direct shear of a planar smooth joint: a fixed two-row block slides at constant
    speed under a free bonded three-row block pressed on it by ``normal_stress`` (Pa,
    an external force spread over its discs) and held sideways by a frictionless wall.

    Returns ``(shear displacement (records,) m, shear stress (records,) Pa, normal
    stress on the joint (records,) Pa, upper block's mean height (records,) m, the
    simulation)``; ``shear`` is the total displacement over the radius.
    """
    sim, row = _jointed_square_block(radius, 5, cols, 2, dict(normal_stiffness=2.8e11, shear_stiffness=1.2e11,
                                                               friction=friction, dilation_angle=dilation_angle),
                                     fixed_rows=[0, 1], wall_left=True)
    upper = row >= 2
    length = 2 * radius * cols
    sim.external[upper] = [0.0, -normal_stress * length * sim.thickness / upper.sum()]
    sim.run(3000)  # the load settles
    speed = shear * radius / (steps * sim.dt)
    sim.v[~upper] = [-speed, 0.0]
    x0 = sim.x[~upper, 0].mean()
    u, tau, sigma, height = [], [], [], []
    for _ in range(records):
        sim.run(steps // records)
        force, _ = _section_force(sim, row, 2)
        u.append(x0 - sim.x[~upper, 0].mean())
        tau.append(-force[0] / (length * sim.thickness))
        sigma.append(force[1] / (length * sim.thickness))
        height.append(sim.x[upper, 1].mean())
    return np.array(u), np.array(tau), np.array(sigma), np.array(height), sim


def case_smooth_joint_direct_shear() -> list[Check]:
    """Direct shear of a planar smooth joint (mu 0.6, 1 MPa): peak = residual =
    ``sigma_n mu`` for psi = 0; with psi = 10 degrees the upper block rises at
    ``tan(psi)`` per unit of slip (over the last half of the run)."""
    mu, sigma_n = 0.6, 1e6
    u, tau, _, _, _ = joint_direct_shear(mu, 0.0, sigma_n)
    last = u >= 0.8 * u[-1]
    label = "smooth joint direct shear (psi 0)"
    checks = [Check(label, "peak shear stress (Pa)", mu * sigma_n, tau.max(), 3e-2),
              Check(label, "residual shear stress (Pa)", mu * sigma_n, tau[last].mean(), 3e-2)]
    psi = 10.0
    u, tau, _, height, _ = joint_direct_shear(mu, psi, sigma_n)
    half = u >= 0.5 * u[-1]
    rate = np.polyfit(u[half], height[half], 1)[0]
    label = f"smooth joint direct shear (psi {psi:g})"
    checks += [Check(label, "dilation rate dU_n / dU_s", np.tan(np.radians(psi)), rate, 2e-2),
               Check(label, "residual shear stress (Pa)", mu * sigma_n, tau[u >= 0.8 * u[-1]].mean(), 3e-2)]
    return checks
