"""A run's particles split over ranks: the boxes, the halo's width, when to redistribute.

The halo of a rank is every particle within ``width`` of its box: the largest kernel support
(support x the largest h) times 1 + :data:`MARGIN` (two supports). Owned particles may leave
their box and ghosts move in and out of the halo's reach until the next redistribution; it is
due once the
motion since the last one, bounded from the step reports (a leapfrog step moves a particle by at
most dt max(|v| before, |v| after)), could bring a pair within the support that the halo lacks:
``reach + 2 moved > width`` with the reach of the next step (h may grow 25 % in it) and its
motion. A redistribution that finds the owned counts more uneven than :data:`IMBALANCE` cuts
the boxes again (recursive coordinate bisection, warpsph.parallel.decomposition).
"""

from __future__ import annotations

import numpy as np

from .comm import Ranks
from .decomposition import Decomposition, bisect
from .halo import Local, redistribute

#: the halo's width beyond the largest support, as a fraction of it (0.5 redistributed the
#: main job 471 times in 6103 steps: 28.5 s on 2 ranks; 1.0: 144 times, 22.5 s, both with the
#: exchanges then on the host)
MARGIN = 1.0
#: largest owned fluid count over the mean that a redistribution accepts without new boxes
IMBALANCE = 1.1
#: h may grow this much in one step (the Newton iteration's bound on one pass)
H_GROWTH = 1.25


class Domain:
    """This rank's view of the split: ``distribute`` the particles (cutting the boxes where
    needed), ``advanced`` after each step, ``due`` when to distribute them again."""

    def __init__(self, ranks: Ranks, dim: int, support: float):
        self.ranks, self.dim, self.support = ranks, dim, support
        self.decomposition: Decomposition | None = None
        self.width = 0.0
        self.moved = 0.0  # bound on any particle's motion since the last redistribution
        self.speed = 0.0  # the fluid's largest speed at the last report
        self.redistributions = 0
        self.rebalances = 0

    def distribute(self, fields: dict[str, np.ndarray], keys: np.ndarray, fluid: np.ndarray,
                   h_max: float, owned_fluid: int) -> Local:
        """This rank's particles and halo from those it holds now (any split of them all); new
        boxes first if there are none or the owned fluid counts are too uneven."""
        counts = self.ranks.allgather(owned_fluid)
        uneven = max(counts) > IMBALANCE * max(np.mean(counts), 1.0)
        if self.decomposition is None or uneven:
            self.rebalances += self.decomposition is not None
            x = np.asarray(fields["x"], dtype=np.float64)[fluid]
            self.decomposition = bisect(self.ranks, x, self.dim)
        self.width = self.support * h_max * (1.0 + MARGIN)
        self.moved = 0.0
        self.redistributions += 1
        return redistribute(self.ranks, self.decomposition, self.width, fields, keys, fluid)

    def advanced(self, dt: float, speed: float) -> None:
        """A step of ``dt`` whose report found the fluid's largest speed ``speed``."""
        self.moved += dt * max(self.speed, speed)
        self.speed = speed

    def due(self, h_max: float, dt_next: float, speed: float) -> bool:
        """Whether the next step could need a particle the halo lacks."""
        moved = self.moved + 2.0 * dt_next * speed  # with the next step's, at twice the speed
        return self.support * H_GROWTH * h_max + 2.0 * moved > self.width

    def owner_of(self, points) -> tuple[int, ...]:
        """The rank whose box holds each point."""
        if not len(points):
            return ()
        x = np.array([tuple(p) + (0.0,) * (3 - len(p)) for p in points], dtype=np.float64)
        return tuple(int(r) for r in self.decomposition.owner(x))


def share(n: int, ranks: Ranks) -> slice:
    """This rank's contiguous share of n items (before the first distribution)."""
    return slice(n * ranks.rank // ranks.size, n * (ranks.rank + 1) // ranks.size)


def gather_owned(ranks: Ranks, arrays: dict[str, np.ndarray], owned: np.ndarray,
                 by: str, everywhere: bool = False) -> dict[str, np.ndarray] | None:
    """Every rank's owned rows of ``arrays``, concatenated and sorted by the array ``by``, on
    rank 0 (None elsewhere) or, with ``everywhere``, on every rank."""
    mine = {name: a[owned] for name, a in arrays.items()}
    parts = ranks.allgather(mine) if everywhere else ranks.gather(mine)
    if parts is None:
        return None
    merged = {name: np.concatenate([p[name] for p in parts]) for name in mine}
    order = np.argsort(merged[by], kind="stable")
    return {name: a[order] for name, a in merged.items()}
