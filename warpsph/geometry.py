"""Particle lattices for scenes (boxes of fluid, the wall layers of a tank) and radial binning.

Positions are (N, 3) with unused components zero. The vertical axis is the last one in use
(y in 2-D, z in 3-D); the tank's inner faces are at 0 and at its length/width, its floor at 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Domain:
    """The axis-aligned box the moving particles must stay in (bounds may be infinite);
    a particle outside it has escaped: through a wall, or flung out by an instability."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    @staticmethod
    def around(lower, upper, margin: float, dim: int) -> "Domain":
        """The box [lower - margin, upper + margin] in ``dim`` axes, unbounded in the others."""
        lo = [lower[k] - margin if k < dim else -np.inf for k in range(3)]
        hi = [upper[k] + margin if k < dim else np.inf for k in range(3)]
        return Domain(tuple(lo), tuple(hi))

    def outside(self, x: np.ndarray) -> np.ndarray:
        """Mask of the rows of ``x`` (N, 3) outside the box."""
        return np.any((x < np.asarray(self.lower)) | (x > np.asarray(self.upper)), axis=1)

    def holds(self, lower, upper) -> bool:
        """Whether the box [lower, upper] (3 components each) lies inside, bounds included."""
        return not any(a < lo or b > hi
                       for a, b, lo, hi in zip(lower, upper, self.lower, self.upper))

    def describe(self) -> str:
        return " x ".join(f"[{lo:g}, {hi:g}]" for lo, hi in zip(self.lower, self.upper)
                          if np.isfinite(lo) or np.isfinite(hi))


def escape_distance(gamma: float, pressure: float, density: float, speed: float, t: float) -> float:
    """How far a free edge of gas moving at ``speed`` can expand into vacuum in a time t: at most
    at |v| + 2 c / (gamma - 1), the vacuum-front speed (Toro 2009, eq. 4.82)."""
    c = np.sqrt(gamma * pressure / density)
    return (abs(speed) + 2.0 * c / (gamma - 1.0)) * t


def free_gas_box(dim: int, gamma: float, pressure: float, density: float, t_end: float,
                 dx: float, half_width: float = 0.5) -> Domain:
    """The domain of gas filling the box [-half_width, half_width]^dim with free edges at rest:
    the box grown by the edges' expansion by t_end and 4 dx."""
    margin = escape_distance(gamma, pressure, density, 0.0, t_end) + 4.0 * dx
    return Domain.around([-half_width] * dim, [half_width] * dim, margin, dim)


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


@dataclass(frozen=True)
class Box:
    """A solid box (an obstacle standing in a tank): its lower and upper corners, and how deep
    inside it a fluid particle must be to have gone through it (``leak_depth``: its particles
    stand dx/2 inside the faces, so a spacing)."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    leak_depth: float = 0.0

    def leak_zone(self) -> Box:
        """The part of the box a fluid particle must not reach."""
        return self.shrunk(self.leak_depth)

    def contains(self, x: np.ndarray) -> np.ndarray:
        """Mask of the rows of ``x`` (N, 3) strictly inside the box (its first dim axes)."""
        d = len(self.lower)
        return np.all((x[:, :d] > np.asarray(self.lower)) & (x[:, :d] < np.asarray(self.upper)),
                      axis=1)

    def describe(self) -> str:
        return " x ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in zip(self.lower, self.upper))

    def shrunk(self, by: float) -> Box:
        return Box(tuple(lo + by for lo in self.lower), tuple(hi - by for hi in self.upper))

    def with_leak_depth(self, depth: float) -> Box:
        return Box(self.lower, self.upper, depth)


def box_walls(box: Box, dx: float, layers: int, dim: int,
              fixed: tuple[int, ...] = ()) -> tuple[np.ndarray, Box]:
    """Wall particles of a solid box, built as the tank's are: a cell-centred lattice of
    spacing dx, ``round(length / dx)`` points along each axis, every point within ``layers``
    spacings of a face (the inside of a large box left empty; a small one is solid); and the box
    those particles stand for, their outer centres +- dx/2 (the tank's faces lie dx/2 outside
    its wall particles too). Along each axis the lattice is centred on the box, except at the
    faces listed in ``fixed`` (axis k: the lower face k, e.g. the floor it stands on, stays)."""
    lower, upper = [], []
    for k in range(dim):
        count = max(1, round((box.upper[k] - box.lower[k]) / dx))
        if k in fixed:
            lo = box.lower[k]
        else:
            lo = 0.5 * (box.lower[k] + box.upper[k]) - 0.5 * count * dx
        lower.append(lo)
        upper.append(lo + count * dx)
    x = lattice(lower, upper, dx, dim)
    depth = np.min(np.concatenate([x[:, :dim] - np.asarray(lower),
                                   np.asarray(upper) - x[:, :dim]], axis=1), axis=1)
    return x[depth < layers * dx], Box(tuple(lower), tuple(upper))


def tank_domain(size, thickness: float, dim: int) -> Domain:
    """The inside of an open-topped tank (as in :func:`tank_walls`) grown by the wall
    thickness on the sides and below, unbounded above: fluid beyond it went through a wall."""
    lower = [-thickness] * dim + [-np.inf] * (3 - dim)
    upper = [size[k] + thickness for k in range(dim - 1)] + [np.inf] * (4 - dim)
    return Domain(tuple(lower), tuple(upper))


def radial_profile(x: np.ndarray, values: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres and mean ``values`` of the radial bins [edges[k], edges[k+1]) holding particles."""
    r = np.linalg.norm(np.asarray(x, dtype=np.float64), axis=1)
    values = np.asarray(values, dtype=np.float64)
    index = np.digitize(r, edges) - 1
    ok = (index >= 0) & (index < len(edges) - 1)
    count = np.bincount(index[ok], minlength=len(edges) - 1)
    total = np.bincount(index[ok], weights=values[ok], minlength=len(edges) - 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    filled = count > 0
    return centres[filled], total[filled] / count[filled]
