"""DKD leapfrog with predicted v and u, and the adaptive global time step.

Step n -> n+1 (Springel 2005, sec. 4):
  1. drift x by dt/2, predict v and u to the half step;
  2. the scheme's derivative stages at the half step (grid, density, EOS, forces);
  3. kick v and u by dt with the half-step derivatives;
  4. drift x by the second dt/2 with the new v.
The run starts with a zero-length drift and one force evaluation, so a and du/dt exist.

Time step: dt = min(cfl min_i h_i / v_sig,i, force_factor min_i sqrt(h_i / |a_i|)), the
Courant condition with the viscous signal velocity (Monaghan 1997) and the acceleration
criterion (Monaghan 1992, sec. 10.3); the criterion that set dt is recorded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from .kernels.integrate import integrate_kernels
from .state import Model, State


@dataclass(frozen=True)
class TimeStepControl:
    cfl: float = 0.3
    force_factor: float = 0.25

    def __call__(self, state: State) -> tuple[float, str]:
        """The largest stable dt after a force evaluation, and the criterion that set it."""
        h = state.h.numpy().astype(np.float64)
        vsig = state.v_signal.numpy().astype(np.float64)
        a = np.linalg.norm(state.accel.numpy().astype(np.float64), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            dt_cfl = self.cfl * np.min(h / vsig)
            dt_force = self.force_factor * np.min(np.sqrt(h / a))
        candidates = {"cfl": dt_cfl, "force": dt_force}
        limiter = min(candidates, key=lambda k: candidates[k] if np.isfinite(candidates[k]) else np.inf)
        return float(candidates[limiter]), limiter


class Leapfrog:
    """Drift-kick-drift over the arrays of a :class:`State`."""

    def __init__(self, model: Model, control: TimeStepControl):
        self.model = model
        self.control = control
        self._drift, self._predict, self._kick = integrate_kernels(model.scalar)

    def describe_drift(self, first: bool) -> str:
        if first:
            return "drift: x += dt/2 v; predict v + dt/2 a, u + dt/2 du/dt"
        return "drift: x += dt/2 v (second half)"

    def describe_kick(self) -> str:
        return "kick: v += dt a, u += dt du/dt"

    def drift(self, state: State, dt: float) -> None:
        wp.launch(self._drift, dim=self.model.n, inputs=[state.v, self.model.scalar(dt)],
                  outputs=[state.x], device=self.model.device)

    def predict(self, state: State, dt: float) -> None:
        wp.launch(self._predict, dim=self.model.n,
                  inputs=[state.v, state.accel, state.u, state.du_dt, self.model.scalar(dt)],
                  outputs=[state.v_pred, state.u_pred], device=self.model.device)

    def kick(self, state: State, dt: float) -> None:
        wp.launch(self._kick, dim=self.model.n,
                  inputs=[state.accel, state.du_dt, self.model.scalar(dt)],
                  outputs=[state.v, state.u], device=self.model.device)

    def step(self, state: State, dt: float, derivatives) -> None:
        """Advance ``state`` by dt; ``derivatives()`` evaluates the forces at the half step."""
        self.drift(state, 0.5 * dt)
        self.predict(state, 0.5 * dt)
        derivatives()
        self.kick(state, dt)
        self.drift(state, 0.5 * dt)
