"""Schemes: the ordered stages a scene's physics needs, and nothing else.

A *stage* is a thin launcher around one ``@wp.kernel`` (or the grid build). The derivative
stages run in order at every force evaluation; the leapfrog owns drift and kick.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from .config import SmoothingKind
from .state import Model, State


class Stage(Protocol):
    """One step of a force evaluation."""

    name: str
    #: also run when refreshing density / pressure at output times (no force needed there)
    refresh_on_output: bool

    def describe(self) -> str: ...

    def __call__(self, state: State) -> None: ...


@dataclass(frozen=True)
class GasPhysics:
    """An ideal gas with adaptive h, Monaghan viscosity and the energy equation."""

    dim: int
    gamma: float
    smoothing: SmoothingKind
    eta: float
    alpha: float
    beta: float
    balsara: bool
    cfl: float
    force_factor: float
    h_tolerance: float
    h_max_iterations: int


@dataclass(frozen=True)
class Scheme:
    derivatives: tuple[Stage, ...]
    integrator: object  # integrator.Leapfrog

    def stage_lines(self) -> list[str]:
        """Every stage of one step, in execution order, for ``warpsph show``."""
        lines = [self.integrator.describe_drift(first=True)]
        lines += [f"{s.name}: {s.describe()}" for s in self.derivatives]
        lines += [self.integrator.describe_kick(), self.integrator.describe_drift(first=False)]
        return lines


def build_scheme(physics: GasPhysics, model: Model) -> Scheme:
    """Assemble the stages of ``physics`` for ``model``."""
    from . import stages
    from .integrator import Leapfrog, TimeStepControl

    if isinstance(physics, GasPhysics):
        grid = stages.BuildNeighbourGrid(model, physics.smoothing)
        derivatives = (
            grid,
            stages.AdaptiveSummationDensity(model, physics, grid),
            stages.IdealGasEOS(model, physics.gamma),
            stages.GasForces(model, physics, grid),
        )
        control = TimeStepControl(cfl=physics.cfl, force_factor=physics.force_factor)
        return Scheme(derivatives, Leapfrog(model, control))
    raise TypeError(f"no scheme for physics {type(physics).__name__}")
