"""Particle lattices for scenes: boxes of fluid and the wall layers of a tank.

Positions are (N, 3) with unused components zero. The vertical axis is the last one in use
(y in 2-D, z in 3-D); the tank's inner faces are at 0 and at its length/width, its floor at 0.
"""

from __future__ import annotations

import numpy as np


def lattice(lower, upper, dx: float, dim: int) -> np.ndarray:
    """Cell-centred lattice points (spacing dx) filling the box [lower, upper] in ``dim`` axes."""
    axes = [np.arange(lower[k] + 0.5 * dx, upper[k] - 0.25 * dx, dx) for k in range(dim)]
    grids = np.meshgrid(*axes, indexing="ij")
    x = np.zeros((grids[0].size, 3))
    for k in range(dim):
        x[:, k] = grids[k].ravel()
    return x


def tank_walls(size, dx: float, layers: int, dim: int) -> np.ndarray:
    """``layers`` layers of wall particles around an open-topped tank of inner size ``size``
    (length[, width], height): every lattice point of the box grown by the layers on the sides
    and below that lies outside the inner box."""
    grow = layers * dx
    lower = [-grow] * dim
    upper = [size[k] + grow for k in range(dim - 1)] + [size[dim - 1]]
    x = lattice(lower, upper, dx, dim)
    inside = np.ones(len(x), dtype=bool)
    for k in range(dim):
        inside &= x[:, k] > 0.0
        if k < dim - 1:
            inside &= x[:, k] < size[k]
    return x[~inside]
