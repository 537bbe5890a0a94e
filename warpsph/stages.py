"""The stages of the gas scheme: thin launchers around one kernel each."""

from __future__ import annotations

import numpy as np
import warp as wp

from .config import SmoothingKind
from .kernels.density import density_kernel, density_struct
from .kernels.eos import ideal_gas_kernel
from .kernels.forces import gas_force_kernel, viscosity_struct
from .kernels.smoothing import SUPPORT
from .neighbours import NeighbourGrid
from .state import Model, State


class SimulationError(RuntimeError):
    """The run cannot go on (non-finite values, a failed iteration): CLI exit code 1."""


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
        self.kernel = density_kernel(physics.smoothing, model.dim, model.scalar)
        p = density_struct(model.scalar)()
        p.eta = model.scalar(physics.eta)
        p.tolerance = model.scalar(physics.h_tolerance)
        p.max_iterations = physics.h_max_iterations
        self.params = p
        self.physics = physics

    def describe(self) -> str:
        ph = self.physics
        return (f"summation density, h = {ph.eta} (m/rho)^(1/d) by Newton iteration "
                f"(tolerance {ph.h_tolerance}, at most {ph.h_max_iterations} passes), grad-h Omega, "
                "div v, curl v")

    def __call__(self, state: State) -> None:
        state.h_reach.zero_()
        wp.launch(self.kernel, dim=self.model.n,
                  inputs=[self.grid.id, state.x, state.v_pred, state.m, self.params],
                  outputs=[state.h, state.rho, state.omega, state.div_v, state.curl_v,
                           state.h_reach, state.h_iterations], device=self.model.device)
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
        wp.launch(self.kernel, dim=self.model.n,
                  inputs=[state.rho, state.u_pred, self.model.scalar(self.gamma)],
                  outputs=[state.pressure, state.sound_speed], device=self.model.device)


class GasForces:
    name = "forces"
    refresh_on_output = False

    def __init__(self, model: Model, physics, grid: BuildNeighbourGrid):
        self.model = model
        self.grid = grid.grid
        self.physics = physics
        self.kernel = gas_force_kernel(physics.smoothing, model.dim, model.scalar, physics.balsara)
        p = viscosity_struct(model.scalar)()
        p.alpha = model.scalar(physics.alpha)
        p.beta = model.scalar(physics.beta)
        p.epsilon = model.scalar(0.01)
        self.params = p

    def describe(self) -> str:
        ph = self.physics
        switch = " with Balsara switch" if ph.balsara else ""
        return (f"symmetric pressure force with grad-h terms, Monaghan viscosity alpha = {ph.alpha:g}, "
                f"beta = {ph.beta:g}{switch}, energy equation du/dt")

    def __call__(self, state: State) -> None:
        wp.launch(self.kernel, dim=self.model.n,
                  inputs=[self.grid.id, state.x, state.v_pred, state.m, state.h, state.h_reach,
                          state.rho, state.omega, state.pressure, state.sound_speed, state.div_v,
                          state.curl_v, self.params],
                  outputs=[state.accel, state.du_dt, state.v_signal], device=self.model.device)
