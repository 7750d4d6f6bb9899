"""Permeability upscaling and transient flow against theory."""

import numpy as np
import pytest
from scipy.special import erfc

from fracnet import Fluid, gallery, solve
from fracnet.transient import TransientFlow, fracture_volume
from fracnet.upscale import (MILLIDARCY, directional_permeability, from_millidarcy, permeability_tensor,
                             to_millidarcy)


def test_snow_and_units():
    k, _ = directional_permeability(gallery.parallel_set(spacing=0.1, aperture=2e-4))
    assert k == pytest.approx((2e-4) ** 3 / (12 * 0.1), rel=1e-12)
    assert to_millidarcy(MILLIDARCY) == pytest.approx(1.0)
    assert from_millidarcy(1.0, millidarcy=1e-15) == 1e-15


@pytest.mark.parametrize("angle", [0.0, 25.0, 60.0, 135.0])
def test_tensor_of_a_rotated_set(angle):
    net = gallery.rotated_parallel_set(angle, spacing=0.04, aperture=1e-4)
    tensor = permeability_tensor(net)
    t = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    exact = (1e-4) ** 3 / 12 * net.length.sum() * np.outer(t, t)
    np.testing.assert_allclose(tensor.k, exact, atol=1e-9 * np.trace(exact))
    assert np.degrees(tensor.angle_max) == pytest.approx(angle % 180, abs=1e-6)
    assert tensor.k_min == pytest.approx(0.0, abs=1e-9 * tensor.k_max)


def test_lattice_tensor_is_isotropic():
    tensor = permeability_tensor(gallery.lattice(21, 21, spacing=0.05))
    assert tensor.k[0, 0] == pytest.approx(tensor.k[1, 1], rel=1e-9)
    assert abs(tensor.k[0, 1]) < 1e-9 * tensor.k[0, 0]


def test_transient_matches_erfc():
    a, mu, kf, p0 = 1e-4, 1e-3, 2.2e9, 1e6
    net = gallery.single_fracture(length=5.0, aperture=a, segments=1000)
    d = a**2 * kf / (12 * mu)
    t_end = 0.3**2 / (4 * d)  # diffusion length 2 sqrt(D t) = 0.3 m
    stepper = TransientFlow(net, {"left": p0}, dt=t_end / 300, fluid=Fluid(mu, kf))
    p = stepper.run_until(t_end)
    exact = p0 * erfc(net.nodes[:, 0] / (2 * np.sqrt(d * t_end)))
    # Implicit Euler (first order in dt) and 5 mm cells: 1 % of p0 everywhere.
    assert np.abs(p - exact).max() < 0.01 * p0
    assert stepper.time == pytest.approx(t_end)


@pytest.mark.parametrize("solver", ["direct", "amg"])
def test_transient_conserves_mass_and_reaches_steady_state(solver):
    net = gallery.lattice(15, 10, spacing=0.01)
    fluid = Fluid(1e-3, 2.2e9)
    stepper = TransientFlow(net, {"left": 1e5, "right": 0.0}, dt=1e-3, fluid=fluid, solver=solver)
    volume = fracture_volume(net)
    p_before = stepper.pressure.copy()
    stepper.step(1)
    # Stored mass change over one step = inflow from the boundaries during it.
    free = ~np.isin(np.arange(net.n_nodes), np.r_[net.node_sets["left"], net.node_sets["right"]])
    stored = np.sum(volume[free] / fluid.bulk_modulus * (stepper.pressure[free] - p_before[free]))
    c = (1e-4) ** 3 / (12e-3 * 0.01)
    e = net.edges
    q = c * (stepper.pressure[e[:, 0]] - stepper.pressure[e[:, 1]])
    boundary_in = np.bincount(e[:, 0], q, minlength=net.n_nodes) - np.bincount(e[:, 1], q, minlength=net.n_nodes)
    assert stored == pytest.approx(boundary_in[~free].sum() * 1e-3, rel=1e-6)
    stepper.step(2000)
    steady = solve(net, {"left": 1e5, "right": 0.0})
    np.testing.assert_allclose(stepper.pressure, steady.pressure, atol=1e-3 * 1e5)


def test_transient_bad_input():
    net = gallery.single_fracture()
    with pytest.raises(ValueError, match="dt"):
        TransientFlow(net, {"left": 1.0}, dt=-1.0)
    with pytest.raises(ValueError, match="volume"):
        TransientFlow(net, {"left": 1.0}, dt=1.0, volume=np.zeros(2))


def test_checkpoint_resume_is_bit_identical(tmp_path):
    net = gallery.lattice(12, 9, spacing=0.01)
    make = lambda: TransientFlow(net, {"left": 1e5, "right": 0.0}, dt=2e-4, solver="amg")  # noqa: E731
    straight = make()
    straight.step(20)
    first = make()
    first.step(10)
    first.save(tmp_path / "state.npz")
    second = make().resume(tmp_path / "state.npz")
    second.step(10)
    np.testing.assert_array_equal(second.pressure, straight.pressure)
    assert second.time == straight.time and second.steps == 20
    with pytest.raises(ValueError, match="checkpoint"):
        TransientFlow(net, {"left": 1e5, "right": 0.0}, dt=1e-3).resume(tmp_path / "state.npz")
