"""Particle order in memory: sorted by grid cell, the same way on every run.

A gather kernel reads the neighbours of particle i; when consecutive particles sit in the same
cell their neighbours overlap and stay in cache. Particles mix as a flow evolves (a dam break
folds its front over), so the runner sorts every particle array by cell at the start, at every
output and every ``every`` steps: 2-3x faster neighbour loops once a flow has mixed.

The order is canonical: the key is the cell of the position (a fixed edge for the whole run:
kernel support times the median initial h; origin at the particles' lower corner) with ties
broken by particle id, so it depends on positions and ids only, not on the order the particles
arrived in. Fluid and wall particles are sorted within their own ranges (fluid stays first).
"""

from __future__ import annotations

import numpy as np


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


class MemoryOrder:
    """Sorts a scheme's particles by cell (edge ``cell``) every ``every`` steps (0: never)."""

    def __init__(self, scheme, cell: float, every: int):
        self.scheme, self.cell, self.every = scheme, cell, every
        n, n_moving = scheme.model.n, scheme.model.n_moving
        self.ranges = [(0, n_moving), (n_moving, n)]

    def due(self, step: int) -> bool:
        return bool(self.every) and step % self.every == 0

    def sort(self, p) -> None:
        if not self.every:
            return
        order = cell_order(p.x.numpy(), p.id.numpy(), self.cell, self.ranges)
        self.scheme.permute(p, order)
