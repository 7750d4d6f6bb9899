"""Why does the fracture stop growing?  Paper 2's injection with the fluid's budget,
the walls and the tip's pressure recorded against time.

    NUMBA_NUM_THREADS=1 python benchmarks/injection_arrest.py base  [--time 400] [--records 100]
    NUMBA_NUM_THREADS=1 python benchmarks/injection_arrest.py field [--discs 2400] [--time 600]
        [--bonded-tension stretch|closed]

``--bonded-tension``: the pipe law of an intact bond in tension
(:attr:`dem.fluid.domains.PipeAperture.bonded_tension`; default that of ``COAL_PIPES``).

``base``: paper 2's base model (50 m x 50 m at the paper's radii, ~2100 discs; s1 9.36,
s2 7.2, P0 4 MPa, 8.676 m^3/h).  ``field``: Table 5's case (s1 13.88, s2 9.25, P0 6.64
MPa, tensile strength 2.0 MPa, 10.48 m^3/h) on the paper's 150 m x 75 m with radii
scaled to ``--discs`` (the machine is shared: <= 2500 discs).

Every record prints one row (and ``--out`` gets the JSON):

* ``L``: fracture half-length, m (:func:`dem.lab.injection.fracture_geometry`);
* ``cracks``; ``Vopen``: the open-crack volume, m^3, the sum over broken bonds of their
  opening (``a0 + gap``, the pipe law without its cap) times the crack face (the
  bond's width, twice the smaller radius) times the thickness;
* the fluid's budget since injection began, all in m^3 of model fluid (the scaled
  fluid: the injected volume is ``beta q t``, see :mod:`dem.lab.injection`), that
  closes the ledger ``injected = stored change + outflow`` term by term:

  - ``in``: injected;
  - ``frac``: stored in the fracture's domains (every domain with a broken bond on its
    edge, and the well): the fluid compressed above ``P0``, ``V (p - P0) / K_f``, plus
    the room their pores gained, ``(1 + P0 / K_f) dV``;
  - ``matrix``: the same over the intact domains (leak-off into the matrix);
  - ``out``: left through the boundary, ``-(boundary + exchange)`` of
    :meth:`~dem.fluid.coupling.PoreFluid.ledger`; ``exch`` its share booked at rebuilds
    (domains switching between boundary and interior);
  - ``handed``: the pore space the free domains took from (or, negative, handed to)
    the boundary domains and the far field at rebuilds, as fluid at ``P0``;
  - ``res``: what the split leaves over (the domains' minimum volume);

* ``pw``: the well's pressure; ``ptip``: the pressure in the domains at the two tips
  (mean), both MPa, and ``ptip - s_n``, the net pressure on the fracture at its tips:
  ``s_n`` the total normal stress on the fracture's plane from the in-situ stresses;
* ``dW``, ``dH``: how far the servo walls have moved out since injection began
  (width and height of the box, mm), and ``dA t``: the box's growth in volume, m^3
  (beside ``Vopen``: does the sample inflate with the fracture?);
* ``nbd``: boundary domains; ``dout``: outline edges changed since the last record;
  ``tips``: the two tips' distances from the well, m, how close the fracture's cracks
  come to the walls, m, and whether the fracture's
  domains include a boundary domain (the fracture has reached the drained outside).

Measured with both laws of an intact bond in tension (seed 0, 100 records; tutorial 06
has the table): base, stretch -> closed: Pb 10.51 -> 12.74 MPa, last crack 183 -> 39 s,
half-length 16.3 -> 19.8 m, 46 cracks each, 99.0 % of the final outflow through an intact
bond stretched to 169 um -> 99.5 % through a broken bond at the outline; seed 1: Pb 10.92
-> 12.61 MPa, 23.6 -> 23.1 m; field at 2404 discs: Pb 15.63 -> 20.97 MPa, 40.0 -> 35.7
m, 70 -> 71 cracks (the last at 196 -> 222 s), 99.6 % through an intact bond at 229 um
-> 99.6 % through a broken bond at the outline; 48-91 CPU s a run, the same for both
laws (load 11-14 on two cores).

At the end it names the pipes the fluid leaves by (:func:`outflow_pipes`) and says which of (a) leak-off into the matrix, (b) outflow through the
boundary, (c) the walls giving way, (d) the pressure at the tip falling below the
stress that opens it, is at work when the last crack forms and after.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from dataclasses import replace

import numpy as np

from dem.fluid.domains import BONDED_TENSION, _edge_keys
from dem.fluid.kernels import triangle_pore_volumes
from dem.lab.injection import (fracture_cluster, fracture_cluster_radii, fracture_geometry, fracture_tips,
                               injection_test)

CASES = {
    "base": dict(size=50.0, n=None, s1=9.36e6, s2=7.2e6, pore_pressure=4e6, tensile_strength=None, rate=8.676,
                 time=400.0),
    "field": dict(size=(150.0, 75.0), n=2400, s1=13.88e6, s2=9.25e6, pore_pressure=6.64e6, tensile_strength=2.0e6,
                  rate=10.48, time=600.0),
}


def box(sim):
    """Width and height of the walls' box, m."""
    return float(sim.wall_point[1, 0] - sim.wall_point[0, 0]), float(sim.wall_point[3, 1] - sim.wall_point[2, 1])


class Recorder:
    """The monitor of :func:`injection_test`: one row of measurements per record."""

    def __init__(self, s1, s2, pipes_a0):
        self.s1, self.s2, self.a0 = s1, s2, pipes_a0
        self.rows = []
        self.start = None

    def __call__(self, state):
        pore, sim = state["fluid"], state["fluid"].sim
        pores = pore.pores
        k_f = pore.fluid.bulk_modulus
        p0 = pore.far_field_pressure
        ledger = pore.ledger()
        free = ~pore._fixed_mask()
        tri_free = (pores.triangle_domain >= 0) & free[np.maximum(pores.triangle_domain, 0)]
        if self.start is None:
            self.start = dict(x=sim.x.copy(), box=box(sim), ledger=ledger, frac=0.0, matrix=0.0,
                              free_room=float(pores.triangle_volume[tri_free].sum()), outline=set())
        cracks = sim.cracks()
        new = slice(state["cracks_before"], sim.n_cracks)
        xy, pair = cracks["position"][new], cracks["pair"][new]
        r_mean = float(sim.radius.mean())
        centre = np.asarray(state["centre"])
        link, start_radius = fracture_cluster_radii(r_mean, state["well_radius"])
        half_length, angle = fracture_geometry(xy, centre, link, start_radius, pair)
        # Open-crack volume: every broken bond's opening times its face.
        broken = np.asarray(sim.bond_pairs)[~sim.intact] if len(sim.bond_pairs) else np.zeros((0, 2), int)
        gap = np.hypot(*(sim.x[broken[:, 1]] - sim.x[broken[:, 0]]).T) - sim.radius[broken].sum(axis=1)
        face = 2.0 * sim.radius[broken].min(axis=1) if len(broken) else np.zeros(0)
        v_open = float(np.sum((self.a0 + np.maximum(gap, 0.0)) * face) * sim.thickness)
        # The fracture's domains: those with a broken bond on a triangle edge, and the well.
        n = len(sim.x)
        keys = _edge_keys(pores.triangles, n)
        broken_keys = np.sort(broken, axis=1)
        broken_keys = broken_keys[:, 0] * n + broken_keys[:, 1]
        on_crack = np.isin(keys, broken_keys).any(axis=1) & (pores.triangle_domain >= 0)
        fracture = np.zeros(pores.n_domains, dtype=bool)
        fracture[pores.triangle_domain[on_crack]] = True
        if not pore.well_open:
            fracture[pore.well_domain] = True
        # Does the fracture reach a boundary domain (held at P0)?
        reaches_boundary = bool(np.any(fracture[pores.boundary]))
        # Storage above P0 and the pores' room gained, by triangle, since injection began.
        v_then = np.empty(len(pores.triangles))
        triangle_pore_volumes(self.start["x"], sim.radius, pores.triangles, sim.thickness, v_then)
        grown = np.where(pores.triangle_domain >= 0, pores.triangle_volume - v_then, 0.0)
        dom = np.maximum(pores.triangle_domain, 0)
        room = np.bincount(dom, grown, minlength=pores.n_domains) * (1 + p0 / k_f)
        compressed = pores.volume * (pore.pressure - p0) / k_f
        frac = float(np.sum((compressed + room)[fracture & free]))
        matrix = float(np.sum((compressed + room)[~fracture & free]))
        injected = ledger["injected"] - self.start["ledger"]["injected"]
        out = -((ledger["boundary"] + ledger["exchange"]) -
                (self.start["ledger"]["boundary"] + self.start["ledger"]["exchange"]))
        exchange = -(ledger["exchange"] - self.start["ledger"]["exchange"])
        stored = ledger["stored_change"] - self.start["ledger"]["stored_change"]
        if not self.rows:  # the split's reference: the state when injection began
            self.start["frac"], self.start["matrix"] = frac, matrix
        frac, matrix = frac - self.start["frac"], matrix - self.start["matrix"]
        # Pore space (at the positions when injection began) that the free domains took
        # from, or handed to, the boundary domains and the far field: as fluid at P0.
        handed = (float(v_then[tri_free].sum()) - self.start["free_room"]) * (1 + p0 / k_f)
        # Which outline edges changed since the last record (boundary flicker).
        outline = set(map(tuple, np.sort(pores.outline, axis=1).tolist()))
        outline_changed = len(outline ^ self.start["outline"]) if self.rows else 0
        self.start["outline"] = outline
        # Pressure at the tips: the domains there; the normal stress on the fracture's plane.
        p_tip, s_n, tip_distance, clearance, tip_xy = float("nan"), float("nan"), [0.0, 0.0], float("nan"), []
        cluster = fracture_cluster(xy, centre, link, start_radius, pair)
        if cluster.sum() >= 2:
            tips, axis = fracture_tips(xy, centre, cluster)
            tip_distance = sorted(float(np.hypot(*(t - centre))) for t in tips)
            tip_xy = tips.tolist()
            # How close the fracture comes to the box (the drained outside), m.
            c = xy[cluster]
            clearance = float(np.min(np.minimum.reduce([c[:, 0] - sim.wall_point[0, 0], sim.wall_point[1, 0] - c[:, 0],
                                                         c[:, 1] - sim.wall_point[2, 1], sim.wall_point[3, 1] - c[:, 1]])))
            at = [pores.domain_at(t, sim.x) for t in tips if np.hypot(*(t - centre)) > 0]
            at = [d for d in at if d >= 0]
            if at:
                p_tip = float(np.mean(pore.pressure[at]))
            normal = np.array([-axis[1], axis[0]])
            s_n = float(self.s1 * normal[0] ** 2 + self.s2 * normal[1] ** 2)
        width, height = box(sim)
        w0, h0 = self.start["box"]
        row = dict(time=state["time"], half_length=half_length, angle=angle, cracks=int(len(xy)), v_open=v_open,
                   injected=injected, fracture=frac, matrix=matrix, out=out, exchange=exchange,
                   handed=handed, residual=injected - out - frac - matrix - handed, stored=stored,
                   outline_changed=outline_changed, tip_distance=tip_distance, reaches_boundary=reaches_boundary,
                   tip_xy=tip_xy, clearance=clearance, mean_diameter=2 * r_mean,
                   box=[width, height], well_pressure=pore.well_pressure,
                   tip_pressure=p_tip, tip_normal_stress=s_n, d_width=width - w0, d_height=height - h0,
                   d_box_volume=(width * height - w0 * h0) * sim.thickness,
                   wall_stress=[s.stress(sim) for s in state["servos"]],
                   n_boundary_domains=int(len(pores.boundary)), n_domains=int(pores.n_domains),
                   fluid_stiffness_scale=state["fluid_stiffness_scale"])
        self.rows.append(row)
        print(f"{row['time']:7.1f} {half_length:6.1f} {row['cracks']:5d} {v_open:8.3f} | {injected:8.2f} "
              f"{frac:8.2f} {matrix:8.2f} {out:8.2f} {exchange:8.2f} {handed:7.2f} {row['residual']:8.1e} | "
              f"{row['well_pressure'] / 1e6:6.2f} {p_tip / 1e6:6.2f} {(p_tip - s_n) / 1e6:6.2f} | "
              f"{1e3 * row['d_width']:6.1f} {1e3 * row['d_height']:6.1f} {row['d_box_volume']:7.3f} "
              f"{row['n_boundary_domains']:4d} {outline_changed:4d} | tips {tip_distance[0]:5.1f} {tip_distance[1]:5.1f} m, "
              f"{clearance:5.1f} m from the box"
              f"{' reaches boundary' if reaches_boundary else ''}", flush=True)


HEADER = ("   time      L cracks    Vopen |       in     frac   matrix      out     exch  handed      res | "
          "    pw   ptip  p-s_n |     dW     dH  dA t   nbd  dout\n"
          "      s      m              m3 |       m3 (model fluid)                                       | "
          "   MPa    MPa    MPa |     mm     mm    m3")


def outflow_pipes(pore) -> list[str]:
    """Where the fluid leaves at the end: the pipes from free domains into the boundary
    domains, by their share of the outflow (cubic law on today's pressures); the
    largest's aperture, place and contact; and how far the pores at more than half the
    well's overpressure reach beside the cracks."""
    sim, pores = pore.sim, pore.pores
    net = pores.network
    p, p0 = pore.pressure, pore.far_field_pressure
    conductance = net.aperture**3 * sim.thickness / (12 * pore.fluid.viscosity * net.length)
    u, v = net.edges.T
    held = np.zeros(pores.n_domains, dtype=bool)
    held[pores.boundary] = True
    into = np.where(~held[u] & held[v], conductance * (p[u] - p[v]), 0.0) + \
        np.where(held[u] & ~held[v], conductance * (p[v] - p[u]), 0.0)
    total = into.sum()
    if not total > 0:
        return ["no outflow at the end"]
    order = np.argsort(-into)
    n = len(sim.x)
    top = order[0]
    i, j = sorted(pores.pipe_pair[top].tolist())
    bonds = np.sort(np.asarray(sim.bond_pairs), axis=1) if len(sim.bond_pairs) else np.zeros((0, 2), int)
    hit = np.flatnonzero((bonds[:, 0] == i) & (bonds[:, 1] == j))
    state = "no bond" if len(hit) == 0 else ("an intact bond" if sim.intact[hit[0]] else "a broken bond")
    gap = np.hypot(*(sim.x[j] - sim.x[i])) - sim.radius[i] - sim.radius[j]
    share = np.cumsum(into[order]) / total
    lines = [f"outflow at the end {total:.3g} m3/s (injection {pore.well.rate:.3g}): the largest pipe carries "
             f"{into[top] / total:.1%} ({int(np.searchsorted(share, 0.9)) + 1} pipe(s) carry 90 %), aperture "
             f"{1e6 * net.aperture[top]:.0f} um (gap {1e6 * gap:.0f} um), {state}, at "
             f"({sim.x[[i, j]].mean(axis=0)[0]:.1f}, {sim.x[[i, j]].mean(axis=0)[1]:.1f}) m, "
             f"from {max(p[u[top]], p[v[top]]) / 1e6:.2f} to {p0 / 1e6:.2f} MPa"]
    high = p > p0 + 0.5 * (pore.well_pressure - p0)
    xy = net.nodes[high]
    cracks = sim.cracks()["position"]
    if len(cracks) and len(xy):
        lines.append(f"pores above half the well's overpressure span x {xy[:, 0].min():.1f}-{xy[:, 0].max():.1f}, "
                     f"y {xy[:, 1].min():.1f}-{xy[:, 1].max():.1f} m; the cracks x {cracks[:, 0].min():.1f}-"
                     f"{cracks[:, 0].max():.1f}, y {cracks[:, 1].min():.1f}-{cracks[:, 1].max():.1f} m; walls at "
                     f"x {sim.wall_point[0, 0]:.1f}, {sim.wall_point[1, 0]:.1f}, y {sim.wall_point[2, 1]:.1f}, "
                     f"{sim.wall_point[3, 1]:.1f} m")
    return lines


def verdict(rows, s2) -> list[str]:
    """What the records say stops the fracture (see the module docstring)."""
    cracks = np.array([r["cracks"] for r in rows])
    if cracks[-1] == 0:
        return ["no cracks: nothing to stop"]
    last = int(np.flatnonzero(cracks == cracks[-1])[0])  # record of the last crack
    end = rows[-1]
    at = rows[last]
    lines = [f"last crack by t = {at['time']:.0f} s ({cracks[-1]} cracks), run to {end['time']:.0f} s; tips "
             f"{end['tip_distance'][0]:.1f} and {end['tip_distance'][1]:.1f} m from the well in a "
             f"{end['box'][0]:.0f} m x {end['box'][1]:.0f} m box, its nearest crack {end['clearance']:.1f} m "
             f"({end['clearance'] / end['mean_diameter']:.1f} mean disc diameters) from the walls; the fracture "
             f"{'reaches' if end['reaches_boundary'] else 'does not reach'} a boundary domain"]
    for label, r in (("at the last crack", at), ("at the end", end)):
        inj = max(r["injected"], 1e-300)
        lines.append(f"{label}: of {r['injected']:.2f} m3 injected, fracture {r['fracture'] / inj:.0%}, "
                     f"matrix {r['matrix'] / inj:.0%}, out {r['out'] / inj:.0%} (exchange at rebuilds "
                     f"{r['exchange'] / inj:.0%}); tip net pressure {(r['tip_pressure'] - r['tip_normal_stress']) / 1e6:.2f} MPa, "
                     f"well - s2 {(r['well_pressure'] - s2) / 1e6:.2f} MPa; box +{r['d_box_volume']:.3f} m3 "
                     f"against open cracks {r['v_open']:.3f} m3")
    after = [r for r in rows[last:]]
    rate_in = (end["injected"] - at["injected"])
    if rate_in > 0:
        lines.append("after the last crack, of what is injected: "
                     f"fracture {(end['fracture'] - at['fracture']) / rate_in:.0%}, "
                     f"matrix {(end['matrix'] - at['matrix']) / rate_in:.0%}, "
                     f"out {(end['out'] - at['out']) / rate_in:.0%}; "
                     f"well pressure {min(r['well_pressure'] for r in after) / 1e6:.2f}-"
                     f"{max(r['well_pressure'] for r in after) / 1e6:.2f} MPa")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--discs", type=int, default=None, help="about this many discs (base: the paper's radii)")
    parser.add_argument("--time", type=float, default=None, help="field injection time, s")
    parser.add_argument("--records", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None, help="write the rows to this JSON file")
    parser.add_argument("--bonded-tension", choices=BONDED_TENSION, default=None,
                        help="aperture of an intact bond in tension (default: COAL_PIPES')")
    args = parser.parse_args(argv)
    case = dict(CASES[args.case])
    if args.discs is not None:
        case["n"] = args.discs
    if args.time is not None:
        case["time"] = args.time
    from dem.lab.injection import COAL_PIPES

    pipes = COAL_PIPES if args.bonded_tension is None else replace(COAL_PIPES, bonded_tension=args.bonded_tension)
    recorder = Recorder(case["s1"], case["s2"], pipes.a0)
    cpu, wall = time.process_time(), time.perf_counter()
    print(HEADER)
    result = injection_test("coal", size=case["size"], n=case["n"], s1=case["s1"], s2=case["s2"],
                            pore_pressure=case["pore_pressure"], tensile_strength=case["tensile_strength"],
                            rate=case["rate"] / 3600.0, injection_time=case["time"], seed=args.seed,
                            records=args.records, monitor=recorder, keep=True, pipes=pipes)
    lines = verdict(recorder.rows, case["s2"]) + outflow_pipes(result.fluid)
    print(f"{args.case} (intact bonds in tension: {pipes.bonded_tension}): {result.counts['n_discs']} discs, Pb {result.breakdown_pressure / 1e6:.2f} MPa at "
          f"{result.breakdown_time:.1f} s, half-length {result.fracture_half_length:.1f} m, {result.n_cracks} cracks, "
          f"ledger {result.fluid_mass_error:.1e}, beta {result.fluid_stiffness_scale:.1f}")
    for line in lines:
        print("  " + line)
    print(f"  CPU {time.process_time() - cpu:.0f} s, wall {time.perf_counter() - wall:.0f} s, load {os.getloadavg()}")
    if args.out:
        with open(args.out, "w") as f:
            json.dump(dict(case=args.case, args=vars(args), rows=recorder.rows, verdict=lines,
                           breakdown_pressure=result.breakdown_pressure), f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
