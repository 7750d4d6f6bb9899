"""Paper 1's runs: one realization solved in both directions on one network."""

import numpy as np
import pytest

from fracnet.papers import realization_cost, table3_flows, voronoi_flow, voronoi_flows


def test_both_directions_on_one_network_equal_two_separate_runs():
    both = voronoi_flows(0.1, 0.1, 122, seed=3)
    for d in ("x", "y"):
        one = voronoi_flow(0.1, 0.1, 122, d, seed=3)
        # Bit for bit: the same network (same seed) and the same solve.
        assert both[d]["q_over_t"] == one["q_over_t"] and both[d]["balance"] == one["balance"]
        assert (both["nodes"], both["edges"]) == (one["nodes"], one["edges"])
    # Steady flow conserves mass, and a square sample of equal cells is nearly isotropic.
    assert both["x"]["balance"] < 1e-8
    assert abs(both["x"]["q_over_t"] / both["y"]["q_over_t"] - 1) < 0.3


# Told to start 2 workers for runs of milliseconds, the sweep warns (when no cluster runs yet).
@pytest.mark.filterwarnings("ignore::fracrock.sweep.ShortSweepWarning")
def test_table3_flows_serial_and_on_two_workers_agree_bit_for_bit():
    serial, run = table3_flows([60, 120], 2, workers=1)
    cluster, run2 = table3_flows([60, 120], 2, workers=2)
    assert run.engine == "serial" and run2.engine == "dask.distributed"
    assert run2.tasks == 2  # a short sweep: shared out once, a task per worker
    assert sorted(serial) == sorted(cluster) == [(60, "x"), (60, "y"), (120, "x"), (120, "y")]
    for key in serial:
        assert np.array_equal(serial[key], cluster[key])


def test_cost_grows_with_the_blocks_and_bad_directions_are_refused():
    assert realization_cost(dict(blocks=10212)) / realization_cost(dict(blocks=122)) > 20
    with pytest.raises(ValueError, match="directions must hold"):
        voronoi_flows(0.1, 0.1, 30, seed=0, directions=("z",))
