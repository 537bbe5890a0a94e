"""The gas scheme's time step: dt = min(cfl min_i h_i / v_sig,i, force_factor min_i
sqrt(h_i / |a_i|)), the Courant condition with the viscous signal velocity (Monaghan 1997) and
the acceleration criterion (Monaghan 1992, sec. 10.3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import smallest


@dataclass(frozen=True)
class GasTimeStep:
    cfl: float
    force_factor: float

    def __call__(self, p) -> tuple[float, str]:
        """The largest stable dt after a force evaluation, and the criterion that set it."""
        h = p.h.numpy().astype(np.float64)
        vsig = p.v_signal.numpy().astype(np.float64)
        a = np.linalg.norm(p.accel.numpy().astype(np.float64), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            dt_cfl = self.cfl * np.min(h / vsig)
            dt_force = self.force_factor * np.min(np.sqrt(h / a))
        return smallest({"cfl": dt_cfl, "force": dt_force})
