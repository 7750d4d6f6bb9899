"""dem.fluid: the pore network of a disc assembly (Euler's count, volumes), the pipe
aperture law, pressure forces, the undrained fluid stiffness, the injection records, bad
input.  The verification cases of dem.fluid (steady flow, a well's transient, the
ledger, the pressurised hole) run in tests/test_verification.py."""

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial import cKDTree

from dem.bench import STANDARD_PACKING, read_packing
from dem.contact import LinearContact
from dem.fluid import PipeAperture, pore_network
from dem.fluid.domains import contact_graph
from dem.fluid.coupling import PoreFluid, Well
from dem.lab.injection import injection_test
from dem.fluid.verification import LEDGER_PIPES, VERIFICATION_PIPES, bed_window, outline_forces, stretched_window
from dem.gallery import hexagonal_packing
from dem.genesis import carve
from dem.simulation import Simulation

PIPES = VERIFICATION_PIPES


def granular(x, r):
    """Discs with the bed's contacts, nothing moving."""
    return Simulation(x, r, LinearContact(1e6, 1e6), fixed=np.ones(len(r), bool), overlap_tolerance=np.inf)


@pytest.fixture(scope="module")
def bed():
    width, height, x, r = read_packing(STANDARD_PACKING)
    return SimpleNamespace(width=width, height=height, position=x, radius=r)


def assert_euler(pores):
    """domains = contacts - discs + components, every contact an edge of the
    triangulation."""
    assert pores.missing_contacts == 0
    assert pores.n_domains == pores.n_contacts - pores.n_discs + pores.n_components
    assert pores.n_domains > 0


def bounded_pore_area(pores, x):
    """Area (m^2) inside the sample's outline (the triangles of bounded domains) and
    that area less the disc sectors inside them (the pore area)."""
    inside = pores.triangle_domain >= 0
    tri = pores.triangles[inside]
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    return float(area.sum()), float(pores.triangle_volume[inside].sum() / pores.thickness)


# --- Euler's count ----------------------------------------------------------------------


def test_euler_count_on_the_bundled_bed(bed):
    """The 10,000 settled discs of the standard benchmark: its loose top and its
    few floating discs included (5 components)."""
    sim = granular(bed.position, bed.radius)
    pores = pore_network(sim, PIPES)
    assert_euler(pores)
    assert pores.n_discs == 10_000 and pores.n_components > 1  # a few discs touch nothing
    # Domain volumes: the pore area inside the outline, times the thickness; never more
    # than the box less the discs.
    outline_area, pore_area = bounded_pore_area(pores, sim.x)
    floor = pores.extra["min_volume"]
    raw = np.bincount(pores.triangle_domain[pores.triangle_domain >= 0],
                      pores.triangle_volume[pores.triangle_domain >= 0], minlength=pores.n_domains)
    np.testing.assert_allclose(pores.volume, np.maximum(raw, floor), rtol=1e-12)
    assert raw.sum() == pytest.approx(pore_area * sim.thickness, rel=1e-12)
    assert pore_area < bed.width * bed.height - np.pi * np.sum(bed.radius**2)
    assert 0.1 < pore_area / outline_area < 0.3  # a settled bed: porosity ~0.2
    # The floor lifts only a few squeezed pores.
    assert np.sum(raw < floor) < 0.1 * pores.n_domains


def test_euler_count_and_pore_area_of_a_carved_disc(bed):
    """A disc of radius 8 mm carved from the bed (~370 discs).  Its pore area, from
    the triangles less the disc sectors, against a count of grid points (spacing
    r_min / 10) inside the outline and outside every disc: to 1 %, the grid's own
    error (~0.3 %) and the overlap lenses counted twice by the sectors."""
    import matplotlib.tri as mtri

    centre = (bed.width / 2, 0.04)
    x, r = carve(bed, centre, 8e-3)
    sim = granular(x, r)
    pores = pore_network(sim, PIPES)
    assert_euler(pores)
    outline_area, pore_area = bounded_pore_area(pores, sim.x)
    h = r.min() / 10
    gx, gy = np.meshgrid(np.arange(-8e-3, 8e-3, h) + h / 2, np.arange(-8e-3, 8e-3, h) + h / 2)
    points = np.column_stack([gx.ravel(), gy.ravel()])
    finder = mtri.Triangulation(sim.x[:, 0], sim.x[:, 1], pores.triangles).get_trifinder()
    triangle = finder(points[:, 0], points[:, 1])
    in_sample = (triangle >= 0) & (pores.triangle_domain[np.maximum(triangle, 0)] >= 0)
    distance, nearest = cKDTree(sim.x).query(points, k=4)
    in_disc = np.any(distance < r[nearest], axis=1)
    assert np.sum(in_sample) * h**2 == pytest.approx(outline_area, rel=5e-3)
    assert np.sum(in_sample & ~in_disc) * h**2 == pytest.approx(pore_area, rel=1e-2)


def test_euler_count_of_a_bonded_window_while_its_bonds_break():
    """A bonded window of the bed stretched along x and squeezed along y (prescribed
    velocities): bonds break and their discs part (domains merge), new contacts form
    (domains split); the count holds at every stage."""
    sim = stretched_window(tensile_strength=1e6)
    seen = set()
    for _ in range(4):
        sim.run(240)
        pores = pore_network(sim, LEDGER_PIPES)
        assert_euler(pores)
        seen.add(pores.n_domains)
    assert sim.n_cracks > 100 and len(seen) == 4


def patch_with_strays():
    """A hexagonal patch of touching discs (r 1 mm, 10 x 10) with three discs taken
    out of its middle (one pore), a small disc floating in that pore, a chain of three
    discs dangling from its right side, and a disc far off: 4 components."""
    x, r, s = hexagonal_packing(rows=10, cols=10, radius=1e-3, overlap=1e-6)
    middle = np.argsort(np.hypot(*(x - x.mean(axis=0)).T))[:3]
    keep = np.ones(len(x), bool)
    keep[middle] = False
    hole = x[middle].mean(axis=0)
    x, r = x[keep], r[keep]
    right = np.argmax(x[:, 0] + 1e-9 * x[:, 1])
    chain = x[right] + np.outer([1, 2, 3], [s, 0.0])
    x = np.vstack([x, chain, hole, x.mean(axis=0) + [0.1, 0.1]])
    r = np.concatenate([r, np.full(3, 1e-3), [0.3e-3, 1e-3]])
    return x, r


def test_euler_count_with_floating_discs_and_a_dangling_chain():
    x, r = patch_with_strays()
    sim = granular(x, r)
    pores = pore_network(sim, PIPES)
    assert_euler(pores)
    assert pores.n_components == 3  # the patch with its chain, the floating disc, the far one
    # Without the strays: the same domains (a tree adds none, a floating disc is in one).
    core = pore_network(granular(x[:-5], r[:-5]), PIPES)
    assert core.n_domains == pores.n_domains
    assert core.n_components == 1
    # The floating disc's pore holds the fluid of the hole (three disc-sized triangles
    # and more) and the floating disc is a corner of its triangles only.
    floating = len(x) - 2
    domains = np.unique(pores.triangle_domain[np.any(pores.triangles == floating, axis=1)])
    assert len(domains) == 1 and domains[0] >= 0


# --- pressure forces ----------------------------------------------------------------------


def test_pressure_forces_with_floating_discs_and_a_dangling_chain():
    """Uniform pressure in and out: no force anywhere (the floating disc in its pore,
    the chain in the open); p inside only: exactly the outline's share, p t per unit
    length along the outward normals, the sample as a whole none."""
    x, r = patch_with_strays()
    sim = granular(x, r)
    p = 2e5
    uniform = PoreFluid(sim, PIPES, far_field_pressure=p)
    assert np.abs(uniform.pressure_forces()).max() <= 1e-12 * p * 1e-3
    inside = PoreFluid(sim, PIPES, far_field_pressure=0.0)
    inside.pressure[:] = p
    force = inside.pressure_forces()
    expected = outline_forces(sim.x, inside.pores.outline, p, sim.thickness)
    np.testing.assert_allclose(force, expected, rtol=0, atol=1e-12 * p * 1e-3)
    assert np.abs(force[-5:]).max() <= 1e-12 * p * 1e-3  # chain, floating, far disc
    assert np.abs(force.sum(axis=0)).max() <= 1e-12 * p * 1e-3
    # The outward push on the left edge is p t times its height: exactly, as the
    # edges at its two corner discs that leave it run along x.
    left = sim.x[:, 0] < sim.x[:, 0].min() + 1.5e-3  # both rows of the zigzag edge
    assert -force[left, 0].sum() == pytest.approx(p * sim.thickness * np.ptp(sim.x[left, 1]), rel=1e-9)


def _finite_difference_stiffness(sim, disc, dx):
    """-dF/dx + -dF_y/dy at ``disc`` (N/m) of the undrained pressure forces, for a move
    by ``dx`` (m) along x and then along y, from rest at zero pressure."""
    stiffness = 0.0
    for axis in range(2):
        probe = PoreFluid(sim, PIPES, far_field_pressure=0.0)
        before = probe.pressure_forces()[disc, axis]
        sim.x[disc, axis] += dx
        probe.relax(1e-12)  # no time to flow: p = K_f (m / V - 1) in the new volumes
        stiffness -= (probe.pressure_forces()[disc, axis] - before) / dx
        sim.x[disc, axis] -= dx
    return stiffness


@pytest.mark.parametrize("assembly, tolerance", [("hexagonal", 1e-6), ("bed", 2e-2)])
def test_undrained_fluid_stiffness_is_the_finite_difference_of_the_pressure_force(assembly, tolerance):
    """Move a disc deep inside a rigid assembly by dx (no time to flow): its pores
    change volume, their pressures by K_f dV / V (PoreFluid.relax), and the force on it
    falls by k dx; fluid_stiffness is the trace of that 2 x 2 stiffness.

    Exact (1e-6) for equal discs.  On the bed's unequal discs (r 0.50-0.83 mm) the
    finite difference is 0.8 % stiffer: moving a disc also turns the corners of its
    neighbours in each triangle, and with unequal radii their sectors, which the pore
    volume subtracts, change; the half-edge pressure force (and so fluid_stiffness)
    sees the polygon through the centres only."""
    if assembly == "hexagonal":
        x, r, _ = hexagonal_packing(rows=10, cols=10, radius=1e-3, overlap=1e-6)
        sim = granular(x - x.mean(axis=0), r)
    else:
        sim = bed_window(0.02)
    k = PoreFluid(sim, PIPES, far_field_pressure=0.0).fluid_stiffness()
    disc = int(np.argmin(np.hypot(*sim.x.T)))
    assert k[disc] > 0
    stiffness = _finite_difference_stiffness(sim, disc, 1e-7 * sim.radius[disc])
    assert stiffness == pytest.approx(k[disc], rel=tolerance)


# --- the pipe aperture ----------------------------------------------------------------------


def test_pipe_aperture_law():
    law = PipeAperture(a0=2e-5, half_force=1e3, a_max=1e-4)
    np.testing.assert_allclose(law.aperture([0.0, 1e3, 3e3], 0.0), [2e-5, 1e-5, 5e-6])
    # In tension (no compressive force) the discs' gap opens the pipe, up to a_max.
    np.testing.assert_allclose(law.aperture([0.0, -5.0, 0.0], [1e-5, 3e-5, 1.0]), [3e-5, 5e-5, 1e-4])
    # A negative gap (overlap) with no force leaves a0.
    assert law.aperture(0.0, -1e-6) == pytest.approx(2e-5)
    forces = np.linspace(0, 1e5, 50)
    assert np.all(np.diff(law.aperture(forces, 0.0)) < 0)


def test_pipe_aperture_opening_factor():
    """``opening_factor`` beta: a parted pair opens a0 + beta gap, capped at a_max, and
    stays a pipe up to the gap where that reaches a_max; compressed pipes and intact
    bonds under "closed" do not see it."""
    law = PipeAperture(a0=2e-5, half_force=1e3, a_max=1e-4, opening_factor=0.1)
    np.testing.assert_allclose(law.aperture([-5.0, 0.0, 0.0], [1e-4, 5e-4, 1e-2]), [3e-5, 7e-5, 1e-4])
    np.testing.assert_allclose(law.aperture([1e3, -5.0], [0.0, 1e-4], [False, True]), [1e-5, 2e-5])
    assert law.reach == pytest.approx(8e-4)
    assert law.aperture(0.0, law.reach) == pytest.approx(law.a_max)
    assert PipeAperture(a0=2e-5, half_force=1e3, a_max=1e-4).reach == pytest.approx(8e-5)


def test_pipe_aperture_law_of_an_intact_bond_in_tension():
    """``bonded_tension``: an intact bond in tension keeps a0 under "closed" and opens
    a0 + gap under "stretch"; compressed, both follow a0 F0 / (F + F0); a broken bond
    (not bonded) opens a0 + gap under both."""
    stretch = PipeAperture(a0=2e-5, half_force=1e3, a_max=1e-4, bonded_tension="stretch")
    closed = PipeAperture(a0=2e-5, half_force=1e3, a_max=1e-4)
    assert closed.bonded_tension == "closed"  # the default
    force, gap = np.array([-50.0, 0.0, 1e3, -50.0]), np.array([3e-5, 1e-5, 0.0, 3e-5])
    bonded = np.array([True, True, True, False])
    np.testing.assert_allclose(stretch.aperture(force, gap, bonded), [5e-5, 3e-5, 1e-5, 5e-5])
    np.testing.assert_allclose(closed.aperture(force, gap, bonded), [2e-5, 2e-5, 1e-5, 5e-5])
    # Without ``bonded`` every pair counts as unbonded: the two laws agree.
    np.testing.assert_allclose(closed.aperture(force, gap), stretch.aperture(force, gap))


def _bonded_lattice_pulled(stretch, tensile_strength):
    """6 x 6 bonded discs (r 1 mm, E_b 1 GPa: 1 MPa of bond tension per 2 um of
    stretch) on a square lattice, fixed; the discs of the third row right of its third
    disc pulled along x at 1 mm/s for ``stretch`` (m): the bond between the row's third
    and fourth discs stretched by ``stretch`` (its neighbours only sheared).  Returns
    (sim, (i, j) that pair)."""
    from dem.bonds import ParallelBond
    from dem.gallery import square_packing

    x, r, _ = square_packing(6, 6, radius=1e-3)
    bond = ParallelBond(1e9, 2.5, tensile_strength, 1e9)
    sim = Simulation(x, r * (1 + 1e-6), LinearContact(1e6, 1e6), bond=bond, fixed=np.ones(len(r), bool),
                     overlap_tolerance=np.inf)
    sim.bond_contacts(gap=1e-9)
    rows = np.unique(np.round(x[:, 1], 9))
    row = np.flatnonzero(np.isclose(x[:, 1], rows[2]))
    row = row[np.argsort(x[row, 0])]
    i, j = row[2], row[3]
    speed = 1e-3
    sim.v[row[3:], 0] = speed
    steps = int(round(stretch / speed / sim.dt))
    sim.dt = stretch / speed / steps  # exactly ``stretch``
    sim.run(steps)
    return sim, (int(min(i, j)), int(max(i, j)))


def _pipe_aperture_at(pores, pair):
    hit = np.flatnonzero((np.sort(pores.pipe_pair, axis=1) == pair).all(axis=1))
    assert len(hit) == 1
    return float(pores.network.aperture[hit[0]])


@pytest.mark.parametrize("law", ["stretch", "closed"])
def test_an_intact_bond_stretched_by_x_keeps_a0_only_when_closed(law):
    """A bond stretched by X = 2 um (1 MPa of tension, strength 1.5 MPa: intact) has
    aperture a0 under "closed" and a0 + X under "stretch"; pulled on to 5 um it breaks
    and opens a0 + 5 um under both; the pore network's pipe carries that aperture, on
    a rebuilt network and on one whose faces are kept (``previous``)."""
    pipes = PipeAperture(a0=1e-5, half_force=1.0, a_max=1e-4, bonded_tension=law, source="test")
    a0 = pipes.a0
    sim, pair = _bonded_lattice_pulled(2e-6, tensile_strength=1.5e6)
    k = np.flatnonzero((np.sort(sim.bond_pairs, axis=1) == pair).all(axis=1))[0]
    assert sim.intact[k] and sim.n_cracks == 0
    gap = np.hypot(*(sim.x[pair[1]] - sim.x[pair[0]])) - sim.radius[list(pair)].sum()
    assert gap == pytest.approx(2e-6, rel=2e-3)
    pores = pore_network(sim, pipes)
    pairs, force, _, bonded = contact_graph(sim, pipes)
    edge = np.flatnonzero((pairs == pair).all(axis=1))[0]
    assert bonded[edge] and force[edge] < 0  # an intact bond, in tension
    expected = a0 if law == "closed" else a0 + gap
    assert _pipe_aperture_at(pores, pair) == pytest.approx(expected, rel=1e-9)
    # Pulled on: the bond breaks (at 3 um) and the crack opens by its gap, whatever the law.
    sim.run(int(round(3e-6 / 1e-3 / sim.dt)))
    assert not sim.intact[k]
    gap = np.hypot(*(sim.x[pair[1]] - sim.x[pair[0]])) - sim.radius[list(pair)].sum()
    assert gap == pytest.approx(5e-6, rel=2e-3)
    for network in (pore_network(sim, pipes), pore_network(sim, pipes, previous=pores)):
        assert _pipe_aperture_at(network, pair) == pytest.approx(a0 + gap, rel=1e-9)


def test_ledger_closes_with_intact_bonds_stretched_open():
    """The ledger case's run (a bonded window in pure shear to 0.5 % strain, bonds
    breaking, domains merging and splitting, a well injecting; in
    tests/test_verification.py under the default law) with intact bonds in tension
    opened by their stretch: stored change = injected + boundary + exchange to 1e-6."""
    from dataclasses import replace

    sim = stretched_window()
    pipes = replace(LEDGER_PIPES, bonded_tension="stretch")
    fluid = PoreFluid(sim, pipes, far_field_pressure=1e4, initial_pressure=2e4,
                      well=Well((0.0, 0.0), 2 * sim.radius.mean(), rate=1e-7))
    fluid.advance(int(0.005 / 20.0 / sim.dt), couple_every=5, flow_every=25)
    assert sim.n_cracks > 0
    assert fluid.ledger()["relative_error"] <= 1e-6


# --- bad input ---------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, match", [
    (dict(a0=0.0, half_force=1.0, a_max=1e-3), "a0 must be positive"),
    (dict(a0=-1e-5, half_force=1.0, a_max=1e-3), "a0 must be positive"),
    (dict(a0=1e-5, half_force=0.0, a_max=1e-3), "half_force must be positive"),
    (dict(a0=1e-5, half_force=1.0, a_max=1e-5), r"a_max .* must exceed a0"),
    (dict(a0=1e-5, half_force=1.0, a_max=5e-6), r"a_max .* must exceed a0"),
    (dict(a0=np.nan, half_force=1.0, a_max=1e-3), "a0 must be positive and finite"),
    (dict(a0=1e-5, half_force=1.0, a_max=1e-3, bonded_tension="open"), r"bonded_tension must be one of .*'open'"),
    (dict(a0=1e-5, half_force=1.0, a_max=1e-3, opening_factor=0.0), r"opening_factor must lie in \(0, 1\]"),
    (dict(a0=1e-5, half_force=1.0, a_max=1e-3, opening_factor=1.5), r"opening_factor must lie in \(0, 1\].*got 1.5$"),
    (dict(a0=1e-5, half_force=1.0, a_max=1e-3, opening_factor=np.nan), r"opening_factor must lie in \(0, 1\]"),
])
def test_pipe_aperture_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PipeAperture(**kwargs)


@pytest.mark.parametrize("kwargs, match", [
    (dict(radius=-1e-3, rate=1e-6), r"Well.radius must be zero \(a point well\) or positive"),
    (dict(radius=np.nan, rate=1e-6), r"Well.radius must be zero \(a point well\) or positive"),
    (dict(radius=1e-3, rate=-1e-6), "Well.rate must be a non-negative injection rate"),
    (dict(radius=1e-3, rate=np.inf), "Well.rate must be a non-negative injection rate"),
    (dict(radius=1e-3, pressure=-1.0), "Well.pressure must be non-negative"),
    (dict(radius=1e-3), "either a rate .* or a pressure"),
    (dict(radius=1e-3, rate=1e-6, pressure=1e5), "either a rate .* or a pressure"),
])
def test_well_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Well((0.0, 0.0), **kwargs)


def test_pore_fluid_bad_input():
    sim = bed_window(0.01)
    with pytest.raises(ValueError, match=r"the well at \(1.0, 0.0\) m is not inside the sample"):
        PoreFluid(sim, PIPES, well=Well((1.0, 0.0), 1e-3, rate=1e-6))
    with pytest.raises(ValueError, match="far_field_pressure must be a non-negative pressure"):
        PoreFluid(sim, PIPES, far_field_pressure=-1.0)
    with pytest.raises(ValueError, match="initial_pressure must be a non-negative pressure"):
        PoreFluid(sim, PIPES, initial_pressure=-5.0)
    with pytest.raises(ValueError, match="scheme must be one of"):
        PoreFluid(sim, PIPES, scheme="crank-nicolson")


@pytest.mark.parametrize("kwargs, match", [
    (dict(s1=-1e6), "s1 must be a non-negative stress"),
    (dict(s2=-1.0), "s2 must be a non-negative stress"),
    (dict(pore_pressure=-1.0), "pore_pressure must be a non-negative stress"),
    (dict(rate=-1e-3), "rate must be positive"),
    (dict(rate=0.0), "rate must be positive"),
    (dict(injection_time=0.0), "injection_time must be positive"),
    (dict(fluid_stiffness_scale=0.5), "fluid_stiffness_scale must be >= 1"),
])
def test_injection_test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        injection_test(**kwargs)


# --- carrying the fluid over when the network is rebuilt ----------------------------------


def test_square_lattice_has_one_domain_per_cell():
    """n x n touching discs on a square lattice (four centres on every cell's circle:
    the triangulation's diagonal is arbitrary, and not a contact): (n - 1)^2 domains,
    each a square cell of area (4 - pi) r^2."""
    from dem.gallery import square_packing

    x, r, _ = square_packing(12, 12, radius=1e-3)
    pores = pore_network(granular(x, r * (1 + 1e-6)), PIPES)  # overlapping by 1 nm: contacts
    assert_euler(pores)
    assert pores.n_domains == 11**2
    np.testing.assert_allclose(pores.volume, (4 - np.pi) * 1e-6, rtol=1e-5)


def _merge_and_split_window():
    """A rigid bonded window whose bonds join pairs up to 5 % of r_min apart; with
    LEDGER_PIPES a broken bond between discs more than 3 um apart is no contact."""
    sim = bed_window(0.02)
    sim.bond_contacts(gap=0.05 * sim.radius.min())
    gap = np.hypot(*(sim.x[sim.bond_pairs[:, 1]] - sim.x[sim.bond_pairs[:, 0]]).T) \
        - sim.radius[sim.bond_pairs].sum(axis=1)
    apart = gap > (LEDGER_PIPES.a_max - LEDGER_PIPES.a0)
    assert apart.sum() > 10
    return sim, apart


def test_fluid_is_carried_over_when_domains_merge_and_split():
    """Rebuilds on a rigid window (a flow step of 1e-30 s: no time to flow).  Nothing
    changed: every domain keeps its fluid.  Bonds between parted discs broken: the
    domains they kept apart merge, and the merged domain holds the sum of their fluid.
    The bonds restored: the domains split again, sharing the fluid by volume, all at
    the merged pressure."""
    sim, apart = _merge_and_split_window()
    fluid = PoreFluid(sim, LEDGER_PIPES, far_field_pressure=0.0)
    free = ~fluid._fixed_mask()
    rng = np.random.default_rng(0)
    fluid.pressure[free] = rng.uniform(1e5, 1e6, free.sum())
    fluid.content = fluid.pressure / fluid.fluid.bulk_modulus * fluid.pores.volume + fluid.pores.volume
    fluid._stored0 = fluid._stored()
    before = fluid.pressure.copy()
    fluid.update(1e-30)
    # p = K_f (m / V - 1) with m / V - 1 ~ 1e-4: the last 12 digits of p are round-off.
    np.testing.assert_allclose(fluid.pressure, before, rtol=1e-9)
    # Merge.
    old_pores, old_content, old_free = fluid.pores, fluid.content.copy(), free
    sim.intact[apart] = False
    fluid.update(1e-30)
    new = fluid.pores
    assert new.n_domains < old_pores.n_domains
    assert np.array_equal(new.triangles, old_pores.triangles)  # the same discs, the same triangles
    inside = old_pores.triangle_domain >= 0
    old_of_new = {}
    for d_old, d_new in zip(old_pores.triangle_domain[inside], new.triangle_domain[inside]):
        old_of_new.setdefault(d_new, set()).add(d_old)
    new_free = ~fluid._fixed_mask()
    merged = [d for d, olds in old_of_new.items() if len(olds) > 1 and new_free[d] and old_free[list(olds)].all()]
    assert len(merged) > 5
    for d in merged:
        held = sum(old_content[o] for o in old_of_new[d])
        assert fluid.content[d] == pytest.approx(held, rel=1e-12)
        assert fluid.pressure[d] == pytest.approx(fluid.fluid.bulk_modulus * (held / new.volume[d] - 1), rel=1e-9)
    assert fluid.ledger()["relative_error"] <= 1e-9
    # Split.
    merged_pressure = fluid.pressure.copy()
    merged_domain = new.triangle_domain.copy()
    sim.intact[apart] = True
    fluid.update(1e-30)
    split = fluid.pores
    assert split.n_domains == old_pores.n_domains
    checked = 0
    for d in merged:
        pieces = np.unique(split.triangle_domain[merged_domain == d])
        # Shared by the pieces' triangle volumes: the same pressure in each (to first
        # order in p / K_f, and exactly where no volume floor lifts a piece).
        raw = np.bincount(split.triangle_domain[inside], split.triangle_volume[inside],
                          minlength=split.n_domains)
        unfloored = pieces[raw[pieces] > split.extra["min_volume"]]
        np.testing.assert_allclose(fluid.pressure[unfloored], merged_pressure[d], rtol=1e-9)
        checked += len(unfloored) if len(pieces) > 1 else 0
    assert checked > 10
    assert fluid.ledger()["relative_error"] <= 1e-9


@pytest.mark.parametrize("well_radius", [0.5e-3, 1.5e-3, 3e-3])
def test_a_well_merges_the_faces_inside_it(well_radius):
    """``merge_circle`` (a borehole) joins the k faces whose triangles have their
    centroids inside it: Euler's count less k - 1, and the pipes between them gone."""
    sim = bed_window(0.03)
    plain = pore_network(sim, PIPES)
    merged = pore_network(sim, PIPES, merge_circle=((0.0, 0.0), well_radius))
    centroid = sim.x[plain.triangles].mean(axis=1)
    faces = np.unique(plain.triangle_domain[np.hypot(*centroid.T) <= well_radius])
    assert np.all(faces >= 0) and len(faces) >= 1
    assert merged.n_domains == plain.n_contacts - plain.n_discs + plain.n_components - (len(faces) - 1)
    inner = np.isin(plain.network.edges, faces).all(axis=1)
    assert merged.n_pipes == plain.n_pipes - inner.sum()
    np.testing.assert_allclose(merged.volume.sum(), plain.volume.sum(), rtol=1e-12)


def test_a_point_well_is_the_pore_that_holds_its_centre():
    """``Well(centre, 0)`` merges nothing: the network keeps Euler's count of faces, and
    the well injects into the one domain that holds its centre (a triangle's worth of
    pore, not a hole's ring of faces)."""
    sim = bed_window(0.03)
    plain = pore_network(sim, PIPES)
    centre = tuple(np.median(sim.x, axis=0))
    fluid = PoreFluid(sim, PIPES, well=Well(centre, 0.0, rate=1e-9))
    assert fluid.pores.n_domains == plain.n_domains == plain.n_contacts - plain.n_discs + plain.n_components
    assert fluid.well_domain == plain.domain_at(centre, sim.x) >= 0
    # A positive radius that reaches into the neighbouring faces merges them.
    wide = PoreFluid(sim, PIPES, well=Well(centre, 3 * float(sim.radius.max()), rate=1e-9))
    assert wide.pores.n_domains < plain.n_domains


def test_a_well_in_a_boundary_domain_still_injects():
    """A rate well whose domain is held at the far-field pressure (a boundary domain)
    injects ``rate x time``, all of it straight out through that domain; the ledger
    closes.  (It used to inject nothing.)"""
    sim = bed_window(0.03)
    pores = PoreFluid(sim, PIPES).pores
    boundary = pores.boundary[0]
    corner = sim.x[pores.triangles[pores.triangle_domain == boundary][0]].mean(axis=0)
    fluid = PoreFluid(sim, PIPES, far_field_pressure=1e5, well=Well(tuple(corner), 1e-5, rate=1e-6))
    assert fluid.well_domain == boundary
    for _ in range(3):
        fluid.update(1e-3)
    ledger = fluid.ledger()
    assert ledger["injected"] == pytest.approx(3e-9, rel=1e-12)
    assert ledger["boundary"] == pytest.approx(-3e-9, rel=1e-9)
    assert ledger["relative_error"] <= 1e-9
    assert fluid.well_pressure == 1e5


def test_euler_count_of_a_bonded_coal_specimen_with_broken_bonds():
    """A genesis specimen (dem.lab.specimens, paper 2's coal, ~150 discs in four walls; the
    walls close no domains): the count holds as made, and after a third of its bonds
    are broken and the discs have moved 500 steps under the locked-in forces (broken
    pairs that part by more than a_max - a0 leave the contact graph)."""
    from dem.lab.injection import COAL_PIPES, coal_injection_material
    from dem.lab.specimens import rectangular_specimen

    sim = rectangular_specimen(coal_injection_material(size=10.0, n=150), seed=0, confined=True).sim
    pores = pore_network(sim, COAL_PIPES)
    assert_euler(pores)
    assert pores.n_wall_domains == 0
    rng = np.random.default_rng(3)
    sim.intact[rng.random(len(sim.intact)) < 1 / 3] = False
    sim.run(500)
    broken = pore_network(sim, COAL_PIPES)
    assert_euler(broken)
    assert np.sum(~sim.intact) > 50



@settings(max_examples=15, deadline=None)
@given(left=st.floats(0.0, 0.1), bottom=st.floats(0.0, 0.17), size=st.floats(0.005, 0.03),
       removed=st.floats(0.0, 0.4), angle=st.floats(0.0, 2 * np.pi), seed=st.integers(0, 2**16))
def test_euler_count_holds_on_any_window_thinned_and_turned(bed, left, bottom, size, removed, angle, seed):
    """Any window of the bed (its loose top included), with a random part of its discs
    taken out and the rest turned by any angle: Euler's count holds, every contact is
    an edge of the triangulation, and the pore volume does not depend on the angle."""
    x, r = bed.position, bed.radius
    keep = (x[:, 0] > left) & (x[:, 0] < left + size) & (x[:, 1] > bottom) & (x[:, 1] < bottom + size)
    keep &= np.random.default_rng(seed).random(len(r)) >= removed
    if keep.sum() < 4:
        return
    x, r = x[keep] - x[keep].mean(axis=0), r[keep]
    turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    straight = pore_network(granular(x, r), PIPES)
    turned = pore_network(granular(x @ turn.T, r), PIPES)
    for pores in (straight, turned):
        assert pores.missing_contacts == 0
        assert pores.n_domains == pores.n_contacts - pores.n_discs + pores.n_components
    assert turned.n_domains == straight.n_domains
    if straight.n_domains:
        np.testing.assert_allclose(np.sort(turned.volume), np.sort(straight.volume), rtol=1e-6)


def _lattice_with_outline_pair():
    """6 x 6 touching discs on a square lattice (fixed), and the two discs in the
    middle of its bottom row: their contact lies on the sample's outline."""
    from dem.gallery import square_packing

    x, r, _ = square_packing(6, 6, radius=1e-3)
    sim = granular(x, r * (1 + 1e-6))  # overlapping by 2 nm: contacts
    bottom = np.flatnonzero(np.isclose(x[:, 1], x[:, 1].min()))
    left, right = bottom[np.argsort(x[bottom, 0])][[2, 3]]
    return sim, left, right


def _part(sim, left, right, gap):
    """Move the row's discs right of ``left`` along x so that ``left`` and ``right``
    stand ``gap`` (m) apart (negative: overlap)."""
    row = np.isclose(sim.x[:, 1], sim.x[right, 1]) & (sim.x[:, 0] > sim.x[left, 0])
    now = np.hypot(*(sim.x[right] - sim.x[left])) - sim.radius[left] - sim.radius[right]
    sim.x[row, 0] += gap - now


@pytest.mark.parametrize("opening_factor", [1.0, 0.1])
def test_a_contact_parted_by_a_hair_keeps_the_boundary_domains(opening_factor):
    """An outline contact that opens and closes by 0.1 um (within the pipe law's reach,
    here 1 um, or 10 um where a parted pair opens its pipe by a tenth of its gap,
    ``opening_factor`` 0.1): the pore behind it stays one boundary domain, the boundary
    set stays the same, no fluid is exchanged with the far field, and the pipe's
    aperture follows a0 + gap.  (Counting only touching pairs, the pore merged with the
    far field at every opening and came back at the far-field pressure at every
    closing: the boundary domains flickered.)  With the factor 0.1 a gap of 5 um, past
    a_max - a0 but within the reach, still keeps the pores apart.  Parted beyond the
    reach, the pore does join the far field, the free pore behind it becomes a boundary
    domain, and the ledger books that pore's fluid as handed to the far field."""
    sim, left, right = _lattice_with_outline_pair()
    pipes = PipeAperture(a0=1e-5, half_force=1.0, a_max=1.1e-5, source="test: reach 1 um",
                         opening_factor=opening_factor)
    assert pipes.reach == pytest.approx(1e-6 / opening_factor)
    fluid = PoreFluid(sim, pipes, far_field_pressure=0.0, initial_pressure=1e5)
    boundary = fluid.pores.boundary.copy()
    domains = fluid.pores.n_domains
    assert domains == 25
    gaps = (1e-7, -2e-9, 1e-7, 5e-8, -2e-9) + ((5e-6, -2e-9) if opening_factor < 1 else ())
    for gap in gaps:
        _part(sim, left, right, gap)
        fluid.update(1e-30)  # no time to flow: only the rebuilds
        assert fluid.pores.n_domains == domains
        np.testing.assert_array_equal(fluid.pores.boundary, boundary)
        assert fluid.ledger()["exchange"] == 0.0
        pipe = np.flatnonzero((np.sort(fluid.pores.pipe_pair, axis=1) == sorted((left, right))).all(axis=1))
        # On the outline: not a pipe between two domains, but still a contact edge.
        assert len(pipe) == 0
        assert any((fluid.pores.contact_pairs == sorted((left, right))).all(axis=1))
    # Beyond the reach: the boundary pore behind the contact joins the far field.
    held = fluid.ledger()
    middle, r = 0.5 * (sim.x[left] + sim.x[right]), sim.radius[left]
    behind = fluid.pores.domain_at(middle + [0.0, r], sim.x)       # a boundary domain
    above = fluid.pores.domain_at(middle + [0.0, 3 * r], sim.x)    # free, at 1e5 Pa
    assert behind in fluid.pores.boundary and above not in fluid.pores.boundary
    lost = fluid.content[above]
    _part(sim, left, right, 2 * pipes.reach)
    fluid.update(1e-30)
    assert fluid.pores.n_domains == domains - 1
    assert fluid.pores.domain_at(middle + [0.0, 3 * r], sim.x) in fluid.pores.boundary
    # Held at the far field's pressure now, the pore above hands all it held to the
    # far field (the pore behind went from one prescribed pressure to another: no
    # exchange); the ledger closes.
    assert fluid.ledger()["exchange"] - held["exchange"] == pytest.approx(-lost, rel=1e-9)
    assert fluid.ledger()["relative_error"] <= 1e-9


def test_a_well_whose_fracture_breaks_through_to_the_outline_stays_open():
    """6 x 6 touching discs (fixed): the contacts above the middle row of cells, from
    the well's cell to the right outline, part beyond the reach.  The well's face joins
    the unbounded face round the sample: the well is then open to the far field (its
    pressure the far field's, what it injects leaves at once) instead of an error, and
    the ledger closes."""
    from dem.gallery import square_packing

    x, r, _ = square_packing(6, 6, radius=1e-3)
    sim = granular(x, r * (1 + 1e-6))
    cols, rows = np.unique(np.round(x[:, 0], 9)), np.unique(np.round(x[:, 1], 9))
    centre = (0.5 * (cols[2] + cols[3]), 0.5 * (rows[2] + rows[3]))  # the middle cell
    pipes = PipeAperture(a0=1e-5, half_force=1.0, a_max=1.01e-5, source="test: reach 0.1 um")
    fluid = PoreFluid(sim, pipes, far_field_pressure=0.0, initial_pressure=1e5,
                      well=Well(centre, 0.8e-3, rate=1e-9))
    assert not fluid.well_open and fluid.pores.n_domains == 25
    fluid.update(1e-3)
    assert fluid.well_pressure > 0
    # Lift the block of discs above the middle row, right of the well, by 1 um.
    block = (x[:, 0] > cols[2] + 1e-9) & (x[:, 1] > rows[2] + 1e-9)
    sim.x[block, 1] += 1e-6
    fluid.update(1e-3)
    assert fluid.well_open and fluid.well_domain == -1
    assert fluid.well_pressure == 0.0
    assert fluid.pores.n_domains == 25 - 3  # the three cells of the channel joined the outside
    before = fluid.ledger()
    fluid.update(1e-3)
    fluid.relax(1e-3)
    ledger = fluid.ledger()
    assert ledger["injected"] - before["injected"] == pytest.approx(2e-12, rel=1e-9)
    assert ledger["relative_error"] <= 1e-9


# --- the fluid lag behind a fresh crack --------------------------------------------------


def _bonded_lattice_round_a_well(lag, mu=1e-3, k_f=1e9):
    """6 x 6 bonded discs (r 1 mm, fixed, bonds too strong to break by themselves) on a
    square lattice, intact pipes shut (a0 1 nm), a well held at 0.2 MPa in the middle
    cell, every other pore at 0.1 MPa; and the bonded pair (row 2, columns 2 and 3)
    whose contact parts the well's cell from the free cell below it."""
    from dem.bonds import ParallelBond
    from dem.gallery import square_packing
    from fracnet import Fluid

    x, r, _ = square_packing(6, 6, radius=1e-3)
    sim = Simulation(x, r * (1 + 1e-6), LinearContact(1e6, 1e6), bond=ParallelBond(1e9, 2.5, 1e12, 1e12),
                     fixed=np.ones(len(r), bool), overlap_tolerance=np.inf)
    sim.bond_contacts(gap=1e-9)
    cols, rows = np.unique(np.round(x[:, 0], 9)), np.unique(np.round(x[:, 1], 9))
    centre = (0.5 * (cols[2] + cols[3]), 0.5 * (rows[2] + rows[3]))
    row = np.flatnonzero(np.isclose(x[:, 1], rows[2]))
    left, right = row[np.argsort(x[row, 0])][[2, 3]]
    k = np.flatnonzero((np.sort(sim.bond_pairs, axis=1) == sorted((left, right))).all(axis=1))[0]
    pipes = PipeAperture(a0=1e-9, half_force=1.0, a_max=1e-3, source="test: intact pipes shut")
    fluid = PoreFluid(sim, pipes, Fluid(viscosity=mu, bulk_modulus=k_f), far_field_pressure=0.0,
                      initial_pressure=1e5, well=Well(centre, 0.8e-3, pressure=2e5), fluid_lag=lag)
    below = fluid.pores.domain_at((centre[0], rows[1] + 1e-3), sim.x)
    assert below >= 0 and below != fluid.well_domain and below not in fluid.pores.boundary
    return sim, fluid, left, right, k, below


def _fill(fluid, pore, opening, steps=100, per_tau=50):
    """Flow steps of tau / ``per_tau`` (tau the cubic-law fill time of ``pore`` through
    one pipe of aperture a0 + ``opening``, m), ``steps`` of them; returns (t / tau,
    pore's excess below the well over its excess at the start)."""
    sim = fluid.sim
    a = fluid.aperture.a0 + opening
    length = fluid.sim.radius.mean()  # the pipe's length: the mean radius of its two discs
    conductance = a**3 * sim.thickness / (12 * fluid.fluid.viscosity * length)
    tau = fluid.pores.volume[pore] / (fluid.fluid.bulk_modulus * conductance)
    well, start = fluid.well_pressure, fluid.pressure[pore]
    deficit = []
    for _ in range(steps):
        fluid.update(tau / per_tau)
        deficit.append((well - fluid.pressure[pore]) / (well - start))
    return np.arange(1, steps + 1) / per_tau, np.array(deficit)


@pytest.mark.parametrize("lag", [False, True])
def test_a_fresh_crack_fills_through_its_pipe_with_the_cubic_law_time_constant(lag):
    """A bond at the well's wall breaks at a gap g = 5 um.  Without the lag its pipe
    opens a0 + g at once and the pore behind fills from the well (held at 0.2 MPa) as
    one compressible pore through one pipe: ``p_w - p = (p_w - p_start) exp(-t / tau)``,
    ``tau = V / (K_f C)``, ``C = a^3 t / (12 mu L)`` (the pore's other pipes are shut).
    With the lag the stretch it broke at is no channel: the pore stays at its pressure,
    below the well's, until the crack opens further; opened to 2 g (g since the break),
    it fills with that same tau.  Implicit (backward Euler) steps of tau / 50 lag the
    exponential by at most ~dt / (2 tau) e^-1 ~ 0.4 % of the starting excess: 0.5 %
    is the tolerance (a pipe of the whole 2 g would fill 8 times faster)."""
    sim, fluid, left, right, k, pore = _bonded_lattice_round_a_well(lag)
    g = 5e-6
    sim.intact[k] = False
    _part(sim, left, right, g)
    fluid.update(1e-30)  # the rebuild right after the break: no time to flow
    if lag:
        assert fluid._break_gap[k] == pytest.approx(g, rel=1e-6)
        _, deficit = _fill(fluid, pore, g, steps=50)
        assert fluid.pressure[pore] < fluid.well_pressure
        assert deficit.min() > 0.999  # the well's pressure has not reached it
        _part(sim, left, right, 2 * g)
        fluid.update(1e-30)
    t, deficit = _fill(fluid, pore, g)
    np.testing.assert_allclose(deficit, np.exp(-t), atol=5e-3)
    assert fluid.ledger()["relative_error"] <= 1e-9


def test_with_the_lag_a_crack_merges_its_pores_once_its_opening_since_the_break_reaches_the_reach():
    """The pipe law's reach is the opening beyond which two pores merge.  With the lag it
    counts from the gap the bond broke at: broken at 0.6 of the reach, the pores stay
    two at 1.5 x the reach (joined by a pipe of a0 + 0.9 reach, the opening since the
    break) and merge past 1.6 x."""
    sim, fluid, left, right, k, pore = _bonded_lattice_round_a_well(True)
    reach = fluid.aperture.reach
    domains = fluid.pores.n_domains
    sim.intact[k] = False
    _part(sim, left, right, 0.6 * reach)
    fluid.update(1e-30)
    _part(sim, left, right, 1.5 * reach)
    fluid.update(1e-30)
    assert fluid.pores.n_domains == domains
    _part(sim, left, right, 1.7 * reach)
    fluid.update(1e-30)
    assert fluid.pores.n_domains == domains - 1
    assert fluid.ledger()["relative_error"] <= 1e-9


def test_ledger_closes_with_the_fluid_lag():
    """The ledger case's run (a bonded window in pure shear to 0.5 % strain, bonds
    breaking, domains merging and splitting, a well injecting) with the fluid lag: the
    gaps the bonds broke at are recorded, and stored change = injected + boundary +
    exchange to 1e-6."""
    sim = stretched_window()
    fluid = PoreFluid(sim, LEDGER_PIPES, far_field_pressure=1e4, initial_pressure=2e4,
                      well=Well((0.0, 0.0), 2 * sim.radius.mean(), rate=1e-7), fluid_lag=True)
    fluid.advance(int(0.005 / 20.0 / sim.dt), couple_every=5, flow_every=25)
    assert sim.n_cracks > 0
    assert np.any(fluid._break_gap[~sim.intact] > 0)
    assert fluid.ledger()["relative_error"] <= 1e-6


def test_break_gap_bad_input():
    """A wrong shape names the shape; a negative or NaN gap of the right shape names the
    value and where it is; the lag under ``bonded_tension="stretch"`` is refused."""
    sim, fluid, *_ = _bonded_lattice_round_a_well(True)
    k = len(sim.bond_pairs)
    with pytest.raises(ValueError, match=rf"one gap \(m\) per bond \({k}\), got shape \(3,\)"):
        pore_network(sim, fluid.aperture, break_gap=np.zeros(3))
    for value in (-1e-6, np.nan):
        bad = np.zeros(k)
        bad[4] = value
        with pytest.raises(ValueError, match=rf"non-negative and finite \(m\): break_gap\[4\] = {value!r}$"):
            pore_network(sim, fluid.aperture, break_gap=bad)
    stretch = PipeAperture(a0=1e-9, half_force=1.0, a_max=1e-3, bonded_tension="stretch")
    with pytest.raises(ValueError, match="break_gap needs PipeAperture.bonded_tension='closed', got 'stretch'"):
        pore_network(sim, stretch, break_gap=np.zeros(k))
    with pytest.raises(ValueError, match="fluid_lag needs PipeAperture.bonded_tension='closed', got 'stretch'"):
        PoreFluid(sim, stretch, fluid_lag=True)
    PoreFluid(sim, stretch)  # without the lag "stretch" is fine


def test_break_gap_with_no_contact_left():
    """Every bond of a 3 x 3 bonded packing broken and its discs drawn ten times apart:
    no edge is left, and the network with the gaps at break is the one without (none)."""
    from dem.bonds import ParallelBond
    from dem.gallery import square_packing

    x, r, _ = square_packing(3, 3, radius=1e-3)
    sim = Simulation(x, r * (1 + 1e-6), LinearContact(1e6, 1e6), bond=ParallelBond(1e9, 2.5, 1e12, 1e12),
                     fixed=np.ones(len(r), bool), overlap_tolerance=np.inf)
    assert sim.bond_contacts(gap=1e-9) == 12
    sim.x[:] *= 10
    sim.intact[:] = False
    pipes = PipeAperture(a0=1e-9, half_force=1.0, a_max=1e-6)
    pairs, _, gap, _ = contact_graph(sim, pipes, break_gap=np.zeros(12))
    assert pairs.shape == (0, 2) and gap.shape == (0,)
    lagged, plain = pore_network(sim, pipes, break_gap=np.zeros(12)), pore_network(sim, pipes)
    assert lagged.n_domains == plain.n_domains and len(lagged.contact_pairs) == 0


def _pair_index(sim, pair):
    """The index of the bond of discs ``pair`` in ``sim.bond_pairs``."""
    return int(np.flatnonzero((np.sort(sim.bond_pairs, axis=1) == sorted(pair)).all(axis=1))[0])


def _pipe_aperture(fluid, pair):
    """The aperture (m) of the pipe across the contact of discs ``pair``."""
    pipe = np.flatnonzero((np.sort(fluid.pores.pipe_pair, axis=1) == sorted(pair)).all(axis=1))
    assert len(pipe) == 1
    return float(np.asarray(fluid.pores.network.aperture)[pipe[0]])


def test_the_gap_at_break_is_recorded_at_the_next_undrained_step():
    """A bond broken at a gap g is seen at the next coupling step, undrained
    (:meth:`PoreFluid.relax`) as well as flow: parted further to 2 g before the next
    flow step, its gap at break stays g (read at the flow step it would be 2 g) and its
    pipe opens by g."""
    sim, fluid, left, right, k, _ = _bonded_lattice_round_a_well(True)
    g = 5e-6
    sim.intact[k] = False
    _part(sim, left, right, g)
    fluid.relax(1e-30)
    _part(sim, left, right, 2 * g)
    fluid.update(1e-30)
    assert fluid._break_gap[k] == pytest.approx(g, rel=1e-6)
    assert _pipe_aperture(fluid, (left, right)) == pytest.approx(fluid.aperture.a0 + g, rel=1e-6)


def test_the_gaps_at_break_follow_their_bonds_when_the_bonds_change():
    """The lag keeps each gap at break with its bond's pair.  A bond broken at g, then
    parted to 2 g; then (a) another bonded pair, listed before it, re-bonded: the bonds
    re-ordered, same count; (b) a smooth joint put on a third bonded pair: a bond
    removed.  Through both the broken bond keeps g (by position it would read another
    bond's record, or the arrays would no longer match) and its pipe opens by g, and the
    re-bonded pair starts intact with no gap."""
    sim, fluid, left, right, k, _ = _bonded_lattice_round_a_well(True)
    g = 5e-6
    sim.intact[k] = False
    _part(sim, left, right, g)
    fluid.update(1e-30)
    _part(sim, left, right, 2 * g)
    assert k >= 2
    rebonded, jointed = (tuple(int(d) for d in sim.bond_pairs[m]) for m in (0, 1))
    n_bonds = len(sim.bond_pairs)
    sim.parallel_bonds([rebonded], sim.bond)
    assert len(sim.bond_pairs) == n_bonds and _pair_index(sim, (left, right)) == k - 1
    fluid.update(1e-30)
    assert fluid._break_gap[_pair_index(sim, (left, right))] == pytest.approx(g, rel=1e-6)
    assert fluid._break_gap[_pair_index(sim, rebonded)] == 0.0
    sim.smooth_joints([jointed], (1.0, 0.0), 1e12, 1e12)
    assert len(sim.bond_pairs) == n_bonds - 1
    fluid.update(1e-30)
    assert len(fluid._break_gap) == n_bonds - 1
    assert fluid._break_gap[_pair_index(sim, (left, right))] == pytest.approx(g, rel=1e-6)
    assert np.count_nonzero(fluid._break_gap) == 1
    assert _pipe_aperture(fluid, (left, right)) == pytest.approx(fluid.aperture.a0 + g, rel=1e-6)
