"""DKD leapfrog with predicted v and u, and the adaptive global time step.

Step n -> n+1 (Springel 2005, sec. 4):
  1. drift x by dt/2, predict v and u to the half step;
  2. the scheme's derivative stages at the half step (grid, density, EOS, forces);
  3. kick v and u by dt with the half-step derivatives;
  4. drift x by the second dt/2 with the new v.
The run starts with a zero-length drift and one force evaluation, so a and du/dt exist.

The scalar that is integrated alongside v is u (gas, energy equation) or rho (weakly
compressible, continuity equation). Only the first ``model.n_moving`` particles (the fluid)
are drifted and kicked; fixed wall particles are stored after them.

Time step, gas: dt = min(cfl min_i h_i / v_sig,i, force_factor min_i sqrt(h_i / |a_i|)), the
Courant condition with the viscous signal velocity (Monaghan 1997) and the acceleration
criterion (Monaghan 1992, sec. 10.3). Weakly compressible: Courant on c0 + max |v|, the same
acceleration criterion and the viscous one, 0.125 h^2 / nu with the artificial viscosity's
nu = alpha h c0 / (2 (d + 2)) (Monaghan 2005, eq. 4.7). The criterion that set dt is recorded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
        return _smallest({"cfl": dt_cfl, "force": dt_force})


def _smallest(candidates: dict[str, float]) -> tuple[float, str]:
    limiter = min(candidates, key=lambda k: candidates[k] if np.isfinite(candidates[k]) else np.inf)
    return float(candidates[limiter]), limiter


@dataclass(frozen=True)
class WeaklyCompressibleTimeStep:
    c0: float
    alpha: float
    dim: int
    n_fluid: int
    cfl: float = 0.25
    force_factor: float = 0.25

    def __call__(self, state: State) -> tuple[float, str]:
        n = self.n_fluid
        h = state.h.numpy()[:n].astype(np.float64)
        v = np.linalg.norm(state.v.numpy()[:n].astype(np.float64), axis=1)
        a = np.linalg.norm(state.accel.numpy()[:n].astype(np.float64), axis=1)
        h_min = float(h.min())
        with np.errstate(divide="ignore", invalid="ignore"):
            dt_force = self.force_factor * np.min(np.sqrt(h / a))
        nu = self.alpha * h_min * self.c0 / (2 * (self.dim + 2))
        dt_visc = 0.125 * h_min * h_min / nu if nu > 0 else float("inf")
        return _smallest({"cfl": self.cfl * h_min / (self.c0 + float(v.max())),
                          "force": dt_force, "viscous": dt_visc})


#: (integrated scalar, its rate, its prediction) per scheme
INTERNAL_ENERGY = ("u", "du_dt", "u_pred")
DENSITY = ("rho", "drho_dt", "rho_pred")


class Leapfrog:
    """Drift-kick-drift over the arrays of a :class:`State`."""

    def __init__(self, model: Model, control, integrated: tuple[str, str, str] = INTERNAL_ENERGY):
        self.model = model
        self.control = control
        self.integrated = integrated
        self.n = model.n_moving
        self._drift, self._predict, self._kick = integrate_kernels(model.scalar)

    @property
    def kernels(self) -> list:
        return [self._drift, self._predict, self._kick]

    def describe_drift(self, first: bool) -> str:
        q, dq, _ = self.integrated
        if first:
            return f"drift: x += dt/2 v; predict v + dt/2 a, {q} + dt/2 {dq}"
        return "drift: x += dt/2 v (second half)"

    def describe_kick(self) -> str:
        q, dq, _ = self.integrated
        return f"kick: v += dt a, {q} += dt {dq}"

    def drift(self, state: State, dt: float) -> None:
        self.model.launch(self._drift, self.n, [state.v, self.model.scalar(dt), state.x],
                          split=False)

    def predict(self, state: State, dt: float) -> None:
        q, dq, q_pred = (getattr(state, name) for name in self.integrated)
        self.model.launch(self._predict, self.n,
                          [state.v, state.accel, q, dq, self.model.scalar(dt), state.v_pred, q_pred],
                          split=False)

    def kick(self, state: State, dt: float) -> None:
        q, dq, _ = (getattr(state, name) for name in self.integrated)
        self.model.launch(self._kick, self.n, [state.accel, dq, self.model.scalar(dt), state.v, q],
                          split=False)

    def step(self, state: State, dt: float, derivatives) -> None:
        """Advance ``state`` by dt; ``derivatives()`` evaluates the forces at the half step."""
        self.drift(state, 0.5 * dt)
        self.predict(state, 0.5 * dt)
        derivatives()
        self.kick(state, dt)
        self.drift(state, 0.5 * dt)
