"""Canonical disc arrangements with known answers, shared by tests and verification."""

from __future__ import annotations

import numpy as np

__all__ = ["hexagonal_packing", "square_packing"]


def hexagonal_packing(rows: int = 30, cols: int = 30, radius: float = 1e-3, overlap: float = 0.0):
    """Equal discs on a triangular lattice of spacing ``s = 2 r - overlap`` (m).

    Returns ``(x (n, 2), r (n,), s)``.  Porosity ``1 - pi / (2 sqrt 3)`` when touching,
    six contacts per inner disc.
    """
    s = 2 * radius - overlap
    gx, gy = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
    x = np.column_stack([((gx + 0.5 * (gy % 2)) * s).ravel(), (gy * s * np.sqrt(3) / 2).ravel()])
    return x, np.full(rows * cols, radius), s


def square_packing(rows: int = 20, cols: int = 20, radius: float = 1e-3, angle: float = 0.0):
    """Equal touching discs on a square lattice of spacing ``s = 2 r`` (m), turned by
    ``angle`` degrees: rows and columns along the axes at 0, along the diagonals at 45
    (the discs then fill a ``rows x cols`` diamond's bounding square as a checkerboard).

    Returns ``(x (n, 2), r (n,), s)``.  Four contacts per inner disc.

    Elasticity of the bonded lattice (normal and shear stiffness ``K_n``, ``K_s`` per
    bond, N/m, thickness ``t``): loaded along a lattice axis ``E = K_n / t`` and
    ``nu = 0``; at 45 degrees ``E = 2 K_n K_s / (t (K_n + K_s))`` and
    ``nu = (K_n - K_s) / (K_n + K_s)`` (from ``C11 = K_n / t``, ``C12 = 0``,
    ``C66 = K_s / (2 t)``; the discs do not rotate under a uniform strain).
    """
    s = 2 * radius
    if angle == 0.0:
        gx, gy = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
        x = np.column_stack([gx.ravel() * s, gy.ravel() * s])
    elif angle == 45.0:
        # The lattice points (i, j) with i + j even, on a grid of spacing s / sqrt 2.
        h = s / np.sqrt(2)
        gx, gy = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
        keep = ((gx + gy) % 2 == 0).ravel()
        x = np.column_stack([gx.ravel() * h, gy.ravel() * h])[keep]
    else:
        raise ValueError(f"angle must be 0 or 45 degrees, got {angle!r}")
    return x, np.full(len(x), radius), s
