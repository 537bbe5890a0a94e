"""Schemes: the ordered stages a scene's physics needs, and nothing else.

A *stage* is a thin launcher around one ``@wp.kernel`` (or the grid build). The derivative
stages run in order at every force evaluation; the leapfrog owns drift and kick.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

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
    reconstruct: bool = False  # viscosity on midpoint-reconstructed velocities
    conduction: float = 0.0  # artificial conductivity alpha_u


@dataclass(frozen=True)
class WeaklyCompressiblePhysics:
    """Free-surface water: Tait EOS, continuity density with delta-SPH, walls, gravity."""

    dim: int
    smoothing: SmoothingKind
    rho0: float
    c0: float
    gravity: tuple[float, float, float]
    alpha: float
    delta: float
    cfl: float
    force_factor: float
    beta: float = 0.0


def gas_energies(host: dict[str, np.ndarray], n: int) -> tuple[float, float]:
    """(internal, potential) energy of an ideal gas: sum m u, no potential."""
    return float(host["m"][:n].astype(np.float64) @ host["u"][:n].astype(np.float64)), 0.0


def tait_energies(physics: WeaklyCompressiblePhysics):
    """(elastic, potential) energy of Tait water: sum m e(rho) with de = P/rho^2 drho,
    e = B/rho0 (((rho/rho0)^6 - 1)/6 + rho0/rho - 1), and -sum m g . x (fluid only)."""
    b = physics.c0**2 * physics.rho0 / 7.0
    g = np.asarray(physics.gravity, dtype=np.float64)

    def energies(host: dict[str, np.ndarray], n: int) -> tuple[float, float]:
        m = host["m"][:n].astype(np.float64)
        s = host["rho"][:n].astype(np.float64) / physics.rho0
        e = b / physics.rho0 * ((s**6 - 1.0) / 6.0 + 1.0 / s - 1.0)
        return float(m @ e), float(-(m @ (host["x"][:n].astype(np.float64) @ g)))

    return energies


@dataclass(frozen=True)
class Scheme:
    derivatives: tuple[Stage, ...]
    integrator: object  # integrator.Leapfrog
    #: State field holding every particle's density at output (walls included)
    output_density: str = "rho"
    #: (host arrays, n_fluid) -> (internal, potential) energy of the fluid
    energies: Callable = gas_energies

    @property
    def uses_velocity_gradient(self) -> bool:
        """Whether a stage reads or writes State.grad_v (allocated only then): the stages say
        so with a ``uses_velocity_gradient`` attribute."""
        return any(getattr(s, "uses_velocity_gradient", False) for s in self.derivatives)

    def stage_lines(self) -> list[str]:
        """Every stage of one step, in execution order, for ``warpsph show``."""
        lines = [self.integrator.describe_drift(first=True)]
        lines += [f"{s.name}: {s.describe()}" for s in self.derivatives]
        lines += [self.integrator.describe_kick(), self.integrator.describe_drift(first=False)]
        return lines


def build_scheme(physics: GasPhysics | WeaklyCompressiblePhysics, model: Model) -> Scheme:
    """Assemble the stages of ``physics`` for ``model``."""
    from . import stages
    from .integrator import DENSITY, Leapfrog, TimeStepControl, WeaklyCompressibleTimeStep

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
    if isinstance(physics, WeaklyCompressiblePhysics):
        grid = stages.BuildNeighbourGrid(model, physics.smoothing)
        derivatives = (grid, stages.TaitEOS(model, physics))
        if model.n_moving < model.n:
            derivatives += (stages.AdamiWalls(model, physics, grid),)
        derivatives += (
            stages.ContinuityDensity(model, physics, grid),
            stages.PairForces(model, physics, grid, energy=False, density_field="rho_pred",
                              reach_field="h"),
        )
        if any(physics.gravity):
            derivatives += (stages.Gravity(model, physics.gravity),)
        control = WeaklyCompressibleTimeStep(c0=physics.c0, alpha=physics.alpha, dim=physics.dim,
                                             n_fluid=model.n_moving, cfl=physics.cfl,
                                             force_factor=physics.force_factor)
        return Scheme(derivatives, Leapfrog(model, control, DENSITY), output_density="rho_pred",
                      energies=tait_energies(physics))
    raise TypeError(f"no scheme for physics {type(physics).__name__}")
