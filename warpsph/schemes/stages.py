"""Stages every scheme shares. A stage is a thin launcher around one kernel: a ``name``,
whether it runs again when density and pressure are refreshed for an output
(``refresh_on_output``), ``describe()`` for ``warpsph show``, the ``kernels`` it launches, and
``__call__(particles)``."""

from __future__ import annotations

import warp as wp

from ..kernels.smoothing import SUPPORT
from ..neighbours import NeighbourGrid, NeighbourSearch
from ..particles import Model


class PassViews:
    """What a pass reads of each neighbour, one ``View`` struct per particle (packed by a
    streaming kernel before the pass), allocated here, at the stage's construction, not in its
    first call (on CUDA a restart's first step may be a graph's capture); and the pass's
    arguments over the particles: a ``Pass`` struct that ``bind(q, views, p)`` fills, one
    object for the particles ``p``, so that the recorded launches replay."""

    def __init__(self, model: Model, View, Pass, bind):
        self.array = wp.empty(model.n, dtype=View, device=model.device)
        self.Pass, self.bind = Pass, bind
        self._arguments = None  # (the particles' struct, the pass's)

    @property
    def bytes_per_particle(self) -> int:
        return wp.types.type_size_in_bytes(self.array.dtype)

    def arguments(self, p):
        if self._arguments is None or self._arguments[0] is not p:
            q = self.Pass()
            self.bind(q, self.array, p)
            self._arguments = (p, q)
        return self._arguments[1]


class FindNeighbours:
    """The neighbours of the step's passes (warpsph.neighbours.NeighbourSearch)."""

    name = "neighbours"
    refresh_on_output = True

    def __init__(self, model: Model, smoothing, mode: str = "grid", radius: float = 0.0,
                 skin: float = 0.0, rows: str = "half"):
        reach = (radius + skin) / radius if mode == "list" else 1.0
        grid = NeighbourGrid(model.dim, SUPPORT[smoothing], model.scalar, model.device, reach)
        self.model = model
        self.search = NeighbourSearch(grid, mode, radius, skin, model.n, model.n_moving, rows)

    @property
    def kernels(self) -> list:
        return self.search.kernels

    def describe(self) -> str:
        if self.search.full:
            return (f"full Verlet list: on each row every particle within (support + skin / 2) "
                    f"max(h, h_reach) + skin / 2 h_min (skin {self.search.skin_h:g} h), in the "
                    "order of the build's cells (half the grid's edge); a pass past a row's reach, "
                    "a row beyond the capacity or one that outgrew its room scans those cells "
                    "(the same sums); rebuilt when a particle may have moved half the skin's "
                    "length, when a pass reached past a row, after a sort by cell or a new grid "
                    "cell")
        if self.search.mode == "list":
            return (f"half Verlet list of the neighbours within the support "
                    f"{self.search.radius:.4g} + a skin {self.search.skin:.4g} (CSR built over "
                    "cells of the list radius, each pair of fluid particles on one row, visited "
                    "in slabs of even then odd number, a wall's row only the fluid's), rebuilt "
                    "when a particle may have moved half the skin, after a sort by cell, or "
                    "when it outgrew its capacity")
        return "wp.HashGrid rebuilt over the predicted positions, cell = kernel support"

    def __call__(self, p) -> None:
        self.search.update(p, self.model.launch)
