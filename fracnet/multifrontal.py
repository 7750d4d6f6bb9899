"""A compiled multifrontal Cholesky factorisation ``P A P^T = L L^T`` (numba + LAPACK).

A module of its own so that numba is loaded only by the solves that use it
(:mod:`fracnet.direct`, backend ``"multifrontal"``): a process pays about 0.3 CPU s to
import it, and at the first call of its cached code (the factorisation is one compiled
call, :func:`_cholesky`, the back-solve another): 0.12-0.15 s for the first compiled
function loaded in the process, which starts numba's runtime and LLVM's first library
(the ordering kernel where the backend has coordinates, else :func:`_cholesky`), then
0.006-0.05 s for each after it (first factorisation and solve of a 30 x 30 grid in fresh
processes, CPU s, one thread, 3 repeats, load 4.9; 0.2 s for the first ``_cholesky`` of a
4 x 4 matrix, :mod:`fracnet.numba_start`).  numba's own dispatcher would first load its
compiler's registries, 0.4 s more: the calls go through :func:`fracnet.numba_start.call`,
which loads the cached code without them (on the numba versions that load was checked
on); the compilation itself (20-37 CPU s,
by the load; where the backend is given coordinates, 6.5-10 s more for the compiled
ordering of :mod:`fracnet.ordering_kernels`: see :mod:`fracnet.direct`) is cached
(``cache=True``) in ``__pycache__`` beside this file, where that is not writable in
numba's user-wide cache directory, or in ``NUMBA_CACHE_DIR``:
it happens once wherever that directory persists, and again wherever it does not (a
fresh container or CI job each time).  Where numba finds no cache directory it can
use, importing this module raises ``RuntimeError``; :mod:`fracnet.direct` then
factorises with SuperLU, as where numba is not installed.

**Why.**  A supernodal or multifrontal factorisation gathers the columns of ``L`` that
share their sparsity into dense blocks and does its floating-point work on them with
BLAS-3 and LAPACK, which the column-by-column codes of a plain install (qdldl's
up-looking LDL^T, SuperLU's LU) cannot.  On a regular graph ordered by nested
dissection (a dense DFN, a lattice, Voronoi joints) most of the work lies in the dense
blocks of the separators near the root, hundreds of unknowns wide.  CHOLMOD does this
but needs the system's SuiteSparse; a multifrontal code in numpy alone was slower than
SuperLU (``benchmarks/multifrontal_numpy.py``: its index maps and extend-add cost more
in numpy than its arithmetic).  Here the index work is compiled (numba) and the dense
work goes to the LAPACK and BLAS that scipy ships (``dpotrf``, ``dtrsm``, ``dsyrk``,
called from the compiled code through ``scipy.linalg.cython_lapack`` and
``cython_blas``, no copies in between).

**The method** (Duff and Reid, *The multifrontal solution of indefinite sparse
symmetric linear equations*, ACM TOMS 1983; Liu, *The multifrontal method for sparse
matrix solution: theory and practice*, SIAM Review 1992; the symbolic steps as in
Davis, *Direct Methods for Sparse Linear Systems*, SIAM 2006):

1. *Symbolic.*  ``B = P A P^T`` in the given fill-reducing order ``P``; its
   elimination tree (the parent of column ``j`` is the first row below ``j`` of
   ``L``'s column ``j``), renumbered in post-order so that every subtree is a range of
   columns; the number of entries of each column of ``L`` (from the row subtrees,
   ``O(nnz(L))``).  Columns ``j, j+1`` whose structures nest (``parent[j] = j + 1``,
   one entry more in ``j``) form a *supernode*; small supernodes are merged with their
   parent where the merged block holds few explicit zeros (``RELAX``, as CHOLMOD's
   relaxed amalgamation).  Each supernode's rows below its columns, sorted.
2. *Numeric*, supernodes in post-order.  The *front* of supernode ``s`` is the dense
   symmetric ``m x m`` matrix over its ``k`` columns and its ``r = m - k`` rows below,
   assembled from ``B``'s entries in its columns plus its children's *update
   matrices*, added in at the rows they share ("extend-add").  It is factorised
   partially::

       F11 = L11 L11^T,   L21 = F21 L11^-T,   U = F22 - L21 L21^T

   (``dpotrf``, ``dtrsm``, ``dsyrk``; small fronts by compiled loops, where a BLAS
   call costs more than its arithmetic), ``[L11; L21]`` being the supernode's columns
   of ``L`` and ``U`` its update matrix, kept on a stack until its parent is assembled.
3. *Solve*: ``L y = P b`` and ``L^T z = y`` supernode by supernode, ``x = P^T z``.

Only lower triangles are stored and read.  A pivot not above ``PIVOT_TOLERANCE``
times its diagonal entry (a singular or indefinite matrix, or a pivot lost to rounding
on an extreme contrast) stops the factorisation with
:class:`NotPositiveDefiniteError`, which names the unknown; :mod:`fracnet.direct`
then factorises with qdldl instead.  That relative test is best-effort: rounding can
leave the last pivot of a singular matrix a little above it (3 of 40 singular
Laplacians with lognormal weights went through), and the factor then solves to
``|x| ~ 1e15`` with a backward error still at round-off.  :mod:`fracnet.direct`
therefore also checks the residual of the first solve (``RESIDUAL_TOLERANCE`` there).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import get_cython_function_address, intrinsic
from threadpoolctl import threadpool_limits

from .numba_start import call, kernel_indices

__all__ = ["MultifrontalCholesky", "NotPositiveDefiniteError"]


class NotPositiveDefiniteError(np.linalg.LinAlgError):
    """A pivot of the Cholesky factorisation was not positive: the matrix is not
    (numerically) symmetric positive definite."""


def _address(module: str, name: str) -> int:
    """The address of the Fortran-convention routine ``name`` of
    ``scipy.linalg.cython_<module>`` (every argument a pointer)."""
    return get_cython_function_address(f"scipy.linalg.cython_{module}", name)


@intrinsic
def _call(typingctx, address, arguments):
    """Call the C function at ``address`` (an integer) with ``arguments``, a tuple of
    integers that are the addresses of its arguments; it returns nothing.  The address
    is an argument, not a constant of the compiled code, so that numba can cache it
    (a ctypes function object would be a "dynamic global", compiled anew in every
    process: 20 s)."""
    count = len(arguments)
    signature = types.void(address, arguments)

    def codegen(context, builder, sig, args):
        pointer = ir.IntType(8).as_pointer()
        function_type = ir.FunctionType(ir.VoidType(), [pointer] * count)
        function = builder.inttoptr(args[0], function_type.as_pointer())
        values = [builder.inttoptr(builder.extract_value(args[1], i), pointer) for i in range(count)]
        builder.call(function, values)
        return context.get_dummy_value()

    return signature, codegen


def _routines() -> np.ndarray:
    """The addresses of ``dpotrf``, ``dtrsm`` and ``dsyrk`` (scipy's LAPACK and BLAS)."""
    return np.array([_address("lapack", "dpotrf"), _address("blas", "dtrsm"), _address("blas", "dsyrk")],
                    dtype=np.int64)


#: A front of ``k`` pivots and ``m`` rows is factorised by compiled loops where
#: ``k m^2`` (about its floating-point work) is below this, else by LAPACK and BLAS.
#: Measured on the dense 1e6-edge DFN (numeric factorisation, CPU s, load 3): 0 (BLAS
#: for all) 0.59-0.64, 4096 0.59, 65536 0.70, 1e6 0.84-0.91: the BLAS calls cost
#: little even on small fronts, the compiled loops gain only on the smallest.
BLAS_MIN_WORK = 4096

#: Relaxed amalgamation (CHOLMOD's defaults): a supernode is merged with its parent
#: (where it is its parent's last child, so that their columns are contiguous) when
#: the merged one has at most ``RELAX[0][0]`` columns, or at most ``RELAX[i][0]`` and a
#: fraction of explicit zeros below ``RELAX[i][1]``, or any size and a fraction of
#: zeros below ``RELAX_ANY``.  Merging trades explicit zeros (more arithmetic) for
#: fewer, larger dense blocks (fewer BLAS calls and extend-adds).  Tried on the dense
#: DFN: (2, 8, 16 columns) 98,784 supernodes, (8, 32, 64) 71,837, (16, 32, 96)
#: 71,608, against 78,972 here, for numeric factorisations within the scatter of the
#: loaded machine (0.67-0.85 s, load 3): only a parent's last child can merge (their
#: columns must be contiguous), so a separator's two children never both do.
RELAX = ((4, 1.0), (16, 0.8), (48, 0.1))
RELAX_ANY = 0.05

#: A pivot must exceed this fraction of its column's diagonal entry of ``A``, else the
#: matrix is reported singular or indefinite.  Why this value: the Schur complements
#: of a graph Laplacian with Dirichlet nodes keep a node's pivot at least about its
#: weakest conductance to the rest, so the ratio is at least about one over the
#: conductance contrast (1e12 in the property tests of the mass balance, 1e14
#: allowed), while a singular Laplacian (no fixed node) leaves a last pivot of the
#: order of rounding, eps = 2.2e-16 times the diagonal and the growth of the sums.
PIVOT_TOLERANCE = 1e-14


# --------------------------------------------------------------------------- symbolic


@njit(cache=True)
def _permuted_etree(n, indptr, indices, perm):
    """Elimination tree of ``B = A[perm][:, perm]`` (``A`` symmetric, CSR, both
    triangles, any order within rows), from ``A``'s arrays without forming ``B``:
    ``parent[j]``, -1 at the roots (Liu's algorithm with path compression, Davis
    2006, ``cs_etree``)."""
    inv = np.empty(n, np.int64)
    for i in range(n):
        inv[perm[i]] = i
    parent = np.full(n, -1, np.int64)
    ancestor = np.full(n, -1, np.int64)
    for k in range(n):
        row = perm[k]
        for p in range(indptr[row], indptr[row + 1]):
            i = inv[indices[p]]
            while i != -1 and i < k:
                following = ancestor[i]
                ancestor[i] = k
                if following == -1:
                    parent[i] = k
                i = following
    return parent


@njit(cache=True)
def _relabelled_tree(parent, post):
    """The tree ``parent`` with node ``post[i]`` renamed ``i``."""
    n = parent.shape[0]
    inv = np.empty(n, np.int64)
    for i in range(n):
        inv[post[i]] = i
    out = np.empty(n, np.int64)
    for i in range(n):
        p = parent[post[i]]
        out[i] = -1 if p == -1 else inv[p]
    return out


@njit(cache=True)
def _postorder(parent):
    """A post-order of the forest ``parent`` (children before parents, each subtree a
    contiguous range), children in increasing order."""
    n = parent.shape[0]
    head = np.full(n, -1, np.int64)
    following = np.full(n, -1, np.int64)
    for j in range(n - 1, -1, -1):  # children lists in increasing order
        if parent[j] != -1:
            following[j] = head[parent[j]]
            head[parent[j]] = j
    post = np.empty(n, np.int64)
    stack = np.empty(n, np.int64)
    k = 0
    for root in range(n):
        if parent[root] != -1:
            continue
        top = 0
        stack[0] = root
        while top >= 0:
            j = stack[top]
            child = head[j]
            if child == -1:
                top -= 1
                post[k] = j
                k += 1
            else:
                head[j] = following[child]
                top += 1
                stack[top] = child
    return post


@njit(cache=True)
def _column_counts(n, indptr, indices, parent):
    """Entries of each column of ``L`` below the diagonal, for a matrix numbered in a
    post-order of its elimination tree ``parent`` (both triangles stored), in
    ``O(nnz(A))`` time and nearly linear: Gilbert, Ng and Peyton, *An efficient
    algorithm to compute row and column counts for sparse Cholesky factorization*,
    SIAM J. Matrix Anal. Appl. 1994, as ``cs_counts`` of Davis 2006.

    Column ``j``'s count is the number of rows ``i > j`` whose row subtree contains
    ``j``.  Each entry ``a_ij`` (``i > j``) where ``j`` is a *leaf* of row ``i``'s
    subtree adds one at ``j``, and one less at the least common ancestor of ``j`` and
    the previous leaf of that row (found by path-compressed ``ancestor`` links); the
    counts are those differences summed over each subtree.  Why not the row-subtree
    walk (``O(nnz(L))``, which this replaced): on the dense 1e6-edge DFN's system it
    visited the 1.3e7 entries below the diagonal of ``L`` in 0.073-0.074 CPU s of the
    factorisation's 0.25 s of symbolic work; this takes 0.037-0.041 (warm, load 2-3)."""
    first = np.full(n, -1, np.int64)  # first[j]: the smallest node of j's subtree
    delta = np.zeros(n, np.int64)
    for k in range(n):  # the post-order is the identity: node k is the k-th
        delta[k] = 1 if first[k] == -1 else 0  # a leaf of the tree
        j = k
        while j != -1 and first[j] == -1:
            first[j] = k
            j = parent[j]
    maxfirst = np.full(n, -1, np.int64)
    prevleaf = np.full(n, -1, np.int64)
    ancestor = np.arange(n)
    for j in range(n):
        if parent[j] != -1:
            delta[parent[j]] -= 1  # j is not a root
        for p in range(indptr[j], indptr[j + 1]):
            i = indices[p]
            if i <= j or first[j] <= maxfirst[i]:
                continue  # j is not a leaf of row i's subtree
            maxfirst[i] = first[j]
            previous = prevleaf[i]
            prevleaf[i] = j
            delta[j] += 1
            if previous != -1:  # the least common ancestor of previous and j
                q = previous
                while q != ancestor[q]:
                    q = ancestor[q]
                node = previous
                while node != q:  # path compression
                    following = ancestor[node]
                    ancestor[node] = q
                    node = following
                delta[q] -= 1
        if parent[j] != -1:
            ancestor[j] = parent[j]
    for j in range(n):  # children before parents: sum each subtree
        if parent[j] != -1:
            delta[parent[j]] += delta[j]
    return delta - 1  # the diagonal entry is counted in delta


@njit(cache=True)
def _supernodes(n, parent, count, relax_cols, relax_zeros, relax_any):
    """The supernodes, after relaxed amalgamation: ``first`` (first column of each,
    and ``n`` at the end) and ``sparent`` (parent supernode, -1 at roots)."""
    # Fundamental (maximal) supernodes: column j joins j - 1's when their structures nest.
    start = np.ones(n, np.bool_)
    for j in range(1, n):
        if parent[j - 1] == j and count[j - 1] == count[j] + 1:
            start[j] = False
    ns = 0
    for j in range(n):
        if start[j]:
            ns += 1
    first = np.empty(ns + 1, np.int64)
    of = np.empty(n, np.int64)
    s = -1
    for j in range(n):
        if start[j]:
            s += 1
            first[s] = j
        of[j] = s
    first[ns] = n
    sparent = np.full(ns, -1, np.int64)
    for s in range(ns):
        p = parent[first[s + 1] - 1]
        if p != -1:
            sparent[s] = of[p]
    # Relaxed amalgamation: s merges into s + 1 where s + 1 is its parent.  The group
    # ending at s (s and what merged into it) is counted by its columns and its true
    # entries (lower triangle, diagonal included).
    cols = np.empty(ns, np.int64)
    true_nz = np.empty(ns, np.int64)
    for s in range(ns):
        cols[s] = first[s + 1] - first[s]
        nz = 0
        for j in range(first[s], first[s + 1]):
            nz += count[j] + 1
        true_nz[s] = nz
    merged = np.zeros(ns, np.bool_)
    for s in range(ns - 1):
        if sparent[s] != s + 1:
            continue
        k = cols[s] + cols[s + 1]
        r = count[first[s + 2] - 1]  # rows below the parent's last column
        dense = k * (k + 1) // 2 + k * r
        zeros = (dense - true_nz[s] - true_nz[s + 1]) / dense
        ok = zeros < relax_any
        for level in range(relax_cols.shape[0]):
            if k <= relax_cols[level] and zeros < relax_zeros[level]:
                ok = True
        if ok:
            merged[s] = True
            cols[s + 1] = k
            true_nz[s + 1] += true_nz[s]
    nfinal = 0
    for s in range(ns):
        if not merged[s]:
            nfinal += 1
    final_of = np.empty(ns, np.int64)
    final_first = np.empty(nfinal + 1, np.int64)
    t = 0
    group_start = 0
    for s in range(ns):
        final_of[s] = t
        if not merged[s]:
            final_first[t] = first[group_start]
            t += 1
            group_start = s + 1
    final_first[nfinal] = n
    final_parent = np.full(nfinal, -1, np.int64)
    for s in range(ns):
        if not merged[s] and sparent[s] != -1:
            final_parent[final_of[s]] = final_of[sparent[s]]
    return final_first, final_parent


@njit(cache=True, inline="always")  # on the symbolic pass's innermost loop: inlined, as written out
def _gathered(rows, used, mark, s, last, i):
    """``(rows, used)`` with row ``i`` added to supernode ``s``'s rows (those from
    ``used`` on) if it lies below the supernode's last column ``last`` and is not there
    yet (``mark[i] == s``); ``rows`` doubled first (its first ``used`` entries copied)
    when full."""
    if i <= last or mark[i] == s:
        return rows, used
    mark[i] = s
    if used == rows.shape[0]:
        bigger = np.empty(2 * rows.shape[0], np.int64)
        bigger[:used] = rows[:used]
        rows = bigger
    rows[used] = i
    return rows, used + 1


@njit(cache=True)
def _sort_in_place(a, begin, end):
    """``a[begin:end]`` sorted in place: by insertion where short (most supernodes have
    a few rows; numba's ``np.sort`` would allocate a copy for each), else by
    ``ndarray.sort``."""
    if end - begin > 32:
        a[begin:end].sort()
        return
    for i in range(begin + 1, end):
        v = a[i]
        j = i - 1
        while j >= begin and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@njit(cache=True)
def _structure(n, indptr, indices, first, sparent):
    """Each supernode's rows below its columns, sorted: ``rows[rptr[s]:rptr[s+1]]``;
    the union of the matrix's rows in its columns and its children's rows, those of
    its own columns left out."""
    ns = sparent.shape[0]
    head = np.full(ns, -1, np.int64)
    following = np.full(ns, -1, np.int64)
    for s in range(ns - 1, -1, -1):
        if sparent[s] != -1:
            following[s] = head[sparent[s]]
            head[sparent[s]] = s
    mark = np.full(n, -1, np.int64)
    # One pass, supernodes in post-order (a child's rows are complete before its
    # parent's are gathered), into a buffer that doubles when full.
    rptr = np.zeros(ns + 1, np.int64)
    capacity = 16 * n + 16
    rows = np.empty(capacity, np.int64)
    used = 0
    for s in range(ns):
        f, last = first[s], first[s + 1] - 1
        begin = used
        for j in range(f, last + 1):
            for p in range(indptr[j], indptr[j + 1]):
                rows, used = _gathered(rows, used, mark, s, last, indices[p])
        c = head[s]
        while c != -1:
            for q in range(rptr[c], rptr[c + 1]):
                rows, used = _gathered(rows, used, mark, s, last, rows[q])
            c = following[c]
        _sort_in_place(rows, begin, used)
        rptr[s + 1] = used
    return rptr, rows[:used].copy(), head, following


@njit(cache=True)
def _layout(first, rptr, sparent):
    """Offsets of each supernode's block of ``L`` (``m x k``, column-major) in one flat
    array; on the stack of update matrices, where each supernode's update is assembled
    (``work``: above its children's) and where it is kept for its parent (``keep``:
    where its first child's began), and the stack's size (simulated in post-order)."""
    ns = sparent.shape[0]
    lptr = np.zeros(ns + 1, np.int64)
    for s in range(ns):
        k = first[s + 1] - first[s]
        m = k + rptr[s + 1] - rptr[s]
        lptr[s + 1] = lptr[s] + m * k
    # The children's updates lie on top of the stack, in order, when their parent is
    # assembled: the parent's own is assembled above them, then moved down to where
    # its first child's began.
    work = np.zeros(ns, np.int64)
    keep = np.zeros(ns, np.int64)
    lowest = np.full(ns, -1, np.int64)  # where the first child's update begins
    top = 0
    size = 0
    for s in range(ns):
        r = rptr[s + 1] - rptr[s]
        work[s] = top
        if top + r * r > size:
            size = top + r * r
        base = top if lowest[s] == -1 else lowest[s]
        keep[s] = base
        top = base + r * r
        p = sparent[s]
        if p != -1 and lowest[p] == -1:
            lowest[p] = base
    return lptr, work, keep, size


# --------------------------------------------------------------------------- numeric


@njit(cache=True)
def _partial_cholesky_loops(Lx, lb, m, k, U, ub, floor):
    """The front's first ``k`` columns, ``Lx[lb:]`` (``m x k``, column-major, lower
    triangle), factorised, and its update ``U[ub:]`` (``r x r``, ``r = m - k``)
    reduced by them, by compiled loops.  Returns the local index of the first pivot
    not above its ``floor``, or -1."""
    r = m - k
    for j in range(k):
        cj = lb + j * m
        d = Lx[cj + j]
        if not d > floor[j]:  # also NaN
            return j
        d = np.sqrt(d)
        Lx[cj + j] = d
        inv = 1.0 / d
        for i in range(j + 1, m):
            Lx[cj + i] *= inv
        for jj in range(j + 1, k):
            lij = Lx[cj + jj]
            if lij != 0.0:
                cjj = lb + jj * m
                for i in range(jj, m):
                    Lx[cjj + i] -= Lx[cj + i] * lij
    # U -= L21 L21^T, lower triangle
    for jj in range(r):
        cu = ub + jj * r - k
        for j in range(k):
            cj = lb + j * m
            lij = Lx[cj + k + jj]
            if lij != 0.0:
                for i in range(k + jj, m):
                    U[cu + i] -= Lx[cj + i] * lij
    return -1


@njit(cache=True)
def _partial_cholesky_blas(Lx, lb, m, k, U, ub, floor, routines, chars, ints, scalars, info):
    """As :func:`_partial_cholesky_loops`, by LAPACK's ``dpotrf`` on the pivot block,
    ``dtrsm`` for the rows below and ``dsyrk`` for the update (``routines``: their
    addresses).  ``chars``, ``ints``, ``scalars``, ``info``: scratch for the Fortran
    arguments, which are passed by address."""
    r = m - k
    L, R, T, N = (chars[0:].ctypes.data, chars[1:].ctypes.data, chars[2:].ctypes.data,
                  chars[3:].ctypes.data)
    ints[0] = k
    ints[1] = m
    ints[2] = max(r, 1)
    ints[3] = r
    pk, pm, pldu, pr = ints[0:].ctypes.data, ints[1:].ctypes.data, ints[2:].ctypes.data, ints[3:].ctypes.data
    block = Lx[lb:].ctypes.data
    _call(routines[0], (L, pk, block, pm, info.ctypes.data))
    if info[0] != 0:
        return max(info[0] - 1, 0)
    for j in range(k):  # the pivots are the squares of L11's diagonal (NaN: unreported)
        d = Lx[lb + j + j * m]
        if not d * d > floor[j]:
            return j
    if r == 0:
        return -1
    scalars[0] = 1.0
    scalars[1] = -1.0
    one, minus_one = scalars[0:].ctypes.data, scalars[1:].ctypes.data
    below = Lx[lb + k:].ctypes.data
    # L21 = F21 L11^-T:  B := B inv(A^T), B = the rows below (r x k), A = L11 (lower)
    _call(routines[1], (R, L, T, N, pr, pk, one, block, pm, below, pm))
    # U = F22 - L21 L21^T (lower triangle)
    _call(routines[2], (L, N, pr, pk, minus_one, below, pm, one, U[ub:].ctypes.data, pldu))
    return -1


@njit(cache=True)
def _factorise(n, indptr, indices, data, first, rptr, rows, head, following,
               lptr, work, keep, stack_size, blas_min_work, pivot_tolerance, routines):
    """The numeric factorisation: ``(Lx, status)``, ``Lx`` every supernode's ``m x k``
    block of ``L`` (column-major) at ``lptr``; ``status`` -1, or the column whose pivot
    was not above ``pivot_tolerance`` times its diagonal entry.

    Each front is assembled where its parts end up: its first ``k`` columns in its
    block of ``L`` (``Lx`` is allocated zeroed, by the operating system's zero pages),
    its update matrix on the stack above its children's, so that nothing is copied but
    the update, once, down to where its parent will find it."""
    ns = first.shape[0] - 1
    Lx = np.zeros(lptr[ns])
    stack = np.empty(max(stack_size, 1))
    local = np.full(n, -1, np.int64)  # global row -> local index in the current front
    biggest = 1
    for s in range(ns):
        biggest = max(biggest, first[s + 1] - first[s] + rptr[s + 1] - rptr[s])
    floor = np.zeros(biggest)  # the smallest acceptable pivot of each column of a front
    where = np.empty(biggest, np.int64)  # a child's rows' local indices in the front
    chars = np.array([ord("L"), ord("R"), ord("T"), ord("N")], np.uint8)
    ints = np.zeros(4, np.int32)
    scalars = np.zeros(2)
    info = np.zeros(1, np.int32)
    for s in range(ns):
        f = first[s]
        k = first[s + 1] - f
        r = rptr[s + 1] - rptr[s]
        m = k + r
        lb = lptr[s]
        ub = work[s]
        for jj in range(r):  # the update's lower triangle, zeroed
            for i in range(ub + jj * r + jj, ub + (jj + 1) * r):
                stack[i] = 0.0
        for t in range(k):
            local[f + t] = t
            floor[t] = 0.0
        for t in range(r):
            local[rows[rptr[s] + t]] = k + t
        # The matrix's entries in the supernode's columns (lower triangle).
        for j in range(k):
            col = f + j
            cj = lb + j * m
            for p in range(indptr[col], indptr[col + 1]):
                i = indices[p]
                if i >= col:
                    Lx[cj + local[i]] += data[p]
                if i == col:
                    floor[j] = pivot_tolerance * abs(data[p])
        # Extend-add of the children's update matrices (sorted rows: a child's lower
        # triangle lands in the front's lower triangle): into the pivot columns in
        # L, into the update below them.
        c = head[s]
        while c != -1:
            rc = rptr[c + 1] - rptr[c]
            src = keep[c]
            for t in range(rc):
                where[t] = local[rows[rptr[c] + t]]
            for jj in range(rc):
                pj = where[jj]
                col = src + jj * rc
                if pj < k:
                    dst = lb + pj * m
                    for ii in range(jj, rc):
                        Lx[dst + where[ii]] += stack[col + ii]
                else:
                    dst = ub + (pj - k) * r - k
                    for ii in range(jj, rc):
                        stack[dst + where[ii]] += stack[col + ii]
            c = following[c]
        if k * m * m < blas_min_work:
            bad = _partial_cholesky_loops(Lx, lb, m, k, stack, ub, floor)
        else:
            bad = _partial_cholesky_blas(Lx, lb, m, k, stack, ub, floor, routines, chars, ints, scalars, info)
        if bad >= 0:
            return Lx, f + bad
        # The update's lower triangle down to where the parent will find it (keep <=
        # work: a forward copy is safe where they overlap).
        dst = keep[s]
        if dst != ub:
            for jj in range(r):
                for t in range(jj * r + jj, (jj + 1) * r):
                    stack[dst + t] = stack[ub + t]
    return Lx, -1


@njit(cache=True)
def _solve(x, first, rptr, rows, lptr, Lx):
    """``x := L^-T L^-1 x`` in place (the permuted order), supernode by supernode.

    The entries of ``x`` at a supernode's rows below its columns are reached through
    ``rows`` once per supernode, not once per column: forward, the columns' updates
    are summed into a dense scratch vector and subtracted from ``x`` at the end;
    backward, those entries are gathered into it first.  Why: the inner loops then
    run over contiguous memory (the factor's column and the scratch), which the
    compiler vectorises; with an indexed access per entry, the dense DFN's back-solve
    (2.0e7 entries of ``L``) took 0.10-0.12 CPU s warm (load 2)."""
    ns = first.shape[0] - 1
    biggest = 1
    for s in range(ns):
        biggest = max(biggest, rptr[s + 1] - rptr[s])
    below = np.empty(biggest)
    for s in range(ns):  # forward, L y = x
        f = first[s]
        k = first[s + 1] - f
        r = rptr[s + 1] - rptr[s]
        m = k + r
        base = lptr[s]
        off = rptr[s]
        for t in range(r):
            below[t] = 0.0
        for j in range(k):
            cj = base + j * m
            xj = x[f + j] / Lx[cj + j]
            x[f + j] = xj
            for i in range(j + 1, k):
                x[f + i] -= Lx[cj + i] * xj
            for t in range(r):
                below[t] += Lx[cj + k + t] * xj
        for t in range(r):
            x[rows[off + t]] -= below[t]
    for s in range(ns - 1, -1, -1):  # backward, L^T z = y
        f = first[s]
        k = first[s + 1] - f
        r = rptr[s + 1] - rptr[s]
        m = k + r
        base = lptr[s]
        off = rptr[s]
        for t in range(r):
            below[t] = x[rows[off + t]]
        for j in range(k - 1, -1, -1):
            cj = base + j * m
            total = x[f + j]
            for i in range(j + 1, k):
                total -= Lx[cj + i] * x[f + i]
            for t in range(r):
                total -= Lx[cj + k + t] * below[t]
            x[f + j] = total / Lx[cj + j]


@njit(cache=True)
def _permute(n, indptr, indices, data, perm):
    """``B = A[perm][:, perm]`` of a symmetric CSR ``A`` (rows of ``B`` unsorted)."""
    inv = np.empty(n, np.int64)
    for i in range(n):
        inv[perm[i]] = i
    bptr = np.zeros(n + 1, np.int64)
    for i in range(n):
        bptr[i + 1] = bptr[i] + indptr[perm[i] + 1] - indptr[perm[i]]
    bind = np.empty(bptr[n], np.int64)
    bdata = np.empty(bptr[n])
    for i in range(n):
        q = bptr[i]
        for p in range(indptr[perm[i]], indptr[perm[i] + 1]):
            bind[q] = inv[indices[p]]
            bdata[q] = data[p]
            q += 1
    return bptr, bind, bdata


@njit(cache=True)
def _cholesky(n, indptr, indices, data, perm, relax_cols, relax_zeros, relax_any, blas_min_work,
              pivot_tolerance, routines):
    """The whole factorisation, symbolic and numeric, in one compiled call: ``(perm,
    first, sparent, rptr, rows, lptr, Lx, bad)``, ``perm`` refined by the elimination
    tree's post-order, ``bad`` as the status of :func:`_factorise`.

    One entry point rather than one call per step from Python: a process pays about
    8 ms the first time it calls each compiled function (loading it from numba's
    cache), for ten functions here."""
    # The elimination tree in the order given, then both renumbered in its post-order
    # (the same fill: the post-order only renames the tree's nodes).
    parent = _permuted_etree(n, indptr, indices, perm)
    post = _postorder(parent)
    perm, parent = perm[post], _relabelled_tree(parent, post)
    bptr, bind, bdata = _permute(n, indptr, indices, data, perm)
    count = _column_counts(n, bptr, bind, parent)
    first, sparent = _supernodes(n, parent, count, relax_cols, relax_zeros, relax_any)
    rptr, rows, head, following = _structure(n, bptr, bind, first, sparent)
    lptr, work, keep, stack_size = _layout(first, rptr, sparent)
    Lx, bad = _factorise(n, bptr, bind, bdata, first, rptr, rows, head, following,
                         lptr, work, keep, stack_size, blas_min_work, pivot_tolerance, routines)
    return perm, first, sparent, rptr, rows, lptr, Lx, bad


def one_blas_thread():
    """A context in which the BLAS and LAPACK that numpy and scipy ship run on one
    thread (``threadpoolctl``), put back as they were on leaving.

    Why: the factorisation makes tens of thousands of small BLAS calls (the dense
    DFN's 78,972 fronts, the largest 762 wide), each too small to share out, and
    OpenBLAS's threads spin while they wait for the next.  With OpenBLAS's default of
    one thread per core, the dense DFN's CLI solve (``python -m fracnet solve``) took
    8.4-9.9 s wall and 8.0 CPU s on 2 cores, against 3.5-4.1 s and 3.0-3.1 CPU s on one
    BLAS thread (load 3; its factorisation 4.6-11.5 CPU s against 1.1-1.2,
    ``benchmarks/direct_backends.py``).  SuperLU is not affected (2.54-2.59 against
    2.60-2.69 CPU s)."""
    return threadpool_limits(limits=1, user_api="blas")


def _kernel_array(a, dtype):
    """``a`` as a writable, contiguous array of ``dtype`` for the compiled kernels: ``a``
    itself where it is one already (no copy), else a converted copy.  Writable and
    contiguous because the kernels' cached forms are compiled for such arrays; a
    read-only or strided one would make numba compile another form."""
    return np.require(a, dtype=dtype, requirements=["C", "W"])


class MultifrontalCholesky:
    """``P A P^T = L L^T`` of a symmetric positive definite ``A`` (scipy sparse, both
    triangles stored), in the fill-reducing order ``perm`` (``perm[k]``: the unknown
    eliminated ``k``-th; the elimination tree's post-order refines it).

    ``.solve(b)`` returns ``A^-1 b``; ``.nnz`` is the number of entries of ``L``
    stored (explicit zeros of the amalgamation and the upper triangles of the
    diagonal blocks included), ``.supernodes`` their number.

    Raises :class:`NotPositiveDefiniteError` where a pivot is not above
    ``PIVOT_TOLERANCE`` times its diagonal entry: best-effort only (see the module's
    docstring), a singular matrix can pass it; ``ValueError`` where ``A`` is not
    square or ``perm`` not a permutation.
    """

    def __init__(self, A, perm):
        import scipy.sparse as sp

        A = sp.csr_matrix(A)
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"A must be a square matrix, got shape {A.shape}")
        if not A.has_canonical_format:
            # Duplicate entries summed (on a copy: the caller's arrays stay as given).
            # Why: the assembly adds them all, but the pivot floor is taken from one
            # diagonal entry, so a diagonal split into duplicates would weaken it.
            A = A.copy()
            A.sum_duplicates()
        n = A.shape[0]
        perm = np.asarray(perm, dtype=np.int64)
        if (perm.shape != (n,) or (n and (perm.min() < 0 or perm.max() >= n))
                or not np.all(np.bincount(perm, minlength=n) == 1)):
            raise ValueError(f"perm must be a permutation of 0..{n - 1}")
        # The kernel reads these and writes none of them: not copied where their type
        # is the kernel's (scipy's int32 indices, the float64 values: a copy of the
        # dense DFN's 2.4e6 values is 19 MB paged in afresh), converted where it is not.
        # Copied where read-only or strided: numba would compile the kernel afresh for
        # such arrays (4 CPU s) instead of loading its cached form.
        indptr, indices = kernel_indices(n, A.indptr, A.indices)
        data = _kernel_array(A.data, np.float64)
        relax_cols = np.array([c for c, _ in RELAX], dtype=np.int64)
        relax_zeros = np.array([z for _, z in RELAX], dtype=np.float64)
        with one_blas_thread():
            perm, first, sparent, rptr, rows, lptr, Lx, bad = call(
                _cholesky, n, indptr, indices, data, perm, relax_cols, relax_zeros, RELAX_ANY, BLAS_MIN_WORK,
                PIVOT_TOLERANCE, _routines())
        self.perm = perm
        self.n = n
        if bad >= 0:
            raise NotPositiveDefiniteError(
                f"the matrix is singular or not positive definite: the pivot of unknown "
                f"{int(perm[bad])} (eliminated {int(bad) + 1}-th of {n}) is not above "
                f"{PIVOT_TOLERANCE:g} times its diagonal entry"
            )
        self._first, self._rptr, self._rows, self._lptr, self._Lx = first, rptr, rows, lptr, Lx
        self.nnz = int(lptr[-1])
        self.supernodes = len(sparent)
        self.largest_front = int(np.max(np.diff(first) + np.diff(rptr))) if len(sparent) else 0

    def factor(self):
        """``L`` as a scipy CSC matrix, ``P A P^T = L L^T`` with ``P`` the order
        ``self.perm`` (its explicit zeros dropped): for checks, not for solving."""
        import scipy.sparse as sp

        if self.supernodes == 0:  # the 0 x 0 matrix
            return sp.csc_matrix((self.n, self.n))
        rows, cols, values = [], [], []
        for s in range(len(self._first) - 1):
            f, k = self._first[s], self._first[s + 1] - self._first[s]
            below = self._rows[self._rptr[s]:self._rptr[s + 1]]
            index = np.concatenate([np.arange(f, f + k), below])
            block = self._Lx[self._lptr[s]:self._lptr[s + 1]].reshape(k, len(index)).T
            i, j = np.nonzero(np.tril(block))
            rows.append(index[i])
            cols.append(f + j)
            values.append(block[i, j])
        return sp.csc_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(self.n, self.n))

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=np.float64)
        if b.shape != (self.n,):
            raise ValueError(f"b must have shape ({self.n},), got {b.shape}")
        x = b[self.perm]
        call(_solve, x, self._first, self._rptr, self._rows, self._lptr, self._Lx)
        out = np.empty(self.n)
        out[self.perm] = x
        return out
