"""The one-thread sweep and the threaded slot-and-gather step make the same sums."""

import numpy as np

from dem.bench import STANDARD_PACKING, read_packing
from dem.neighbours import build_verlet_list, incoming_pairs
from dem.simulation import BLOCK, N_BLOCK_TERMS, Verlet, _gather, _pair_buffers, _pair_pass_serial, _pair_scatter


def test_the_sweep_gives_the_gathered_sums_to_the_bit():
    # 2000 discs of the bundled bed, shaken so that pairs touch, part and slide, two of
    # them fixed (no contact between them); random spins and shear history.  Every
    # disc's six sums (force, torque, dashpot parts), the updated shear springs and the
    # sliding work per block must be the same bits from both forms: the step's
    # results are then independent of the thread count.
    rng = np.random.default_rng(1)
    _, _, x, r = read_packing(STANDARD_PACKING)
    x, r = x[:2000] + rng.normal(0, 0.02 * r.min(), (2000, 2)), r[:2000]
    v = rng.normal(0, 0.05, x.shape)
    spin = rng.normal(0, 50.0, len(r))
    inv_mass = 1.0 / (2650.0 * np.pi * r**2)
    inv_mass[[0, 1]] = 0.0
    empty = np.zeros(0, dtype=np.int64)
    start, neighbour, _ = build_verlet_list(x, r, 0.5 * r.min(), empty, empty, np.zeros(0))
    shear = rng.normal(0, 0.05, len(neighbour))
    kn, ks, mu, beta, dt = 1e6, 8e5, 0.5, 0.3, 1e-6
    verlet = Verlet(start, neighbour, shear, x.copy(), 0.5 * r.min(), empty, empty)
    blocks = (len(r) + BLOCK - 1) // BLOCK

    root, in_start, in_pair, slot, _ = _pair_buffers(True, verlet, inv_mass, beta)
    shear_gathered, energy_gathered = shear.copy(), np.zeros((blocks, N_BLOCK_TERMS))
    _pair_pass_serial(x, v, spin, r, start, neighbour, shear_gathered, root, kn, ks, mu, dt, slot, energy_gathered)
    gathered = np.array([_gather(i, r[i], start, in_start, in_pair, slot) for i in range(len(r))])

    root, in_start, inbox_of, inbox, acc = _pair_buffers(False, verlet, inv_mass, beta)
    shear_swept, energy_swept = shear.copy(), np.zeros((blocks, N_BLOCK_TERMS))
    _pair_scatter(x, v, spin, r, start, neighbour, shear_swept, root, in_start, inbox_of, inbox, acc, kn, ks, mu, dt,
                  energy_swept)

    touching = np.count_nonzero(slot[:, 0])
    assert 0.3 * len(neighbour) < touching < len(neighbour)  # both kinds of pair are exercised
    assert energy_gathered[:, 0].sum() > 0  # and some slide or part
    assert np.array_equal(acc, gathered)
    assert np.array_equal(shear_swept, shear_gathered)
    assert np.array_equal(energy_swept, energy_gathered)
    in_start_check, in_pair_check = incoming_pairs(start, neighbour)
    assert np.array_equal(inbox_of[in_pair_check], np.arange(len(neighbour)))  # each pair's place in the inbox
