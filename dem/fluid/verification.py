"""Verification cases of the disc-fluid coupling (issue 9, sections 1-3), registered with
dem's others (:mod:`dem.verification`), so that ``fracrock verify`` and the test suite
run them.

Every case is built on the bundled bed of the granular benchmark
(:data:`dem.bench.STANDARD_PACKING`: 10,000 discs of radius 0.50-0.83 mm settled under
gravity, about 3.4 contacts per disc): a square window of its dense lower part, or a
ring carved from it, with every touching pair bonded.  A real, irregular packing, and no
genesis run to wait for.

* :func:`case_pore_uniform_pressure` — a uniform pressure in and round the sample pushes
  no disc; the same pressure inside with none outside pushes the outline by ``p``
  per unit length along its normals, and the sample as a whole not at all;
* :func:`case_pore_steady_flow` — the pipe network of a rigid bonded assembly between a
  well at one pressure and the outline at another: repeated implicit flow steps of
  :class:`~dem.fluid.coupling.PoreFluid` reach :func:`fracnet.solve`'s pressures and
  rates on the same network;
* :func:`case_pore_well_diffusion` — a well at a constant rate in a rigid assembly:
  the flow steps are the network's own transient (:class:`fracnet.TransientFlow`) and
  that transient is the line source ``p = q mu / (4 pi k t) E1(r^2 / (4 D t))`` with
  the network's equivalent permeability;
* :func:`case_pore_fluid_ledger` — the fluid ledger over a run whose discs move and
  whose bonds break (domains merging), with both time schemes;
* :func:`case_pressurised_hole` — a ring of bonded discs whose cavity is held at a
  pressure: the hoop stress near the wall against Lame (Kirsch with no in-situ stress);
* :func:`case_hole_in_situ` — a drilled bonded block of paper 2's coal under unequal
  in-situ stresses (servo walls) and a pore pressure: the hoop stress round the hole
  against Kirsch, and the well pressure that breaks the first bond at the hole, with no
  leak-off, against Hubbert-Willis ``3 s2 - s1 + sigma_t - P0``.

SI units; stresses tension positive (as :func:`dem.measure.stress_tensor`), pore
pressures positive in compression of the fluid.
"""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
from scipy.special import exp1

from fracrock.verification import Check

from ..bench import STANDARD_PACKING, read_packing
from ..bonds import ParallelBond
from ..contact import LinearContact
from ..simulation import Simulation
from .coupling import PoreFluid, Well
from .domains import PipeAperture

__all__ = ["bed_window", "bed_ring", "VERIFICATION_PIPES", "side_node_sets", "equivalent_permeability",
           "case_pore_uniform_pressure", "case_pore_steady_flow", "case_pore_well_diffusion",
           "case_pore_fluid_ledger", "case_pressurised_hole", "hole_in_situ", "case_hole_in_situ", "cases"]

#: Pipes of the verification cases: a0 10 um at zero force, halved at 1 N (the bed's
#: contacts carry ~0.01-1 N: k_n 1e6 N/m, gravity overlaps of ~1e-8-1e-6 m), at most
#: 1 mm.  Made up for the checks; no physics depends on the values.
VERIFICATION_PIPES = PipeAperture(a0=1e-5, half_force=1.0, a_max=1e-3, source="verification cases (made up)")

#: Bond parameters of the bonded assemblies: a modulus of 1 GPa (stiff beside the bed's
#: 1e6 N/m contacts) and strengths that never break.
STRONG_BOND = ParallelBond(1e9, 2.5, 1e15, 1e15)

#: The dense lower part of the bed: its windows are centred at this height, m.
BED_CENTRE_HEIGHT = 0.05


def _bed():
    width, _, x, r = read_packing(STANDARD_PACKING)
    return width, x, r


def _bonded(x, r, fixed: bool, bond: ParallelBond = STRONG_BOND, **kwargs) -> Simulation:
    """A simulation of discs ``x``, ``r`` with the bed's contacts, every pair closer than
    1e-3 r_min bonded."""
    sim = Simulation(x, r, LinearContact(1e6, 1e6, friction=0.5), bond=bond,
                     fixed=np.full(len(x), fixed), overlap_tolerance=np.inf, **kwargs)
    sim.bond_contacts(gap=1e-3 * r.min())
    return sim


def bed_window(size: float = 0.03, fixed: bool = True, bond: ParallelBond = STRONG_BOND, **kwargs) -> Simulation:
    """The discs of the bundled bed lying wholly inside a ``size`` x ``size`` (m) square
    at mid-width and :data:`BED_CENTRE_HEIGHT`, centred at the origin and bonded
    (0.03 m: ~500 discs, 0.06 m: ~2000).  ``fixed``: discs that never move (a rigid
    assembly)."""
    if not 0 < size <= 0.1:
        raise ValueError(f"size must be in (0, 0.1] m (the bed is 0.135 m wide), got {size!r}")
    width, x, r = _bed()
    centre = np.array([width / 2, BED_CENTRE_HEIGHT])
    keep = np.all(np.abs(x - centre) + r[:, None] <= size / 2, axis=1)
    return _bonded(x[keep] - centre, r[keep], fixed, bond, **kwargs)


def bed_ring(inner: float, outer: float, **kwargs) -> Simulation:
    """The discs of the bed lying wholly inside the ring ``inner <= |x| <= outer`` (m),
    centred at the origin, bonded, free to move."""
    from ..genesis import carve

    width, x, r = _bed()
    centre = (width / 2, outer + 0.005)
    position, radius = carve(SimpleNamespace(position=x, radius=r), centre, outer, inner)
    return _bonded(position, radius, False, **kwargs)


def side_node_sets(pores, band: float) -> dict:
    """``left``, ``right``, ``bottom``, ``top``: the boundary domains whose centroids lie
    within ``band`` (m) of each side of the boundary domains' bounding box."""
    b = pores.boundary
    xy = pores.network.nodes[b]
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    return dict(left=b[xy[:, 0] < lo[0] + band], right=b[xy[:, 0] > hi[0] - band],
                bottom=b[xy[:, 1] < lo[1] + band], top=b[xy[:, 1] > hi[1] - band])


def equivalent_permeability(pores, fluid, band: float) -> float:
    """Permeability (m^2) of the domain network, the geometric mean of the permeameter
    values along x and y (:func:`fracnet.upscale.directional_permeability`)."""
    from fracnet.upscale import directional_permeability

    network = replace(pores.network, node_sets={**pores.network.node_sets, **side_node_sets(pores, band)})
    kx, _ = directional_permeability(network, "x", fluid=fluid, thickness=pores.thickness)
    ky, _ = directional_permeability(network, "y", fluid=fluid, thickness=pores.thickness)
    return float(np.sqrt(kx * ky)), float(kx), float(ky)


def _bounded_area(pores, x) -> float:
    """Area (m^2) of the triangles of the bounded domains: the sample inside its outline."""
    tri = pores.triangles[pores.triangle_domain >= 0]
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    return float(0.5 * np.sum((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])))


def outline_forces(x, outline, pressure: float, thickness: float) -> np.ndarray:
    """The force (n, 2), N, of a pressure ``pressure`` (Pa) inside the outline with none
    outside: ``p t`` times each outline edge's outward normal (its length along it), half
    to each end disc.  ``outline`` (b, 2) as :attr:`PoreNetwork.outline`, counter-clockwise
    seen from the sample, so the outward normal of ``u -> v`` is ``(v - u)`` turned a
    quarter right."""
    u, v = outline[:, 0], outline[:, 1]
    edge = x[v] - x[u]
    push = 0.5 * pressure * thickness * np.column_stack([edge[:, 1], -edge[:, 0]])
    force = np.zeros((len(x), 2))
    for end in (u, v):
        np.add.at(force, end, push)
    return force


# --------------------------------------------------------------------------------------
# The cases.
# --------------------------------------------------------------------------------------


def case_pore_uniform_pressure() -> list[Check]:
    """A bonded window of the bed (~500 discs).  The same pressure ``p`` in every domain
    and round the sample: no net force on any disc (each disc's half-edges close a
    polygon round it), to round-off.  ``p`` inside, none outside: every disc gets
    exactly the outline's share, ``p t`` per unit length along the outline's outward
    normals (interior discs none), and the sample as a whole no net force."""
    sim = bed_window(0.03)
    p, t = 1e6, sim.thickness
    scale = p * t * sim.radius.mean()  # the force of p on one disc's width, N
    fluid = PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=p)
    uniform = np.abs(fluid.pressure_forces()).max()
    inside_only = PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=0.0)
    inside_only.pressure[:] = p  # boundary domains too: the whole sample at p
    force = inside_only.pressure_forces()
    expected = outline_forces(sim.x, inside_only.pores.outline, p, t)
    outline_length = float(np.sum(np.hypot(*(sim.x[inside_only.pores.outline[:, 1]]
                                             - sim.x[inside_only.pores.outline[:, 0]]).T)))
    # Pressure inside a closed outline: sum x (x) F = p t A I, A the area it encloses
    # (exact for the half-edge lumping: x is linear along each edge).
    moment = np.einsum("ka,kb->ab", sim.x, force) / (p * t * _bounded_area(inside_only.pores, sim.x))
    name = "uniform pore pressure, bonded bed window"
    return [
        Check(name, "max |force| / (p t r), p inside and out", 0.0, uniform / scale, 0.0, absolute=1e-12),
        Check(name, "max |force - outline share| / (p t r), p inside only", 0.0,
              np.abs(force - expected).max() / scale, 0.0, absolute=1e-12),
        Check(name, "|net force| / (p t L_outline), p inside only", 0.0,
              np.hypot(*force.sum(axis=0)) / (p * t * outline_length), 0.0, absolute=1e-12),
        Check(name, "sum x F_x / (p t A_outline), p inside only", 1.0, moment[0, 0], 1e-12),
        Check(name, "sum y F_y / (p t A_outline), p inside only", 1.0, moment[1, 1], 1e-12),
        Check(name, "sum x F_y / (p t A_outline), p inside only", 0.0, moment[0, 1], 0.0, absolute=1e-12),
    ]


def _steady_well(size=0.03, pressure=1e5):
    sim = bed_window(size)
    fluid = PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=0.0, well=Well((0.0, 0.0), 2 * sim.radius.mean(),
                                                                             pressure=pressure))
    return sim, fluid


def case_pore_steady_flow() -> list[Check]:
    """A rigid bonded window of the bed (~500 discs, ~320 domains): the well domain at
    1e5 Pa, the boundary domains at 0.  PoreFluid.update (implicit) repeated with long
    steps until the pressures stop changing reaches fracnet.solve's pressures and flow
    rates on the same network to 1e-6 (the solve's own balance tolerance is 1e-8)."""
    from fracnet import solve

    p_well = 1e5
    sim, fluid = _steady_well(pressure=p_well)
    dt = 1e6 * fluid.explicit_time_step()  # a million times a pore's diffusion time
    previous = fluid.pressure.copy()
    steps = 0
    for steps in range(1, 50):
        fluid.update(dt)
        change = np.abs(fluid.pressure - previous).max()
        previous = fluid.pressure.copy()
        if change <= 1e-12 * p_well:
            break
    pores, well = fluid.pores, fluid.well_domain
    network = pores.network
    steady = solve(network, [(pores.boundary, 0.0), ([well], p_well)], fluid=fluid.fluid)
    from fracnet import cubic_law_conductance

    c = cubic_law_conductance(network.aperture, network.length, fluid.fluid.viscosity, network.width)
    flux = c * (fluid.pressure[network.edges[:, 0]] - fluid.pressure[network.edges[:, 1]])
    at_well = network.edges == well
    well_rate = float(np.sum(flux[at_well[:, 0]]) - np.sum(flux[at_well[:, 1]]))
    steady_rate = float(steady.node_inflow[well])
    name = f"steady flow in a rigid bonded assembly ({pores.n_domains} domains, {steps} steps)"
    return [
        Check(name, "max |p - p_solve| / p_well", 0.0, np.abs(fluid.pressure - steady.pressure).max() / p_well,
              0.0, absolute=1e-6),
        Check(name, "well rate (m^3/s)", steady_rate, well_rate, 1e-6),
        Check(name, "max |q - q_solve| / max |q_solve|", 0.0,
              np.abs(flux - steady.flux).max() / np.abs(steady.flux).max(), 0.0, absolute=1e-6),
        Check(name, "relative fluid ledger error", 0.0, fluid.ledger()["relative_error"], 0.0, absolute=1e-6),
    ]


#: The line-source comparison: radius in disc diameters, and the window of times, by
#: the similarity variable at that radius and at the nearest boundary domain.
DIFFUSION_RADIUS = 5.0
LINE_SOURCE_TOLERANCE = 0.2


def case_pore_well_diffusion() -> list[Check]:
    """A rigid bonded window of the bed (0.06 m, ~2000 discs, ~1400 domains), a well
    injecting q = 1e-6 m^3/s (per 1 m thickness) into the domain at its centre, the
    boundary domains at 0.

    1. The network's own transient: 20 flow steps of PoreFluid.update (implicit,
       rebuilding the network each time) against fracnet.TransientFlow on the same
       fixed network, the same dt and volumes: to round-off (1e-9).
    2. The line source ``p = q mu / (4 pi k t) E1(r^2 / (4 D t))`` with the network's
       equivalent permeability k (fracnet.upscale, geometric mean of x and y) and
       ``D = k K_f / (mu phi)``, ``phi`` the domains' volume over the sample's area;
       the mean pressure of the domains 4-6 disc diameters from the well against the
       mean of the formula at their radii, at three times with ``r^2 / (4 D t)`` from
       0.45 to 0.25 at that radius (the front has passed) and at least 3.5 at the
       nearest boundary domain (the boundary, at 0, does not yet matter: E1(3.5) is
       0.7 % of E1 at the measurement radius).

    Tolerance 20 %: a random network of ~1400 pores is not a continuum.  The ring
    averages ~50 domains of a network whose pipe conductances scatter by the contact
    forces; the equivalent k differs by ~1 % between x and y; and the well is one
    domain, not a line.  Measured: 4-7 % above the formula (closer as t grows; at
    earlier times, r^2 / (4 D t) ~ 1-4, the network runs 17-300 % ahead of the
    continuum front, which is why those times are not checked).
    """
    from fracnet import TransientFlow

    sim = bed_window(0.06)
    q = 1e-6
    fluid = PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=0.0,
                      well=Well((0.0, 0.0), 0.5 * sim.radius.mean(), rate=q))
    pores, well = fluid.pores, fluid.well_domain
    network, water = pores.network, fluid.fluid
    diameter = 2 * sim.radius.mean()
    k, kx, ky = equivalent_permeability(pores, water, band=diameter)
    phi = pores.volume.sum() / (_bounded_area(pores, sim.x) * pores.thickness)
    diffusivity = k * water.bulk_modulus / (water.viscosity * phi)
    radius = np.hypot(*network.nodes.T)  # the well is at the origin
    nearest_boundary = radius[pores.boundary].min()
    r_check = DIFFUSION_RADIUS * diameter
    ring = np.abs(radius - r_check) <= diameter
    # Times: r^2 / (4 D t) = 0.45, 0.35, 0.25 at the ring.
    times = r_check**2 / (4 * diffusivity * np.array([0.45, 0.35, 0.25]))
    dt = times[-1] / 400
    # 1. the flow steps of the coupling against the network's own transient.
    reference = TransientFlow(network, [(pores.boundary, 0.0)], dt, volume=pores.volume, fluid=water,
                              rate=[([well], q)])
    own = 0.0
    for _ in range(20):
        fluid.update(dt)
        own = max(own, np.abs(fluid.pressure - reference.step(1)).max() / reference.pressure.max())
    checks = [Check(f"well in a rigid bonded assembly ({pores.n_domains} domains)",
                    "max |p_coupling - p_TransientFlow| / p_well, 20 steps", 0.0, own, 0.0, absolute=1e-9)]
    # 2. the transient against the line source.
    name = (f"line source, k {k:.3g} m^2 (x {kx:.3g}, y {ky:.3g}), phi {phi:.3f}, "
            f"r {DIFFUSION_RADIUS:g} diameters ({ring.sum()} domains)")
    scale = q * water.viscosity / (4 * np.pi * k * pores.thickness)
    for t in times:
        assert nearest_boundary**2 / (4 * diffusivity * t) >= 3.5
        p = reference.run_until(t)
        line = scale * exp1(radius[ring] ** 2 / (4 * diffusivity * t))
        checks.append(Check(name, f"mean p at t = {t:.3g} s (Pa)", float(line.mean()), float(p[ring].mean()),
                            LINE_SOURCE_TOLERANCE))
    return checks


def stretched_window(size=0.03, strain_rate=20.0, tensile_strength=1e6) -> Simulation:
    """A bonded window of the bed whose discs move with the prescribed velocity of a
    pure shear, ``v = strain_rate (x, -y)`` (1/s): stretched along x (bonds of
    ``tensile_strength`` Pa break, domains merge) and squeezed along y (contacts form,
    domains split)."""
    bond = ParallelBond(1e9, 2.5, tensile_strength, tensile_strength)
    sim = bed_window(size, fixed=True, bond=bond)
    sim.v[:] = strain_rate * np.column_stack([sim.x[:, 0], -sim.x[:, 1]])
    return sim


#: Pipes of the ledger case: a broken bond opened by more than 3 um is no longer a
#: contact, so that the stretched window's domains merge within 0.5 % strain.
LEDGER_PIPES = PipeAperture(a0=1e-5, half_force=1.0, a_max=1.3e-5, source="ledger case (made up)")


def case_pore_fluid_ledger() -> list[Check]:
    """The fluid ledger ``stored change = injected + boundary + exchange`` closes to
    1e-6 over a run whose discs move (a window of the bed, ~500 discs, in pure shear by
    prescribed velocities to 0.5 % strain), whose bonds break and whose domains split
    (contacts forming along y) and merge (broken bonds opening along x), a well
    injecting at the centre, pores at 20 kPa and the far field at 10 kPa; with both
    schemes.  Then both schemes on a rigid window with flow steps of 0.2 of the
    explicit limit: the well pressures agree to 2 % (measured 0.2 %: the implicit
    scheme's first-order error in dt)."""
    checks = []
    for scheme in ("implicit", "explicit"):
        sim = stretched_window()
        fluid = PoreFluid(sim, LEDGER_PIPES, far_field_pressure=1e4, initial_pressure=2e4,
                          well=Well((0.0, 0.0), 2 * sim.radius.mean(), rate=1e-7), scheme=scheme)
        counts = [fluid.pores.n_domains]
        steps = int(0.005 / 20.0 / sim.dt)
        for _ in range(4):
            fluid.advance(steps // 4, couple_every=5, flow_every=25)
            counts.append(fluid.pores.n_domains)
        ledger = fluid.ledger()
        name = (f"fluid ledger, moving discs, {scheme} ({sim.n_cracks} bonds broke, "
                f"domains {' -> '.join(map(str, counts))})")
        checks.append(Check(name, "relative error", 0.0, ledger["relative_error"], 0.0, absolute=1e-6))
        checks.append(Check(name, "bonds broke, domains split and merged", 1.0,
                            float(sim.n_cracks > 0 and max(counts) > counts[0] and counts[-1] < counts[0]), 0.0))
    # Implicit against explicit on a rigid network.
    pressures = {}
    for scheme in ("implicit", "explicit"):
        sim = bed_window(0.03)
        fluid = PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=0.0,
                          well=Well((0.0, 0.0), 2 * sim.radius.mean(), rate=1e-7), scheme=scheme)
        dt = 0.2 * fluid.explicit_time_step()
        for _ in range(60):
            fluid.update(dt)
        pressures[scheme] = fluid.well_pressure
    checks.append(Check("rigid bonded window, 60 flow steps of 0.2 x the explicit limit",
                        "well pressure, explicit (Pa)", pressures["implicit"], pressures["explicit"], 0.02))
    return checks


def case_pressurised_hole() -> list[Check]:
    """A ring of bonded discs carved from the bed (inner radius 8 mean disc radii,
    outer 40; ~1200 discs), free, its cavity's domain held at P = 1 MPa by
    ``Well(pressure=P)``, every other domain and the far field at 0 (the pores drained:
    the flow steps are not run, only the pressure forces).  At rest, the hoop stress in
    measurement circles (radius a/4, 16 round each of r = 1.5, 1.75, 2 a) against Lame's
    ring ``sigma_theta = P a^2 / (b^2 - a^2) (1 + b^2 / r^2)`` (tension positive; Kirsch
    with no in-situ stress, for a ring of finite outer radius b), with a the radius of a
    circle of the cavity domain's area (the pressure pushes on the polygon through its
    wall discs' centres) and b the outer discs' centres' radius.  The stress is the
    change from the state before pressurising.

    Also the exact part: at rest, the Love-Weber sum over all contacts is the moment of
    the pressure forces, ``P A t`` times the identity (equilibrium of the whole ring).

    Tolerance 20 % on the band's mean: a bonded bed of 3.4 contacts per disc, a wall one
    disc thick and ragged (the cavity domain reaches into the pores behind it), circles
    of ~6 discs (the 16 circles at one radius scatter by ~20 %, a standard error of
    ~5 % on their mean).  Measured: hoop 0.97, 0.78, 0.86 of Lame at r/a 1.5, 1.75, 2
    (mean 0.87), radial 0.82, 0.86, 0.93 (mean 0.87): the granular ring is below the
    continuum there.  Granular scatter, not a bias: 24 circles at each of r/a = 1.25,
    1.5, ..., 3.25 give hoop/Lame 1.00, 0.95, 0.77, 0.89, 0.99, 1.02, 0.91, 0.86, 0.91
    (mean 0.92), and the whole ring's mean stress (Love-Weber over pi (b^2 - a^2) t) is
    Lame's mean to 0.5 %.  The equilibrium checks hold to 1e-4.
    """
    from ..measure import Circle, contact_forces, stress_tensor

    mean_radius = float(read_packing(STANDARD_PACKING)[3].mean())
    sim = bed_ring(8 * mean_radius, 40 * mean_radius, local_damping=0.7)
    sim.run(500)  # the bed's gravity-settled contact forces relax against the bonds
    p_cavity = 1e6
    fluid = PoreFluid(sim, VERIFICATION_PIPES, far_field_pressure=0.0,
                      well=Well((0.0, 0.0), 8 * mean_radius, pressure=p_cavity))
    pores = fluid.pores
    cavity = pores.triangles[pores.triangle_domain == fluid.well_domain]
    x = sim.x.copy()
    area = 0.5 * np.sum((x[cavity[:, 1], 0] - x[cavity[:, 0], 0]) * (x[cavity[:, 2], 1] - x[cavity[:, 0], 1])
                        - (x[cavity[:, 1], 1] - x[cavity[:, 0], 1]) * (x[cavity[:, 2], 0] - x[cavity[:, 0], 0]))
    a = float(np.sqrt(area / np.pi))
    b = float(np.max(np.hypot(*x.T)))
    radii = np.array([1.5, 1.75, 2.0]) * a
    angles = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)

    def polar_stress():
        """Hoop and radial stress (2, radii, angles), Pa, in the measurement circles."""
        values = np.zeros((2, len(radii), len(angles)))
        for i, r in enumerate(radii):
            for j, theta in enumerate(angles):
                s = stress_tensor(sim, Circle((r * np.cos(theta), r * np.sin(theta)), 0.25 * a))
                tangent, normal = np.array([-np.sin(theta), np.cos(theta)]), np.array([np.cos(theta), np.sin(theta)])
                values[:, i, j] = tangent @ s @ tangent, normal @ s @ normal
        return values

    # The state before pressurising (the fluid's forces taken off for the measurement).
    sim.external -= fluid._force
    before = polar_stress()
    sim.external += fluid._force
    # At rest after ~2000 steps (the measured stresses then change by < 0.5 %); 3000
    # bring the whole ring's equilibrium (Love-Weber against the loads) to ~1e-4 (the
    # damped ring-down leaves 6e-4 at 2000 and 2500).
    for _ in range(6):
        sim.run(500)
        fluid.apply_forces()  # the same pressures on the moved discs
    change = polar_stress() - before
    k = p_cavity * a**2 / (b**2 - a**2)
    hoop = change[0].mean(axis=1) / (k * (1 + b**2 / radii**2))
    radial = change[1].mean(axis=1) / (k * (1 - b**2 / radii**2))
    pairs, force_on_j, _ = contact_forces(sim)
    x = sim.x
    branch = x[pairs[:, 1]] - x[pairs[:, 0]]
    love_weber = -np.einsum("ka,kb->ab", force_on_j, branch)
    moment = np.einsum("ka,kb->ab", x, fluid.pressure_forces())
    area_now = 0.5 * np.sum((x[cavity[:, 1], 0] - x[cavity[:, 0], 0]) * (x[cavity[:, 2], 1] - x[cavity[:, 0], 1])
                            - (x[cavity[:, 1], 1] - x[cavity[:, 0], 1]) * (x[cavity[:, 2], 0] - x[cavity[:, 0], 0]))
    name = (f"pressurised hole in a bonded ring, a {a * 1e3:.2f} mm, b/a {b / a:.2f} ({len(x)} discs; "
            f"at r/a 1.5, 1.75, 2: hoop/Lame {', '.join(f'{v:.2f}' for v in hoop)}, "
            f"radial/Lame {', '.join(f'{v:.2f}' for v in radial)})")
    return [
        Check(name, "hoop stress, mean over r = 1.5-2 a / Lame", 1.0, float(hoop.mean()), 0.2),
        Check(name, "radial stress, mean over r = 1.5-2 a / Lame", 1.0, float(radial.mean()), 0.2),
        Check(name, "Love-Weber sum / moment of the pressure forces (xx)", moment[0, 0], love_weber[0, 0], 1e-3),
        Check(name, "Love-Weber sum / moment of the pressure forces (yy)", moment[1, 1], love_weber[1, 1], 1e-3),
        # The cavity's triangles all hold P: sum x (x) F = P A t I on the deformed cavity.
        Check(name, "moment of the pressure forces / (P A t)", 1.0,
              0.5 * np.trace(moment) / (p_cavity * area_now * sim.thickness), 1e-9),
        Check(name, "bonds broken", 0.0, float(sim.n_cracks), 0.0),
    ]


#: The in-situ case: total stresses and pore pressure (Pa), compression positive; the
#: second state raises s2 by 1 MPa, Hubbert-Willis by 3 MPa.
IN_SITU = dict(s1=6e6, s2=4e6, pore_pressure=2e6)
IN_SITU_RAISED_S2 = 5e6
IN_SITU_SEEDS = (0, 1, 2)


def _area(triangles, x) -> float:
    a, b, c = x[triangles[:, 0]], x[triangles[:, 1]], x[triangles[:, 2]]
    return float(0.5 * np.sum((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])))


def kirsch_circle_hoop(centre_radius, theta, circle_radius, s_x, s_y, hole_radius, points: int = 12):
    """Kirsch's hoop stress (Pa, compression positive, far field ``s_x``, ``s_y``, no
    borehole pressure) averaged as a measurement circle averages it: the Cartesian
    tensor's mean over the circle (a polar Gauss grid of ``points`` x 2 ``points``),
    projected on the hoop direction at the circle's centre.  (Near the hole the field
    is curved enough over a circle of a/2 that its centre value is off by several %.)"""
    from fem_check.kirsch import kirsch_stresses

    nodes, weights = np.polynomial.legendre.leggauss(points)
    rho = 0.5 * (nodes + 1) * circle_radius          # radial Gauss points in (0, R)
    w_rho = 0.5 * weights * circle_radius * rho      # times the Jacobian rho
    phi = np.linspace(0, 2 * np.pi, 2 * points, endpoint=False)
    centre = centre_radius * np.array([np.cos(theta), np.sin(theta)])
    px = centre[0] + rho[:, None] * np.cos(phi)[None, :]
    py = centre[1] + rho[:, None] * np.sin(phi)[None, :]
    r, t = np.hypot(px, py), np.arctan2(py, px)
    radial, hoop, shear = kirsch_stresses(r, t, s_x, s_y, 0.0, hole_radius)
    c, s = np.cos(t), np.sin(t)
    # Polar to Cartesian (compression positive).
    sxx = radial * c**2 + hoop * s**2 - 2 * shear * s * c
    syy = radial * s**2 + hoop * c**2 + 2 * shear * s * c
    sxy = (radial - hoop) * s * c + shear * (c**2 - s**2)
    weight = w_rho[:, None] * np.full_like(phi, 2 * np.pi / len(phi))[None, :]
    mean = [float(np.sum(weight * v) / np.sum(weight)) for v in (sxx, syy, sxy)]
    tangent = np.array([-np.sin(theta), np.cos(theta)])
    tensor = np.array([[mean[0], mean[2]], [mean[2], mean[1]]])
    return float(tangent @ tensor @ tangent)


def hole_in_situ(seed: int = 0, s1: float = 6e6, s2: float = 4e6, pore_pressure: float = 2e6, n: int = 900,
                 well_radius: float = 6.0, ramp: float = 5e4, steps_per_increment: int = 100,
                 measure_stress: bool = True, pipes: PipeAperture | None = None,
                 runaway: float | None = None) -> dict:
    """A square of about ``n`` of paper 2's coal discs with a hole drilled at its centre
    (the discs within ``well_radius`` mean radii taken out before bonding, as
    :func:`dem.lab.injection.injection_test` drills it), the pore pressure ``P0`` in every
    domain and round the sample, the in-situ total stresses ``s1`` (x), ``s2`` (y) held by
    servo walls at ``s - P0``.  No flow (no leak-off: the pipes are closed, only the
    pressure forces act).

    1. The stress change from loading, in measurement circles of radius a/2 at 16 angles
       on r = 1.6 a and 2 a (a: the radius of a circle of the hole domain's area), fitted
       by ``A + C cos 2 theta`` at each radius: the hoop stress at 0 (``A + C``) and at 90
       degrees (``A - C``) from the s1 axis, beside Kirsch's for the walls' stress change.
    2. The hole's domain then pressurised from P0 by ``ramp`` Pa every
       ``steps_per_increment`` steps (5e4 per 100: quasi-static, the first-crack
       pressure moves < 1 % at 2.5x slower) until the first bond breaks: that pressure,
       the crack's radius (in a) and angle from the s1 axis, and Hubbert-Willis with the
       measured wall stresses.

    Returns a dict of these (Pa, m, degrees).
    """
    from fem_check.kirsch import hubbert_willis

    from ..lab.injection import COAL_PIPES, MEASURED_TENSILE_STRENGTH, _drilled_specimen, coal_injection_material
    from ..measure import Circle, stress_tensor
    from ..servo import ServoWall

    material = coal_injection_material(50.0, n=n)
    mean_radius = material.r_min * (1 + material.radius_ratio) / 2
    sim, centre, drilled = _drilled_specimen(material, seed, well_radius * mean_radius)
    centre = np.asarray(centre)
    width = sim.wall_point[1, 0] - sim.wall_point[0, 0]
    height = sim.wall_point[3, 1] - sim.wall_point[2, 1]
    well = Well(tuple(centre), 0.5 * drilled, pressure=pore_pressure)
    fluid = PoreFluid(sim, COAL_PIPES if pipes is None else pipes, far_field_pressure=pore_pressure, well=well)
    pores = fluid.pores
    a = float(np.sqrt(_area(pores.triangles[pores.triangle_domain == fluid.well_domain], sim.x) / np.pi))
    servos = [ServoWall(0, s1 - pore_pressure, height), ServoWall(1, s1 - pore_pressure, height),
              ServoWall(2, s2 - pore_pressure, width), ServoWall(3, s2 - pore_pressure, width)]
    radii, angles = np.array([1.6, 2.0]) * a, np.linspace(0, 2 * np.pi, 16, endpoint=False)

    def hoop_stress():
        """(radii, angles) hoop stress, Pa, compression positive."""
        out = np.zeros((len(radii), len(angles)))
        for i, r in enumerate(radii):
            for j, theta in enumerate(angles):
                direction = np.array([np.cos(theta), np.sin(theta)])
                stress = stress_tensor(sim, Circle(tuple(centre + r * direction), 0.5 * a))
                tangent = np.array([-direction[1], direction[0]])
                out[i, j] = -(tangent @ stress @ tangent)
        return out

    def run(steps):
        for _ in range(steps // 25):
            for servo in servos:
                servo.update(sim, 25)
            sim.run(25)

    def wall_stresses():
        return (0.5 * (servos[0].stress(sim) + servos[1].stress(sim)),
                0.5 * (servos[2].stress(sim) + servos[3].stress(sim)))

    before = hoop_stress() if measure_stress else None
    walls_before = wall_stresses()
    for _ in range(40):
        run(200)
        fluid.apply_forces()  # the same pressures on the moved discs
        if all(abs(s.stress(sim) - s.target_stress) <= 0.02 * s.target_stress for s in servos):
            break
    run(500)
    out = dict(a=a, drilled=drilled, mean_radius=float(sim.radius.mean()), n_discs=len(sim.x),
               width=width, height=height, cracks_loading=int(sim.n_cracks))
    sx, sy = wall_stresses()
    out.update(wall_s1=sx + pore_pressure, wall_s2=sy + pore_pressure)
    if measure_stress:
        change = hoop_stress() - before
        design = np.column_stack([np.ones_like(angles), np.cos(2 * angles)])
        coef = np.linalg.lstsq(design, change.T, rcond=None)[0]  # (2, radii)
        ds_x, ds_y = sx - walls_before[0], sy - walls_before[1]
        out.update(radii=radii / a, hoop_0=coef[0] + coef[1], hoop_90=coef[0] - coef[1],
                   kirsch_0=np.array([kirsch_circle_hoop(r, 0.0, 0.5 * a, ds_x, ds_y, a) for r in radii]),
                   kirsch_90=np.array([kirsch_circle_hoop(r, np.pi / 2, 0.5 * a, ds_x, ds_y, a) for r in radii]))
    # Pressurise until the first bond breaks.
    first = sim.n_cracks
    pressure = pore_pressure
    limit = pore_pressure + 10 * (abs(s1) + abs(s2) + MEASURED_TENSILE_STRENGTH)
    while sim.n_cracks == first and pressure < limit:
        pressure += ramp
        fluid.well = Well(tuple(centre), 0.5 * drilled, pressure=pressure)
        fluid.pressure[fluid.well_domain] = pressure
        fluid.apply_forces()
        run(steps_per_increment)
    crack = sim.cracks()["position"][first] - centre if sim.n_cracks > first else np.full(2, np.nan)
    angle = float(np.degrees(np.arctan2(crack[1], crack[0])))
    sx, sy = wall_stresses()
    out.update(first_crack_pressure=pressure, crack_radius=float(np.hypot(*crack)) / a,
               crack_angle=(angle + 90.0) % 180.0 - 90.0,  # from the s1 axis, either side
               crack_type=int(sim.cracks()["type"][first]) if sim.n_cracks > first else -1,
               hubbert_willis=hubbert_willis(sx + pore_pressure, sy + pore_pressure, MEASURED_TENSILE_STRENGTH,
                                             pore_pressure))
    # Optionally on: the pressure at which the cracks reach ``runaway`` hole radii.  The
    # fluid does not follow them (the network is not rebuilt): a dry crack from a
    # pressurised hole, which grows stably.
    if runaway is not None:
        while pressure < limit:
            cracks = sim.cracks()["position"][first:] - centre
            if len(cracks) and np.hypot(*cracks.T).max() > runaway * a:
                break
            pressure += ramp
            fluid.well = Well(tuple(centre), 0.5 * drilled, pressure=pressure)
            fluid.pressure[fluid.well_domain] = pressure
            fluid.apply_forces()
            run(steps_per_increment)
        out.update(runaway_pressure=pressure, runaway_cracks=int(sim.n_cracks - first))
    return out


def case_hole_in_situ() -> list[Check]:
    """Kirsch and Hubbert-Willis in a bonded block of paper 2's coal (see
    :func:`hole_in_situ`: ~860 discs, a hole of ~7 mean radii, the sample ~8 hole radii
    wide; s1 6, s2 4, P0 2 MPa; three seeds; no leak-off).

    * Hoop stress at 0 and 90 degrees from s1, mean over the seeds and the two radii,
      against Kirsch averaged over the same circles.  Measured 0.96 (0 deg) and 1.07
      (90 deg) of Kirsch with frictionless box walls (injection procedure 4; with the
      coal's friction on the walls, whose shear kept ~0.27 of s - P0 from the block, it
      was 0.72 and 0.79).  A circle of a/2 holds ~12 discs and the seeds' fits scatter
      by ~15 %, ~9 % for the mean of three.  Tolerance 20 %: it fails for a missing or
      doubled concentration (Kirsch's 1 + a^2/r^2, 3 a^4/r^4 terms), stresses of the
      wrong sign, or walls whose friction holds the block (0.72).
    * The well pressure at the first broken bond against Hubbert-Willis
      ``3 s2 - s1 + sigma_t - P0`` with this coal's Brazilian strength (1.37 MPa).
      Measured 1.58-1.66x Hubbert-Willis (mean 1.62) on blocks with their stress
      installed (:func:`dem.genesis.install_stress`) in frictionless walls (with the walls'
      friction, 1.57-1.63x; on servo-packed blocks then, 1.30-1.68x).
      Tolerance 75 %, a loose bound, and the reason it is not tighter: the first bond
      is not broken by Kirsch's hoop tension at the wall.  Raising s2 by 1 MPa raises Hubbert-Willis by 3 MPa but the first-bond
      pressure by only ~0.6 MPa (printed in the case's name; 1.58-1.66x Hubbert-Willis,
      frictionless walls): the hole's domain reaches
      through the gaps of its one-disc wall into the pores behind, and the fluid there
      pries a bond open, against the bond's strength (7 MPa) more than against the
      in-situ stress.  Hubbert-Willis, a continuum with a smooth, sealed wall, is the
      wrong model of that first bond; what the check still catches: pressure forces
      missing or of the wrong sign (no bond breaks), or several times too weak (the
      first bond far above 1.75x Hubbert-Willis).
    * The first crack lies at the hole (within 1.6 a).
    """
    runs = [hole_in_situ(seed, **IN_SITU) for seed in IN_SITU_SEEDS]
    raised = [hole_in_situ(seed, **dict(IN_SITU, s2=IN_SITU_RAISED_S2), measure_stress=False)
              for seed in IN_SITU_SEEDS]
    hoop_0 = np.mean([r["hoop_0"] for r in runs])
    hoop_90 = np.mean([r["hoop_90"] for r in runs])
    kirsch_0 = np.mean([r["kirsch_0"] for r in runs])
    kirsch_90 = np.mean([r["kirsch_90"] for r in runs])
    pb = np.array([r["first_crack_pressure"] for r in runs])
    hw = np.array([r["hubbert_willis"] for r in runs])
    pb_raised = np.array([r["first_crack_pressure"] for r in raised])
    hw_raised = np.array([r["hubbert_willis"] for r in raised])
    first = runs[0]
    ratios = ", ".join(f"{v:.2f}" for v in pb / hw)
    angles = ", ".join(f"{r['crack_angle']:.0f}" for r in runs)
    name = (f"hole under in-situ stresses, coal ({first['n_discs']} discs, a {first['a'] / first['mean_radius']:.1f} "
            f"mean radii, {len(runs)} seeds; first bond at P/HW {ratios}, {angles} deg from s1; s2 + 1 MPa: "
            f"HW + {np.mean(hw_raised - hw) / 1e6:.2f}, first bond + {np.mean(pb_raised - pb) / 1e6:.2f} MPa)")
    return [
        Check(name, "hoop stress at 0 deg, r 1.6-2 a (Pa)", kirsch_0, hoop_0, 0.2),
        Check(name, "hoop stress at 90 deg, r 1.6-2 a (Pa)", kirsch_90, hoop_90, 0.2),
        Check(name, "first-bond pressure, mean over seeds (Pa)", float(np.mean(hw)), float(np.mean(pb)), 0.75),
        Check(name, "first crack radius / a, largest", 1.0, max(r["crack_radius"] for r in runs + raised), 0.6),
    ]


def cases():
    return [case_pore_uniform_pressure, case_pore_steady_flow, case_pore_well_diffusion, case_pore_fluid_ledger,
            case_pressurised_hole, case_hole_in_situ]
