"""One step of compressible flow on a network that may change between steps
(``fracnet.transient.compressible_step``, ``explicit_compressible_step``,
``explicit_time_step``, ``fluid_content``): the fluid ledger, the steady limit, the
transient of a fixed network, the explicit scheme's stability limit, bad input."""

import math

import numpy as np
import pytest
import scipy.linalg

from fracnet import Fluid, gallery, solve
from fracnet.laws import cubic_law_conductance
from fracnet.transient import (TransientFlow, compressible_step, explicit_compressible_step, explicit_time_step,
                               fluid_content)

FLUID = Fluid(viscosity=1e-3, bulk_modulus=2.2e9)


def lattice_case(seed=0, nx=12, ny=9):
    """A square lattice of uneven apertures and domain volumes (m, m^3)."""
    rng = np.random.default_rng(seed)
    net = gallery.lattice(nx, ny, spacing=0.01, aperture=1e-4)
    net = type(net)(net.nodes, net.edges, rng.uniform(0.5e-4, 2e-4, net.n_edges), node_sets=net.node_sets)
    volume = rng.uniform(0.5e-6, 2e-6, net.n_nodes)
    return net, volume


def diffusion_time(net, volume, fluid=FLUID):
    """The time for a pressure change to cross one domain, s (``V / (K_f sum C)``)."""
    return explicit_time_step(net, volume, fluid)


def test_fluid_content_is_volume_times_compressed_density():
    # m = V (1 + p / K_f): 1 m^3 at 2.2 MPa in water of K_f 2.2 GPa holds 1.001 m^3.
    assert fluid_content(1.0, 2.2e6, FLUID) == pytest.approx(1.001, rel=1e-15)
    np.testing.assert_allclose(fluid_content([2.0, 3.0], 0.0, FLUID), [2.0, 3.0])


@pytest.mark.parametrize("step", [compressible_step, explicit_compressible_step])
def test_ledger_closes_to_round_off_with_changing_volumes(step):
    """Over steps whose domain volumes change (a deforming rock), with a source and two
    prescribed pressures: what the free domains hold at the end minus what they held is
    dt (sources + boundary inflow), summed exactly."""
    net, volume = lattice_case()
    rng = np.random.default_rng(1)
    well = net.n_nodes // 2 + 3
    pressure = {"left": 2e5, "right": 0.0}
    fixed = np.zeros(net.n_nodes, bool)
    fixed[net.node_sets["left"]] = fixed[net.node_sets["right"]] = True
    dt = 20 * diffusion_time(net, volume)
    content = fluid_content(volume, 1e5, FLUID)
    for _ in range(5):
        volume = volume * rng.uniform(0.999, 1.001, net.n_nodes)  # squeezed and dilated
        result = step(net, content, volume, dt, FLUID, pressure=pressure, rate=[([well], 1e-7)])
        stored = math.fsum(result.content[~fixed]) - math.fsum(content[~fixed])
        flowed = dt * (result.injected + result.boundary_inflow)
        assert result.injected == pytest.approx(1e-7, rel=1e-15)
        scale = max(abs(dt * result.boundary_inflow), dt * 1e-7)
        assert abs(stored - flowed) <= 1e-9 * scale
        # The end content is the pressure's: m = V (1 + p / K_f), prescribed ones included.
        np.testing.assert_allclose(result.content, fluid_content(volume, result.pressure, FLUID), rtol=1e-12)
        np.testing.assert_array_equal(result.pressure[net.node_sets["left"]], 2e5)
        content = result.content


def test_closed_network_stores_all_it_is_given():
    """No prescribed pressure: storage alone keeps the system definite, the fluid stays
    in, and long after the diffusion time a closed network is at one pressure,
    ``K_f (sum m / sum V - 1)``."""
    net, volume = lattice_case(seed=2)
    rng = np.random.default_rng(7)
    content = fluid_content(volume, rng.uniform(0.0, 1e6, net.n_nodes), FLUID)
    q, dt = 1e-8, 1e-3 * diffusion_time(net, volume)
    result = compressible_step(net, content, volume, dt, FLUID, rate=[([0], q)])
    assert result.boundary_inflow == 0.0
    assert math.fsum(result.content) - math.fsum(content) == pytest.approx(q * dt, rel=1e-9)
    settled = compressible_step(net, content, volume, 1e8 * diffusion_time(net, volume), FLUID)
    p = FLUID.bulk_modulus * (math.fsum(content) / math.fsum(volume) - 1.0)
    np.testing.assert_allclose(settled.pressure, p, rtol=1e-6)
    assert math.fsum(settled.content) == pytest.approx(math.fsum(content), rel=1e-14)


def test_a_squeezed_closed_domain_raises_its_pressure_by_kf_dv_over_v():
    net = gallery.single_fracture(segments=1)  # two nodes, one edge
    volume = np.array([1e-3, 1e-3])
    content = fluid_content(volume, 0.0, FLUID)
    squeezed = volume * (1 - 1e-4)
    # 1e3 times the diffusion time V / (K_f C) = 5 ms: both domains at one pressure.  (A
    # step 1e11 times it would leave only the storage term to fix the level of a closed
    # network, and the solve would lose six digits to round-off.)
    result = compressible_step(net, content, squeezed, 5.0, FLUID)
    # m = V' (1 + p / K_f) -> p = K_f (V / V' - 1) = K_f 1e-4 / (1 - 1e-4)
    np.testing.assert_allclose(result.pressure, FLUID.bulk_modulus * 1e-4 / (1 - 1e-4), rtol=1e-9)


def test_long_step_is_the_steady_solution():
    """dt 1e12 times a domain's diffusion time: the storage term is 1e-12 of the pipes'
    (1e-9 for the slowest mode of a lattice 12 domains across: implicit Euler damps a
    mode by 1 / (1 + lambda dt)) and the step gives fracnet.solve's pressures and flow
    rates to 1e-6."""
    net, volume = lattice_case(seed=3)
    bc = {"left": 3e5, "right": 1e5}
    well = net.n_nodes // 2
    steady = solve(net, bc, rate=[([well], 2e-6)], fluid=FLUID)
    dt = 1e12 * diffusion_time(net, volume)
    step = compressible_step(net, fluid_content(volume, 0.0, FLUID), volume, dt, FLUID, pressure=bc,
                             rate=[([well], 2e-6)])
    np.testing.assert_allclose(step.pressure, steady.pressure, rtol=1e-6)
    c = cubic_law_conductance(net.aperture, net.length, FLUID.viscosity, net.width)
    flux = c * (step.pressure[net.edges[:, 0]] - step.pressure[net.edges[:, 1]])
    np.testing.assert_allclose(flux, steady.flux, atol=1e-6 * np.abs(steady.flux).max())
    # What leaves through the prescribed pressures is what the well gives, less the
    # little the domains still store over this long step.
    assert step.boundary_inflow == pytest.approx(-2e-6, rel=1e-5)


def test_repeated_steps_on_a_fixed_network_are_transient_flow():
    """The same implicit Euler as TransientFlow (same dt, matrix and source): the
    pressures agree to round-off after every step."""
    net, volume = lattice_case(seed=4)
    bc, rate = {"right": 1e5}, [([5], 1e-7)]
    dt = 3 * diffusion_time(net, volume)
    reference = TransientFlow(net, bc, dt, volume=volume, fluid=FLUID, rate=rate, initial_pressure=2e4)
    pressure = np.full(net.n_nodes, 2e4)
    pressure[net.node_sets["right"]] = 1e5
    content = fluid_content(volume, pressure, FLUID)
    for _ in range(30):
        step = compressible_step(net, content, volume, dt, FLUID, pressure=bc, rate=rate)
        content = step.content
        p_ref = reference.step(1)
        np.testing.assert_allclose(step.pressure, p_ref, rtol=1e-9, atol=1e-9 * 1e5)
    # Still moving after 30 steps (not a test of two steady states).
    assert np.ptp(step.pressure) > 1e3


def test_explicit_and_implicit_agree_for_small_steps():
    net, volume = lattice_case(seed=5)
    bc, rate = {"left": 1e5, "right": 0.0}, [([40], 1e-7)]
    dt = 0.05 * diffusion_time(net, volume)
    c_imp = c_exp = fluid_content(volume, 0.0, FLUID)
    for _ in range(400):
        imp = compressible_step(net, c_imp, volume, dt, FLUID, pressure=bc, rate=rate)
        exp = explicit_compressible_step(net, c_exp, volume, dt, FLUID, pressure=bc, rate=rate)
        c_imp, c_exp = imp.content, exp.content
    assert exp.substeps == 1
    # First order in dt: both are within dt / (diffusion time) = 5 % of each other
    # wherever the pressure has risen; measured 2e-3 of the range.
    np.testing.assert_allclose(exp.pressure, imp.pressure, atol=0.01 * np.ptp(imp.pressure))


def _forward_euler_growth(net, volume, h, steps=400):
    """Largest |p| after ``steps`` forward-Euler steps of ``h`` from a checkerboard
    disturbance of 1 Pa on a closed network (the mode the stability limit is about)."""
    c = cubic_law_conductance(net.aperture, net.length, FLUID.viscosity, net.width)
    e0, e1 = net.edges[:, 0], net.edges[:, 1]
    ij = np.round(net.nodes / 0.01).astype(int)
    p = np.where((ij[:, 0] + ij[:, 1]) % 2 == 0, 1.0, -1.0)
    m = fluid_content(volume, p, FLUID)
    for _ in range(steps):
        q = c * (p[e0] - p[e1])
        m += h * (np.bincount(e1, q, minlength=net.n_nodes) - np.bincount(e0, q, minlength=net.n_nodes))
        p = FLUID.bulk_modulus * (m / volume - 1.0)
    return np.abs(p).max()


def test_explicit_time_step_is_the_stability_limit():
    """On a lattice of equal pipes and domains Gershgorin's bound is sharp: a step
    2x explicit_time_step blows up, 0.8x of it decays; and it never exceeds the exact
    limit 2 / lambda_max(K_f V^-1 L)."""
    net = gallery.lattice(16, 16, spacing=0.01, aperture=1e-4)
    volume = np.full(net.n_nodes, 1e-6)
    limit = explicit_time_step(net, volume, FLUID)
    c = cubic_law_conductance(net.aperture, net.length, FLUID.viscosity, net.width)
    laplacian = np.zeros((net.n_nodes,) * 2)
    for (i, j), ci in zip(net.edges, c):
        laplacian[[i, j], [i, j]] += ci
        laplacian[i, j] -= ci
        laplacian[j, i] -= ci
    lam = scipy.linalg.eigvalsh(FLUID.bulk_modulus * laplacian / volume[0]).max()
    assert limit <= 2 / lam * (1 + 1e-12)
    assert limit >= 0.8 * 2 / lam  # not needlessly small
    # PFC's form for an inner domain: V 12 mu L / (N K_f a^3), N = 4 pipes.
    assert limit == pytest.approx(1e-6 * 12 * 1e-3 * 0.01 / (4 * 2.2e9 * 1e-12), rel=1e-12)
    assert _forward_euler_growth(net, volume, 2.0 * limit) > 1e6
    assert _forward_euler_growth(net, volume, 0.8 * limit) < 1.0
    # explicit_compressible_step sub-cycles to stay stable whatever dt it is asked for.
    content = fluid_content(volume, 0.0, FLUID)
    content[0] *= 1.0 + 1e5 / FLUID.bulk_modulus
    step = explicit_compressible_step(net, content, volume, 50 * limit, FLUID, safety=0.8)
    assert step.substeps == math.ceil(50 / 0.8)
    assert np.all(np.isfinite(step.pressure)) and np.abs(step.pressure).max() <= 1e5


def test_no_pipes_no_limit():
    net, volume = lattice_case()
    net = type(net)(net.nodes, net.edges, net.aperture * 0 + 1e-30, node_sets=net.node_sets)
    assert explicit_time_step(net, volume, FLUID) > 1e30


@pytest.mark.parametrize("step", [compressible_step, explicit_compressible_step])
def test_bad_input(step):
    net, volume = lattice_case()
    content = fluid_content(volume, 0.0, FLUID)
    for dt in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="dt must be a positive time step"):
            step(net, content, volume, dt, FLUID)
    bad = volume.copy()
    bad[3] = 0.0
    with pytest.raises(ValueError, match="volume must give a positive volume"):
        step(net, content, bad, 1.0, FLUID)
    bad[3] = -1e-6
    with pytest.raises(ValueError, match="volume must give a positive volume"):
        step(net, content, bad, 1.0, FLUID)
    with pytest.raises(ValueError, match="volume must give a positive volume .* for each of the 108 nodes"):
        step(net, content, volume[:-1], 1.0, FLUID)
    with pytest.raises(ValueError, match="content must give a finite fluid content"):
        step(net, content[:-1], volume, 1.0, FLUID)
    bad = content.copy()
    bad[0] = np.nan
    with pytest.raises(ValueError, match="content must give a finite fluid content"):
        step(net, bad, volume, 1.0, FLUID)
    with pytest.raises(ValueError, match="overlaps a pressure boundary"):
        step(net, content, volume, 1.0, FLUID, pressure={"left": 1e5}, rate={"left": 1e-6})


def test_explicit_safety_must_be_a_fraction():
    net, volume = lattice_case()
    content = fluid_content(volume, 0.0, FLUID)
    for safety in (0.0, 1.5, -0.1):
        with pytest.raises(ValueError, match="safety must be in"):
            explicit_compressible_step(net, content, volume, 1.0, FLUID, safety=safety)
