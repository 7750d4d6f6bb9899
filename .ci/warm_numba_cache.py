"""Compile the costliest numba kernels of dem and fracnet into numba's on-disk cache.

    python .ci/warm_numba_cache.py WHERE

A fresh clone has no numba cache (``cache=True`` writes it into ``__pycache__`` next to
the sources).  The first test that steps a dem ``Simulation`` then compiles
``dem.simulation._run`` (about 170 CPU s on the CI machine, 0.2 s once cached), and the
first that builds a Voronoi network compiles ``fracnet.delaunay``'s kernels.  Under
pytest-xdist every worker that reaches them first compiles them itself, at the same
time as the others; the same for the multifrontal Cholesky (``fracnet.multifrontal``)
and its compiled geometric ordering (``fracnet.ordering_kernels``).  ``.ci/run`` calls
this script once, before README's test command: each kernel is compiled once, and the
workers (and the tutorials' subprocesses) load it from the cache.

The compiles run in two processes, side by side, on the two cores CI has.  Most of
``_run``'s compile is its callees, each cached on its own and found in the cache when
``_run`` is compiled: the threaded disc pass (about 80 CPU s, its two passes), the
one-thread pass (23 CPU s) and the rebuild (22 CPU s).  One process compiles the
threaded pass, the other the one-thread pass and the rebuild, then fracnet's kernels
(about 77 CPU s); once the other's dem part is in the cache, the first compiles
``_run`` itself, which then loads its callees.  Measured in a fresh clone (CPU s, 2
cores, load 3-5): dem 169 and fracnet 77 in one process each, the longer 169; split,
92 (threaded pass) + 35 (``_run``) in one, 67 + 57 (fracnet) in the other, the longer
127.

``WHERE`` is put first on ``sys.path``: ``.`` warms the repository's copy, the one
``python -m pytest`` imports and the one the tutorials' tests hand their subprocesses
(``PYTHONPATH``); another folder warms the copy found from there.  numba keys its
cache by the source file's path, so each copy compiles its own.  Nothing is checked
here; the tests check.
"""

import multiprocessing
import sys
import time


def _one_disc():
    from dem import LinearContact, Simulation

    return Simulation([[0.0, 0.0]], [1e-3], LinearContact(1e6, 1e6))


def warm_dem_pass(threaded: bool):
    """One form of the disc pass (its sweep and its heads pass), on the argument types
    ``_run`` hands it, so that ``_run``'s compile finds it in the cache."""
    import numpy as np

    from dem import simulation as s

    sim = _one_disc()
    discs, verlet, walls, law, setting, _, _, _ = sim._kernel_state()
    inbox = sim._inbox_of_list()
    blocks = (len(sim.x) + s.BLOCK - 1) // s.BLOCK
    root = s._damping_roots(verlet.start, verlet.neighbour, discs.inv_mass, law.beta)
    wall_start, wall_item = s._wall_candidates(discs.x, discs.radius, discs.inv_mass, verlet.skin, walls)
    candidates = (wall_start, wall_item, np.zeros((wall_item.shape[0], 2)))
    kernel = s._disc_pass_threads if threaded else s._disc_pass_serial
    s._both_passes(kernel, 1, discs, verlet, law, setting, root, inbox, np.zeros((0, 2)), np.zeros(0), candidates,
                   walls, np.zeros((blocks, s.N_BLOCK_TERMS)), np.zeros(blocks))
    if not threaded:
        s._run_rebuild(False, discs.x, discs.radius, discs.inv_mass, verlet, law.beta, walls)


def warm_dem():
    """``_run`` and the rest of a run (its callees load from the cache if there)."""
    _one_disc().run(1)


def warm_fracnet():
    import numpy as np
    import scipy.sparse as sp

    from fracnet import voronoi_joints
    from fracnet.direct import factorize

    voronoi_joints(1.0, 1.0, blocks=50, seed=0)
    # The multifrontal backend with coordinates: its factorisation, back-solve and
    # compiled ordering.  Any system compiles what every call loads: the backend passes
    # the kernels int32 indices (int64 only from 2**31 entries on, which no test
    # reaches; fracnet.numba_start.kernel_indices) and float64 values.
    n = 30
    T = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    A = (sp.kron(sp.eye(n), T) + sp.kron(T, sp.eye(n))).tocsr()
    xy = np.array([(i, j) for i in range(n) for j in range(n)], dtype=float)
    factorize(A, "multifrontal", coordinates=xy).solve(np.ones(n * n))


def _timed(label, warm, *args):
    start = time.process_time()
    warm(*args)
    print(f"numba cache, {label}: {time.process_time() - start:.1f} CPU s", flush=True)


def _second_process(where, dem_part_done):
    sys.path.insert(0, where)
    _timed("dem one-thread pass and rebuild", warm_dem_pass, False)
    dem_part_done.set()
    _timed("fracnet", warm_fracnet)


if __name__ == "__main__":
    where = sys.argv[1]
    sys.path.insert(0, where)
    # spawn: a fresh interpreter, nothing compiled inherited (fork would copy this one).
    context = multiprocessing.get_context("spawn")
    dem_part_done = context.Event()
    other = context.Process(target=_second_process, args=(where, dem_part_done))
    other.start()
    _timed("dem threaded pass", warm_dem_pass, True)
    while not dem_part_done.wait(1.0) and other.is_alive():
        pass  # (if the other process failed, _run compiles the rest itself)
    _timed("dem run", warm_dem)
    other.join()
    import dem

    where_warmed = dem.__file__.rsplit('/', 2)[0]
    if other.exitcode == 0:
        print(f"numba cache of {where_warmed}: warmed")
    else:
        print(f"numba cache of {where_warmed}: NOT warmed: the second process (dem's one-thread pass and "
              f"rebuild, then fracnet) failed with exit code {other.exitcode}", file=sys.stderr)
    sys.exit(other.exitcode)
