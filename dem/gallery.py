"""Canonical disc arrangements with known answers, shared by tests and verification."""

from __future__ import annotations

import numpy as np

__all__ = ["hexagonal_packing"]


def hexagonal_packing(rows: int = 30, cols: int = 30, radius: float = 1e-3, overlap: float = 0.0):
    """Equal discs on a triangular lattice of spacing ``s = 2 r - overlap`` (m).

    Returns ``(x (n, 2), r (n,), s)``.  Porosity ``1 - pi / (2 sqrt 3)`` when touching,
    six contacts per inner disc.
    """
    s = 2 * radius - overlap
    gx, gy = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
    x = np.column_stack([((gx + 0.5 * (gy % 2)) * s).ravel(), (gy * s * np.sqrt(3) / 2).ravel()])
    return x, np.full(rows * cols, radius), s
