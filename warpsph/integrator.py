"""DKD leapfrog with predicted v and the scheme's integrated scalar (Springel 2005, sec. 4).

Step n -> n+1:
  1. drift x by dt/2, predict v and q to the half step (q: u for a gas, rho for water);
  2. the scheme's force evaluation at the half step (grid, density, EOS, forces);
  3. kick v and q by dt with the half-step derivatives;
  4. drift x by the second dt/2 with the new v.
A run starts with a zero-length drift and one force evaluation, so a and dq/dt exist. Only the
first ``model.n_moving`` particles (the fluid) are drifted and kicked; fixed wall particles are
stored after them. dt comes from the device array ``dt`` (full, half, zero: see
warpsph.kernels.integrate.STEPS), which the step report's time-step kernel writes.
"""

from __future__ import annotations

import warp as wp

from .kernels.integrate import STEPS, integrate_kernels
from .launch import STREAMING_CHUNK
from .particles import Model


class Leapfrog:
    """Drift, predict and kick over a scheme's particle struct (fields x, v, v_pred, accel and
    the integrated scalar ``q``, its rate and its prediction)."""

    def __init__(self, model: Model, integrated: tuple[str, str, str]):
        self.model = model
        self.integrated = integrated
        self.n = model.n_moving
        self._drift, self._predict, self._kick = integrate_kernels(model.scalar)
        #: the step's dt, dt/2 and 0, written on the device by the step report
        self.dt = wp.zeros(len(STEPS), dtype=model.scalar, device=model.device)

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

    def drift(self, p, step: str = "half", velocities=None) -> None:
        """x += ``step`` (a name of STEPS) v (or ``velocities``)."""
        v = p.v if velocities is None else velocities
        self.model.launch(self._drift, self.n, [v, self.dt, STEPS[step], p.x],
                          min_chunk=STREAMING_CHUNK)

    def predict(self, p, step: str = "half") -> None:
        """v_pred = v + ``step`` a and the same for the integrated scalar."""
        q, dq, q_pred = (getattr(p, name) for name in self.integrated)
        self.model.launch(self._predict, self.n,
                          [p.v, p.accel, q, dq, self.dt, STEPS[step], p.v_pred, q_pred],
                          min_chunk=STREAMING_CHUNK)

    def kick(self, p) -> None:
        """v += dt a and the same for the integrated scalar."""
        q, dq, _ = (getattr(p, name) for name in self.integrated)
        self.model.launch(self._kick, self.n, [p.accel, dq, self.dt, STEPS["full"], p.v, q],
                          min_chunk=STREAMING_CHUNK)
