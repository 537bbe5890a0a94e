"""The stages of the gas scheme: thin launchers around one kernel each."""

from __future__ import annotations

import numpy as np
import warp as wp

from .config import SmoothingKind
from .kernels.boundary import adami_wall_kernel
from .kernels.common import water_struct
from .kernels.density import continuity_kernel, density_kernel, density_struct
from .kernels.eos import ideal_gas_kernel, tait_kernel
from .kernels.forces import body_force_kernel, gas_force_kernel, viscosity_struct
from .kernels.smoothing import SUPPORT
from .launch import PerWorker
from .neighbours import NeighbourGrid
from .state import Model, State


class SimulationError(RuntimeError):
    """The run cannot go on (non-finite values, a failed iteration): CLI exit code 1."""


def require_velocity_gradient(state: State, model: Model) -> None:
    """The kernels index grad_v without bounds checks: refuse a state made without it."""
    if state.grad_v.shape[0] != model.n:
        raise ValueError("the reconstructed viscosity needs the velocity gradient: make the state "
                         "with State.from_initial(..., velocity_gradient=True)")


class BuildNeighbourGrid:
    name = "neighbour-grid"
    refresh_on_output = True

    def __init__(self, model: Model, kind: SmoothingKind):
        self.grid = NeighbourGrid(model.dim, SUPPORT[kind], model.scalar, model.device)

    def describe(self) -> str:
        return "wp.HashGrid rebuilt over the predicted positions, cell = kernel support"

    def __call__(self, state: State) -> None:
        self.grid.build(state.x, state.h)


class AdaptiveSummationDensity:
    name = "density"
    refresh_on_output = True

    def __init__(self, model: Model, physics, grid: BuildNeighbourGrid):
        self.model = model
        self.grid = grid.grid
        #: sums State.grad_v (for a reconstructed viscosity) instead of div v and curl v alone
        self.uses_velocity_gradient = physics.reconstruct
        self.kernel = density_kernel(physics.smoothing, model.dim, model.scalar,
                                     gradient=self.uses_velocity_gradient)
        p = density_struct(model.scalar)()
        p.eta = model.scalar(physics.eta)
        p.tolerance = model.scalar(physics.h_tolerance)
        p.max_iterations = physics.h_max_iterations
        self.params = p
        self.physics = physics
        n_extra = model.launch.workers(model.n) - 1  # threads a launch over n really uses
        self.reach_buffers = [wp.zeros(model.n, dtype=model.scalar, device=model.device)
                              for _ in range(n_extra)]

    def describe(self) -> str:
        ph = self.physics
        return (f"summation density, h = {ph.eta} (m/rho)^(1/d) by Newton iteration "
                f"(tolerance {ph.h_tolerance}, at most {ph.h_max_iterations} passes), grad-h Omega, "
                + ("velocity gradient (div v, curl v)" if self.uses_velocity_gradient
                   else "div v, curl v"))

    def __call__(self, state: State) -> None:
        if self.uses_velocity_gradient:
            require_velocity_gradient(state, self.model)
        # h_reach is the kernel's one scatter (a running maximum): one buffer per thread
        reach = [state.h_reach, *self.reach_buffers]
        for buffer in reach:
            buffer.zero_()
        self.model.launch(self.kernel, self.model.n,
                          [self.grid.id, state.x, state.v_pred, state.m, self.params, state.h,
                           state.rho, state.omega, state.div_v, state.curl_v, state.grad_v,
                           PerWorker(reach),
                           state.h_iterations])
        if self.model.launch.workers(self.model.n) > 1:
            combined = state.h_reach.numpy()  # CPU only: a view that writes through
            for buffer in self.reach_buffers:
                np.maximum(combined, buffer.numpy(), out=combined)
        iterations = state.h_iterations.numpy()
        failed = np.flatnonzero(iterations < 0)
        if failed.size:
            ids = state.id.numpy()[failed]
            raise SimulationError(
                f"smoothing-length iteration did not converge in {self.physics.h_max_iterations} "
                f"passes for {failed.size} particle(s), ids {ids[:10].tolist()}")


class IdealGasEOS:
    name = "eos"
    refresh_on_output = True

    def __init__(self, model: Model, gamma: float):
        self.model = model
        self.gamma = gamma
        self.kernel = ideal_gas_kernel(model.scalar)

    def describe(self) -> str:
        return f"ideal gas P = (gamma-1) rho u, c = sqrt(gamma (gamma-1) u), gamma = {self.gamma:g}"

    def __call__(self, state: State) -> None:
        self.model.launch(self.kernel, self.model.n,
                          [state.rho, state.u_pred, self.model.scalar(self.gamma),
                           state.pressure, state.sound_speed], split=False)


class PairForces:
    """Symmetric pressure force + Monaghan viscosity (+ energy equation for a gas)."""

    name = "forces"
    refresh_on_output = False

    def __init__(self, model: Model, physics, grid: BuildNeighbourGrid, *, energy: bool,
                 density_field: str, reach_field: str):
        self.model = model
        self.grid = grid.grid
        self.physics = physics
        self.energy = energy
        self.density_field = density_field  # rho (summation) or rho_pred (continuity)
        self.reach_field = reach_field  # h_reach (adaptive h) or h (fixed, uniform h)
        self.reconstruct = getattr(physics, "reconstruct", False)
        self.uses_velocity_gradient = self.reconstruct  # reads State.grad_v
        self.conduction = getattr(physics, "conduction", 0.0)
        self.kernel = gas_force_kernel(physics.smoothing, model.dim, model.scalar,
                                       getattr(physics, "balsara", False), energy, self.reconstruct,
                                       self.conduction > 0.0)
        p = viscosity_struct(model.scalar)()
        p.alpha = model.scalar(physics.alpha)
        p.beta = model.scalar(physics.beta)
        p.epsilon = model.scalar(0.01)
        # the mean particle spacing in units of h (h = eta dx)
        p.eta_crit = model.scalar(1.0 / physics.eta if self.reconstruct else 0.0)
        p.alpha_u = model.scalar(self.conduction)
        self.params = p

    def describe(self) -> str:
        ph = self.physics
        switch = " with Balsara switch" if getattr(ph, "balsara", False) else ""
        if self.reconstruct:
            switch += (", on velocities reconstructed to the pair midpoint (van Leer limiter; "
                       "Frontiere et al. 2017)")
        if self.energy:
            heat = (f", artificial conductivity alpha_u = {self.conduction:g} (Price 2008)"
                    if self.conduction > 0.0 else "")
            return (f"symmetric pressure force with grad-h terms, Monaghan viscosity alpha = "
                    f"{ph.alpha:g}, beta = {ph.beta:g}{switch}, energy equation du/dt{heat}")
        return (f"symmetric pressure force, Monaghan viscosity alpha = {ph.alpha:g}, "
                f"beta = {ph.beta:g}")

    def __call__(self, state: State) -> None:
        if self.uses_velocity_gradient:
            require_velocity_gradient(state, self.model)
        rho = getattr(state, self.density_field)
        reach = getattr(state, self.reach_field)
        # walls, stored after the fluid, get no acceleration: launch over the moving particles
        self.model.launch(self.kernel, self.model.n_moving,
                          [self.grid.id, state.x, state.v_pred, state.m, state.h, reach, rho,
                           state.omega, state.pressure, state.sound_speed, state.u_pred,
                           state.div_v, state.curl_v, state.grad_v, self.params, state.accel,
                           state.du_dt, state.v_signal])


def GasForces(model: Model, physics, grid: BuildNeighbourGrid) -> PairForces:
    return PairForces(model, physics, grid, energy=True, density_field="rho", reach_field="h_reach")


class TaitEOS:
    name = "eos"
    refresh_on_output = True

    def __init__(self, model: Model, physics):
        self.model = model
        self.physics = physics
        self.kernel = tait_kernel(model.scalar)

    def describe(self) -> str:
        ph = self.physics
        return (f"Tait P = B ((rho/rho0)^7 - 1), B = c0^2 rho0 / 7, c0 = {ph.c0:.4g}, "
                f"rho0 = {ph.rho0:g}")

    def __call__(self, state: State) -> None:
        T = self.model.scalar
        self.model.launch(self.kernel, self.model.n_moving,
                          [state.rho_pred, T(self.physics.rho0), T(self.physics.c0),
                           state.pressure, state.sound_speed], split=False)


def water_params(model: Model, physics):
    """The WaterParams struct of ``physics`` (rho0, c0, B, gravity, delta)."""
    T = model.scalar
    p = water_struct(T)()
    p.rho0, p.c0, p.tait_b = T(physics.rho0), T(physics.c0), T(physics.c0**2 * physics.rho0 / 7.0)
    p.gravity = model.vector(*physics.gravity)
    p.delta = T(physics.delta)
    return p


class AdamiWalls:
    name = "walls"
    refresh_on_output = True

    def __init__(self, model: Model, physics, grid: BuildNeighbourGrid):
        self.model = model
        self.grid = grid.grid
        self.kernel = adami_wall_kernel(physics.smoothing, model.dim, model.scalar)
        self.params = water_params(model, physics)

    def describe(self) -> str:
        return ("fixed wall particles: pressure extrapolated from the fluid with the hydrostatic "
                "term (Adami, Hu & Adams 2012), density from the inverse Tait equation")

    def __call__(self, state: State) -> None:
        n_wall = self.model.n - self.model.n_moving
        self.model.launch(self.kernel, n_wall,
                          [self.grid.id, state.x, state.h, state.kind, self.params,
                           state.rho_pred, state.pressure, state.sound_speed],
                          start=self.model.n_moving)


class ContinuityDensity:
    name = "continuity"
    refresh_on_output = False

    def __init__(self, model: Model, physics, grid: BuildNeighbourGrid):
        self.model = model
        self.grid = grid.grid
        self.physics = physics
        self.kernel = continuity_kernel(physics.smoothing, model.dim, model.scalar,
                                        physics.delta > 0)
        self.params = water_params(model, physics)

    def describe(self) -> str:
        if self.physics.delta > 0:
            return (f"continuity equation D rho/Dt with delta-SPH density diffusion, delta = "
                    f"{self.physics.delta:g} (Molteni & Colagrossi 2009, hydrostatic correction of "
                    "Fourtakas et al. 2019); fixed h")
        return "continuity equation D rho/Dt; fixed h"

    def __call__(self, state: State) -> None:
        self.model.launch(self.kernel, self.model.n_moving,
                          [self.grid.id, state.x, state.v_pred, state.m, state.h, state.rho_pred,
                           state.kind, self.params, state.drho_dt])


class Gravity:
    name = "gravity"
    refresh_on_output = False

    def __init__(self, model: Model, gravity: tuple[float, float, float]):
        self.model = model
        self.gravity = gravity
        self.kernel = body_force_kernel(model.scalar)

    def describe(self) -> str:
        return f"gravity a += g, g = {tuple(float(g) for g in self.gravity)}"

    def __call__(self, state: State) -> None:
        self.model.launch(self.kernel, self.model.n_moving,
                          [self.model.vector(*self.gravity), state.accel], split=False)
