"""The water scheme's time step: the Courant condition on c0 + max |v|, the acceleration
criterion force_factor min sqrt(h / |a|) (Monaghan 1992, sec. 10.3) and the viscous one,
0.125 h^2 / nu with the artificial viscosity's nu = alpha h c0 / (2 (d + 2)) (Monaghan 2005,
eq. 4.7), over the fluid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import smallest


@dataclass(frozen=True)
class WaterTimeStep:
    h: float  # the fixed h, as the run's precision holds it
    c0: float
    alpha: float
    dim: int
    n_fluid: int
    cfl: float
    force_factor: float

    def __call__(self, p) -> tuple[float, str]:
        n, h = self.n_fluid, self.h
        v = np.linalg.norm(p.v.numpy()[:n].astype(np.float64), axis=1)
        a = np.linalg.norm(p.accel.numpy()[:n].astype(np.float64), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            dt_force = self.force_factor * np.min(np.sqrt(h / a))
        nu = self.alpha * h * self.c0 / (2 * (self.dim + 2))
        dt_visc = 0.125 * h * h / nu if nu > 0 else float("inf")
        return smallest({"cfl": self.cfl * h / (self.c0 + float(v.max())),
                         "force": dt_force, "viscous": dt_visc})
