"""Particle order in memory: sorted by neighbour-grid cell.

A gather kernel reads the neighbours of particle i; when consecutive particles sit in the same
cell their neighbours overlap and stay in cache. Particles mix as a flow evolves (a dam break
folds its front over), so the runner sorts all particle arrays by cell every few steps.

The order is canonical: the key is the cell of the position (cell edge: kernel support times the
median h, origin at the particles' lower corner) with ties broken by particle id, so it depends
on the particles' values only, not on the order they arrived in. A restarted run, sorted the
same way after reading its snapshot, therefore continues with the very arrays of the run it
resumes. Fluid and wall particles are sorted within their own ranges (fluid stays first).
"""

from __future__ import annotations

import numpy as np


def cell_order(x: np.ndarray, h: np.ndarray, ids: np.ndarray, support: float,
               ranges: list[tuple[int, int]]) -> np.ndarray:
    """The permutation that sorts each [start, stop) of ``ranges`` by (cell, id)."""
    x = np.asarray(x, dtype=np.float64)
    cell = support * float(np.median(h))
    index = np.floor((x - x.min(axis=0)) / cell).astype(np.int64)
    dims = index.max(axis=0) + 1
    key = (index[:, 2] * dims[1] + index[:, 1]) * dims[0] + index[:, 0]
    order = np.empty(len(x), dtype=np.int64)
    for start, stop in ranges:
        order[start:stop] = start + np.lexsort((ids[start:stop], key[start:stop]))
    return order
