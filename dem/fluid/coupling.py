"""Pore pressure in time on a deforming disc assembly, and its forces on the discs.

Two coupling steps (:meth:`PoreFluid.advance` interleaves them with the discs' steps):

* the **flow step** (:meth:`PoreFluid.update`, every ``flow_every`` = 50 mechanical steps):

  1. the pore network is rebuilt from the discs as they are now
     (:func:`dem.fluid.domains.pore_network`): apertures from the contact forces and
     gaps, volumes from the geometry (while the contact graph is unchanged the faces are
     kept and only these are updated);
  2. the fluid each old domain held is handed to the new domains (:meth:`_carry_over`)
     by the volume of the old domain's triangles that each new domain inherits: when
     domains merge their fluid adds up, when one splits it is shared by volume; nothing
     is created or lost;
  3. one step of compressible flow on the new network, on ``fracnet``:
     ``V (1 + p / K_f) - m = dt_c (s - L p)`` (:func:`fracnet.transient.compressible_step`),
     with ``m`` the fluid carried over.  The volume change enters through ``m``: a pore
     squeezed to less than its fluid raises its pressure and drives fluid out;

* the **undrained step** (:meth:`PoreFluid.relax`, every ``couple_every`` = 5 steps in
  between): no time to flow, each pore's pressure follows its volume,
  ``p = K_f (m / V - 1)`` (a compiled kernel).  Without it the pore fluid, an undrained
  spring on the discs stiffer than their contacts (:meth:`PoreFluid.fluid_stiffness`),
  would act with a lag of 50 steps and the coupling would go unstable.

After each, every domain's pressure pushes the discs round it
(:meth:`PoreFluid.pressure_forces`) through ``Simulation.external``.

Which flow scheme.  The default, ``"implicit"``, is unconditionally stable: one
factorisation of a matrix with a row per domain each flow step.  ``"explicit"`` is
PFC2D's scheme, sub-cycled at its stability limit
(:func:`fracnet.transient.explicit_time_step`, ``~ V mu R / (K_f a^3)``): a few flops per
pipe per sub-step, but the sub-step shrinks with the smallest, best-connected pore and
with ``a^3``.  In paper 2's injection (time-scaled water in coal) it is 2.4e-6 s against
a mechanical step of 2.1e-4 s: ~90 sub-steps per mechanical step, ~4500 per flow step,
and more once bonds break and pipes open to millimetres.  The two give the same
breakdown pressure there (tutorial 06); the implicit one is the default because its cost
does not depend on the apertures.

The fluid ledger (:meth:`PoreFluid.ledger`), all volumes in m^3 of fluid at zero
pressure: ``stored - stored_0 = injected + boundary + exchange``, with ``boundary`` the
net inflow through prescribed-pressure domains and ``exchange`` the fluid handed between
free and prescribed domains at rebuilds (a pore that opens onto the outside gives its
fluid to the far field).  Each term is summed as it happens; the relative error is
reported and stays at round-off.

Units SI: pressures in Pa (positive: the fluid is compressed), forces in N, volumes
in m^3, times in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from fracnet import WATER, Fluid
from fracnet.transient import (compressible_step, explicit_compressible_step, explicit_time_step,
                               fluid_content)

from .domains import PipeAperture, PoreNetwork, pore_network
from .kernels import pressure_forces as kernel_pressure_forces
from .kernels import undrained_step

__all__ = ["Well", "PoreFluid", "SCHEMES"]

SCHEMES = ("implicit", "explicit")


@dataclass(frozen=True)
class Well:
    """A borehole at ``centre`` (m) of ``radius`` (m): the triangles whose centroid lies
    inside form one domain.  ``radius`` 0 is a point well: the domain (pore) that holds
    ``centre``, as PFC2D users inject into one domain.  Either a constant ``rate``
    (m^3/s, > 0 injects) or a constant ``pressure`` (Pa)."""

    centre: tuple
    radius: float
    rate: float | None = None
    pressure: float | None = None

    def __post_init__(self) -> None:
        if not (self.radius >= 0 and np.isfinite(self.radius)):
            raise ValueError(f"Well.radius must be zero (a point well) or positive (m), got {self.radius!r}")
        if (self.rate is None) == (self.pressure is None):
            raise ValueError("a Well takes either a rate (m^3/s) or a pressure (Pa), not both or neither")
        if self.rate is not None and not (self.rate >= 0 and np.isfinite(self.rate)):
            raise ValueError(f"Well.rate must be a non-negative injection rate (m^3/s), got {self.rate!r}")
        if self.pressure is not None and not (self.pressure >= 0 and np.isfinite(self.pressure)):
            raise ValueError(f"Well.pressure must be non-negative (Pa), got {self.pressure!r}")


class PoreFluid:
    """The pore fluid of a disc assembly, coupled to its :class:`~dem.Simulation`.

    Parameters
    ----------
    sim : dem.Simulation
    aperture : PipeAperture
    fluid : fracnet.Fluid
        Viscosity and bulk modulus (water by default).
    far_field_pressure : float
        Pa: the pressure of the unbounded face round the sample and of the boundary
        domains (held).
    initial_pressure : float, optional
        Pa, in every domain at the start (default: the far-field pressure).
    well : Well, optional
    scheme : {"implicit", "explicit"}
    fluid_lag : bool
        The fluid lags behind a fresh crack (default False: it does not).  A bond that
        breaks opens its pipe only by the opening *since it broke*: ``a0 + (gap -
        gap_at_break)`` (the opening times ``PipeAperture.opening_factor``), not ``a0 +
        gap``, and its two pores merge only once that opening reaches :attr:`~dem.fluid.domains.PipeAperture.reach`.

        What it changes, and why it is an option.  On paper 2's metre-sized discs a
        bond breaks at a gap of 0.5-2.8 mm (median 1.6 mm over the base run's 32
        cracks): the elastic stretch of the bond at its strength, ``~ sigma_b (r_i +
        r_j) / E_b``, lumped at one contact.  Without the lag that stretch becomes a
        channel the moment the bond breaks: the first crack's pipe opens to 1.22 mm,
        whose cubic-law fill time ``12 mu L V / (K_f a^3 t)`` for a pore of 0.05-0.2
        m^3 behind it is 1-3e-6 s of the model's time (a mechanical step is 7.9e-5 s),
        so the well's pressure is in the new crack at the next flow step (the well's
        pressure drops 1.7 % there).  A real crack opens from zero at its tip and the
        fluid front lags behind it (Garagash and Detournay, "The tip region of a
        fluid-driven fracture in an elastic medium", J. Appl. Mech. 2000).  With the lag the aperture is continuous
        across the break (``a0`` just before under ``bonded_tension="closed"``, ``a0``
        just after): the stretch the bond held is no channel, as it was none while the
        bond held, and the pore behind fills at the rate the cubic law gives the
        crack's opening since the break.  Measured on the base run
        (``benchmarks/injection_lag.py``): right after the first break the pore behind
        holds 4.64 MPa against the well's 11.90, but within the next flow step (50
        mechanical steps) the discs open the crack by another 2.4 mm, past the reach,
        and the two pores merge: the lag lasts less than a flow step, and the
        breakdown pressure moves +0.8 to +2.3 % (s2 5.2-9.2 MPa), its slope on s2 not
        at all (+2.05 against +2.06 per MPa).  So the default stays without it.

        What is recorded as the gap at break: the bond's opening (``|x_j - x_i| - r_i
        - r_j``, m, at least 0) at the first coupling step after it breaks, undrained
        (:meth:`relax`) or flow (:meth:`update`), whichever comes first.  Under
        :meth:`advance` that is at the end of the ``couple_every`` mechanical steps in
        which it broke, so the gap recorded includes what the discs opened in at most
        ``couple_every - 1`` steps after the break.  Bonds broken before this fluid was
        made count from zero, as without the lag.  The gaps are kept by bond pair: a
        bond removed from the simulation (a smooth joint put on its pair) drops its
        gap, a bond added starts intact with none, and re-ordered bonds keep theirs.

        Only under ``aperture.bonded_tension="closed"`` (a :class:`ValueError`
        otherwise): under ``"stretch"`` an intact bond's pipe already opens by its whole
        gap, and counting a broken one's from the gap it broke at would shut the pipe
        as the bond breaks.
    """

    def __init__(self, sim, aperture: PipeAperture, fluid: Fluid = WATER, far_field_pressure: float = 0.0,
                 initial_pressure: float | None = None, well: Well | None = None, scheme: str = "implicit",
                 fluid_lag: bool = False):
        if scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
        if not np.isfinite(far_field_pressure) or far_field_pressure < 0:
            raise ValueError(f"far_field_pressure must be a non-negative pressure (Pa), got {far_field_pressure!r}")
        self.sim, self.aperture, self.fluid, self.scheme, self.well = sim, aperture, fluid, scheme, well
        self.far_field_pressure = float(far_field_pressure)
        self.fluid_lag = bool(fluid_lag)
        if self.fluid_lag and aperture.bonded_tension != "closed":
            raise ValueError(f"fluid_lag needs PipeAperture.bonded_tension='closed', got "
                             f"{aperture.bonded_tension!r}: under 'stretch' an intact bond's pipe opens by its "
                             f"whole gap, and the lag would shut it as the bond breaks")
        # The fluid lag's bookkeeping, by bond: the bond pairs (k, 2), which held at the
        # last coupling step, and the gap (m) each broken bond broke at (0 for bonds broken
        # before: they count from zero).
        self._bond_pairs = np.array(sim.bond_pairs, dtype=np.int64).reshape(-1, 2)
        self._intact_seen = np.array(sim.intact, dtype=bool)
        self._break_gap = np.zeros(len(self._intact_seen))
        self._bond_table = None  # the simulation's bond table the pairs were last compared on
        p0 = self.far_field_pressure if initial_pressure is None else float(initial_pressure)
        if not np.isfinite(p0) or p0 < 0:
            raise ValueError(f"initial_pressure must be a non-negative pressure (Pa), got {initial_pressure!r}")
        self.pores = self._build()
        self.pressure = np.full(self.pores.n_domains, p0)
        self.pressure[self._fixed_mask()] = self._fixed_values()[self._fixed_mask()]
        self.content = fluid_content(self.pores.volume, self.pressure, fluid)
        self.time = 0.0
        self.steps = 0
        self.rebuild_seconds = 0.0
        self.substeps = 0
        self.injected = 0.0   # m^3, through the well's rate
        self.boundary = 0.0   # m^3, net in through prescribed-pressure domains
        self.exchange = 0.0   # m^3, handed from prescribed to free domains at rebuilds
        self._stored0 = self._stored()
        self._force = np.zeros_like(sim.external)
        self._since_flow = 0.0
        self._mechanical_steps = 0
        self._last_flow_step = 0
        self._cracks_at_flow = sim.n_cracks  # bonds broken when the network was last rebuilt
        self.apply_forces()

    # --- the network ---------------------------------------------------------------
    def _build(self, previous: PoreNetwork | None = None) -> PoreNetwork:
        well = self.well
        lag = getattr(self, "fluid_lag", False)  # (a PoreFluid pickled before the option: none)
        pores = pore_network(self.sim, self.aperture,
                             merge_circle=None if well is None or well.radius == 0 else (well.centre, well.radius),
                             previous=previous,
                             break_gap=self._break_gap if lag else None)
        if pores.extra["reused"]:
            return pores
        pores.extra["well"] = -1
        if well is not None:
            domain = pores.domain_at(well.centre, self.sim.x)
            if domain < 0 and previous is None:
                raise ValueError(f"the well at {tuple(well.centre)} m is not inside the sample (no domain there)")
            # Later, -1: a fracture from the well has broken through to the outside, its
            # cracks opened beyond the pipe law's reach all the way to the outline, and
            # the well's face is now the unbounded face round the sample (open to the
            # far field, see :attr:`well_open`).
            pores.extra["well"] = domain
        return pores

    @property
    def well_domain(self) -> int:
        """The domain the well injects into; -1 when it is open to the far field."""
        return int(self.pores.extra["well"])

    @property
    def well_open(self) -> bool:
        """Whether the well's face has joined the unbounded face round the sample (a
        fracture open from the well to the outline): what it injects leaves at once, at
        the far-field pressure."""
        return self.well is not None and self.well_domain < 0

    def _fixed_mask(self) -> np.ndarray:
        fixed = np.zeros(self.pores.n_domains, dtype=bool)
        fixed[self.pores.boundary] = True
        if self.well is not None and self.well.pressure is not None and not self.well_open:
            fixed[self.well_domain] = True
        return fixed

    def _outside_pore_pressure(self) -> float:
        """Pressure (Pa) of the fluid that enters the sample's pores from outside: the
        boundary domains' and that of triangles the far field hands to a domain when
        the domains are rebuilt.  The far field's here; 0 behind a jacket."""
        return self.far_field_pressure

    def _fixed_values(self) -> np.ndarray:
        value = np.full(self.pores.n_domains, self._outside_pore_pressure())
        if self.well is not None and self.well.pressure is not None and not self.well_open:
            value[self.well_domain] = self.well.pressure
        return value

    def _stored(self) -> float:
        return float(np.sum(self.content[~self._fixed_mask()]))

    # --- coupling steps ---------------------------------------------------------------
    def _inject(self, dt: float) -> None:
        """Put the well's rate over ``dt`` into the well domain's fluid.

        A well whose domain is held at the far-field pressure (a boundary domain: the
        well near the outline, or a fracture from it that has reached the outside)
        still injects: what it gives leaves at once through that domain, booked as
        injected and as outflow, so that the injected volume stays ``rate x time``; so
        does a well open to the far field (:attr:`well_open`)."""
        if self.well is None or self.well.rate is None:
            return
        volume = self.well.rate * dt
        self.injected += volume
        if self.well_open or self._fixed_mask()[self.well_domain]:
            self.boundary -= volume
        else:
            self.content[self.well_domain] += volume

    def relax(self, dt: float) -> None:
        """The short coupling step (between flow steps, ``dt`` s): inject, then give
        every free domain the pressure its fluid has in its present volume (no time to
        flow: the undrained response), and put the pressure forces on the discs."""
        self._inject(dt)
        self._since_flow += dt
        if getattr(self, "fluid_lag", False):
            self._note_breaks()  # the gap at break, within couple_every steps of it
        pores = self.pores
        fixed = self._fixed_mask()
        force = np.empty_like(self._force)
        volume = np.empty(pores.n_domains)
        undrained_step(self.sim.x, self.sim.radius, pores.triangles, pores.triangle_domain, self.content, fixed,
                       self._fixed_values(), self.fluid.bulk_modulus, pores.extra["min_volume"], pores.thickness,
                       self.far_field_pressure, pores.outline, volume, self.pressure, force,
                       np.empty(len(pores.triangles)))
        self.sim.external += force - self._force
        self._force = force

    def update(self, dt: float) -> None:
        """The flow step: advance the fluid by ``dt`` (s) to the discs' present
        positions — rebuild the pore network, carry the fluid over, one step of flow on
        fracnet — and put the new pressure forces on the discs.  Fluid injected by
        :meth:`relax` since the last flow step is not injected again."""
        import time as _time

        t0 = _time.perf_counter()
        self._inject(max(dt - self._since_flow, 0.0))
        self._since_flow = 0.0
        old = self.pores
        old_fixed, old_value = self._fixed_mask(), self._fixed_values()
        if getattr(self, "fluid_lag", False):
            self._note_breaks()
        self.pores = self._build(previous=old)
        if not self.pores.extra["reused"]:  # same faces: every domain keeps its fluid
            self.content = self._carry_over(old, old_fixed, old_value)
        self.rebuild_seconds += _time.perf_counter() - t0
        fixed = self._fixed_mask()
        pressure = {"fixed": self._fixed_values()[fixed]} if fixed.any() else None
        network = self.pores.network
        if fixed.any():
            network = _with_node_set(network, "fixed", np.flatnonzero(fixed))
        step = (compressible_step if self.scheme == "implicit" else explicit_compressible_step)(
            network, self.content, self.pores.volume, dt, self.fluid, pressure=pressure)
        self.pressure, self.content = step.pressure, step.content
        self.boundary += dt * step.boundary_inflow
        self.substeps += step.substeps
        self.time += dt
        self.steps += 1
        self._cracks_at_flow = self.sim.n_cracks
        self.apply_forces()

    def _note_breaks(self) -> None:
        """Record the gap (m, at least 0) at which every bond broken since the last
        coupling step broke (the fluid lag, see the class docstring).  Called at every
        coupling step, so cheap: a boolean compare of the bonds' states, their openings
        only when one broke, their pairs only when the simulation's bond table is a new
        one (it is replaced whole whenever bonds are added, removed or re-ordered;
        ``sim.intact`` is a view of it)."""
        intact = self.sim.intact
        table = intact if intact.base is None else intact.base
        if table is not self._bond_table:
            pairs = self.sim.bond_pairs
            if not np.array_equal(pairs, self._bond_pairs):
                self._follow_bonds(np.asarray(pairs, dtype=np.int64))
            self._bond_table = table
        if np.array_equal(intact, self._intact_seen):
            return
        newly = self._intact_seen & ~intact
        if newly.any():
            opening = self.sim.bond_openings()["opening"]
            self._break_gap[newly] = np.maximum(opening[newly], 0.0)
        self._intact_seen = np.array(intact, dtype=bool)

    def _follow_bonds(self, pairs) -> None:
        """Carry the lag's records over to the simulation's new bonds ``pairs`` (k, 2) by
        pair: a bond kept keeps its state and gap wherever it now stands, a new bond
        starts intact with no gap, a removed one's records go."""
        n = int(max(pairs.max(initial=-1), self._bond_pairs.max(initial=-1))) + 1

        def keys(p):
            p = np.sort(p, axis=1)
            return p[:, 0] * n + p[:, 1]

        old, new = keys(self._bond_pairs), keys(pairs)
        known = np.isin(new, old)
        order = np.argsort(old)
        at = order[np.searchsorted(old, new[known], sorter=order)]
        seen, gap = np.ones(len(new), dtype=bool), np.zeros(len(new))
        seen[known], gap[known] = self._intact_seen[at], self._break_gap[at]
        self._bond_pairs, self._intact_seen, self._break_gap = pairs.copy(), seen, gap

    def advance(self, steps: int, servos=(), couple_every: int = 5, flow_every: int = 50, servo_every: int = 25,
                on_step=None, flow_on_crack: bool = False):
        """Run the discs ``steps`` mechanical steps with the fluid coupled: the undrained
        update (:meth:`relax`) every ``couple_every`` steps and a flow step
        (:meth:`update`) every ``flow_every``, the last step always a flow step; servo
        walls (:class:`dem.servo.ServoWall`) updated every ``servo_every`` steps.
        ``on_step()``, if given, is called after every coupling step, undrained or flow
        (to watch the pressures between flow steps; it must not change the run).

        ``flow_on_crack``: also take a flow step (a short one, over the steps since the
        last) at the first coupling step after a bond breaks.  A broken bond changes the
        pore network (its pipe opens, its pores may merge), and only a flow step rebuilds
        it: without this the fluid reaches a crack up to ``flow_every`` steps late while
        the well keeps pressurising (on paper 2's base model at S 300, with 1.2 s of field
        time per flow step, the breakdown pressure 12.45 MPa without it and 12.36 with
        it; at the default S 100 it changes nothing measurable, ``dem.lab.injection``)."""
        sim = self.sim
        done = 0
        while done < steps:
            n = min(couple_every, steps - done)
            sim.run(n)
            done += n
            self._mechanical_steps += n
            if servos and self._mechanical_steps % servo_every < n:
                for servo in servos:
                    servo.update(sim, servo_every)
            # (getattr: a PoreFluid pickled before this attribute existed starts from now)
            cracked = flow_on_crack and sim.n_cracks != getattr(self, "_cracks_at_flow", sim.n_cracks)
            if self._mechanical_steps % flow_every < n or done == steps or cracked:
                self.update(self._mechanical_steps_since_flow(n) * sim.dt)
            else:
                self.relax(n * sim.dt)
            if on_step is not None:
                on_step()
        return self

    def _mechanical_steps_since_flow(self, n):
        steps = self._mechanical_steps - self._last_flow_step
        self._last_flow_step = self._mechanical_steps
        return steps

    def _carry_over(self, old: PoreNetwork, old_fixed, old_value) -> np.ndarray:
        """Fluid content of the new domains from what the old ones held (see the module
        docstring); books the fluid that crosses between free and prescribed domains."""
        new = self.pores
        x = self.sim.x
        n = len(x)
        old_content = self.content.copy()
        # Prescribed domains are reservoirs: what they hand over is at their pressure.
        old_content[old_fixed] = fluid_content(old.volume[old_fixed], old_value[old_fixed], self.fluid)
        # Which old domain each new triangle was in: the same three discs, or else the
        # old triangle (at today's positions) round its centroid.
        def key(tri):
            s = np.sort(tri, axis=1)
            return (s[:, 0] * n + s[:, 1]) * n + s[:, 2]

        old_keys, new_keys = key(old.triangles), key(new.triangles)
        order = np.argsort(old_keys)
        where = np.searchsorted(old_keys[order], new_keys)
        where = np.minimum(where, len(order) - 1)
        found = old_keys[order][where] == new_keys
        origin = np.full(len(new_keys), -1)
        origin[found] = old.triangle_domain[order[where[found]]]
        lost = np.flatnonzero(~found)
        if len(lost):
            origin[lost] = _locate(old.triangles, old.triangle_domain, x, x[new.triangles[lost]].mean(axis=1))
        # Old domain D (or the far field, -1) -> new domain N (or -1), by volume.
        weight = new.triangle_volume + 1e-30  # zero-volume triangles still carry a share
        n_old, n_new = old.n_domains, new.n_domains
        src = np.where(origin >= 0, origin, n_old)          # n_old: the far field
        dst = np.where(new.triangle_domain >= 0, new.triangle_domain, n_new)
        share = np.bincount(src, weight, minlength=n_old + 1)
        content = np.zeros(n_new + 1)
        far_content = fluid_content(1.0, self._outside_pore_pressure(), self.fluid)  # per m^3 of far field
        per_volume = np.append(old_content / np.maximum(share[:n_old], 1e-300), far_content)
        # Old domains no new triangle came from hand their fluid to the new domain
        # nearest their centroid.
        orphan = np.flatnonzero(share[:n_old] == 0)
        np.add.at(content, dst, weight * per_volume[src])
        if len(orphan):
            centroid = x[new.triangles].mean(axis=1)
            _, nearest = cKDTree(centroid).query(old.network.nodes[orphan])
            np.add.at(content, dst[nearest], old_content[orphan])
        content[n_new] = 0.0
        content_new = content[:n_new]
        # Ledger: fluid moved from prescribed (or far-field) origins into free domains,
        # minus fluid moved from free origins into prescribed (or far-field) domains.
        fixed = self._fixed_mask()
        src_fixed = np.append(old_fixed, True)[src]
        dst_fixed = np.append(fixed, True)[dst]
        moved = weight * per_volume[src]
        self.exchange += float(np.sum(moved[src_fixed & ~dst_fixed]) - np.sum(moved[~src_fixed & dst_fixed]))
        if len(orphan):
            to = np.append(fixed, True)[dst[nearest]]
            self.exchange -= float(np.sum(old_content[orphan][~old_fixed[orphan] & to]))
            self.exchange += float(np.sum(old_content[orphan][old_fixed[orphan] & ~to]))
        content_new[fixed] = fluid_content(new.volume[fixed], self._fixed_values()[fixed], self.fluid)
        return content_new

    # --- forces ----------------------------------------------------------------------
    def pressure_forces(self) -> np.ndarray:
        """Force of the pore pressure on every disc (n, 2), N.

        The fluid of a domain pushes on the two half-edges of its boundary at each disc,
        along their outward normals: each triangle ``(a, b, c)`` (counter-clockwise) of a
        domain at pressure ``p`` gives disc ``a`` the force ``p t / 2 (b_y - c_y, c_x - b_x)``
        (its two half-edges; inside a domain the shared half-edges cancel).  The fluid
        round the sample, at the far-field pressure, pushes likewise on the half-edges of
        the sample's outline, into the sample.  Round every disc the half-edges of all
        its faces close a polygon, so a uniform pressure, inside and out, gives no net
        force on any disc; pressure ``p`` in the domains and none outside gives ``p``
        per unit length of outline (times the thickness), outwards.
        """
        pores = self.pores
        force = np.empty((len(self.sim.x), 2))
        kernel_pressure_forces(self.sim.x, pores.triangles, pores.triangle_domain, self.pressure, pores.thickness,
                               self.far_field_pressure, pores.outline, force)
        return force

    def apply_forces(self) -> None:
        """Replace this fluid's previous forces in ``sim.external`` with today's."""
        force = self.pressure_forces()
        self.sim.external += force - self._force
        self._force = force

    def fluid_stiffness(self) -> np.ndarray:
        """Undrained stiffness of the pore fluid at every disc (n,), N/m.

        Moving disc ``i`` by ``dx`` changes the volume of each domain ``D`` round it by
        ``g_iD . dx``, with ``g_iD`` the same half-edge vector that carries the domain's
        pressure force onto the disc (:meth:`pressure_forces`); with no time to flow the
        pressure changes by ``K_f g_iD . dx / V_D`` and the force on the disc by that times
        ``g_iD``: a spring of stiffness ``sum_D K_f |g_iD|^2 / V_D``.  Held pressures
        (boundary, well at constant pressure) add none.
        """
        pores, x = self.pores, self.sim.x
        n = len(x)
        free = ~self._fixed_mask()
        inside = pores.triangle_domain >= 0
        tri, dom = pores.triangles[inside], pores.triangle_domain[inside]
        keys, gx, gy = [], [], []
        half = 0.5 * pores.thickness
        for k in range(3):
            a, b, c = tri[:, k], tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
            keys.append(a.astype(np.int64) * pores.n_domains + dom)
            gx.append(half * (x[b, 1] - x[c, 1]))
            gy.append(half * (x[c, 0] - x[b, 0]))
        keys, gx, gy = np.concatenate(keys), np.concatenate(gx), np.concatenate(gy)
        unique, inverse = np.unique(keys, return_inverse=True)
        sx = np.bincount(inverse, gx, minlength=len(unique))
        sy = np.bincount(inverse, gy, minlength=len(unique))
        disc, domain = unique // pores.n_domains, unique % pores.n_domains
        k_f = np.where(free[domain], self.fluid.bulk_modulus * (sx**2 + sy**2) / pores.volume[domain], 0.0)
        return np.bincount(disc, k_f, minlength=n)

    # --- ledger --------------------------------------------------------------------
    def ledger(self) -> dict:
        """Fluid volumes (m^3 at zero pressure) since the start and the relative error
        of ``stored change = injected + boundary + exchange``."""
        stored = self._stored() - self._stored0
        balance = stored - (self.injected + self.boundary + self.exchange)
        scale = max(abs(self.injected), abs(self.boundary), abs(self.exchange), abs(stored), 1e-300)
        return dict(stored_change=stored, injected=self.injected, boundary=self.boundary, exchange=self.exchange,
                    error=balance, relative_error=abs(balance) / scale)

    def explicit_time_step(self) -> float:
        """The explicit scheme's stable fluid step on today's network, s."""
        return explicit_time_step(self.pores.network, self.pores.volume, self.fluid)

    @property
    def well_pressure(self) -> float:
        if self.well is None:
            return float("nan")
        return self.far_field_pressure if self.well_open else float(self.pressure[self.well_domain])


def _with_node_set(network, name, nodes):
    from dataclasses import replace

    return replace(network, node_sets={**network.node_sets, name: nodes})


def _locate(triangles, triangle_domain, x, points) -> np.ndarray:
    """Domain (or -1) of the old triangle, at today's positions, that holds each point;
    the nearest old triangle's when none holds it (a triangle turned inside out)."""
    centroid = x[triangles].mean(axis=1)
    tree = cKDTree(centroid)
    k = min(12, len(centroid))
    _, near = tree.query(points, k=k)
    near = np.atleast_2d(near)
    out = triangle_domain[near[:, 0]].copy()
    for row, p in enumerate(points):
        for t in near[row]:
            a, b, c = x[triangles[t, 0]], x[triangles[t, 1]], x[triangles[t, 2]]
            d1 = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
            d2 = (c[0] - b[0]) * (p[1] - b[1]) - (c[1] - b[1]) * (p[0] - b[0])
            d3 = (a[0] - c[0]) * (p[1] - c[1]) - (a[1] - c[1]) * (p[0] - c[0])
            if min(d1, d2, d3) >= 0:
                out[row] = triangle_domain[t]
                break
    return out
