"""The standard granular benchmark: a settled bed of discs under gravity in a box.

Physics (fixed, so that codes can be compared): unit-thickness discs of density 2650,
linear contacts k_n = k_s = 1e6 N/m, friction 0.5 with discs and walls, viscous damping
ratio 0.3 (normal and tangential, for the pair's effective mass), gravity 9.81 along -y,
walls at x = 0, x = W, y = 0, y = H, dt = 0.2 sqrt(m_min / k_n), skin 0.5 r_min.
"""

from __future__ import annotations

import time
import zipfile
from pathlib import Path

import numpy as np

from .contact import LinearContact
from .simulation import Simulation, Walls

__all__ = ["STANDARD_PACKING", "read_packing", "write_packing", "tile_packing", "granular_benchmark"]

#: The settled bed of 10,000 discs of the standard benchmark, shipped with the package:
#: radii uniform in [0.50, 0.83] mm, box 0.1349663 m wide, top wall at 0.2 m, settled
#: under gravity with the benchmark's own physics (about 3.4 contacts per disc).
STANDARD_PACKING = Path(__file__).resolve().parent / "data" / "pack_10000.npz"


#: Memory per disc, bytes, of the granular benchmark (a tiled bed) and of a bonded
#: sample, used to refuse, before any work, a problem that cannot fit in memory.
#: Measured as the growth of the peak resident set from 10^4 to 10^6 discs (the standard
#: bed tiled, a few steps): 258 B per disc for the granular bed, 368 B for the bonded
#: sample (bonds, crack log); rounded up for the genesis run that packs a bonded sample
#: first, and for other numpy/numba versions.
GRANULAR_BYTES_PER_DISC = 400
BONDED_BYTES_PER_DISC = 1000


def _require_memory(discs: float, bytes_per_disc: float, what: str, hint: str) -> None:
    from fracrock.commandline import require_memory

    require_memory(discs * bytes_per_disc, f"{what} of about {discs:,.0f} discs", hint)


def read_packing(path=STANDARD_PACKING):
    """``(width, height, x (n, 2), r (n,))`` in m, from a packing file.

    Either ``.npz`` with ``width``, ``height``, ``position`` and ``radius`` (as the
    bundled :data:`STANDARD_PACKING`), or text: first line ``# W H``, then ``x y r``
    per disc.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"packing file {str(path)!r} does not exist")
    if path.suffix == ".npz":
        what = "a .npz archive of the arrays width, height, position, radius"
        try:
            data = np.load(path, allow_pickle=False)  # never unpickle (run code from) a data file
        except (ValueError, OSError, EOFError, zipfile.BadZipFile):
            raise ValueError(f"{path.name}: not a packing ({what})") from None
        if isinstance(data, np.ndarray):
            raise ValueError(f"{path.name}: one numpy array, not a packing ({what})")
        with data:
            missing = [k for k in ("width", "height", "position", "radius") if k not in data]
            if missing:
                raise ValueError(f"{path.name}: not a packing, it lacks the array(s) {missing} ({what})")
            try:
                width, height = float(data["width"]), float(data["height"])
                return width, height, np.array(data["position"], dtype=float), np.array(data["radius"], dtype=float)
            except (ValueError, TypeError, OSError, EOFError, zipfile.BadZipFile) as error:
                raise ValueError(f"{path.name}: cannot read the packing's arrays: {error}") from None
    with open(path) as f:
        header = f.readline().split()
    if len(header) != 3 or header[0] != "#":
        raise ValueError(f"{path.name}: the first line must be '# W H', got {' '.join(header)!r}")
    width, height = float(header[1]), float(header[2])
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[1] != 3:
        raise ValueError(f"{path.name}: every disc line must be 'x y r'")
    return width, height, data[:, :2].copy(), data[:, 2].copy()


def write_packing(path, width: float, height: float, x, r) -> None:
    """Write a packing as text (``# W H``, then ``x y r`` per disc, m), the format the
    LIGGGHTS peer deck in ``benchmarks/liggghts`` reads."""
    with open(path, "w") as f:
        f.write(f"# {float(width)!r} {float(height)!r}\n")  # plain numbers, also for numpy scalars
        np.savetxt(f, np.column_stack([x, r]), fmt="%.9e")


def tile_packing(width, x, r, copies: int):
    """``copies`` beds side by side, every second one mirrored in x (dense seams)."""
    if not (int(copies) == copies and copies >= 1):
        raise ValueError(f"copies must be a whole number >= 1, got {copies}")
    _require_memory(len(r) * copies, GRANULAR_BYTES_PER_DISC, "a granular bed", "use fewer copies (--tile)")
    xs, rs = [], []
    for k in range(copies):
        xk = x.copy()
        if k % 2 == 1:
            xk[:, 0] = width - xk[:, 0]
        xk[:, 0] += k * width
        xs.append(xk)
        rs.append(r)
    return copies * width, np.vstack(xs), np.concatenate(rs)


def granular_benchmark(packing=STANDARD_PACKING, steps: int = 1000, copies: int = 1, threads: int | None = None) -> dict:
    """Run the benchmark; returns the JSON fields of ``python -m dem bench granular``.

    ``threads``: kernel threads (default all of numba's).  ``state_checksum`` is the
    SHA-256 of the final positions' bytes: the same for any thread count.
    """
    import hashlib

    from .simulation import set_threads

    threads = set_threads(threads)
    width, height, x, r = read_packing(packing)
    if copies > 1:
        width, x, r = tile_packing(width, x, r, copies)
    contact = LinearContact(1e6, 1e6, friction=0.5, damping_ratio=0.3)
    mass_min = 2650.0 * np.pi * r.min() ** 2
    dt = 0.2 * np.sqrt(mass_min / contact.normal_stiffness)
    # JIT compile (cached on disk after the first process) on a tiny copy of the problem.
    t0 = time.perf_counter()
    Simulation(x[:50], r[:50], contact, dt=dt, walls=Walls.box(width, height), gravity=(0, -9.81)).run(2)
    compile_s = time.perf_counter() - t0
    sim = Simulation(x, r, contact, dt=dt, walls=Walls.box(width, height), gravity=(0.0, -9.81),
                     skin=0.5 * r.min(), overlap_tolerance=0.5)
    wall, cpu = time.perf_counter(), time.process_time()
    sim.run(steps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    n = len(r)
    return dict(
        n=n,
        steps=steps,
        particle_steps_per_s=n * steps / wall,
        particle_steps_per_cpu_s=n * steps / cpu,
        contacts_per_particle=2.0 * sim.contacts() / n,  # each contact counts for both discs
        neighbour_rebuilds=sim.rebuilds,
        compile_s=compile_s,
        kinetic_energy=sim.kinetic_energy(),
        dt=dt,
        threads=threads,
        state_checksum=hashlib.sha256(sim.x.tobytes()).hexdigest(),
    )


def bonded_sample(n: int, seed: int = 0, platen_speed: float = 0.05):
    """The bonded benchmark's sample: about ``n`` discs of paper 2's coal (Table 2:
    density 1635, radii 0.5-0.83 mm, contact and bond modulus 2.4 GPa, ``k_n = E t``,
    ``k_n / k_s = 2.5``, friction 0.71, bond strengths 7 MPa), height twice its width,
    packed by :func:`dem.genesis.rectangular_sample` at 0.1 MPa, every contact bonded,
    the top and bottom platens closing at ``platen_speed`` (m/s, together).

    Returns ``(sim, bonds, sample)``.
    """
    from .bonds import ParallelBond
    from .genesis import rectangular_sample

    r_min, ratio, porosity = 0.5e-3, 1.66, 0.15
    mean_area = np.pi * r_min**2 * (1 + ratio + ratio**2) / 3
    width = np.sqrt(n * mean_area / (1 - porosity) / 2.0)
    contact = LinearContact(2.4e9, 2.4e9 / 2.5, friction=0.71, damping_ratio=0.0)
    sample = rectangular_sample(width, 2 * width, r_min, ratio, porosity, contact=contact, density=1635.0,
                                confining_stress=1e5, seed=seed, steps_per_stage=500)
    bond = ParallelBond(modulus=2.4e9, stiffness_ratio=2.5, tensile_strength=7e6, cohesion=7e6)
    sim = Simulation(sample.position, sample.radius, contact, density=1635.0, local_damping=0.7,
                     walls=Walls.box(sample.width, sample.height), bond=bond, overlap_tolerance=np.inf)
    bonds = sim.bond_contacts(gap=1e-3 * r_min)
    sim.wall_velocity[2] = [0.0, 0.5 * platen_speed]
    sim.wall_velocity[3] = [0.0, -0.5 * platen_speed]
    return sim, bonds, sample


def bonded_benchmark(n: int = 10_000, steps: int = 1000, seed: int = 0, platen_speed: float = 0.05) -> dict:
    """A bonded sample of about ``n`` discs under uniaxial compression, timed
    (:func:`bonded_sample`).  Genesis is not timed.
    """
    if not (int(n) == n and n >= 10):
        raise ValueError(f"n must be a whole number of at least 10 discs, got {n}")
    if not (int(steps) == steps and steps >= 1):
        raise ValueError(f"steps must be a whole number >= 1, got {steps}")
    if not (platen_speed > 0 and np.isfinite(platen_speed)):
        raise ValueError(f"platen_speed must be positive, got {float(platen_speed)!r} m/s")
    _require_memory(n, BONDED_BYTES_PER_DISC, "a bonded sample", "use a smaller --n")
    sim, bonds, sample = bonded_sample(n, seed, platen_speed)
    t0 = time.perf_counter()
    sim.run(2)  # compiled already by genesis; this call warms the bond kernel
    compile_s = time.perf_counter() - t0
    wall, cpu = time.perf_counter(), time.process_time()
    sim.run(steps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    count = len(sim.radius)
    return dict(
        n=count, steps=steps,
        particle_steps_per_s=count * steps / wall,
        particle_steps_per_cpu_s=count * steps / cpu,
        contacts_per_particle=2.0 * sim.contacts() / count,
        neighbour_rebuilds=sim.rebuilds,
        compile_s=compile_s,
        kinetic_energy=sim.kinetic_energy(),
        bonds=bonds,
        cracks=sim.n_cracks,
        porosity=sample.porosity,
        dt=sim.dt,
    )
