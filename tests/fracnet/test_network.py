"""Network construction and its input validation."""

import numpy as np
import pytest

from fracnet import Network


def make(**kw):
    args = dict(nodes=[[0, 0], [1, 0], [1, 1]], edges=[[0, 1], [1, 2]], aperture=1e-4)
    args.update(kw)
    return Network(**args)


def test_lengths_from_coordinates():
    net = make()
    np.testing.assert_allclose(net.length, [1.0, 1.0])
    np.testing.assert_allclose(net.tangent, [[1, 0], [0, 1]])
    assert net.degree().tolist() == [1, 2, 1]


@pytest.mark.parametrize("aperture", [-1e-4, 0.0, np.nan, np.inf])
def test_bad_aperture_is_named(aperture):
    with pytest.raises(ValueError, match="aperture"):
        make(aperture=[1e-4, aperture])


def test_zero_length_edge():
    with pytest.raises(ValueError, match="zero or invalid length"):
        make(nodes=[[0, 0], [1, 0], [1, 0]])


def test_node_index_out_of_range():
    with pytest.raises(ValueError, match="node index 5"):
        make(edges=[[0, 1], [1, 5]])


def test_self_loop():
    with pytest.raises(ValueError, match="itself"):
        make(edges=[[0, 1], [2, 2]])


def test_inconsistent_lengths():
    with pytest.raises(ValueError, match="one value per edge"):
        make(aperture=[1e-4, 1e-4, 1e-4])
    with pytest.raises(ValueError, match="nodes must be"):
        make(nodes=[[0, 0, 0], [1, 0, 0], [1, 1, 0]])


def test_nan_coordinates_and_bad_node_set():
    with pytest.raises(ValueError, match="NaN"):
        make(nodes=[[0, 0], [np.nan, 0], [1, 1]])
    with pytest.raises(ValueError, match="node set 'left'"):
        make(node_sets={"left": [7]})


def test_subnetwork_renumbers_nodes_and_sets():
    net = make(node_sets={"end": [2]})
    sub = net.subnetwork(np.array([False, True]))
    assert sub.n_nodes == 2 and sub.edges.tolist() == [[0, 1]]
    assert sub.node_sets["end"].tolist() == [1]
