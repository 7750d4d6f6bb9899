"""Reading and writing networks and results: ``.npz`` and any meshio line mesh (VTU...).

meshio and pyvista are imported inside the functions, so ``import fracnet`` stays fast.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .network import Network
from .solve import FlowResult

__all__ = ["load_network", "save_network", "write_vtu", "plot_network"]


def load_network(path) -> Network:
    """Read a network from ``.npz`` or from a meshio line mesh.

    ``.npz``: arrays ``nodes`` (n, 2) m, ``edges`` (m, 2) int, ``aperture`` (m,) m and
    optionally ``width`` (m,) m.  Other formats (VTU, XDMF, ...): the ``line`` cells are
    the edges and the cell data ``aperture`` (required) and ``width`` (optional) their
    properties; a third coordinate, if present, must be zero.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"network file {str(path)!r} does not exist")
    if path.suffix == ".npz":
        with np.load(path) as data:
            missing = [k for k in ("nodes", "edges", "aperture") if k not in data]
            if missing:
                raise ValueError(f"{path.name} lacks the array(s) {missing}; it needs nodes, edges, aperture")
            width = data["width"] if "width" in data else 1.0
            return Network(nodes=data["nodes"], edges=data["edges"], aperture=data["aperture"], width=width)
    import meshio

    try:
        mesh = meshio.read(path)
    except Exception as error:  # meshio raises many kinds; report them all the same way
        raise ValueError(f"cannot read {str(path)!r} as a mesh: {error}") from error
    blocks = [i for i, c in enumerate(mesh.cells) if c.type == "line"]
    if not blocks:
        raise ValueError(f"{path.name} has no line cells to use as fracture edges")
    if "aperture" not in mesh.cell_data:
        raise ValueError(f"{path.name} has no cell data 'aperture'")
    edges = np.vstack([mesh.cells[i].data for i in blocks])
    aperture = np.concatenate([np.ravel(mesh.cell_data["aperture"][i]) for i in blocks])
    width = 1.0
    if "width" in mesh.cell_data:
        width = np.concatenate([np.ravel(mesh.cell_data["width"][i]) for i in blocks])
    points = np.asarray(mesh.points, dtype=float)
    if points.shape[1] == 3:
        if np.any(points[:, 2] != 0):
            raise ValueError(f"{path.name} is not planar: some points have z != 0")
        points = points[:, :2]
    return Network(nodes=points, edges=edges, aperture=aperture, width=width)


def save_network(network: Network, path) -> None:
    """Write ``network`` to ``.npz`` (the CLI's format) or, by extension, any meshio format."""
    path = Path(path)
    if path.suffix == ".npz":
        np.savez(path, nodes=network.nodes, edges=network.edges, aperture=network.aperture, width=network.width)
    else:
        write_vtu(network, path)


def write_vtu(network: Network, path, result: FlowResult | None = None) -> None:
    """Write the network as line cells for ParaView (VTU, or any meshio format).

    Cell data: ``aperture``, ``width`` (m), ``set_id`` and, with a result, ``flux``
    (m^3/s) and ``velocity`` (m/s, flux over the open section ``a w``).  Point data with
    a result: ``pressure`` (Pa; isolated nodes get 0 and ``isolated`` = 1).
    """
    import meshio

    points = np.column_stack([network.nodes, np.zeros(network.n_nodes)])
    cell_data = {
        "aperture": [network.aperture],
        "width": [network.width],
        "set_id": [network.set_id.astype(np.int32)],
    }
    point_data = {}
    if result is not None:
        cell_data["flux"] = [result.flux]
        cell_data["velocity"] = [result.flux / (network.aperture * network.width)]
        point_data["pressure"] = np.nan_to_num(result.pressure, nan=0.0)
        point_data["isolated"] = result.isolated.astype(np.int8)
    meshio.write(
        str(path),
        meshio.Mesh(points, [("line", network.edges)], cell_data=cell_data, point_data=point_data),
    )


def plot_network(network: Network, result: FlowResult | None = None, filename=None, window_size=(900, 900)):
    """Off-screen pyvista picture of the network, edges coloured by |flux| (log scale).

    Without a result the edges are coloured by aperture.  Saves a PNG to ``filename``
    when given and returns the image as an (h, w, 3) array.
    """
    import pyvista as pv

    points = np.column_stack([network.nodes, np.zeros(network.n_nodes)])
    cells = np.column_stack([np.full(network.n_edges, 2), network.edges]).ravel()
    mesh = pv.PolyData(points, lines=cells)
    if result is not None:
        flux = np.abs(result.flux)
        positive = flux[flux > 0]
        floor = positive.max() * 1e-6 if positive.size else 1.0
        mesh.cell_data["log10 |flux| (m^3/s)"] = np.log10(np.maximum(flux, floor))
        scalars = "log10 |flux| (m^3/s)"
    else:
        mesh.cell_data["aperture (m)"] = network.aperture
        scalars = "aperture (m)"
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.add_mesh(mesh, scalars=scalars, line_width=2, cmap="viridis")
    plotter.view_xy()
    image = plotter.screenshot(filename, return_img=True)
    plotter.close()
    return image
