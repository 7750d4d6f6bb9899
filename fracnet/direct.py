"""Sparse direct factorisation of the flow matrix: ``factorize(A).solve(b)``.

The reduced flow matrix ``A`` (a graph Laplacian with its Dirichlet rows removed) is
symmetric positive definite, so it has a Cholesky-type factorisation
``P A P^T = L D L^T`` with ``L`` unit lower triangular and ``D`` diagonal and positive,
stable without pivoting.  The permutation ``P`` is a fill-reducing ordering; the work
goes into the entries of ``L`` that it creates ("fill-in").

Four backends; the default is the first of the first three that is installed
(CHOLMOD only from ``CHOLMOD_MIN_UNKNOWNS`` unknowns on), with the fourth in place of
qdldl on large regular graphs (below):

* ``"cholmod"`` (optional): CHOLMOD's *supernodal* Cholesky ``P A P^T = L L^T``, with
  AMD ordering or the geometric one below, through scikit-sparse.  A supernodal
  factorisation gathers columns of ``L`` with the same sparsity into dense blocks and
  works on them with BLAS-3, which the column-by-column codes below cannot.
  scikit-sparse has no self-contained wheel:
  it builds against the system's SuiteSparse (Debian/Ubuntu: ``apt-get install
  libsuitesparse-dev``, then ``pip install "scikit-sparse>=0.4.12,<0.5"``; 0.5 needs
  SuiteSparse 7).  Where it reports the matrix not positive definite (a pivot lost to
  rounding on a network of extreme conductance contrast) the factorisation falls back
  to qdldl, which needs no square roots.
* ``"qdldl"``: the QDLDL up-looking LDL^T factorisation of the OSQP
  project, with SuiteSparse's approximate minimum degree (AMD) ordering of ``A``
  itself, both inside the ``qdldl`` wheel.  It uses the symmetry: half the matrix,
  one triangle of the factor, no pivot search.  A large system
  (``QDLDL_SPATIAL_MIN_UNKNOWNS``) is factorised with its unknowns in the Morton order
  of their coordinates: AMD finds the same fill, and the factorisation, 25-35 % faster
  on the 1e6-edge DFNs, reads memory in order.  :func:`fracnet.solve` numbers the
  unknowns so in its assembly (``fracnet.solve._spatial_rows``) and then gives qdldl
  no coordinates; where ``factorize`` is given the coordinates, qdldl renumbers the
  system itself.
* ``"superlu"``: ``scipy.sparse.linalg.splu`` with its column ordering COLAMD, an LU
  factorisation that ignores the symmetry (what ``scipy.sparse.linalg.spsolve`` and
  OpenPNM's default solver run).  Used when neither of the others is installed, and
  in place of qdldl on large regular graphs, in the geometric ordering without
  pivoting (``SUPERLU_GEOMETRIC_MIN_UNKNOWNS``), where numba is missing.
* ``"multifrontal"``: the compiled multifrontal Cholesky of :mod:`fracnet.multifrontal`
  (numba for the index work, scipy's LAPACK and BLAS for the dense fronts; numba is a
  dependency of the package), in the geometric ordering.  A plain install's fastest
  backend on large regular graphs (``MULTIFRONTAL_MIN_UNKNOWNS``); elsewhere it needs
  AMD's ordering, which it does not have (see below).  Its first solve is checked
  against a singular matrix that its pivot test let through (``RESIDUAL_TOLERANCE``).

**The geometric ordering.**  Where ``factorize`` is given the unknowns' coordinates
and the graph is regular (``GEOMETRIC_MIN_REGULAR_FRACTION``: a dense DFN, a lattice,
Voronoi joints), CHOLMOD and SuperLU factorise ``A`` permuted by a geometric nested
dissection (:func:`fracnet.ordering.nested_dissection`) in that order, instead of
ordering it themselves.  On the dense 1e6-edge DFN AMD's analysis was the largest
phase of the whole solve; the geometric ordering costs a third of it, for 7 % more
fill and the same factorisation time (CHOLMOD, one thread, load 10-12, CPU s:
AMD analysis 0.62-0.75, factorisation 0.70-0.72, solve 0.07; geometric ordering
0.13-0.16 and 0.05 for permuting the matrix, analysis 0.10-0.11, factorisation 0.66-0.78,
solve 0.07; the ordering, then without vertex covers, measures 0.20-0.23 now, see
:mod:`fracnet.ordering`; fill 17.2e6 against 20.1e6 entries, 18.4e6 since the
separators are vertex covers of the cut edges, see :func:`fracnet.ordering._cover`,
with a numeric factorisation about 10 % faster).  On irregular DFNs (sparse,
power-law and lognormal lengths, two oriented sets) straight cuts are poor
separators and AMD stays: see ``GEOMETRIC_MIN_REGULAR_FRACTION``.  CHOLMOD's
supernode amalgamation (``nrelax``, ``zrelax``, which scikit-sparse does not expose)
was tried from C on the same matrix: 21e3 to 63e3 supernodes, the same factorisation
time; a METIS ordering (2.6 s of analysis) halves the flops, 1.3e9 against 2.9e9,
and was no faster either.

Measured on the reduced systems of ``fracnet.solve`` after its star-mesh elimination
(CPU seconds of factor + solve, one thread, two runs each on a loaded machine; the
qdldl and SuperLU rows of ``benchmarks/solver_settings.py`` time the same on the system
before that elimination):

============================  =========  =======  ========
network                       unknowns   qdldl    SuperLU
============================  =========  =======  ========
power-law DFN, 1e6 edges      2.95e5     0.7-0.9  1.4-1.7
Voronoi, 2e5 blocks           2.75e5     1.6-1.8  3.1-3.2
============================  =========  =======  ========

CHOLMOD against qdldl, same kind of measurement (load 8-11, one run each; analysis,
i.e. ordering and symbolic factorisation, + numeric factorisation + solve):

==================================  =========  ==================  =====
network                             unknowns   CHOLMOD supernodal  qdldl
==================================  =========  ==================  =====
dense DFN, 1e6 edges (no elim.)     4.88e5     0.74 + 0.67 + 0.07  2.5-3.4
 ... geometric ordering (above)     4.88e5     0.25 + 0.70 + 0.07  -
power-law DFN, 1e6 edges            2.95e5     0.34 + 0.24 + 0.03  0.94
constant sparse DFN, 1e6 edges      2.66e5     0.34 + 0.18 + 0.02  0.65
Voronoi, 1e6 blocks (no elim.)      1.92e6     3.16 + 5.18 + 0.27  -
 ... geometric ordering              1.92e6     1.19 + 3.57 + 0.25  -
==================================  =========  ==================  =====

(On the Voronoi system AMG-CG takes 4.4-4.6 s for setup and solve (fresh CLI
processes, load 4.5-5), the geometric CHOLMOD path 3.4-3.5 s for analysis,
factorisation and back-solve plus 0.8-0.9 s of ordering (the table's row, one run at
load 8-11, has 1.19 s for ordering and analysis together); the whole ``fracnet.solve``
5.06-5.25 CPU s direct against 5.46-5.66 AMG, and in one process 5.74 against 5.17: a
tie, at 1.38 GB of peak memory against 0.89 GB, so AMG stays there
(``benchmarks/solver_settings.py --regular``: the same tie, 0.97-1.11, from 2.4e5 to
1.9e6 unknowns).
Tried and slower: CHOLMOD with a METIS ordering, 2.5 s of analysis on the dense DFN
and 13 s on Voronoi, for 15-20 % less fill; ``cholespy``, a self-contained wheel of
CHOLMOD that is simplicial, not supernodal, 3.8-4.2 s on the dense DFN; CHOLMOD from
``cvxopt``'s wheel, 0.96 + 0.94 s there, plus 0.23 s of conversion.)

``cholespy`` 2.2.0 again, as a plain install's candidate (its wheels bundle CHOLMOD,
reference BLAS and METIS; cp311 and abi3 cp312+ for manylinux x86_64, macOS arm64 and
x86_64, Windows amd64, none for Linux aarch64; and they put METIS's ``lib/``, ``bin/``
and ``include/`` into site-packages).  Its constructor takes the matrix and nothing
else: no ordering, no supernodal switch (the project's source sets CHOLMOD's nested
dissection, METIS, and the simplicial factorisation); a matrix permuted by the geometric
ordering first is reordered by it, at the same cost (dense DFN, load 6: 9.4 against
9.6 s).  ``benchmarks/direct_backends.py``, the systems
``fracnet.solve`` factorises, CPU s of factorisation, one thread, load 5-7, two runs
interleaved: dense DFN (4.88e5 unknowns) cholespy 10.5-12.2 against SuperLU geometric
3.4-3.8 and qdldl 9.8-10.1; power-law DFN (2.95e5) 4.0-6.1 against qdldl 1.8-1.9;
two sets (2.95e5) 4.9-5.8 against qdldl 1.6-2.1; Voronoi, 1e6 blocks (1.92e6), one
run at load 7.6-8.4, 64.2 against SuperLU geometric 18.0 (AMG, what "auto" runs there,
takes less than that for the whole solve); a 400 x 400 lattice 3.7-3.9 against SuperLU
geometric 1.7-2.1.  It is not used.  Nor is SuperLU in single precision
refined in double (``superlu32`` there): on the dense DFN at load 7.5-7.9 its
factorisation took 2.5-3.0 s against 3.2-3.3, and its 6 refinements to 1e-10 of the
right-hand side 0.8 s against 0.13 s for one double-precision solve.  A
multifrontal Cholesky in numpy and scipy's LAPACK (``benchmarks/multifrontal_numpy.py``)
was 1.8-2.5x slower than SuperLU there.

**The compiled multifrontal backend** (:mod:`fracnet.multifrontal`) does the same with
its index maps and extend-add compiled by numba, and is what a plain install runs on
large regular graphs.  ``benchmarks/direct_backends.py --backends qdldl superlu
multifrontal --first-call``, dense DFN (4.88e5 unknowns), CPU s of ordering and
factorisation + back-solve, one thread, two runs interleaved, load 3.0-3.4:

============  ===========================  =============================================
backend       factorisation + solve        notes
============  ===========================  =============================================
qdldl         6.46-6.57 + 0.07-0.08        AMD
SuperLU       2.55-2.67 + 0.12-0.14        geometric ordering, no pivoting
multifrontal  1.15 + 0.10 (1.88 the first  geometric ordering 0.22 of it (in numpy:
              time in the process)         measured before the compiled ordering);
                                           20.0e6 entries stored, 78,972 supernodes,
                                           largest front 762
============  ===========================  =============================================

The first call in a process costs more: importing numba 0.27-0.32 s, and through
numba's dispatcher, setting up its compiler's registries at the first call of the
cached code 0.43-0.44 s (a fixed cost of numba's, whatever is called; then about 8 ms
per compiled function loaded from the cache, which is why the factorisation is one
compiled call, ``fracnet.multifrontal._cholesky``: first factorisation and solve of a
4 x 4 matrix in a fresh process 0.72-0.73 CPU s in all, against 0.76-0.80 with one call
per step, 3 interleaved pairs at load 6; the compiled ordering's first call adds 0.02).
The three kernels are now called through :func:`fracnet.numba_start.call`, which loads
their cached machine code without those registries (numba's runtime only; on the numba
versions that load was checked on, ``numba_start.CHECKED_NUMBA``): the first
factorisation and solve of a 30 x 30 grid with coordinates, numba's import included,
0.82-0.89 CPU s in a fresh process before, 0.51-0.63 after (4 interleaved pairs, load
3.6); in the dense DFN's CLI solve, numba's import 0.31, the three loads 0.13
(ordering: it also starts numba's runtime), 0.03 and 0.006.  With numba's cache empty
(a fresh install, once) the compilation takes 20-21 s, and the first factorisation
given coordinates compiles the ordering, :mod:`fracnet.ordering_kernels`, 6.5-10 s more
(measured again at load 3.3, two runs each, CPU s of a fresh process's first
factorisation and solve of a 40 x 40 grid: 36.4-36.6 without coordinates, 11.0-11.8
with them once the factorisation is cached, 42.4-46.6 with them from an empty cache;
a warm process 1.4 with them); all of it is cached for later processes
(``__pycache__``; ``.ci/warm_numba_cache.py`` fills it before the tests).  Of the warm
1.15 s (``benchmarks`` phase by phase, load 3): geometric ordering 0.22-0.26 with the
edges listed (in numpy, as measured then; compiled, as the backend runs it now,
0.13-0.16 + 0.02-0.04 for the edges: :mod:`fracnet.ordering`), elimination tree,
post-order and permutation 0.14-0.15, column counts 0.08, supernodes and their rows
0.12, numeric factorisation 0.59-0.65 (of which about 0.3 is assembly, extend-add and
moving updates, 0.2 the LAPACK/BLAS calls of the 102 fronts of 256 unknowns and more,
which hold 1.67e9 of the 2.41e9 flops).  On the irregular DFNs, in the geometric ordering
(AMD's would need an AMD code of our own) and warm, it factorises in about what qdldl
takes with
AMD minus a third (power-law 1e6 edges 0.9 against 1.44 s, two sets 1.0 against
1.56, sparse 0.68 against 0.83, lognormal 0.6 against 0.81, load 3), which numba's
first-call cost (0.85 s) eats in a fresh process: qdldl stays there.  Measured again
with the compiled ordering and the single entry point, warm, CPU s of ordering and
factorisation + back-solve of the eliminated systems, load 4-6, two runs: two sets
(2.95e5 unknowns) 0.71 + 0.08-0.09 against qdldl's 1.59-1.70 + 0.03; power law
(2.95e5) 0.60-0.66 + 0.06-0.07 against 1.52-1.54 + 0.03; lognormal (1.85e5)
0.39-0.40 + 0.04 against 0.80-0.88 + 0.02; sparse (2.66e5) 0.45-0.49 + 0.04-0.05
against 0.81-0.89 + 0.02.  End to end, fresh CLI processes with the multifrontal
backend in qdldl's place from 1e5 unknowns, in the geometric ordering, regular graph or
not (the "after" tree was the repository at commit 895111c with ``if backend in
("qdldl", "superlu") and coordinates is not None and n >= 100_000 and _imports("numba"):
return "multifrontal"`` added after ``n = A.shape[0]`` in :func:`geometric_backend`;
reproduced on one tree by ``benchmarks/fracnet_before_after.py TREE TREE FILES
--no-cholmod --repeats 3 --after-multifrontal-from 100000``; 3 interleaved pairs, CPU s
of ``fracnet.solve``, load 6.7): two sets 2.37-2.41 -> 2.28-2.31 (median ratio 0.96),
power law 2.21-2.42 -> 2.16-2.19 (0.97), lognormal 1.25-1.46 -> 1.55-1.56 (1.21), sparse
1.57-1.67 -> 1.89-1.95 (1.19): a gain of 3-4 % on two families, a loss of 20 % on the
other two, so "auto" keeps qdldl there.  Measured again with numba's quicker start
(:mod:`fracnet.numba_start`; same command, load 1.7-2.1): two sets 1.66-1.71 ->
1.72-1.81 (1.06), power law 1.58-1.77 -> 1.66-1.73 (1.02), lognormal 0.90-1.00 ->
1.19-1.25 (1.27), sparse 1.15-1.19 -> 1.46-1.52 (1.28): qdldl still stays.  On the Voronoi 1e6-block system (1.9e6
unknowns) ``--solver direct`` with it takes 8.5-8.8 s wall (9.0 CPU s for the whole
process, 1.63 GB) against AMG's 7.5-11.4 (8.0, 0.91 GB), load 3.4: AMG stays there.
"""

from __future__ import annotations

import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["BACKENDS", "available_backends", "default_backend", "geometric_backend", "factorize"]

#: The general backends first (fastest first), then ``"multifrontal"``, which the
#: default choice takes only in the geometric ordering (:func:`geometric_backend`).
BACKENDS = ("cholmod", "qdldl", "superlu", "multifrontal")


def _imports(module: str) -> bool:
    """Whether ``module`` imports here.  A module imported already is answered from
    ``sys.modules`` (where ``None`` marks one hidden on purpose, as on a plain install),
    without the import machinery: "auto" asks several times per solve.  numba is only
    looked for (``importlib.util.find_spec``), not imported: that takes 0.3 s, which
    the solves that do not use it should not pay.  So numba found may still not load
    :mod:`fracnet.multifrontal`; the multifrontal backend then falls back to SuperLU
    (:class:`_Multifrontal`)."""
    if module in sys.modules:
        return sys.modules[module] is not None
    if module == "numba":
        import importlib.util

        return importlib.util.find_spec(module) is not None
    try:
        __import__(module)
    except ImportError:
        return False
    return True


#: The package each backend needs.
_MODULES = {"cholmod": "sksparse.cholmod", "qdldl": "qdldl", "superlu": "scipy.sparse.linalg",
            "multifrontal": "numba"}


def available_backends() -> tuple:
    """The backends whose packages import here, in the order of :data:`BACKENDS`
    (``"superlu"`` always)."""
    return tuple(name for name in BACKENDS if _imports(_MODULES[name]))


#: Below this many unknowns the default backend is qdldl even where CHOLMOD is
#: installed: a small factor has no dense blocks for BLAS-3 to gain on, and loading
#: CHOLMOD's libraries costs more than it saves (measured, fresh CLI processes at load
#: 8-9, wall seconds of the solve: power-law DFN of 3.5e4 unknowns 0.14-0.17 with
#: qdldl, 0.19 with CHOLMOD; sparse DFN of 3.9e4, 0.20-0.24 and 0.23-0.34; in one
#: process, the library loaded, 0.07 and 0.08 CPU s.  From 2.66e5 unknowns on, the
#: smallest 1e6-edge system of the table above, it was faster; 2e5 lies between).
CHOLMOD_MIN_UNKNOWNS = 200_000


def geometric_min_unknowns() -> int:
    """From how many unknowns on a regular graph with coordinates is factorised in the
    geometric ordering where CHOLMOD is not installed: the smaller of
    ``SUPERLU_GEOMETRIC_MIN_UNKNOWNS`` (SuperLU) and, where numba is installed,
    ``MULTIFRONTAL_MIN_UNKNOWNS`` (the multifrontal backend)."""
    if _imports("numba"):
        return min(MULTIFRONTAL_MIN_UNKNOWNS, SUPERLU_GEOMETRIC_MIN_UNKNOWNS)
    return SUPERLU_GEOMETRIC_MIN_UNKNOWNS


def geometric_backend(backend: str, A, coordinates=None, regular: bool | None = None) -> str:
    """``backend``, or in its place, where it is ``"qdldl"`` or ``"superlu"`` (no
    CHOLMOD) and the graph is regular (``GEOMETRIC_MIN_REGULAR_FRACTION``) with its
    ``coordinates`` given, the backend measured faster in the geometric ordering:
    ``"multifrontal"`` from ``MULTIFRONTAL_MIN_UNKNOWNS`` unknowns on where numba is
    installed, else ``"superlu"`` from ``SUPERLU_GEOMETRIC_MIN_UNKNOWNS`` on.
    ``regular``: whether ``A`` is regular (:func:`is_regular`), where the caller knows
    it already."""
    n = A.shape[0]
    if (backend in ("qdldl", "superlu") and coordinates is not None and n >= geometric_min_unknowns()
            and (is_regular(A) if regular is None else regular)):
        if n >= MULTIFRONTAL_MIN_UNKNOWNS and _imports("numba"):
            return "multifrontal"
        if n >= SUPERLU_GEOMETRIC_MIN_UNKNOWNS:
            return "superlu"
    return backend


def default_backend(n: int | None = None) -> str:
    """The first of :data:`BACKENDS` that is installed: ``"cholmod"`` when
    scikit-sparse imports (and the system has at least ``CHOLMOD_MIN_UNKNOWNS``
    unknowns, where ``n`` is given), else ``"qdldl"`` when qdldl does, else
    ``"superlu"``."""
    if n is not None and n < CHOLMOD_MIN_UNKNOWNS:
        return "qdldl" if _imports("qdldl") else "superlu"
    return next(name for name in available_backends() if name != "multifrontal")


def _geometric_permutation(A: sp.csr_matrix, coordinates, regular: bool | None = None):
    """``(perm, P A P^T as CSC)`` in the geometric nested dissection
    (:func:`fracnet.ordering.nested_dissection`) where the unknowns' ``coordinates``
    are given and the graph is regular (``GEOMETRIC_MIN_REGULAR_FRACTION``; ``regular``
    where known already), else ``(None, None)``: the backend then orders the matrix
    itself."""
    if coordinates is None or not (is_regular(A) if regular is None else regular):
        return None, None
    from .ordering import nested_dissection

    perm = nested_dissection(coordinates, _upper_edges(A))
    return perm, _symmetric_permutation(A, perm)


def _solve_permuted(solve, b: np.ndarray, perm) -> np.ndarray:
    """``A^-1 b`` from ``solve``, the solver of ``P A P^T`` (``perm``: P's order; None: no
    permutation)."""
    b = np.ascontiguousarray(b, dtype=float)
    if perm is None:
        return np.asarray(solve(b)).ravel()
    x = np.empty_like(b)
    x[perm] = np.asarray(solve(np.ascontiguousarray(b[perm]))).ravel()
    return x


class _SuperLU:
    """SuperLU's LU with COLAMD, behind the same ``.solve(b)`` as qdldl's solver; with
    the geometric ordering where the unknowns' coordinates are given and the graph is
    regular (as for CHOLMOD)."""

    def __init__(self, A: sp.csr_matrix, coordinates=None, regular=None):
        self.ordering = "colamd"
        self._perm, csc = _geometric_permutation(A, coordinates, regular)
        if self._perm is not None:
            csc.sort_indices()
            # The matrix is symmetric positive definite: no pivoting is needed, so the
            # ordering stays the one given, and the factor is that of a Cholesky.
            self._lu = spla.splu(csc, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                                 options=dict(SymmetricMode=True))
            self.ordering = "geometric"
            return
        # A is symmetric: its CSR arrays are its CSC arrays, no conversion needed.
        csc = sp.csc_matrix((A.data, A.indices, A.indptr), shape=A.shape)
        # COLAMD (SuperLU's default) measured faster than minimum degree on A^T + A in
        # symmetric mode on both Voronoi and DFN graphs (benchmarks/solver_settings.py).
        self._lu = spla.splu(csc, permc_spec="COLAMD")

    def solve(self, b: np.ndarray) -> np.ndarray:
        return _solve_permuted(self._lu.solve, b, self._perm)


#: The geometric ordering is used where at least this fraction of the unknowns have
#: the same number of neighbours: a regular mesh of crossings (a dense DFN: 92 % of
#: its nodes have 4 neighbours; a lattice) or of joint triple points (Voronoi: 96 %
#: have 3).  There a straight cut is about as small a separator as any.  A DFN with
#: many fracture tips, T-junctions and chains (sparse, power-law, lognormal lengths,
#: two oriented sets: 40-53 % of the nodes of the most common degree, once the sparse
#: nodes are eliminated) has much smaller separators where the graph is thin, which
#: AMD's local choices find and straight cuts do not: there the geometric ordering
#: gave 1.6-1.9x AMD's fill and 4-6x its flops, and the factorisation was no faster
#: overall (CHOLMOD, one thread, load 11: power-law DFN 0.67 s both ways, 2 sets
#: 0.79-0.93 against 0.74-0.77, sparse 0.53-0.55 against 0.52-0.56).
GEOMETRIC_MIN_REGULAR_FRACTION = 0.8


#: Without CHOLMOD, a regular system of at least this many unknowns is factorised by
#: SuperLU in the geometric ordering rather than by qdldl with AMD (both without
#: pivoting, the matrix being symmetric positive definite).  Measured, CPU s of
#: factorisation + solve, one thread, load 10, 2 runs each, qdldl / SuperLU
#: geometric: dense DFN 3.1e4 unknowns 0.06-0.08 / 0.09-0.10; 1.2e5 0.38-0.39 /
#: 0.42-0.44; lattice 200 x 200 (4.0e4) 0.08-0.10 / 0.14; 400 x 400 (1.6e5)
#: 0.85-0.86 / 0.75-0.80; the whole solve of the dense 1e6-edge DFN (4.9e5) 3.83-4.00
#: / 2.49-2.50.
SUPERLU_GEOMETRIC_MIN_UNKNOWNS = 150_000

#: Without CHOLMOD, a regular system of at least this many unknowns is factorised by
#: the multifrontal backend in the geometric ordering where numba is installed (in
#: place of SuperLU, which factorises it where numba is not).  Why from there: a
#: process that has not used numba yet pays about 0.85 CPU s to import it (0.32) and
#: to set up its compiler's registries at the first call of the cached code (0.55),
#: whatever the size; the factorisation itself is 2-2.5x faster than SuperLU's.
#: Measured in fresh CLI processes (``benchmarks/fracnet_before_after.py``, main
#: against this backend, 3 interleaved pairs, CPU s of ``fracnet.solve``, load
#: 3.5-4): lattice with lognormal apertures (s = 1) 400 x 400 (1.6e5 unknowns)
#: 1.37-1.41 -> 1.36-1.50 (a tie, median ratio 1.05), 550 x 550 (3.0e5) 2.72-2.79 ->
#: 1.98-2.00 (0.72); dense 1e6-edge DFN (4.9e5) 3.30-3.86 -> 2.56-2.88 (0.78).
#: Measured again once numba's start cost less (:mod:`fracnet.numba_start`: 0.45 CPU s
#: instead of 0.85), the multifrontal backend from 5e4 unknowns on (``fracnet_before_after.py
#: TREE TREE FILES --no-cholmod --repeats 3 --after-multifrontal-from 50000``, 3
#: interleaved pairs, load 1.8-2.1, CPU s of ``fracnet.solve``, median ratio): lattice,
#: lognormal apertures (s = 1), 250 x 250 (6.2e4 unknowns) 0.48-0.66 -> 0.65 (1.17), 330
#: x 330 (1.1e5) 1.11-1.38 -> 0.79-0.83 (0.72), 400 x 400 (1.6e5) 1.17-1.21 -> 0.96-0.99
#: (0.81); dense DFN, 48 crossings per trace, 1.3e5 nodes 0.65-0.87 -> 0.77-0.78 (0.97);
#: Voronoi joints, 6e4 blocks (1.2e5 nodes) 0.63-0.73 -> 0.78 (1.17), 9e4 blocks (1.7e5)
#: 0.83-0.85 -> 0.90-0.92 (1.07).  A gain on lattices from 1e5 unknowns, a tie on the
#: dense DFN, a loss on Voronoi joints (3 neighbours per node, not 4): no one lower
#: threshold holds across the regular graphs, so it stays.
MULTIFRONTAL_MIN_UNKNOWNS = 200_000


def common_degree_fraction(degree) -> float:
    """Fraction of the nodes whose number of neighbours ``degree`` is the most common
    one (0 for no nodes): how regular a graph is."""
    degree = np.asarray(degree)
    return float(np.bincount(degree).max() / len(degree)) if len(degree) else 0.0


def regular_fraction(A) -> float:
    """Fraction of the rows of ``A`` (a graph Laplacian, diagonal stored) with the most
    common number of off-diagonal entries, i.e. of neighbours."""
    return common_degree_fraction(np.diff(sp.csr_matrix(A).indptr) - 1)


def is_regular(A) -> bool:
    """Whether the graph of ``A`` is regular enough for the geometric ordering:
    ``regular_fraction(A) >= GEOMETRIC_MIN_REGULAR_FRACTION``."""
    return regular_fraction(A) >= GEOMETRIC_MIN_REGULAR_FRACTION


def _symmetric_permutation(A: sp.csr_matrix, perm: np.ndarray) -> sp.csc_matrix:
    """``B = A[perm][:, perm]`` of a symmetric CSR ``A``, returned as CSC (the same
    arrays, by symmetry), with its column indices unsorted within each column.

    Row ``i`` of ``B`` is row ``perm[i]`` of ``A`` with every column ``j`` renamed
    ``inv[j]``: one gather of ``A``'s arrays, no sort (CHOLMOD accepts unsorted
    columns; scipy's two fancy-indexing passes took 0.07 s against 0.05 s here on the
    dense DFN's 2.4e6 entries).
    """
    n = A.shape[0]
    itype = A.indices.dtype
    inv = np.empty(n, dtype=itype)
    inv[perm] = np.arange(n, dtype=itype)
    lengths = np.diff(A.indptr)[perm]
    indptr = np.zeros(n + 1, dtype=A.indptr.dtype)
    np.cumsum(lengths, out=indptr[1:])
    source = np.repeat(A.indptr[perm] - indptr[:-1], lengths) + np.arange(indptr[-1], dtype=A.indptr.dtype)
    return sp.csc_matrix((A.data[source], inv[A.indices[source]], indptr), shape=A.shape)


def _upper_edges(A: sp.csr_matrix) -> np.ndarray:
    """The off-diagonal entries ``(i, j)``, ``i < j``, of a symmetric CSR matrix: the
    edges of its graph, each once."""
    rows = np.repeat(np.arange(A.shape[0], dtype=A.indices.dtype), np.diff(A.indptr))
    upper = A.indices > rows
    return np.column_stack([rows[upper], A.indices[upper]])


#: The first solve of the multifrontal backend is checked: where its relative residual
#: ``|A x - b| / |b|`` (2-norms) is above this, the factorisation is not trusted.  Why:
#: its pivot test is relative (``fracnet.multifrontal.PIVOT_TOLERANCE``) and
#: best-effort; rounding can leave a singular matrix's last pivot just above it, and
#: the backward error of such a solve stays at round-off (1e-17) while ``|x| ~ 1e15``.
#: The residual shows it: measured 5e-2 to 10 for 40 singular Laplacians with
#: lognormal weights (random right-hand sides; one in the matrix's range, summing to
#: zero, is solved to round-off, a solution up to a constant), against 1e-14 to 7e-10
#: on reduced lattice systems of lognormal apertures (60 x 60, s = 2 and 3; 150 x 150,
#: s = 2 and 3; those factorised without a lost pivot): this value lies between, a
#: factor of 1e3 above the worst of the latter.
RESIDUAL_TOLERANCE = 1e-6


class _Multifrontal:
    """The compiled multifrontal Cholesky of :mod:`fracnet.multifrontal` (numba and
    LAPACK), in the geometric nested dissection where the unknowns' ``coordinates``
    are given (regular graph or not: the caller chose it), else in scipy's reverse
    Cuthill-McKee order (a band: fine for small systems only).

    Falls back (``.backend`` then names the backend that factorised): to SuperLU, as
    where numba is missing, where ``fracnet.multifrontal`` does not import (numba
    present but unusable: an ``ImportError``, or a ``RuntimeError`` where numba finds
    no cache directory); to qdldl (or SuperLU) where a pivot is lost, as for CHOLMOD,
    or where the first solve's residual is above ``RESIDUAL_TOLERANCE``, which is
    checked at that solve (one product ``A x``; ``.backend`` may change there).  If
    the fallback's first solve misses it too, the matrix is singular (or too
    ill-conditioned for a double-precision solve): ``NotPositiveDefiniteError``."""

    def __init__(self, A: sp.csr_matrix, coordinates=None, regular=None):
        self.fell_back_to = None
        self._A = A
        self._checked = False  # whether a first solve has been checked
        try:
            from .multifrontal import MultifrontalCholesky, NotPositiveDefiniteError
        except (ImportError, RuntimeError):
            self.fell_back_to = "superlu"
            self._factor = _SuperLU(A, coordinates, regular)
            self.ordering = self._factor.ordering
            self._checked = True  # as the SuperLU backend: not checked
            return
        if coordinates is not None:
            from .ordering import matrix_nested_dissection

            # numba is loaded here anyway: the compiled kernel, which reads the graph
            # from A itself (the same permutation as nested_dissection of its edges).
            perm, self.ordering = matrix_nested_dissection(coordinates, A), "geometric"
        else:
            from scipy.sparse.csgraph import reverse_cuthill_mckee

            perm, self.ordering = reverse_cuthill_mckee(A, symmetric_mode=True), "rcm"
        try:
            self._factor = MultifrontalCholesky(A, perm)
        except NotPositiveDefiniteError:
            self._fall_back()

    def _fall_back(self):
        """Factorise with qdldl (SuperLU with COLAMD, which pivots, without it)."""
        self.fell_back_to = "qdldl" if _imports("qdldl") else "superlu"
        self._factor = _QDLDL(self._A) if self.fell_back_to == "qdldl" else _SuperLU(self._A)
        self.ordering = "amd" if self.fell_back_to == "qdldl" else "colamd"

    def solve(self, b: np.ndarray) -> np.ndarray:
        x = self._factor.solve(b)
        if self._checked:
            return x
        b = np.asarray(b, dtype=float)
        norm_b = np.linalg.norm(b)
        if norm_b == 0.0:  # x = 0 whatever the factor: check the next solve
            return x
        residual = np.linalg.norm(self._A @ x - b) / norm_b
        if residual <= RESIDUAL_TOLERANCE:  # also False for NaN
            self._checked = True
            return x
        missed = [f"{self.fell_back_to or 'multifrontal'} {residual:.1e}"]
        if self.fell_back_to is None:
            self._fall_back()
            self.backend = self.fell_back_to
            x = self._factor.solve(b)
            residual = np.linalg.norm(self._A @ x - b) / norm_b
            if residual <= RESIDUAL_TOLERANCE:
                self._checked = True
                return x
            missed.append(f"{self.fell_back_to} {residual:.1e}")
        from .multifrontal import NotPositiveDefiniteError

        raise NotPositiveDefiniteError(
            f"the matrix is singular or too ill-conditioned: the relative residual "
            f"|A x - b| / |b| of the solve is above RESIDUAL_TOLERANCE = "
            f"{RESIDUAL_TOLERANCE:g} ({', '.join(missed)})"
        )


class _CHOLMOD:
    """CHOLMOD's supernodal Cholesky (scikit-sparse), ordered by geometric nested
    dissection where the unknowns' coordinates are given and the graph is regular
    (``GEOMETRIC_MIN_REGULAR_FRACTION``), else by AMD; qdldl where CHOLMOD finds a
    non-positive pivot."""

    def __init__(self, A: sp.csr_matrix, coordinates=None, regular=None):
        from sksparse.cholmod import CholmodNotPositiveDefiniteError, cholesky

        self.fell_back_to = None  # the backend that factorised instead, if any
        self.ordering = "amd"
        # Geometric nested dissection (fracnet.ordering), passed to CHOLMOD as the
        # matrix permuted by it, analysed in its natural order.  Why: AMD's analysis
        # was the largest single phase of a dense DFN's solve (0.63-0.68 s of 1.4 s),
        # this ordering and the analysis of the permuted matrix take 0.2-0.3 s, and
        # the factorisation the same time (table above).
        self._perm, csc = _geometric_permutation(A, coordinates, regular)
        if self._perm is not None:
            ordering, self.ordering = "natural", "geometric"
        else:
            # A is symmetric: its CSR arrays are its CSC arrays; CHOLMOD reads the
            # lower triangle.  AMD, not CHOLMOD's default (which may try METIS): on
            # the dense 1e6-edge DFN a METIS ordering took 2.5 s against 0.6 s for
            # AMD's analysis, for a factorisation no faster.
            csc, ordering = sp.csc_matrix((A.data, A.indices, A.indptr), shape=A.shape), "amd"
        try:
            self._factor = cholesky(csc, mode="supernodal", ordering_method=ordering)
        except CholmodNotPositiveDefiniteError:
            self.fell_back_to = "qdldl" if _imports("qdldl") else "superlu"
            self._factor = _QDLDL(A) if self.fell_back_to == "qdldl" else _SuperLU(A)
            self._perm, self.ordering = None, "amd" if self.fell_back_to == "qdldl" else "colamd"

    def solve(self, b: np.ndarray) -> np.ndarray:
        if isinstance(self._factor, (_QDLDL, _SuperLU)):
            return self._factor.solve(b)
        return _solve_permuted(self._factor, b, self._perm)


class _Empty:
    """The 0 x 0 system (every unknown eliminated before the factorisation)."""

    def __init__(self, A):
        pass

    def solve(self, b: np.ndarray) -> np.ndarray:
        return np.zeros(0)


def _lower_triangle(A: sp.csr_matrix, no_duplicates: bool = False) -> sp.csr_matrix:
    """``scipy.sparse.tril(A)`` of a CSR matrix, sorted, as CSR.  Where ``A`` is in
    canonical form (sorted, no duplicates: what :func:`factorize` passes, the reduced
    flow matrix) its entries on and below the diagonal are kept in place, one mask and
    no conversion (``tril`` goes through coordinates and back: 0.042-0.047 against
    0.028 CPU s on the power-law 1e6-edge DFN's eliminated system, 2.9e5 unknowns); the
    same arrays.  ``no_duplicates``: ``A`` has no duplicate entries but its rows may be
    unsorted (a symmetric permutation of a canonical matrix): masked the same way, and
    the lower triangle's rows sorted afterwards (half the entries to sort)."""
    if not (A.has_canonical_format or no_duplicates):
        lower = sp.tril(A, format="csr")
        lower.sort_indices()
        return lower
    n = A.shape[0]
    keep = A.indices <= np.repeat(np.arange(n, dtype=A.indices.dtype), np.diff(A.indptr))
    kept_before = np.zeros(A.nnz + 1, dtype=A.indptr.dtype)  # entries kept before each
    np.cumsum(keep, out=kept_before[1:])
    lower = sp.csr_matrix((A.data[keep], A.indices[keep], kept_before[A.indptr]), shape=A.shape)
    if not A.has_canonical_format:
        lower.sort_indices()
    return lower


class _QDLDL:
    """qdldl's LDL^T with AMD ordering; it reads the upper triangle of ``A`` only.

    Where the unknowns' ``coordinates`` are given, ``A`` is first renumbered in the
    Morton order of its unknowns (:func:`spatial_order`), so that neighbours in the
    plane get nearby numbers.  :func:`fracnet.solve` gives none: it numbers the
    unknowns in that order in its assembly already (``fracnet.solve._spatial_rows``,
    before the elimination, which keeps the order), so this renumbering serves the
    other callers of :func:`factorize`.  AMD then orders the same graph to about the
    same fill, but breaks its many ties by those numbers, and the factorisation, which
    follows AMD's order, touches memory in order.  Measured on the eliminated systems
    of the 1e6-edge DFNs (CPU s of elimination, renumbering, factorisation and solve,
    one process, 3 interleaved repeats, load 3.2-5): power law (2.95e5 unknowns, fill
    2.66e6 -> 2.62e6 entries) 2.01-2.22 -> 1.38-1.69, of which 0.15-0.19 is the
    renumbering; two sets (2.95e5) 2.06-2.14 -> 1.42-1.54; lognormal (1.85e5)
    1.01-1.29 -> 0.77-0.90.  The same system in a random order took 1.77-2.40 s to
    factorise against 1.59-2.10 as numbered and 1.07-1.18 in Morton order.
    """

    def __init__(self, A: sp.csr_matrix, coordinates=None):
        import qdldl

        self._perm = None
        if coordinates is not None and A.shape[0] >= QDLDL_SPATIAL_MIN_UNKNOWNS:
            self._perm = spatial_order(coordinates)
            # P A P^T: its CSC arrays are its CSR arrays (symmetric), rows unsorted.
            if not A.has_canonical_format:  # duplicates summed before the gather
                A = A.copy()
                A.sum_duplicates()
            permuted = _symmetric_permutation(A, self._perm)
            A = sp.csr_matrix((permuted.data, permuted.indices, permuted.indptr), shape=A.shape)
        # The upper triangle in CSC is the lower triangle in CSR, transposed: for a
        # symmetric matrix that is the same entries, so one lower triangle serves.
        lower = _lower_triangle(A, no_duplicates=self._perm is not None)
        upper = sp.csc_matrix((lower.data, lower.indices, lower.indptr), shape=A.shape)
        self._solver = qdldl.Solver(upper, upper=True)

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=float)
        if self._perm is None:
            return np.asarray(self._solver.solve(b))
        x = np.empty_like(b)
        x[self._perm] = np.asarray(self._solver.solve(np.ascontiguousarray(b[self._perm])))
        return x


#: From this many unknowns on, qdldl is given the system renumbered in Morton order
#: where the coordinates are known (``_QDLDL``).  Below it the factor fits in the
#: processor's caches anyway and the renumbering only costs: measured, CPU ms of
#: factorisation and solve, median of 4-140 repeats in one process, DFN systems after
#: elimination, as numbered -> Morton: 1.4e3 unknowns 2.4 -> 3.8, 6.3e3 12.6 -> 15.1,
#: 2.4e4 35 -> 41, 2.7e4 49 -> 51, 5.1e4 225 -> 197 (and 25-30 % less from 1.9e5 on).
#: ``fracnet.solve._spatial_rows`` compares it with the unknowns before the
#: elimination instead (see there why that is acceptable).
QDLDL_SPATIAL_MIN_UNKNOWNS = 40_000


def spatial_order(coordinates) -> np.ndarray:
    """The unknowns in the Morton order of their ``coordinates`` (n, 2): the
    permutation that sorts them along a Z-shaped curve through the plane (the codes
    of :func:`fracnet.ordering.nested_dissection`, equalised coordinates), so that
    points close in the plane get close positions; ties keep their order.  No points:
    the empty permutation."""
    from .ordering import _morton_codes

    if len(coordinates) == 0:
        return np.zeros(0, dtype=np.intp)
    code, _ = _morton_codes(np.asarray(coordinates, dtype=float))
    return np.argsort(code, kind="stable")


def factorize(A, backend: str | None = None, coordinates=None, regular: bool | None = None):
    """Factorise the symmetric positive definite ``A`` once, for one or many solves.

    Parameters
    ----------
    A : sparse matrix, (n, n)
        Symmetric positive definite (the reduced flow matrix of :func:`fracnet.solve`,
        in any units: the factorisation is scale-free).  Only its symmetry and
        definiteness are relied on, not checked.
    backend : {"cholmod", "qdldl", "superlu", "multifrontal"}, optional
        Default: ``default_backend(n)`` for the ``n`` unknowns of ``A``, the
        multifrontal backend (or SuperLU without numba) in place of qdldl on large
        regular graphs with coordinates (:func:`geometric_backend`).  A backend that is
        not installed raises ``ValueError``.
    coordinates : (n, 2) array, optional
        Where the unknowns lie in the plane (m; the nodes of the network).  With the
        ``"cholmod"`` and ``"superlu"`` backends, on a regular graph
        (``GEOMETRIC_MIN_REGULAR_FRACTION``) they give the fill-reducing ordering,
        geometric nested dissection (:func:`fracnet.ordering.nested_dissection`), in
        place of AMD or COLAMD; the ``"multifrontal"`` backend orders by it on any
        graph (reverse Cuthill-McKee without coordinates, for small systems); qdldl
        orders by AMD whatever is given, but renumbers the unknowns in their Morton
        order first (:func:`spatial_order`: the same fill, a factorisation that
        touches memory in order, see ``_QDLDL``; :func:`fracnet.solve` numbers them
        so itself and gives qdldl none).
    regular : bool, optional
        :func:`is_regular` of ``A``, where the caller has it already (it is computed
        here otherwise, where ``coordinates`` are given).

    Returns
    -------
    object with ``.solve(b) -> x`` for a right-hand side ``b`` of shape ``(n,)``,
    ``.backend``, the name of the backend that factorised, and ``.ordering``, its
    fill-reducing ordering (``"geometric"``, ``"amd"``, ``"colamd"`` or ``"rcm"``).
    The multifrontal backend checks the residual of its first solve
    (``RESIDUAL_TOLERANCE``) and may fall back to qdldl there, changing both; a
    matrix found singular that way raises
    :class:`fracnet.multifrontal.NotPositiveDefiniteError` (a ``LinAlgError``).
    """
    if backend not in BACKENDS + (None,):
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend is not None and not _imports(_MODULES[backend]):  # that one only: loading CHOLMOD takes time
        raise ValueError(
            f"backend {backend!r} is not installed here; installed: {available_backends()}"
        )
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be a square matrix, got shape {A.shape}")
    A = sp.csr_matrix(A)
    A.sort_indices()
    if coordinates is not None:
        coordinates = np.asarray(coordinates, dtype=float)
        if coordinates.shape != (A.shape[0], 2):
            raise ValueError(
                f"coordinates must have shape ({A.shape[0]}, 2), one point per unknown, "
                f"got {coordinates.shape}"
            )
        if regular is None and backend != "qdldl":  # once, for backend and ordering both
            regular = is_regular(A)
    if backend is None:
        backend = geometric_backend(default_backend(A.shape[0]), A, coordinates, regular)
    if A.shape[0] == 0:
        factor = _Empty(A)
    elif backend == "qdldl":
        factor = _QDLDL(A, coordinates)
    else:
        factor = {"cholmod": _CHOLMOD, "superlu": _SuperLU, "multifrontal": _Multifrontal}[backend](
            A, coordinates, regular)
    factor.backend = getattr(factor, "fell_back_to", None) or backend
    if not hasattr(factor, "ordering"):
        factor.ordering = {"qdldl": "amd", "superlu": "colamd", "cholmod": "amd"}[backend]
    return factor
