"""Neighbour search: a ``wp.HashGrid`` rebuilt every step over the current positions.

The cell edge is the kernel support of the bulk of the particles: support * max h, unless a few
particles have a much larger h (the hot, rarefied centre of a blast wave), in which case it is
capped at support * 2 mean(h) so those few do not coarsen the grid for everybody. A query with a
radius larger than the cell visits more cells and stays exact, and any cell edge gives the same
neighbours, so the edge is kept while the ideal one stays within :data:`CELL_TOLERANCE` (a step
replayed as a CUDA graph keeps its grid). The grid's dimensions cover the particles' bounding
box plus two cells, with headroom, so cells do not alias (wrap onto each other) and the grid is
not reallocated inside a step; both are decided on the host from the step report, between steps.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

MAX_CELLS = {1: 1 << 20, 2: 2048, 3: 160}


#: relative change of the ideal cell edge that makes the grid adopt it
CELL_TOLERANCE = 0.1
#: the grid's dimensions are allocated this much larger than the particles need
HEADROOM = 1.25


class NeighbourGrid:
    """Owns the hash grid: ``configure(cell, lower, upper)`` between steps, ``build(x)`` before
    the neighbour loops of a step."""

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

    def ideal_cell(self, h_max: float, h_mean: float) -> float:
        """support max(h), at most support 2 mean(h)."""
        return self.support * min(h_max, 2.0 * h_mean)

    def cell_size(self, h: np.ndarray) -> float:
        return self.ideal_cell(float(np.max(h)), float(np.mean(h, dtype=np.float64)))

    def configure(self, cell: float, lower, upper) -> bool:
        """Use cells of edge ``cell`` for particles in the box [lower, upper]; True if the grid
        changed (a new edge, or new, larger dimensions)."""
        cap = MAX_CELLS[self.dim]
        extent = np.asarray(upper, dtype=np.float64) - np.asarray(lower, dtype=np.float64)
        needed = tuple(min(cap, math.ceil(extent[k] / cell) + 2) if k < self.dim else 1
                       for k in range(3))
        changed = cell != self.cell
        self.cell = cell
        if self._grid is None or any(d > g for d, g in zip(needed, self.dims)):
            self.dims = tuple(min(cap, math.ceil(HEADROOM * d)) if k < self.dim else 1
                              for k, d in enumerate(needed))
            self._grid = wp.HashGrid(*self.dims, device=self.device, dtype=self.scalar)
            changed = True
        return changed

    def adapt(self, h_max: float, h_mean: float, lower, upper) -> bool:
        """Adopt the ideal cell edge if it moved by more than CELL_TOLERANCE; grow the grid if the
        box needs it. True if the grid changed."""
        ideal = self.ideal_cell(h_max, h_mean)
        cell = ideal if abs(ideal - self.cell) > CELL_TOLERANCE * self.cell else self.cell
        return self.configure(cell, lower, upper)

    def build(self, x: wp.array) -> None:
        """Bin the points ``x`` into the cells."""
        self._grid.build(x, self.scalar(self.cell))
