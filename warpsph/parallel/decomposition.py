"""Recursive coordinate bisection (Berger & Bokhari 1987) by particle count.

The ranks are split in two halves (sizes within one), and the particles with them: along the
longest side of the group's bounding box, at the coordinate that leaves the left half its share
of the group's particles; each half is split again until every group is one rank. The cut is
found by bisection on its coordinate with a global count per trial (one allreduce of a small
array per trial, every group of a level at once), so no rank ever holds another's particles.
The boxes tile all of space (the outer sides are infinite), each half-open [lower, upper).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .comm import Ranks

#: bisection passes on a cut's coordinate (float64: the interval is then below round-off)
PASSES = 60


@dataclass(frozen=True)
class Decomposition:
    """One box per rank: ``lower[r] <= x < upper[r]`` (component-wise) belongs to rank r."""

    lower: np.ndarray  # (K, 3)
    upper: np.ndarray

    @property
    def size(self) -> int:
        return len(self.lower)

    def owner(self, x: np.ndarray, first: list[int] | None = None) -> np.ndarray:
        """The rank whose box holds each position; the boxes ``first`` are tried first (the
        near ones: a particle moves less than the halo's width between redistributions), the
        others only for the positions none of those holds."""
        owner = np.full(len(x), -1, dtype=np.int64)
        for r in first or []:
            owner[self.inside(x, r)] = r
        left = np.flatnonzero(owner < 0)
        for r in range(self.size):
            if not len(left):
                break
            if first is None or r not in first:
                inside = self.inside(x[left], r)
                owner[left[inside]] = r
                left = left[~inside]
        return owner

    def near(self, r: int, width: float) -> list[int]:
        """The other ranks whose boxes come within ``width`` of box r."""
        gap = np.maximum(self.lower - self.upper[r], 0.0) + np.maximum(self.lower[r] - self.upper,
                                                                        0.0)
        close = np.sqrt(np.sum(gap * gap, axis=1)) < width
        return [int(k) for k in np.flatnonzero(close) if k != r]

    def inside(self, x: np.ndarray, r: int) -> np.ndarray:
        return np.all((x >= self.lower[r]) & (x < self.upper[r]), axis=1)

    def distance(self, x: np.ndarray, r: int) -> np.ndarray:
        """Distance from each position to box r (0 inside)."""
        gap = np.maximum(self.lower[r] - x, 0.0) + np.maximum(x - self.upper[r], 0.0)
        return np.sqrt(np.sum(gap * gap, axis=1))


def bisect(ranks: Ranks, x: np.ndarray, dim: int) -> Decomposition:
    """The boxes of ``ranks.size`` ranks for the positions ``x`` (each rank passes its own
    particles; every rank gets the same boxes)."""
    k = ranks.size
    lower = np.full((k, 3), -np.inf)
    upper = np.full((k, 3), np.inf)
    x = np.asarray(x, dtype=np.float64)
    groups = [(0, k)]  # [first rank, rank count) of each group of the level
    while any(count > 1 for _, count in groups):
        split = [(first, count) for first, count in groups if count > 1]
        member = [Decomposition(lower, upper).inside(x, first) for first, _ in split]
        n = len(split)
        lo = ranks.allreduce(np.array([x[m].min(axis=0) if m.any() else np.full(3, np.inf)
                                       for m in member]).reshape(n, 3), "min")
        hi = ranks.allreduce(np.array([x[m].max(axis=0) if m.any() else np.full(3, -np.inf)
                                       for m in member]).reshape(n, 3), "max")
        totals = ranks.allreduce(np.array([m.sum() for m in member], dtype=np.float64), "sum")
        extent = np.where(np.isfinite(hi - lo), hi - lo, 0.0)[:, :dim]
        axis = np.argmax(extent, axis=1)
        target = np.array([t * (c // 2) / c for t, (_, c) in zip(totals, split)])
        a = lo[np.arange(n), axis].copy()
        b = hi[np.arange(n), axis].copy()
        b = np.where(np.isfinite(b), np.nextafter(b, np.inf), 0.0)
        a = np.where(np.isfinite(a), a, 0.0)
        for _ in range(PASSES):
            mid = 0.5 * (a + b)
            below = ranks.allreduce(np.array([np.count_nonzero(x[m, ax] < c) for m, ax, c in
                                              zip(member, axis, mid)], dtype=np.float64), "sum")
            a = np.where(below < target, mid, a)
            b = np.where(below < target, b, mid)
        groups = [g for g in groups if g[1] == 1]
        for (first, count), ax, cut in zip(split, axis, b):
            half = count // 2
            left = slice(first, first + half)
            right = slice(first + half, first + count)
            upper[left, ax] = cut
            lower[right, ax] = cut
            groups += [(first, half), (first + half, count - half)]
    return Decomposition(lower, upper)
