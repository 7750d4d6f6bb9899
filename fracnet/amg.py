"""Smoothed-aggregation AMG for graph Laplacians, assembled from pyamg's parts.

``pyamg.smoothed_aggregation_solver`` is general (block systems, several near-null
vectors), and pays for it on a scalar graph Laplacian: its coarse operators come out as
BSR matrices with 1 x 1 blocks, whose Gauss-Seidel and de-duplication run 2-3 times
slower than on CSR, and its Jacobi prolongation smoother estimates a spectral radius by
power iteration.  For a graph Laplacian both are unnecessary:

* Gershgorin bounds the spectrum of ``D^-1 A`` by 2 (the diagonal is the sum of the
  off-diagonal magnitudes, or more at Dirichlet-reduced rows), so the smoother weight
  ``omega / rho`` needs no eigenvalue estimate;
* everything stays CSR.

Strength of connection and aggregation are pyamg's C++ kernels, called directly
(its Python wrapper of the strength also rescales every row, which aggregation does
not read); the smoothed prolongator is formed from ``A``'s own arrays (see
:func:`smoothed_prolongator`).  No numba here: a fresh process paid 1.2 s (load 15) to load
even a cached numba kernel, which is more than the kernels saved on a 1e6-edge
network.  The hierarchy is the textbook one (Vanek, Mandel, Brezina 1996): strength of
connection, standard aggregation, tentative prolongator from the constant vector,
one Jacobi smoothing step, Galerkin coarse operator ``R A P``.  pyamg's
``MultilevelSolver`` runs the cycles and its CG.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

__all__ = ["laplacian_sa_solver"]


def _canonical(M) -> sp.csr_matrix:
    """``M`` as CSR with sorted column indices and no duplicates."""
    M = sp.csr_matrix(M)
    M.sum_duplicates()  # also sorts the indices; a no-op on a canonical matrix
    return M


def _matmul(A: sp.csr_matrix, B: sp.csr_matrix) -> sp.csr_matrix:
    """``A @ B`` of two CSR matrices, without scipy's counting pass.

    scipy forms a sparse product in two passes over the same work: one that counts
    the entries of the result (``csr_matmat_maxnnz``), to allocate it, and one that
    computes them.  Here the result is allocated at an upper bound of its size instead,
    ``sum_k nnz(A[:, k]) nnz(B[k, :])``, read from the row lengths (memory that is
    not written is not touched: the unused tail costs no pages), and only the second
    pass runs: the same C++ kernel (``csr_matmat``), so the same entries in the same
    order, bit for bit.  Measured on the Voronoi 1e6-block system (1.9e6 unknowns),
    CPU s of the whole AMG setup in one process, 3 interleaved repeats at load 3-3.9:
    2.54-3.32 with scipy's products, 2.29-2.72 with these (under cProfile the counting
    pass took 0.77 s of 3.9).  Falls back to
    ``A @ B`` where scipy's kernel is not found (a private module of scipy's).
    """
    try:
        from scipy.sparse._sparsetools import csr_matmat
    except ImportError:
        return sp.csr_matrix(A @ B)
    m, n = A.shape[0], B.shape[1]
    bound = int(np.diff(B.indptr)[A.indices].sum())
    itype = np.int32 if max(bound, m, n, A.nnz, B.nnz) < 2**31 - 1 else np.int64
    indptr = np.empty(m + 1, dtype=itype)
    indices = np.empty(bound, dtype=itype)
    data = np.empty(bound, dtype=np.result_type(A.dtype, B.dtype))
    csr_matmat(m, n, A.indptr.astype(itype, copy=False), A.indices.astype(itype, copy=False), A.data,
               B.indptr.astype(itype, copy=False), B.indices.astype(itype, copy=False), B.data,
               indptr, indices, data)
    nnz = int(indptr[-1])
    # Shrunk in place (realloc: the tail goes back to the allocator, nothing is
    # copied), not sliced: scipy copies a view of less than half its base array out of
    # it at the next sum_duplicates (0.2 CPU s over the Voronoi 1e6-block hierarchy,
    # under cProfile), and a slice keeps the whole bound allocated until then.
    indices.resize(nnz, refcheck=False)
    data.resize(nnz, refcheck=False)
    return sp.csr_matrix((data, indices, indptr), shape=(m, n))


def diagonal_positions(M: sp.csr_matrix):
    """Where each row's diagonal entry sits in ``M.data`` (and ``M.indices``), or
    ``None`` unless ``M`` is canonical CSR (sorted rows, no duplicates: at most one
    diagonal entry per row) with a diagonal entry in every row.  Found once per level
    of :func:`laplacian_sa_solver` and read twice: by :func:`smoothed_prolongator` and
    by :func:`diagonal_first` (for :func:`v_cycle`)."""
    n = M.shape[0]
    if not M.has_canonical_format:
        return None
    rows = np.repeat(np.arange(n, dtype=M.indices.dtype), np.diff(M.indptr))
    diagonal = np.flatnonzero(M.indices == rows)  # in row order, at most one per row
    return diagonal if len(diagonal) == n else None


def smoothed_prolongator(A, aggregate, n_aggregates, B, weight, diagonal=None):
    """The smoothed-aggregation prolongator ``P = T - weight D^-1 A T``.

    ``T`` is the tentative prolongator of the near-null vector ``B`` (the constant on
    the finest level): ``T[i, J] = B_i / ||B_J||`` for node ``i`` in aggregate ``J =
    aggregate[i]``, ``B_J`` the part of ``B`` on ``J`` (what pyamg's
    ``fit_candidates`` computes for one candidate); a node with ``aggregate = -1``
    has an empty row.  ``T`` has one entry per row, so ``A T`` is ``A`` with every
    column ``j`` moved to column ``aggregate[j]`` and scaled by ``T[j]``: formed from
    ``A``'s arrays, with no sparse product.

    ``diagonal``: :func:`diagonal_positions` of ``A``, where known.  Then ``T`` is
    folded into the same pass: ``-weight D^-1 A T`` formed entry by entry from ``A``'s
    arrays, and ``T``'s one entry of row ``i`` added at the row's diagonal entry (which
    lands in column ``aggregate[i]``, where ``T`` has that entry), so
    that no ``T`` is built and no sparse difference ``T - A T`` formed (on the Voronoi
    1e6-block system, scipy's ``csr_minus_csr`` alone took 0.24 CPU s over the levels
    under cProfile).  The same ``P`` up to rounding.  With the positions shared with
    :func:`v_cycle` and :func:`_matmul`'s arrays shrunk in place, the setup and the
    cycle's operators on that system took 2.10-2.30 CPU s against 2.25-2.55 before
    (5 interleaved pairs in one process, load 2-2.5), the same 11 CG iterations.

    Returns ``(P, B_coarse)``, ``B_coarse = ||B_J||`` (``T B_coarse = B``).
    """
    n = A.shape[0]
    inside = aggregate >= 0
    norm = np.sqrt(np.bincount(aggregate[inside], B[inside] ** 2, minlength=n_aggregates))
    t = np.zeros(n)
    t[inside] = B[inside] / norm[aggregate[inside]]
    column = np.where(inside, aggregate, 0)  # an empty row of T adds explicit zeros
    if diagonal is not None:
        a_ii = A.data[diagonal]
        shifted = A.data * t[A.indices]  # (A T) before the sum over each aggregate
        # -weight / a_ii repeated along each row (one pass, not a row index and a gather).
        shifted *= np.repeat(-weight / a_ii, np.diff(A.indptr))
        # T's one entry of row i sits in column aggregate[i], where the row's diagonal
        # entry lands too: added there (not folded in as a_ii / weight, which weight = 0,
        # plain aggregation, would make infinite).
        shifted[diagonal] += t
        P = sp.csr_matrix((shifted, column[A.indices], A.indptr.copy()), shape=(n, n_aggregates))
        P.sum_duplicates()  # in place, row pointers included: hence A's copied above
        P.eliminate_zeros()
        return P, norm
    T = sp.csr_matrix((t, column, np.arange(n + 1, dtype=A.indptr.dtype)), shape=(n, n_aggregates))
    # weight / a_ii repeated along each row (one pass, not a row index and a gather).
    row_scale = np.repeat(weight / A.diagonal(), np.diff(A.indptr))
    AT = sp.csr_matrix(
        (A.data * t[A.indices] * row_scale, column[A.indices], A.indptr.copy()), shape=(n, n_aggregates)
    )
    AT.sum_duplicates()  # in place, row pointers included: hence A's copied above
    P = T - AT
    P.eliminate_zeros()
    return P, norm


def laplacian_sa_solver(
    A: sp.csr_matrix,
    theta: float = 0.05,
    omega: float = 4.0 / 3.0,
    max_coarse: int = 3000,
    max_levels: int = 12,
):
    """A pyamg ``MultilevelSolver`` for a symmetric M-matrix ``A`` (a graph Laplacian).

    Parameters
    ----------
    A : csr_matrix
        Symmetric positive definite, non-positive off-diagonals.
    theta : float
        Symmetric strength threshold: ``|a_ij| >= theta sqrt(a_ii a_jj)`` is strong.
    omega : float
        Jacobi prolongation-smoother weight, divided by the Gershgorin bound 2.
    max_coarse : int
        Stop coarsening at this many unknowns; the coarsest level is factorised (LU).
    """
    from pyamg import amg_core
    from pyamg.multilevel import MultilevelSolver
    from pyamg.relaxation.smoothing import change_smoothers

    A = _canonical(A)
    levels = []
    B = np.ones(A.shape[0])
    while True:
        started = time.process_time()
        level = MultilevelSolver.Level()
        level.A, level.B = A, B[:, None]
        levels.append(level)
        n = A.shape[0]
        if n <= max_coarse or len(levels) >= max_levels:
            break
        # Strong connections, then standard aggregation of their graph.
        s_ptr, s_idx, s_data = np.empty_like(A.indptr), np.empty_like(A.indices), np.empty_like(A.data)
        amg_core.symmetric_strength_of_connection(n, theta, A.indptr, A.indices, A.data, s_ptr, s_idx, s_data)
        aggregate = np.empty(n, dtype=A.indices.dtype)
        roots = np.empty(n, dtype=A.indices.dtype)
        n_aggregates = amg_core.standard_aggregation(n, s_ptr, s_idx[: s_ptr[-1]], aggregate, roots)
        if n_aggregates == 0 or n_aggregates > 0.9 * n:
            break  # coarsening stalled
        # P = (I - omega/rho D^-1 A) T, rho <= 2 by Gershgorin; T from the candidate B.
        level.diagonal_positions = diagonal_positions(A)  # read again by v_cycle
        P, B = smoothed_prolongator(A, aggregate, n_aggregates, B, 0.5 * omega, level.diagonal_positions)
        R = _canonical(P.T)
        level.P, level.R = P, R
        # Galerkin coarse operator; scipy's product (measured faster than a one-pass
        # numba product here) leaves the columns unsorted.
        A = _canonical(_matmul(R, _matmul(A, P)))
        level.setup_cpu_seconds = time.process_time() - started
    started = time.process_time()
    ml = MultilevelSolver(levels, coarse_solver="splu")
    change_smoothers(
        ml,
        ("gauss_seidel", {"sweep": "forward"}),
        ("gauss_seidel", {"sweep": "backward"}),
    )
    # pyamg factorises the coarsest level at its first solve: do it now, so that the
    # setup holds all the setup work.
    ml.coarse_solver(levels[-1].A, np.zeros(levels[-1].A.shape[0]))
    # CPU seconds of each level's setup (strength, aggregation, P, R A P), and of the
    # coarsest level's LU: read by benchmarks/fracnet_profile.py.
    levels[-1].setup_cpu_seconds = time.process_time() - started
    return ml


def balance_cg(A, b, preconditioner, boundary_conductance, x0=None, rtol=1e-8,
               balance_tol=1e-9, maxiter=1000, flow=None):
    """Preconditioned CG that stops when the mass balance holds, not only the residual.

    For the reduced Laplacian system the sum of the residuals is exactly the global
    mass-balance error, ``sum(r) = (Q_in - Q_out) + sources``, so it is watched each
    iteration against ``balance_tol`` times the flow through the boundaries, which is
    ``0.5 * sum |b_i - d_i x_i|`` with ``d_i`` the conductance from node ``i`` to the
    pressure boundaries, or ``flow`` when given (a correction equation, whose own
    solution carries no meaningful flow, is measured against the flow of the solution
    it corrects).  Both that and ``||r|| <= rtol ||b||`` must hold, so a sum that
    vanishes by cancellation alone does not stop the iteration.

    The residual here is CG's recursively updated one, which drifts from the true
    ``b - A x`` in long runs; :func:`fracnet.solve` therefore measures the balance
    afterwards from the edge fluxes and, where needed, solves again for a correction.

    Returns ``(x, iterations)``; ``iterations == maxiter`` when the test was not met.
    """
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=float)
    r = b - A @ x if x0 is not None else b.copy()
    # Only rows next to a pressure boundary carry boundary flow.
    rows = np.flatnonzero(boundary_conductance)
    b_rows, d_rows = b[rows], boundary_conductance[rows]
    z = preconditioner(r)
    p = z.copy()
    rz = r @ z
    b_norm = max(np.linalg.norm(b), 1e-300)
    step = np.empty_like(r)  # scratch for alpha p and alpha q: no new array per iteration
    for iteration in range(1, maxiter + 1):
        q = A @ p
        alpha = rz / (p @ q)
        x += np.multiply(p, alpha, out=step)
        r -= np.multiply(q, alpha, out=step)
        through = flow if flow is not None else 0.5 * np.abs(b_rows - d_rows * x[rows]).sum()
        if abs(r.sum()) <= balance_tol * through:
            if np.linalg.norm(r) <= rtol * b_norm:
                return x, iteration
        z = preconditioner(r)
        rz_new = r @ z
        p *= rz_new / rz
        p += z
        rz = rz_new
    return x, maxiter


def _single(M: sp.csr_matrix) -> sp.csr_matrix:
    """``M`` with its values in single precision, sharing its index arrays."""
    return sp.csr_matrix((M.data.astype(np.float32), M.indices, M.indptr), shape=M.shape)


def diagonal_first(M: sp.csr_matrix, dtype=None, diagonal=None) -> sp.csr_matrix:
    """``M`` (square, canonical CSR: column indices sorted in every row, no duplicate
    entries) with the diagonal entry first in every row; values cast to ``dtype``
    (default: ``M``'s) in a new array, so ``M`` itself is not changed.

    The same matrix, laid out for pyamg's Gauss-Seidel kernel: it scans each row
    testing every entry for ``j == i``, and where the diagonal sits among its sorted
    neighbours that branch falls at an unpredictable place in the row (Voronoi
    network: 0 to 3 of 4 entries).  Put first, it is taken at the first entry of every
    row, which the processor predicts.  Measured on the Voronoi 1e6-block system's
    finest level (1.9e6 rows, 4 entries each, float32): 28.3-29.7 -> 17.5-18.6 ms per
    sweep, 4 interleaved repeats of 10 sweeps.  Gauss-Seidel and the mat-vecs read a
    row's entries in any order; only the rounding of the row sums changes.

    The diagonal swaps places with the row's first entry: two entries per row move,
    not the whole row (on that level, 4 repeats: 0.14-0.33 CPU s, against 0.24-0.43
    for shifting the entries before the diagonal one place right).

    ``diagonal``: :func:`diagonal_positions` of ``M`` where known (the setup stores
    them on each level), else found here.

    Any other input comes back in its own order (its index arrays shared, values
    cast): a matrix that is not canonical (unsorted rows or duplicate entries,
    where "the diagonal entry" of a row need not be one entry), or one with a row
    without a diagonal entry (never in a Galerkin hierarchy of an SPD matrix: ``R A P``
    keeps its structural diagonal).
    """
    dtype = M.dtype if dtype is None else dtype
    n = M.shape[0]
    data = M.data.astype(dtype)  # a copy: M itself stays canonical
    if diagonal is None:  # else given: diagonal_positions(M), found by the setup
        diagonal = diagonal_positions(M)
    if diagonal is None:
        return sp.csr_matrix((data, M.indices, M.indptr), shape=M.shape)
    first = M.indptr[:-1]
    indices = M.indices.copy()
    data[diagonal], data[first] = data[first], data[diagonal]
    indices[diagonal] = indices[first]
    indices[first] = np.arange(n, dtype=indices.dtype)
    return sp.csr_matrix((data, indices, M.indptr), shape=M.shape)


def _positions(level):
    """The diagonal positions that :func:`laplacian_sa_solver` found for ``level.A``
    (``None``: none stored, e.g. a hierarchy of pyamg's own)."""
    return getattr(level, "diagonal_positions", None)


def v_cycle(ml, sweeps: int = 1, single: bool = True):
    """The V-cycle of ``ml`` as a preconditioner ``r -> z``, without pyamg's wrapper.

    ``MultilevelSolver.aspreconditioner`` runs ``solve(r, maxiter=1)``, which also forms
    the fine-level residual before and after the cycle to test convergence: two extra
    mat-vecs on the largest matrix at every CG iteration.  This calls the same kernels
    (forward Gauss-Seidel down, backward up, LU on the coarsest level) and nothing else.

    The cycle works on its own copy of every level's operators but the coarsest: ``A``
    laid out by :func:`diagonal_first` (new value and column-index arrays, built with
    temporaries of the matrix's size), ``P`` and ``R`` with their values cast (index
    arrays shared).  ``single``: smooth, restrict and prolong in single precision
    (float32 values), the coarsest level's LU staying in double precision (in single
    precision it went singular on a test network).  A preconditioner only has to be a
    good approximation: CG itself, its residual and the mass-balance test stay in
    double precision, and took the same number of iterations (dense 1e6-edge DFN 17,
    Voronoi 1e6 blocks 11; solutions equal to 6e-14 relative).  Half the bytes per
    value make the memory-bound sweeps faster: CG on the Voronoi system, 3 interleaved
    pairs at load 10, 3.64-3.88 s -> 3.35-3.76 s.  Building the operators costs
    0.13-0.15 CPU s on that system with the diagonal positions found by the setup
    (0.19-0.20 s finding them here, 5 interleaved pairs at load 2-2.5); before they were
    shared, 0.18-0.31 CPU s (5 levels; ``benchmarks/amg_layout.py``, 2 runs of
    4 and 6 repeats, load 3.2-3.6), against 0.03-0.18 s for float32 copies alone;
    the diagonal-first layout saves about 15 ms per forward sweep over the levels (as
    measured there), so with a forward and a backward sweep per V-cycle about 0.3 s
    over CG's 11 iterations.
    """
    from pyamg.relaxation.relaxation import gauss_seidel

    levels = ml.levels
    coarse_A = levels[-1].A
    coarse_solve = ml.coarse_solver
    dtype = np.float32 if single else np.float64
    # Each level's A with its diagonal first in every row (see diagonal_first): what
    # the Gauss-Seidel sweeps, most of a cycle's work, read fastest.
    if single:
        operators = [(diagonal_first(lvl.A, np.float32, _positions(lvl)), _single(lvl.P), _single(lvl.R))
                     for lvl in levels[:-1]]
    else:
        operators = [(diagonal_first(lvl.A, None, _positions(lvl)), lvl.P, lvl.R) for lvl in levels[:-1]]

    def cycle(level, b):
        if level == len(levels) - 1:
            return np.asarray(coarse_solve(coarse_A, b.astype(np.float64)), dtype=dtype).ravel()
        A, P, R = operators[level]
        x = np.zeros_like(b)
        gauss_seidel(A, x, b, iterations=sweeps, sweep="forward")
        residual = A @ x
        np.subtract(b, residual, out=residual)  # b - A x, in A x's array
        x += P @ cycle(level + 1, R @ residual)
        gauss_seidel(A, x, b, iterations=sweeps, sweep="backward")
        return x

    return lambda r: cycle(0, np.asarray(r, dtype=dtype)).astype(np.float64)
