"""A multifrontal Cholesky in numpy and scipy only, tried as a plain install's fast
direct solver and measured slower than SuperLU: kept here with its figures.

Run:  python benchmarks/multifrontal_numpy.py FILE.npz [FILE.npz ...] [--repeat 2]

On the system that ``fracnet.solve`` factorises for each network file (the regular
ones: a dense DFN, Voronoi joints; see ``benchmarks/direct_backends.py``), prints the
CPU seconds of this factorisation (its symbolic part, the index maps, and its numeric
part apart) and back-solve, interleaved with SuperLU in the same geometric ordering,
and both residuals.

Why it was tried.  CHOLMOD's supernodal Cholesky (optional, needs the system's
SuiteSparse) factorises the dense 1e6-edge DFN in 0.7 s; SuperLU, the fastest backend
of a plain install there, takes 1.4-1.9 s quiet.  A supernodal-type factorisation
that runs its dense blocks in the BLAS and LAPACK which numpy and scipy ship would need
no compiled code of ours.

What was measured (dense 1e6-edge DFN, 4.88e5 unknowns, one thread, load 6, CPU s):
this code 6.8 s (symbolic index maps 4.3, numeric 2.5: assembly and extend-add 0.9, the
batched small fronts 0.8, the large fronts near the root through LAPACK 0.6), against
2.7-2.9 s for SuperLU's factorisation; the same residual |Ax - b| / |b|, 3e-11.
Through this script at load 6.1: 8.7 s (numeric 3.3) + 0.67 s of solve, against 4.9 s for SuperLU's
ordering and factorisation + 0.19 s of solve.  The extend-add moves
2.7e7 entries through numpy's fancy indexing over 17 levels, and building its index
maps costs more than the floating-point work; in compiled code both would be a small
part.  A compiled multifrontal or supernodal code is the way to CHOLMOD's speed; this
one is not used by ``fracnet``: :mod:`fracnet.multifrontal` is that compiled code
(numba), 2.2x faster than SuperLU there (``benchmarks/direct_backends.py``).

**The method** (Duff and Reid, *The multifrontal solution of indefinite sparse
symmetric linear equations*, ACM TOMS 1983; Liu, *The multifrontal method for sparse
matrix solution: theory and practice*, SIAM Review 1992).  The nested dissection of
:func:`fracnet.ordering.dissection_tree` cuts the network into cells, each cut by a
separator, down to leaf cells of a few nodes.  Every edge joins two nodes of one
cell's *front* (a separator, or a leaf cell's nodes) or a node to one of an ancestor's
separator.  So the unknowns of a front, once everything below it is eliminated, are
coupled only among themselves and to a few nodes of the separators around its cell,
its *boundary*.  Each front is a small dense symmetric matrix

    F = [[F11, F21^T], [F21, F22]]    (pivots first, then the boundary)

assembled from the entries of ``A`` in the front's pivot columns plus its children's
*update matrices*, added in at the rows and columns of the nodes they share
("extend-add").  The front is factorised partially,

    F11 = L11 L11^T,   L21 = F21 L11^-T,   U = F22 - L21 L21^T,

``L11`` and ``L21`` being the front's columns of the Cholesky factor ``L`` of the
permuted matrix, and ``U`` its update matrix, passed to the parent.  The work is dense
BLAS-3 on blocks: the fronts of the cells near the root are hundreds of unknowns wide
and hold most of the floating-point work.

**How it is organised for numpy.**  Fronts of one level of the tree are independent;
they are grouped by their (padded) numbers of pivots and boundary nodes, and each group
is factorised in one batched call (``np.linalg.cholesky``, ``np.linalg.inv``,
``np.matmul`` over a stack of equal-sized matrices).  The groups of fewer than
``BATCH_MIN_FRONTS`` fronts, near the root, go front by front through LAPACK's
``dpotrf``/``dtrtri`` and BLAS's ``dtrmm``/``dsyrk`` at their exact sizes.  The
inverse ``W = L11^-1`` is kept instead of ``L11``: it costs as much as the
factorisation of the block and turns both triangular solves into matrix products.  A
padded pivot has a unit diagonal and no coupling, so it changes nothing.

Only the lower triangle of every front is read (LAPACK's and numpy's Cholesky read
only that, and the update's lower triangle is what the parent's lower triangle gets).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402
from scipy.linalg import blas, lapack  # noqa: E402


#: A group of at least this many equal-sized fronts is factorised by one batched numpy
#: call per step; smaller groups (the few large fronts near the root) front by front by
#: LAPACK and BLAS at their exact sizes, where numpy's batched inverse and full matrix
#: products would do 2-6x the necessary floating-point work.
BATCH_MIN_FRONTS = 8

#: Pivot and boundary counts up to this are rounded up to a multiple of ``PAD`` so
#: that fronts of similar size share a group (fewer numpy calls); larger ones are
#: kept exact (the padding would be floating-point work on the largest fronts).
PAD_UP_TO = 96
PAD = 4


class TreeMismatchError(ValueError):
    """The matrix has an entry that the dissection tree does not allow (an edge between
    two cells that are not one inside the other)."""


class NotPositiveDefiniteError(np.linalg.LinAlgError):
    """A pivot block was not positive definite (rounding on an extreme contrast)."""


def _bit_length(v: np.ndarray) -> np.ndarray:
    """Number of significant bits of each positive integer ``v`` (< 2**53)."""
    return np.frexp(v.astype(np.float64))[1].astype(np.int64)


def _padded(count: np.ndarray) -> np.ndarray:
    """``count`` rounded up to a multiple of ``PAD`` where it is at most ``PAD_UP_TO``."""
    return np.where(count <= PAD_UP_TO, -(-count // PAD) * PAD, count)


def _ragged_arange(counts: np.ndarray) -> np.ndarray:
    """``concatenate([arange(c) for c in counts])`` without a Python loop."""
    total = int(counts.sum())
    starts = np.cumsum(counts) - counts
    return np.arange(total, dtype=np.int64) - np.repeat(starts, counts)


class _Level:
    """The fronts of one level of the tree, laid out in one flat buffer: front ``j``
    occupies ``(m_j + 1)**2`` entries from ``base[j]``, a row-major ``m_j x m_j`` matrix
    with one spare row and column (``m_j = kpad_j + bpad_j``) into which the padding of
    its children's update matrices is added harmlessly."""

    def __init__(self, ids, k, b):
        self.ids = ids  # front ids, sorted by group then id
        self.k, self.b = k, b
        self.kpad, self.bpad = _padded(k), _padded(b)
        self.m = self.kpad + self.bpad
        self.stride = self.m + 1
        sizes = self.stride * self.stride
        self.base = np.cumsum(sizes) - sizes
        self.size = int(sizes.sum())
        # Groups: runs of equal (kpad, bpad) (the fronts are sorted that way).
        shape = self.kpad * (1 << 32) + self.bpad
        cut = np.flatnonzero(np.diff(shape)) + 1
        self.groups = [(int(s), int(e)) for s, e in zip(np.r_[0, cut], np.r_[cut, len(ids)])]


class MultifrontalCholesky:
    """``P A P^T = L L^T`` for a symmetric positive definite ``A`` (CSR, both triangles
    stored) in the order ``perm`` of a nested dissection whose tree is ``front``
    (:func:`fracnet.ordering.dissection_tree`).  ``.solve(b)`` returns ``A^-1 b``.

    Raises :class:`TreeMismatchError` where ``A`` has an entry between two cells that
    are not nested, :class:`NotPositiveDefiniteError` where a pivot block is not
    positive definite.
    """

    def __init__(self, A: sp.csr_matrix, perm: np.ndarray, front: np.ndarray):
        n = A.shape[0]
        self.n = n
        self.perm = np.asarray(perm, dtype=np.int64)
        pos = np.empty(n, dtype=np.int64)
        pos[self.perm] = np.arange(n)
        fid = np.asarray(front, dtype=np.int64)[self.perm]  # front of each position
        level = _bit_length(fid) - 1

        # The lower triangle of P A P^T: entries (q, r), q >= r, in positions.
        q = pos[np.repeat(np.arange(n), np.diff(A.indptr))]
        r = pos[A.indices]
        lower = q >= r
        q, r, values = q[lower], r[lower], A.data[lower]
        self._check_tree(q, r, fid, level)

        # Each position's rank among its front's pivots.
        by_front = np.lexsort((np.arange(n), fid))
        fid_sorted = fid[by_front]
        starts = np.r_[0, np.flatnonzero(np.diff(fid_sorted)) + 1]
        counts = np.diff(np.r_[starts, n])
        prank = np.empty(n, dtype=np.int64)
        prank[by_front] = _ragged_arange(counts)
        self._pivot_fronts, self._pivot_counts = fid_sorted[starts], counts

        coupling = q != r
        # Entries by the level of their column's front: the assembly of each level.
        entry_level = level[r]
        order = np.argsort(entry_level, kind="stable")
        q, r, values, coupling = q[order], r[order], values[order], coupling[order]
        bounds = np.searchsorted(entry_level[order], np.arange(level.max() + 2))

        self.levels = []
        top = int(level.max()) if n else 0
        child_keys = np.zeros(0, dtype=np.int64)  # (front, position) pairs of the level below
        child = None
        key_base = n + 1
        for L in range(top, -1, -1):
            lo, hi = bounds[L], bounds[L + 1]
            eq, er, ev, ec = q[lo:hi], r[lo:hi], values[lo:hi], coupling[lo:hi]
            # Boundary pairs (front, position): the ancestors' nodes next to the front's
            # pivots, and the children's boundary nodes that are not this level's pivots.
            outside = ec & (fid[eq] != fid[er])
            adjacent = fid[er[outside]] * key_base + eq[outside]
            if len(child_keys):
                cq = child_keys % key_base
                lifted = (child_keys // key_base >> 1) * key_base + cq
                lifted = lifted[level[cq] < L]
            else:
                lifted = child_keys
            keys = np.unique(np.concatenate([adjacent, lifted]))
            key_front, key_pos = keys // key_base, keys % key_base
            # The fronts of this level: those with pivots and the parents of the level below.
            pivot_here = self._pivot_fronts[_bit_length(self._pivot_fronts) - 1 == L]
            parents = child.ids >> 1 if child is not None else np.zeros(0, dtype=np.int64)
            ids = np.unique(np.concatenate([pivot_here, parents, key_front]))
            k = np.zeros(len(ids), dtype=np.int64)
            at = np.searchsorted(ids, pivot_here)
            k[at] = self._pivot_counts[np.searchsorted(self._pivot_fronts, pivot_here)]
            b = np.bincount(np.searchsorted(ids, key_front), minlength=len(ids)).astype(np.int64)
            # Sort the fronts by group (padded sizes), then id.
            group_order = np.lexsort((ids, _padded(b), _padded(k)))
            ids, k, b = ids[group_order], k[group_order], b[group_order]
            lev = _Level(ids, k, b)
            id_order = np.argsort(ids)
            sorted_ids = ids[id_order]

            def index_of(front_ids):
                return id_order[np.searchsorted(sorted_ids, front_ids)]

            # Boundary pairs: their front's index j and their rank t in its boundary.
            key_j = index_of(key_front)
            key_starts = np.searchsorted(keys, sorted_ids * key_base)[np.argsort(id_order)]
            key_t = np.arange(len(keys)) - key_starts[key_j]

            def local(j, positions):
                """Local index in front j of each position (a pivot of j or in its
                boundary)."""
                is_pivot = fid[positions] == lev.ids[j]
                out = prank[positions].copy()
                other = ~is_pivot
                if other.any():
                    found = np.searchsorted(keys, lev.ids[j[other]] * key_base + positions[other])
                    out[other] = lev.kpad[j[other]] + key_t[found]
                return out

            # Assembly targets for A's entries whose column is a pivot here.
            ej = index_of(fid[er])
            lev.assembly = lev.base[ej] + local(ej, eq) * lev.stride[ej] + prank[er]
            lev.assembly_values = ev
            # Unit diagonal on padded pivots.
            pad_counts = lev.kpad - lev.k
            pj = np.repeat(np.arange(len(ids)), pad_counts)
            pi = lev.k[pj] + _ragged_arange(pad_counts)
            lev.unit_diagonal = lev.base[pj] + pi * (lev.stride[pj] + 1)
            # Pivot and boundary positions per front, padded with the dummy position n.
            lev.pivots = self._padded_positions(lev, fid, prank, L, level, n)
            lev.key_j, lev.key_t, lev.key_pos = key_j, key_t, key_pos
            # Extend-add from the level below: each child's boundary entries, mapped
            # into its parent's front.
            if child is not None:
                lev.extend = self._extend_maps(child, lev, index_of, local)
            else:
                lev.extend = []
            self.levels.append(lev)
            child, child_keys = lev, keys

        self._factorise()

    # ------------------------------------------------------------------ symbolic

    @staticmethod
    def _check_tree(q, r, fid, level):
        """Every entry (q > r) joins r's front to itself or to one of its ancestors."""
        off = q != r
        fq, fr = fid[q[off]], fid[r[off]]
        lq, lr = level[q[off]], level[r[off]]
        ok = (lq <= lr) & ((fr >> np.maximum(lr - lq, 0)) == fq)
        if not ok.all():
            raise TreeMismatchError(
                f"{int((~ok).sum())} entries of the matrix join cells of the dissection that "
                "are not nested: the ordering's tree does not fit this matrix"
            )

    @staticmethod
    def _padded_positions(lev, fid, prank, L, level, n):
        """(fronts, kpad) array of each front's pivot positions, ``n`` in the padding."""
        out = np.full(int(lev.kpad.sum()), n, dtype=np.int64)
        here = np.flatnonzero(level == L)
        id_order = np.argsort(lev.ids)
        j = id_order[np.searchsorted(lev.ids[id_order], fid[here])]
        starts = np.cumsum(lev.kpad) - lev.kpad
        out[starts[j] + prank[here]] = here
        return out, starts

    def _extend_maps(self, child, parent, index_of, local):
        """For the even and the odd children (siblings never in one pass: their
        targets overlap): flat source indices in the child level's buffer and flat
        target indices in the parent's, over the lower triangle of each child's
        boundary block, padding included (it maps to the parent's spare row)."""
        # Every boundary slot of every child (padding included): its child j, slot t.
        cj = np.repeat(np.arange(len(child.ids)), child.bpad)
        ct = _ragged_arange(child.bpad)
        real = ct < child.b[cj]
        # The slot's position (for a real slot) from the child's boundary pairs.
        slot_start = np.cumsum(child.b) - child.b
        positions = np.zeros(len(cj), dtype=np.int64)
        order_pairs = np.lexsort((child.key_t, child.key_j))
        pair_pos_sorted = child.key_pos[order_pairs]
        # Pairs sorted by (j, t): slot (j, t) is pair slot_start[j] + t.
        positions[real] = pair_pos_sorted[slot_start[cj[real]] + ct[real]]
        pj = index_of(child.ids[cj] >> 1)
        target_local = np.full(len(cj), 0, dtype=np.int64)
        target_local[real] = local(pj[real], positions[real])
        target_local[~real] = parent.m[pj[~real]]  # the spare row and column
        source_row = child.base[cj] + (child.kpad[cj] + ct) * child.stride[cj]
        source_col = child.kpad[cj] + ct
        target_row = parent.base[pj] + target_local * parent.stride[pj]
        # Lower-triangle pairs (t1, t2 <= t1) of each child's slots.
        slot_first = np.repeat(np.cumsum(child.bpad) - child.bpad, child.bpad)
        pairs_per_slot = ct + 1
        e1 = np.repeat(np.arange(len(cj)), pairs_per_slot)
        e2 = np.repeat(slot_first, pairs_per_slot) + _ragged_arange(pairs_per_slot)
        source = source_row[e1] + source_col[e2]
        target = target_row[e1] + target_local[e2]
        odd = (child.ids[cj[e1]] & 1).astype(bool)
        return [(source[~odd], target[~odd]), (source[odd], target[odd])]

    # ------------------------------------------------------------------ numeric

    def _factorise(self):
        buffer_below = None
        self.factors = []
        for lev in self.levels:
            buf = np.zeros(lev.size)
            buf[lev.assembly] = lev.assembly_values
            buf[lev.unit_diagonal] = 1.0
            for source, target in lev.extend:
                buf[target] += buffer_below[source]
            level_factors = []
            for s, e in lev.groups:
                level_factors.append(self._factorise_group(lev, buf, s, e))
            self.factors.append(level_factors)
            buffer_below = buf

    @staticmethod
    def _group_view(lev, buf, s, e):
        m = int(lev.m[s])
        block = buf[lev.base[s]: lev.base[s] + (e - s) * (m + 1) ** 2]
        return block.reshape(e - s, m + 1, m + 1)[:, :m, :m]

    def _factorise_group(self, lev, buf, s, e):
        k, m = int(lev.kpad[s]), int(lev.m[s])
        G = self._group_view(lev, buf, s, e)
        if k == 0:
            return None, np.zeros((e - s, m, 0))
        if e - s >= BATCH_MIN_FRONTS:
            try:
                L11 = np.linalg.cholesky(G[:, :k, :k])
            except np.linalg.LinAlgError as error:
                raise NotPositiveDefiniteError(str(error)) from None
            W = np.linalg.inv(L11)
            L21 = np.matmul(G[:, k:, :k], W.transpose(0, 2, 1))
            if m > k:
                G[:, k:, k:] -= np.matmul(L21, L21.transpose(0, 2, 1))
            return W, L21
        W = np.empty((e - s, k, k))
        L21 = np.empty((e - s, m - k, k))
        for i in range(e - s):
            F = G[i]
            L11, info = lapack.dpotrf(np.asfortranarray(F[:k, :k]), lower=1, clean=1)
            if info != 0:
                raise NotPositiveDefiniteError(f"pivot block not positive definite (dpotrf info {info})")
            Wi, info = lapack.dtrtri(L11, lower=1)
            W[i] = Wi
            if m > k:
                # L21 = F21 W^T, then F22 -= L21 L21^T (lower triangle).
                Li = blas.dtrmm(1.0, Wi, np.asfortranarray(F[k:, :k]), side=1, lower=1, trans_a=1)
                L21[i] = Li
                F[k:, k:] = blas.dsyrk(-1.0, Li, beta=1.0, c=np.asfortranarray(F[k:, k:]), lower=1)
        return W, L21

    # ------------------------------------------------------------------ solve

    def solve(self, b: np.ndarray) -> np.ndarray:
        n = self.n
        x = np.zeros(n + 1)
        x[:n] = np.asarray(b, dtype=float)[self.perm]
        for lev, factors in zip(self.levels, self.factors):  # forward, leaves first
            (pivots, starts), bnd = lev.pivots, self._boundary_slots(lev)
            targets, updates = [], []
            for (s, e), (W, L21) in zip(lev.groups, factors):
                k = int(lev.kpad[s])
                if k == 0:
                    continue
                piv = pivots[starts[s]: starts[s] + (e - s) * k].reshape(e - s, k)
                y = np.matmul(W, x[piv][:, :, None])[:, :, 0]
                x[piv] = y
                if L21.shape[1]:
                    targets.append(bnd[1][bnd[0][s]: bnd[0][e]])
                    updates.append(np.matmul(L21, y[:, :, None])[:, :, 0].ravel())
            x[n] = 0.0
            if targets:
                x -= np.bincount(np.concatenate(targets), np.concatenate(updates), minlength=n + 1)
                x[n] = 0.0
        for lev, factors in zip(reversed(self.levels), reversed(self.factors)):  # backward
            (pivots, starts), bnd = lev.pivots, self._boundary_slots(lev)
            for (s, e), (W, L21) in zip(lev.groups, factors):
                k = int(lev.kpad[s])
                if k == 0:
                    continue
                piv = pivots[starts[s]: starts[s] + (e - s) * k].reshape(e - s, k)
                z = x[piv]
                if L21.shape[1]:
                    xb = x[bnd[1][bnd[0][s]: bnd[0][e]]].reshape(e - s, -1)
                    z = z - np.matmul(L21.transpose(0, 2, 1), xb[:, :, None])[:, :, 0]
                x[piv] = np.matmul(W.transpose(0, 2, 1), z[:, :, None])[:, :, 0]
                x[n] = 0.0
        out = np.empty(n)
        out[self.perm] = x[:n]
        return out

    def _boundary_slots(self, lev):
        """``(starts, positions)``: each front's padded boundary positions (``n`` in
        the padding), computed once."""
        if getattr(lev, "_slots", None) is None:
            cj = np.repeat(np.arange(len(lev.ids)), lev.bpad)
            ct = _ragged_arange(lev.bpad)
            real = ct < lev.b[cj]
            order_pairs = np.lexsort((lev.key_t, lev.key_j))
            slot_start = np.cumsum(lev.b) - lev.b
            positions = np.full(len(cj), self.n, dtype=np.int64)
            positions[real] = lev.key_pos[order_pairs][slot_start[cj[real]] + ct[real]]
            starts = np.r_[0, np.cumsum(lev.bpad)]
            lev._slots = (starts, positions)
        return lev._slots


def main(argv=None):
    from direct_backends import factorised_system  # this folder's sibling script

    from fracnet import direct
    from fracnet.ordering import dissection_tree

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)
    for path in args.files:
        A, xy = factorised_system(path)
        b = np.random.default_rng(0).standard_normal(A.shape[0])
        print(f"\n{os.path.basename(path)}: {A.shape[0]} unknowns, load {os.getloadavg()[0]:.1f}; CPU s")
        for _ in range(args.repeat):
            t0 = time.process_time()
            perm, front = dissection_tree(xy, direct._upper_edges(A))
            t1 = time.process_time()
            original, numeric = MultifrontalCholesky._factorise, {}

            def timed(self):
                t = time.process_time()
                original(self)
                numeric["s"] = time.process_time() - t

            MultifrontalCholesky._factorise = timed
            try:
                factor = MultifrontalCholesky(A, perm, front)
            finally:
                MultifrontalCholesky._factorise = original
            t2 = time.process_time()
            x = factor.solve(b)
            t3 = time.process_time()
            entries = sum(len(source) for level in factor.levels for source, _ in level.extend)
            print(f"  multifrontal: ordering {t1 - t0:.2f}, factorisation {t2 - t1:.2f} (numeric "
                  f"{numeric['s']:.2f}), solve {t3 - t2:.2f}, residual "
                  f"{np.linalg.norm(A @ x - b) / np.linalg.norm(b):.1e}; {len(factor.levels)} levels, "
                  f"{entries:.3g} extend-add entries", flush=True)
            t0 = time.process_time()
            lu = direct.factorize(A, "superlu", coordinates=xy)
            t1 = time.process_time()
            x = lu.solve(b)
            t2 = time.process_time()
            print(f"  SuperLU ({lu.ordering}): ordering and factorisation {t1 - t0:.2f}, solve "
                  f"{t2 - t1:.2f}, residual {np.linalg.norm(A @ x - b) / np.linalg.norm(b):.1e}", flush=True)


if __name__ == "__main__":
    main()
