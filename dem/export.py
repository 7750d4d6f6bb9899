"""Export for ParaView (meshio VTU) and quick pictures (pyvista, off-screen).

Discs are written as points with point data ``radius`` (m), ``velocity`` (m/s, 3
components for ParaView), ``spin`` (rad/s), ``fixed`` and the disc stress
``stress_xx``, ``stress_yy``, ``stress_xy`` (Pa, tension positive,
:func:`dem.measure.disc_stress`); use ParaView's glyph filter
(scale by radius) to draw them.  Cracks are short line segments across the broken
bonds' centres, normal to the bond, with cell data ``type`` (0 tensile, 1 shear) and
``time`` (s); intact bonds are segments between disc centres with their forces.  meshio and pyvista are imported inside the functions.
"""

from __future__ import annotations

import numpy as np

__all__ = ["write_discs_vtu", "write_bonds_vtu", "write_cracks_vtu", "plot_discs", "draw_discs", "disc_snapshot"]


def write_discs_vtu(sim, path) -> None:
    import meshio

    points = np.column_stack([sim.x, np.zeros(len(sim.x))])
    cells = [("vertex", np.arange(len(sim.x)).reshape(-1, 1))]
    from .measure import disc_stress

    velocity = np.column_stack([sim.v, np.zeros(len(sim.x))])
    stress = disc_stress(sim)
    meshio.write(str(path), meshio.Mesh(points, cells, point_data=dict(
        radius=sim.radius, velocity=velocity, spin=sim.spin, fixed=sim.fixed.astype(np.int8),
        stress_xx=stress[:, 0, 0], stress_yy=stress[:, 1, 1], stress_xy=stress[:, 0, 1])))


def write_bonds_vtu(sim, path) -> None:
    """Intact parallel bonds as line segments between disc centres, with cell data
    ``normal_force``, ``shear_force`` (N, tension positive) and ``moment`` (N m)."""
    import meshio

    intact = sim.intact
    pairs = sim.bond_pairs[intact]
    points = np.column_stack([sim.x, np.zeros(len(sim.x))])
    meshio.write(str(path), meshio.Mesh(points, [("line", pairs.astype(np.int64))], cell_data=dict(
        normal_force=[sim.bond_fn[intact]], shear_force=[sim.bond_fs[intact]], moment=[sim.bond_moment[intact]])))


def _crack_segments(sim):
    cracks = sim.cracks()
    i, j = cracks["pair"][:, 0], cracks["pair"][:, 1]
    d = sim.x[j] - sim.x[i]
    n = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300)[:, None]
    half = (sim.bond.radius_multiplier if sim.bond else 1.0) * np.minimum(sim.radius[i], sim.radius[j])
    t = np.column_stack([-n[:, 1], n[:, 0]]) * half[:, None]
    return cracks["position"] - t, cracks["position"] + t, cracks


def write_cracks_vtu(sim, path) -> None:
    import meshio

    a, b, cracks = _crack_segments(sim)
    k = len(a)
    points = np.column_stack([np.vstack([a, b]), np.zeros(2 * k)])
    lines = np.column_stack([np.arange(k), k + np.arange(k)])
    meshio.write(str(path), meshio.Mesh(points, [("line", lines)], cell_data=dict(
        type=[cracks["type"].astype(np.int32)], time=[cracks["time"]])))


def plot_discs(sim, field: str = "speed", filename=None, window_size=(800, 800)):
    """Off-screen picture: discs coloured by ``speed``, ``radius`` or ``spin``, cracks in
    red (tensile) and blue (shear).  Saves a PNG when ``filename`` is given; returns the
    image (h, w, 3)."""
    import pyvista as pv

    values = {"speed": np.hypot(sim.v[:, 0], sim.v[:, 1]), "radius": sim.radius, "spin": sim.spin}
    if field not in values:
        raise ValueError(f"field must be one of {sorted(values)}, got {field!r}")
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    cloud = pv.PolyData(np.column_stack([sim.x, np.zeros(len(sim.x))]))
    cloud.point_data[field] = values[field]
    cloud.point_data["diameter"] = 2 * sim.radius
    disc = pv.Disc(inner=0.0, outer=0.5, c_res=24)
    plotter.add_mesh(cloud.glyph(geom=disc, scale="diameter", orient=False), scalars=field, cmap="viridis")
    if sim.n_cracks:
        a, b, cracks = _crack_segments(sim)
        for kind, colour in ((0, "red"), (1, "blue")):
            sel = cracks["type"] == kind
            if sel.any():
                pts = np.column_stack([np.vstack([a[sel], b[sel]]), np.full(2 * sel.sum(), 1e-6)])
                m = sel.sum()
                lines = np.column_stack([np.full(m, 2), np.arange(m), m + np.arange(m)]).ravel()
                plotter.add_mesh(pv.PolyData(pts, lines=lines), color=colour, line_width=3)
    plotter.view_xy()
    image = plotter.screenshot(filename, return_img=True)
    plotter.close()
    return image


def disc_snapshot(sim) -> dict:
    """The discs and the crack log of ``sim`` as plain lists (JSON-like): what
    :func:`draw_discs` needs, small enough to keep in a sweep's record file.

    Keys: ``x`` (n x 2, m), ``radius`` (m), ``crack_position`` (k x 2, m),
    ``crack_type`` (0 tensile, 1 shear).
    """
    log = sim.cracks() if sim.n_cracks else dict(position=np.zeros((0, 2)), type=np.zeros(0, int))
    return dict(x=sim.x.tolist(), radius=sim.radius.tolist(), crack_position=np.asarray(log["position"]).tolist(),
                crack_type=np.asarray(log["type"]).astype(int).tolist())


def draw_discs(sim, ax, cracks: bool = True, colour="0.8"):
    """Draw the discs on a matplotlib ``ax`` (grey circles, true size) and, with
    ``cracks``, the crack log as dots: red tensile, blue shear.  ``sim`` is a
    :class:`~dem.simulation.Simulation` or its :func:`disc_snapshot` (e.g. from a lab
    test run in a sweep).  For notebooks; see :func:`plot_discs` for the off-screen
    pyvista picture."""
    from matplotlib.collections import EllipseCollection

    snapshot = sim if isinstance(sim, dict) else disc_snapshot(sim)
    x, d = np.asarray(snapshot["x"]), 2 * np.asarray(snapshot["radius"])
    ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=x,
                                        offset_transform=ax.transData, facecolors=colour, edgecolors="0.5",
                                        linewidths=0.2))
    if cracks and len(snapshot["crack_type"]):
        kind = np.asarray(snapshot["crack_type"])
        ax.scatter(*np.asarray(snapshot["crack_position"]).T, s=6, c=np.where(kind == 0, "C3", "C0"), zorder=3)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax
