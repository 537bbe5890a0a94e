"""Neighbour search: a ``wp.HashGrid`` rebuilt every step over the current positions.

The cell edge is the kernel support of the bulk of the particles: support * max h, unless a few
particles have a much larger h (the hot, rarefied centre of a blast wave), in which case it is
capped at support * 2 median(h) so those few do not coarsen the grid for everybody. A query with
a radius larger than the cell visits more cells and stays exact. The grid dimensions cover the
particles' bounding box plus one cell, so cells never alias (wrap onto each other), up to a
per-dimension cap on the cell count.

Particle order in memory (:func:`cell_order`): a gather kernel reads the neighbours of particle
i; when consecutive particles sit in the same cell their neighbours overlap and stay in cache.
Particles mix as a flow evolves (a dam break folds its front over), so the runner sorts all
particle arrays by cell every few steps.

The order is canonical: the key is the cell of the position (a fixed edge for the whole run:
kernel support times the median initial h; origin at the particles' lower corner) with ties
broken by particle id, so it depends on positions and ids only, not on the order the particles
arrived in nor on an h that a restart's refresh recomputes. A restarted run, sorted the
same way after reading its snapshot, therefore continues with the very arrays of the run it
resumes. Fluid and wall particles are sorted within their own ranges (fluid stays first).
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
        h_max = float(h.max())
        return self.support * min(h_max, 2.0 * float(np.median(h)))

    def build(self, x: wp.array, h: wp.array) -> None:
        self.cell = self.cell_size(h.numpy())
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


def cell_order(x: np.ndarray, ids: np.ndarray, cell: float,
               ranges: list[tuple[int, int]]) -> np.ndarray:
    """The permutation that sorts each [start, stop) of ``ranges`` by (cell of edge ``cell``,
    id)."""
    x = np.asarray(x, dtype=np.float64)
    index = np.floor((x - x.min(axis=0)) / cell).astype(np.int64)
    dims = index.max(axis=0) + 1
    key = (index[:, 2] * dims[1] + index[:, 1]) * dims[0] + index[:, 0]
    order = np.empty(len(x), dtype=np.int64)
    for start, stop in ranges:
        order[start:stop] = start + np.lexsort((ids[start:stop], key[start:stop]))
    return order
