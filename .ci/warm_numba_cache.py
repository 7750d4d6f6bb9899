"""Compile the costliest numba kernels of one package into numba's on-disk cache.

    python .ci/warm_numba_cache.py dem|fracnet WHERE

A fresh clone has no numba cache (``cache=True`` writes it into ``__pycache__`` next to
the sources).  The first test that steps a dem ``Simulation`` then compiles
``dem.simulation._run`` (about 90 CPU s on the CI machine, 0.2 s once cached), and the
first that builds a Voronoi network compiles ``fracnet.delaunay``'s kernels.  Under
pytest-xdist every worker that reaches them first compiles them itself, at the same
time as the others; the same for the multifrontal Cholesky (``fracnet.multifrontal``,
20-37 CPU s to compile) and, where it is given coordinates, its compiled geometric
ordering (``fracnet.ordering_kernels.dissection_keys``, 6.5-10 CPU s more).  ``.ci/run``
calls this script once per package, the two side by side, before README's test
command: each kernel is compiled once, and the workers (and the tutorials'
subprocesses) load it from the cache.

``WHERE`` is put first on ``sys.path``: ``.`` warms the repository's copy, the one
``python -m pytest`` imports and the one the tutorials' tests hand their subprocesses
(``PYTHONPATH``); another folder warms the copy found from there.  numba keys its
cache by the source file's path, so each copy compiles its own.  Nothing is checked
here; the tests check.
"""

import sys
import time


def warm_dem():
    from dem import LinearContact, Simulation

    Simulation([[0.0, 0.0]], [1e-3], LinearContact(1e6, 1e6)).run(1)


def warm_fracnet():
    import numpy as np
    import scipy.sparse as sp

    from fracnet import voronoi_joints
    from fracnet.direct import factorize

    voronoi_joints(1.0, 1.0, blocks=50, seed=0)
    # The multifrontal backend with coordinates: its factorisation, back-solve and
    # compiled ordering.  Any system compiles what every call loads: the backend casts
    # indices to int64 and values to float64 before its compiled calls.
    n = 30
    T = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    A = (sp.kron(sp.eye(n), T) + sp.kron(T, sp.eye(n))).tocsr()
    xy = np.array([(i, j) for i in range(n) for j in range(n)], dtype=float)
    factorize(A, "multifrontal", coordinates=xy).solve(np.ones(n * n))


if __name__ == "__main__":
    package, where = sys.argv[1:3]
    sys.path.insert(0, where)
    start = time.process_time()
    dict(dem=warm_dem, fracnet=warm_fracnet)[package]()
    module = sys.modules[package]
    print(f"numba cache of {module.__file__.rsplit('/', 2)[0]}/{package}: {time.process_time() - start:.1f} CPU s")
