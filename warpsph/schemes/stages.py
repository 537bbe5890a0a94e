"""Stages every scheme shares. A stage is a thin launcher around one kernel: a ``name``,
whether it runs again when density and pressure are refreshed for an output
(``refresh_on_output``), ``describe()`` for ``warpsph show``, the ``kernels`` it launches, and
``__call__(particles)``."""

from __future__ import annotations

from ..kernels.smoothing import SUPPORT
from ..neighbours import NeighbourGrid
from ..particles import Model


class BuildNeighbourGrid:
    name = "neighbour-grid"
    refresh_on_output = True
    kernels = ()

    def __init__(self, model: Model, smoothing):
        self.grid = NeighbourGrid(model.dim, SUPPORT[smoothing], model.scalar, model.device)

    def describe(self) -> str:
        return "wp.HashGrid rebuilt over the predicted positions, cell = kernel support"

    def __call__(self, p) -> None:
        self.grid.build(p.x)
