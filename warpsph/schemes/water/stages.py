"""The water scheme's stages: a launcher around one kernel each."""

from __future__ import annotations

from ...particles import Model
from ..stages import BuildNeighbourGrid
from .kernels import continuity_kernel, force_kernel, tait_kernel, wall_kernel, water_struct
from .parameters import WaterPhysics


def water_params(model: Model, physics: WaterPhysics):
    """The WaterParams struct of ``physics``."""
    T = model.scalar
    p = water_struct(T)()
    p.rho0, p.c0, p.tait_b = T(physics.rho0), T(physics.c0), T(physics.tait_b)
    p.gravity = model.vector(*physics.gravity)
    p.delta, p.h = T(physics.delta), T(physics.h)
    p.alpha, p.epsilon = T(physics.alpha), T(0.01)
    return p


class _WaterStage:
    def __init__(self, model: Model, physics: WaterPhysics, kernel):
        self.model, self.physics, self.kernel = model, physics, kernel
        self.kernels = (kernel,)
        self.params = water_params(model, physics)


class TaitEOS(_WaterStage):
    name = "eos"
    refresh_on_output = True

    def __init__(self, model: Model, physics: WaterPhysics):
        super().__init__(model, physics, tait_kernel(model.scalar))

    def describe(self) -> str:
        ph = self.physics
        return (f"Tait P = B ((rho/rho0)^7 - 1), B = c0^2 rho0 / 7, c0 = {ph.c0:.4g}, "
                f"rho0 = {ph.rho0:g}")

    def __call__(self, p) -> None:
        self.model.launch(self.kernel, self.model.n_moving, [p, self.params], split=False)


class _NeighbourStage(_WaterStage):
    def __init__(self, model: Model, physics: WaterPhysics, grid: BuildNeighbourGrid, kernel):
        super().__init__(model, physics, kernel)
        self.grid = grid.grid


class AdamiWalls(_NeighbourStage):
    name = "walls"
    refresh_on_output = True

    def __init__(self, model: Model, physics: WaterPhysics, grid: BuildNeighbourGrid):
        super().__init__(model, physics, grid,
                         wall_kernel(physics.smoothing, model.dim, model.scalar))

    def describe(self) -> str:
        return ("fixed wall particles: pressure extrapolated from the fluid with the hydrostatic "
                "term (Adami, Hu & Adams 2012), density from the inverse Tait equation")

    def __call__(self, p) -> None:
        n_wall = self.model.n - self.model.n_moving
        self.model.launch(self.kernel, n_wall, [self.grid.id, p, self.params],
                          start=self.model.n_moving)


class ContinuityDensity(_NeighbourStage):
    name = "continuity"
    refresh_on_output = False

    def __init__(self, model: Model, physics: WaterPhysics, grid: BuildNeighbourGrid):
        super().__init__(model, physics, grid, continuity_kernel(
            physics.smoothing, model.dim, model.scalar, physics.delta > 0))

    def describe(self) -> str:
        if self.physics.delta > 0:
            return (f"continuity equation D rho/Dt with delta-SPH density diffusion, delta = "
                    f"{self.physics.delta:g} (Molteni & Colagrossi 2009, hydrostatic correction of "
                    "Fourtakas et al. 2019); fixed h")
        return "continuity equation D rho/Dt; fixed h"

    def __call__(self, p) -> None:
        self.model.launch(self.kernel, self.model.n_moving, [self.grid.id, p, self.params])


class WaterForces(_NeighbourStage):
    name = "forces"
    refresh_on_output = False

    def __init__(self, model: Model, physics: WaterPhysics, grid: BuildNeighbourGrid):
        super().__init__(model, physics, grid,
                         force_kernel(physics.smoothing, model.dim, model.scalar))

    def describe(self) -> str:
        g = tuple(float(c) for c in self.physics.gravity)
        return (f"symmetric pressure force, Monaghan viscosity alpha = {self.physics.alpha:g} "
                f"(no beta), gravity g = {g}")

    def __call__(self, p) -> None:
        self.model.launch(self.kernel, self.model.n_moving, [self.grid.id, p, self.params])
