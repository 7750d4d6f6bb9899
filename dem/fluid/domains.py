"""The pore network of a disc assembly: domains (pores) and pipes (contacts), as PFC2D.

A *domain* is a face of the planar contact graph: the discs are its vertices, every
contact or bond its edges (a contact that parts stays one while its gap is within the
pipe law's reach, :func:`contact_graph`), and a domain is a region closed by a loop of
them.  To find
the faces, the disc centres are triangulated and triangles are merged across every
triangle edge that is *not* a contact; the contact edges keep the faces apart.

Which triangulation: the *regular* (weighted Delaunay) one, with weights ``r^2``, the dual
of the discs' power diagram.  Two discs that touch without overlapping a third always
share an edge of it (the contact point is in both their power cells), which the plain
Delaunay triangulation does not promise for unequal discs.  It is computed with
``scipy.spatial.ConvexHull`` as the lower hull of the lifted points
``(x, y, x^2 + y^2 - r^2)``.

Counting: for a planar graph with ``V`` vertices (discs), ``E`` edges (contacts) and
``C`` components (an isolated disc is one) Euler's formula gives ``V - E + F = 1 + C``
faces including the unbounded one, so ``domains = contacts - discs + components``.
Triangles that reach a hull edge that is not a contact belong to the unbounded face: the
space round the sample, at the far-field pressure.  Domains next to it across a contact
are the *boundary domains*; walls are not modelled as closing domains, so there are no
wall domains (their count is reported as 0).

Volume of a domain: the area of its triangles minus the sectors of the discs at their
corners (``theta r^2 / 2`` each), times the thickness; a domain never gets less than
:data:`MIN_VOLUME_FRACTION` of the mean, so that a pore squeezed shut keeps a finite
storage (PFC2D keeps a minimum too).

Pipes: one per contact or bond with a different domain on each side, with cubic-law
conductance; the aperture follows the contact state (:class:`PipeAperture`).  Its length
is the mean radius of the two discs.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, cKDTree

from fracnet import Network

from .kernels import triangle_pore_volumes

__all__ = ["PipeAperture", "PoreNetwork", "pore_network", "contact_graph", "MIN_VOLUME_FRACTION", "BONDED_TENSION"]

#: Smallest domain volume, as a fraction of the mean domain volume.
MIN_VOLUME_FRACTION = 0.05


#: What an intact bond in tension does to its pipe (:attr:`PipeAperture.bonded_tension`).
BONDED_TENSION = ("stretch", "closed")


@dataclass(frozen=True)
class PipeAperture:
    """Hydraulic aperture of the pipe at a contact (m), from the contact's state.

    * bonded or touching and compressed by a normal force ``F > 0`` (N, compression
      positive: the contact spring plus the bond):
      ``a = a0 F0 / (F + F0)`` — ``a0`` at zero force, half of it at ``F = F0``;
    * a broken bond or a contact whose discs stand apart by ``gap`` (m, surface to
      surface): ``a = a0 + gap``;
    * an *intact* bond in tension (``F <= 0``), by ``bonded_tension``:

      - ``"stretch"``: ``a = a0 + gap``, as a broken bond: the bond's elastic stretch
        opens the pipe;
      - ``"closed"``: ``a = a0`` (the law at ``F = 0``) until the bond breaks: the
        stretch of the cement is no channel, the crack opens when it breaks;

    capped at ``a_max``.  Two discs that touched or were bonded and have parted stay a
    pipe while ``a0 + gap < a_max`` (:attr:`reach`); beyond, the pipe would no longer
    throttle: the contact is gone and the two domains merge.

    ``opening_factor`` (``beta``, 0 < beta <= 1, default 1) is the hydraulic opening per
    unit of mechanical opening of a parted pair: ``a = a0 + beta gap`` wherever the law
    above says ``a0 + gap``, and the reach becomes ``(a_max - a0) / beta``.  A rough
    crack's hydraulic aperture is a fraction of its mechanical one (Barton, Bandis and
    Bakhtar 1985, "Strength, deformation and conductivity coupling of rock joints",
    IJRMMS 22), and a fresh crack in a disc model is a straight slot.  Measured on paper
    2's base model (``benchmarks/injection_regime.py``, variants ``open x0.02``: beta
    0.02 with a_max 0.4 mm): it raises the breakdown pressure by 3.9, 2.9 and 1.9 MPa at
    s2 5.2, 7.2 and 9.2 MPa, so its slope on s2 (Eq. 10's c, paper 2: 5.7) falls from
    2.06 to 1.58 per MPa.  It does not bring the paper's slope, so the default stays 1.

    Why the choice matters: the stretch of an intact bond at a given stress grows with
    the disc size.  A tensile normal stress ``sigma`` on a bond opens it by
    ``sigma (r_i + r_j) / E_b`` (its springs' stiffness per area is ``E_b / (r_i + r_j)``,
    :mod:`dem.bonds`): 0.47 mm per MPa on paper 2's coal discs of 0.56 m mean radius
    (``E_b`` 2.4 GPa), 23 times ``a0``, against 0.55 um per MPa on the coal's 0.67 mm lab
    discs.  Under ``"stretch"`` the rock ahead of a fracture's tip drains the fracture
    through its intact, stretched bonds (``benchmarks/injection_arrest.py``: 86-99.9 % of
    the outflow through one or two of them), which finer discs of the same rock would
    not open.

    What the sources do.  Paper 2 (Wang et al. 2014) says only that a pipe's aperture
    grows with the normal opening of its contact and is larger once the bond is broken:
    no formula, and not whether an intact bond's stretch counts.  Yade's coupled
    DEM-flow code for bonded rock (``DFNFlowEngine``, ``pkg/pfv/DFNFlow.cpp``, with the
    ``JCFpm`` contact law, ``pkg/dem/JointedCohesiveFrictionalPM.cpp``) records every
    interaction's normal opening since it was bonded, but gives the cubic-law
    conductance ``a^3 / (12 mu)`` of that opening only to interactions that are broken
    or lie on a joint (``isBroken || isOnJoint``); an intact bond, stretched or not,
    keeps the intact matrix's conductance: the ``"closed"`` law.

    The default is ``"closed"``.  The intact rock's permeability is then what ``a0``
    (and ``F0`` in compression) make it, whatever the disc size and however hard the
    rock is pulled, and a pipe opens to ``a0 + gap`` when its bond breaks, as a crack
    does.  Measured side by side (``benchmarks/injection_arrest.py``, paper 2's coal,
    seed 0 unless said; ``"stretch"`` -> ``"closed"``): breakdown pressure 10.51 ->
    12.74 MPa on the 50 m base model (seed 1: 10.92 -> 12.61) and 15.63 -> 20.97 MPa
    on the field case's 150 m x 75 m at 2404 discs, where under ``"stretch"`` the well's
    pressure stalled at 14.3-15.6 MPa for 25 s before the first crack, leaking through
    the stretched bonds of the well's wall; half-length 16.3 -> 19.8 m (seed 1: 23.6 ->
    23.1 m; field 40.0 -> 35.7 m); the same crack counts (46, 55-57, 70-71) and CPU
    time.  On the field model at the paper's size (9560 discs, 600 s,
    ``benchmarks/injection_field.py``): Pb 14.69 -> 20.30 MPa, half-length 42.6 ->
    63.8 m.  Under both the fracture ends by draining to the outline through one pipe
    (99-99.6 % of the outflow), but under ``"closed"`` that pipe is a broken bond at
    the outline, the crack itself, not an intact bond stretched to 169-229 um.
    ``"stretch"`` is kept for comparison (issue 9's first law).

    ``source`` says where the values come from.
    """

    a0: float
    half_force: float  # F0, N
    a_max: float
    source: str = ""
    bonded_tension: str = "closed"
    # beta: hydraulic opening per mechanical opening, (0, 1].  Out of the repr: the repr
    # keys checkpoints (dem.lab.injection), and the default must keep older keys.
    opening_factor: float = field(default=1.0, repr=False)

    def __post_init__(self) -> None:
        for name in ("a0", "half_force", "a_max"):
            value = getattr(self, name)
            if not (value > 0 and np.isfinite(value)):
                raise ValueError(f"PipeAperture.{name} must be positive and finite, got {value!r}")
        if not 0 < self.opening_factor <= 1:
            raise ValueError(f"PipeAperture.opening_factor must lie in (0, 1] (hydraulic opening per mechanical "
                             f"opening), got {float(self.opening_factor)}")
        if not self.a_max > self.a0:
            raise ValueError(f"PipeAperture.a_max ({self.a_max!r} m) must exceed a0 ({self.a0!r} m)")
        if self.bonded_tension not in BONDED_TENSION:
            raise ValueError(f"PipeAperture.bonded_tension must be one of {BONDED_TENSION}, "
                             f"got {self.bonded_tension!r}")

    @property
    def reach(self) -> float:
        """Gap (m) up to which two discs apart are still a pipe: the gap at which
        ``a0 + opening_factor gap`` reaches ``a_max``."""
        return (self.a_max - self.a0) / self.opening_factor

    def aperture(self, normal_force, gap, bonded=False) -> np.ndarray:
        """Aperture (m) for compressive ``normal_force`` (N, compression positive),
        ``gap`` (m, >= 0 where the discs stand apart) and ``bonded`` (bool, whether an
        intact bond joins the discs; only read under ``bonded_tension="closed"``)."""
        normal_force = np.asarray(normal_force, dtype=float)
        gap = np.maximum(np.asarray(gap, dtype=float), 0.0)
        if self.bonded_tension == "closed":
            # An intact bond holds its discs' faces shut: no opening counts until it breaks.
            gap = np.where(np.asarray(bonded, dtype=bool), 0.0, gap)
        squeezed = self.a0 * self.half_force / (np.maximum(normal_force, 0.0) + self.half_force)
        opened = self.a0 + self.opening_factor * gap
        return np.minimum(np.where(normal_force > 0, squeezed, opened), self.a_max)


def contact_graph(sim, aperture: PipeAperture, triangles=None, previous_pairs=None, break_gap=None):
    """The edges of the contact graph and their state.

    Returns ``pairs`` (k, 2) with ``i < j``: touching pairs, intact bonds, broken bonds
    whose discs stand apart by less than the reach (:attr:`PipeAperture.reach`:
    ``(a_max - a0) / opening_factor``),
    and the ``previous_pairs`` (the last network's edges) that have parted by less than
    that and are still edges of ``triangles`` (default: the regular triangulation of
    the discs as they are); ``normal_force`` (k,) N, the compressive normal force the
    pair carries (contact spring plus bond, compression positive; 0 for a pair apart);
    ``gap`` (k,) m, ``|x_j - x_i| - r_i - r_j`` (negative when overlapping); ``bonded``
    (k,) whether an intact bond joins them.

    ``break_gap`` (one per bond of ``sim.bond_pairs``, m, >= 0), optional: the gap each
    broken bond's discs stood apart by when it broke, as recorded (the fluid lag of
    :class:`~dem.fluid.coupling.PoreFluid` records it at the first coupling step after
    the break, within ``couple_every`` mechanical steps of it).  Given, a broken bond's
    ``gap`` is its opening *since* then, ``|x_j - x_i| - r_i - r_j - break_gap``: that
    is what its pipe opens by (``a0 + opening_factor gap``) and what must reach
    :attr:`PipeAperture.reach` before its two pores merge.  Intact bonds and other
    contacts are not changed.  Only under ``bonded_tension="closed"`` (a
    :class:`ValueError` otherwise: under ``"stretch"`` the intact bond's pipe is open by
    its whole gap already, and counting from the gap at break would shut it).

    Why a contact that parts stays an edge: the aperture law is continuous, ``a0`` when
    two discs just touch and ``a0 + gap`` once they part, so two discs a micrometre
    apart still throttle the flow between their pores as much as two touching; they
    stop being a pipe only once ``a0 + gap`` reaches ``a_max``, as a broken bond does
    (``a0 + opening_factor gap`` under an ``opening_factor`` below 1).
    Dropping a contact the moment its discs parted made the domains jump at every
    contact that opened and closed by a hair: the two pores on its sides merged and
    split again, and where the contact was on the sample's outline the pore behind it
    flickered between the far field and the interior, handing its fluid to the far
    field and taking the far field's back each time.  Pairs that never touched are
    not edges: a pore stays a pore until a contact closes it.
    """
    from ..measure import contact_forces

    x, radius = sim.x, sim.radius
    n = len(x)
    reach = aperture.reach
    pairs, force_on_j, _ = contact_forces(sim)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    # The compressive normal force pushes j away from i, along the branch i -> j.
    branch = x[pairs[:, 1]] - x[pairs[:, 0]]
    unit = branch / np.hypot(branch[:, 0], branch[:, 1])[:, None]
    compressive = np.einsum("ka,ka->k", np.asarray(force_on_j).reshape(-1, 2), unit)
    pairs = np.sort(pairs, axis=1)
    keys = [pairs[:, 0].astype(np.int64) * n + pairs[:, 1]]
    forces = [compressive]
    bonded_keys = np.zeros(0, dtype=np.int64)
    if break_gap is not None:
        if aperture.bonded_tension != "closed":
            raise ValueError(f"break_gap needs PipeAperture.bonded_tension='closed', got {aperture.bonded_tension!r}: "
                             f"under 'stretch' an intact bond's pipe opens by its whole gap already")
        break_gap = _checked_break_gap(break_gap, len(sim.bond_pairs))
    if len(sim.bond_pairs):
        bp = np.sort(np.asarray(sim.bond_pairs, dtype=np.int64), axis=1)
        gap = np.hypot(*(x[bp[:, 1]] - x[bp[:, 0]]).T) - radius[bp[:, 0]] - radius[bp[:, 1]]
        if break_gap is not None:
            gap = gap - np.where(sim.intact, 0.0, break_gap)
        broken_close = ~sim.intact & (gap < reach)
        keys.append(bp[broken_close, 0] * n + bp[broken_close, 1])
        forces.append(np.zeros(int(broken_close.sum())))
        bonded_keys = bp[sim.intact, 0] * n + bp[sim.intact, 1]
    if previous_pairs is not None and len(previous_pairs):
        # Contacts of the last network that have parted by less than the reach.
        held = np.asarray(previous_pairs, dtype=np.int64).reshape(-1, 2)
        apart = np.hypot(*(x[held[:, 1]] - x[held[:, 0]]).T) - radius[held[:, 0]] - radius[held[:, 1]]
        held = held[apart < reach]
        tri = regular_triangulation(x, radius) if triangles is None else triangles
        held = held[np.isin(held[:, 0] * n + held[:, 1], _edge_keys(tri, n).ravel())]
        keys.append(held[:, 0] * n + held[:, 1])
        forces.append(np.zeros(len(held)))
    keys = np.concatenate(keys)
    forces = np.concatenate(forces)
    unique, inverse = np.unique(keys, return_inverse=True)
    normal_force = np.bincount(inverse, forces, minlength=len(unique))
    pairs = np.column_stack([unique // n, unique % n]).astype(np.int64)
    gap = np.hypot(*(x[pairs[:, 1]] - x[pairs[:, 0]]).T) - radius[pairs[:, 0]] - radius[pairs[:, 1]]
    if break_gap is not None and len(sim.bond_pairs):
        # A broken bond's opening counts from the gap it broke at (see above).
        broken = ~sim.intact
        keys_broken = bp[broken, 0] * n + bp[broken, 1]
        hit = np.isin(keys_broken, unique)  # (none at all when no edge is left)
        gap[np.searchsorted(unique, keys_broken[hit])] -= break_gap[broken][hit]
    bonded = np.isin(unique, bonded_keys)
    return pairs, normal_force, gap, bonded


def _checked_break_gap(break_gap, n_bonds) -> np.ndarray:
    """``break_gap`` as a float array, or a ValueError naming what is wrong with it."""
    break_gap = np.asarray(break_gap, dtype=float)
    if break_gap.shape != (n_bonds,):
        raise ValueError(f"break_gap must hold one gap (m) per bond ({n_bonds}), got shape {break_gap.shape}")
    bad = np.flatnonzero(~(np.isfinite(break_gap) & (break_gap >= 0)))
    if len(bad):
        first = bad[0]
        raise ValueError(f"break_gap must be non-negative and finite (m): break_gap[{first}] = "
                         f"{float(break_gap[first])!r}" + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""))
    return break_gap


def regular_triangulation(x, radius) -> np.ndarray:
    """Triangles (m, 3) of the regular triangulation of discs ``x`` (n, 2), ``radius``
    (n,), counter-clockwise, from the lower convex hull of the lifted points."""
    x = np.asarray(x, dtype=float)
    if len(x) < 3:
        return np.zeros((0, 3), dtype=np.int64)
    centre = x.mean(axis=0)
    scale = np.ptp(x, axis=0).max()
    local = (x - centre) / scale  # well-conditioned lift
    lifted = np.column_stack([local, np.sum(local**2, axis=1) - (radius / scale) ** 2])
    hull = ConvexHull(lifted, qhull_options="Qt")
    lower = hull.equations[:, 2] < -1e-12
    tri = hull.simplices[lower].astype(np.int64)
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tri[cross < 0] = tri[cross < 0][:, [0, 2, 1]]
    return tri[np.abs(cross) > 1e-14 * scale**2]


@dataclass(eq=False)
class PoreNetwork:
    """Domains and pipes of a disc assembly (SI units).

    Attributes
    ----------
    network : fracnet.Network
        One node per domain (at its centroid), one edge per pipe; node set
        ``"boundary"`` holds the boundary domains.
    volume : (d,) m^3
    triangles : (m, 3) disc indices; ``triangle_domain`` (m,) the domain of each,
        -1 for the unbounded face round the sample.
    pipe_pair : (p, 2) the discs of each pipe's contact.
    contact_pairs : (k, 2) the contact graph's edges (:func:`contact_graph`).
    outline : (b, 2) the contacts between the sample and the unbounded face round it,
        each ordered counter-clockwise as seen from the sample's side.
    n_discs, n_contacts, n_components : the contact graph (Euler's count:
        ``n_faces = n_contacts - n_discs + n_components`` when it is planar; ``n_faces``
        is ``n_domains`` unless a well merged some faces into one domain).
    missing_contacts : contacts that are not edges of the triangulation (0 for discs
        that do not overlap; counted, as they would break Euler's count).
    """

    network: Network
    volume: np.ndarray
    triangles: np.ndarray
    triangle_domain: np.ndarray
    triangle_volume: np.ndarray
    pipe_pair: np.ndarray
    contact_pairs: np.ndarray
    outline: np.ndarray
    n_discs: int
    n_contacts: int
    n_components: int
    missing_contacts: int
    thickness: float
    n_wall_domains: int = 0
    extra: dict = field(default_factory=dict)

    @property
    def n_domains(self) -> int:
        return len(self.volume)

    @property
    def n_faces(self) -> int:
        """Faces of the contact graph (bounded): the domains before a well merged any."""
        return int(self.extra["n_faces"])

    @property
    def n_pipes(self) -> int:
        return self.network.n_edges

    @property
    def boundary(self) -> np.ndarray:
        return self.network.node_sets["boundary"]

    def domain_at(self, point, x) -> int:
        """The domain containing ``point`` (m), -1 if it lies in the unbounded face,
        for disc centres ``x``."""
        p = np.asarray(point, dtype=float)
        a, b, c = (x[self.triangles[:, k]] for k in range(3))

        def side(u, v):
            return (v[:, 0] - u[:, 0]) * (p[1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (p[0] - u[:, 0])

        inside = (side(a, b) >= 0) & (side(b, c) >= 0) & (side(c, a) >= 0)
        hit = np.flatnonzero(inside)
        return int(self.triangle_domain[hit[0]]) if len(hit) else -1


def _edge_keys(tri, n):
    """The three edges of every triangle as ``i * n + j`` with ``i < j``: (m, 3), edge
    ``k`` opposite corner ``k``."""
    keys = np.empty(tri.shape, dtype=np.int64)
    for k in range(3):
        u, v = tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
        keys[:, k] = np.minimum(u, v) * n + np.maximum(u, v)
    return keys


def pore_network(sim, aperture: PipeAperture, merge_circle=None, previous: PoreNetwork | None = None,
                 break_gap=None) -> PoreNetwork:
    """Build the domains and pipes of ``sim``'s current contact graph.

    Parameters
    ----------
    sim : dem.Simulation
    aperture : PipeAperture
        The pipe aperture law and its parameters.
    merge_circle : ((x, y), radius), optional
        Triangles whose centroid lies in this circle join one domain whatever contacts
        cross it (a borehole whose wall is the ring of discs round it).
    previous : PoreNetwork, optional
        The network of the last call.  Its contacts stay edges while their discs are
        apart by less than the reach (:func:`contact_graph`).  When the contact graph has not changed and none
        of its triangles has turned inside out, the faces are the same: its triangles
        and domains are kept and only volumes and apertures are updated
        (``extra["reused"]`` is then True).  Cheaper, and the same answer.
    break_gap : (bonds,) m, optional
        The gap each broken bond broke at: its pipe opens by the opening since
        (:func:`contact_graph`; the fluid lag of :class:`~dem.fluid.coupling.PoreFluid`).
    """
    x, radius = sim.x, sim.radius
    n = len(x)
    held = previous.contact_pairs if previous is not None and previous.n_discs == n else None
    if held is not None:
        pairs, normal_force, gap, bonded = contact_graph(sim, aperture, previous.triangles, held, break_gap)
        if np.array_equal(previous.contact_pairs, pairs):
            reused = _same_faces(previous, sim, aperture, normal_force, gap, bonded)
            if reused is not None:
                return reused
    tri = regular_triangulation(x, radius)
    pairs, normal_force, gap, bonded = contact_graph(sim, aperture, tri, held, break_gap)
    m = len(tri)
    keys = _edge_keys(tri, n)
    contact_keys = pairs[:, 0] * n + pairs[:, 1]
    flat = keys.ravel()
    order = np.argsort(flat, kind="stable")
    sorted_keys = flat[order]
    # Each interior edge appears twice (its two triangles), a hull edge once.
    first = np.r_[True, sorted_keys[1:] != sorted_keys[:-1]]
    edge_key = sorted_keys[first]
    group = np.cumsum(first) - 1
    counts = np.bincount(group)
    owner_tri = order // 3
    t_first = np.full(len(edge_key), -1)
    t_second = np.full(len(edge_key), -1)
    start = np.flatnonzero(first)
    t_first[:] = owner_tri[start]
    two = counts == 2
    t_second[two] = owner_tri[start[two] + 1]
    is_contact = np.isin(edge_key, contact_keys)
    missing = int(len(contact_keys) - np.isin(contact_keys, edge_key).sum())
    # Merge across open edges; the unbounded face is node m.
    OUTER = m
    open_edge = ~is_contact
    u = t_first[open_edge]
    v = np.where(two, t_second, OUTER)[open_edge]
    # The faces of the contact graph, before a well merges some (Euler's count).
    faces_graph = sp.coo_matrix((np.ones(len(u)), (u, v)), shape=(m + 1, m + 1))
    n_faces_and_outer, _ = connected_components(faces_graph, directed=False)
    if merge_circle is not None:
        centre, r_well = merge_circle
        centroid = x[tri].mean(axis=1)
        in_well = np.flatnonzero(np.hypot(*(centroid - np.asarray(centre, float)).T) <= r_well)
        if len(in_well) > 1:
            u = np.concatenate([u, in_well[:-1]])
            v = np.concatenate([v, in_well[1:]])
    graph = sp.coo_matrix((np.ones(len(u)), (u, v)), shape=(m + 1, m + 1))
    _, label = connected_components(graph, directed=False)
    outer_label = label[OUTER]
    keep = np.unique(label[label != outer_label])
    domain_of_label = np.full(label.max() + 1, -1)
    domain_of_label[keep] = np.arange(len(keep))
    triangle_domain = domain_of_label[label[:m]]
    nd = len(keep)
    # Volumes.
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    triangle_volume = np.empty(m)
    triangle_pore_volumes(x, radius, tri, sim.thickness, triangle_volume)
    inside = triangle_domain >= 0
    volume = np.bincount(triangle_domain[inside], triangle_volume[inside], minlength=nd)
    min_volume = MIN_VOLUME_FRACTION * volume.mean() if nd else 0.0
    volume = np.maximum(volume, min_volume)
    centroid = np.zeros((nd, 2))
    weight = np.bincount(triangle_domain[inside], area[inside], minlength=nd)
    for k in range(2):
        centroid[:, k] = np.bincount(triangle_domain[inside], (area * (a[:, k] + b[:, k] + c[:, k]) / 3)[inside],
                                     minlength=nd) / np.where(weight > 0, weight, 1.0)
    # Pipes: contact edges with two different domains on their sides.
    d1 = np.where(t_first >= 0, triangle_domain[t_first], -1)
    d2 = np.where(two, triangle_domain[np.maximum(t_second, 0)], -1)
    pipe = is_contact & (d1 != d2) & (d1 >= 0) & (d2 >= 0)
    boundary_side = is_contact & (d1 != d2) & ((d1 < 0) | (d2 < 0))
    boundary = np.unique(np.concatenate([d1[boundary_side], d2[boundary_side]]))
    boundary = boundary[boundary >= 0]
    # The sample's outline: contact edges with the unbounded face on one side, each
    # oriented counter-clockwise in its triangle on the sample's side.
    outline = np.flatnonzero(boundary_side)
    side_tri = np.where(d1[outline] >= 0, t_first[outline], t_second[outline])
    corner = np.where(d1[outline] >= 0, order[start[outline]] % 3, order[np.minimum(start[outline] + 1, len(order) - 1)] % 3)
    outline_edges = np.column_stack([tri[side_tri, (corner + 1) % 3], tri[side_tri, (corner + 2) % 3]])
    pipe_key = edge_key[pipe]
    pipe_pair = np.column_stack([pipe_key // n, pipe_key % n])
    where = np.searchsorted(contact_keys, pipe_key)
    pipe_aperture = aperture.aperture(normal_force[where], gap[where], bonded[where])
    length = 0.5 * (radius[pipe_pair[:, 0]] + radius[pipe_pair[:, 1]])
    network = Network(centroid, np.column_stack([d1[pipe], d2[pipe]]), pipe_aperture, width=sim.thickness,
                      length=length, node_sets={"boundary": boundary})
    _, component = connected_components(sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                                                       shape=(n, n)), directed=False)
    n_components = int(component.max() + 1) if n else 0
    return PoreNetwork(network, volume, tri, triangle_domain, triangle_volume, pipe_pair, pairs, outline_edges, n,
                       len(pairs), n_components, missing, sim.thickness, extra=dict(min_volume=min_volume, reused=False, n_faces=int(n_faces_and_outer - 1)))


def _same_faces(previous: PoreNetwork, sim, aperture: PipeAperture, normal_force, gap, bonded):
    """``previous`` with today's volumes and apertures, or None if one of its triangles
    has turned inside out (the faces must then be found again)."""
    x = sim.x
    tri = previous.triangles
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    if np.any(area <= 0):
        return None
    triangle_volume = np.empty(len(tri))
    triangle_pore_volumes(x, sim.radius, tri, sim.thickness, triangle_volume)
    inside = previous.triangle_domain >= 0
    volume = np.bincount(previous.triangle_domain[inside], triangle_volume[inside], minlength=previous.n_domains)
    volume = np.maximum(volume, previous.extra["min_volume"])
    n = len(x)
    keys = previous.contact_pairs[:, 0] * n + previous.contact_pairs[:, 1]
    where = np.searchsorted(keys, previous.pipe_pair[:, 0] * n + previous.pipe_pair[:, 1])
    network = replace(previous.network, aperture=aperture.aperture(normal_force[where], gap[where], bonded[where]))
    return replace(previous, network=network, volume=volume, triangle_volume=triangle_volume,
                   extra=dict(previous.extra, reused=True))
