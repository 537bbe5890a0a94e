"""Neighbour search: a ``wp.HashGrid`` rebuilt every step over the current positions.

The cell edge is the kernel support of the bulk of the particles: support * max h, unless a few
particles have a much larger h (the hot, rarefied centre of a blast wave), in which case it is
capped at support * 2 median(h) so those few do not coarsen the grid for everybody. A query with
a radius larger than the cell visits more cells and stays exact. The grid dimensions cover the
particles' bounding box plus one cell, so cells never alias (wrap onto each other), up to a
per-dimension cap on the cell count.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

MAX_CELLS = {1: 1 << 20, 2: 2048, 3: 160}


class NeighbourGrid:
    """Owns the hash grid; ``build(x, h)`` before the neighbour loops of a step."""

    def __init__(self, dim: int, support: float, scalar, device: str):
        self.dim = dim
        self.support = support
        self.scalar = scalar
        self.device = device
        self.cell = 0.0
        self.dims = (0, 0, 0)
        self._grid: wp.HashGrid | None = None

    @property
    def id(self) -> int:
        return self._grid.id

    def nbytes(self, n: int) -> int:
        """Memory the hash grid holds for ``n`` points: their ids and cells, each double-buffered
        for the radix sort with 1.5x headroom (``hash_grid_reserve`` in Warp's
        native/hashgrid.cpp), and a start and an end per cell."""
        return 2 * 2 * (3 * n // 2) * 4 + 2 * 4 * math.prod(self.dims)

    def cell_size(self, h: np.ndarray) -> float:
        """The cell edge for smoothing lengths ``h``: support max(h), at most support 2
        median(h)."""
        h_max = float(h.max())
        return self.support * min(h_max, 2.0 * float(np.median(h)))

    def build(self, x: wp.array, cell: float) -> None:
        """Bin the points ``x`` into cells of edge ``cell``."""
        self.cell = cell
        pos = x.numpy()
        extent = pos.max(axis=0) - pos.min(axis=0)
        cap = MAX_CELLS[self.dim]
        dims = tuple(
            min(cap, math.ceil(extent[k] / self.cell) + 2) if k < self.dim else 1 for k in range(3))
        if self._grid is None or any(d > g for d, g in zip(dims, self.dims)):
            grow = tuple(max(d, g) for d, g in zip(dims, self.dims))
            self._grid = wp.HashGrid(*grow, device=self.device, dtype=self.scalar)
            self.dims = grow
        self._grid.build(x, self.scalar(self.cell))
