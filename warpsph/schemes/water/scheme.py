"""The water scheme assembled: stages, fields, time step, energies, outputs."""

from __future__ import annotations

import numpy as np

from ...particles import InitialConditions, Model
from ..base import Conservation, Scheme
from ..stages import BuildNeighbourGrid
from .parameters import WaterPhysics
from .particles import FIELDS
from .stages import AdamiWalls, ContinuityDensity, TaitEOS, WaterForces
from .timestep import WaterTimeStep


class WaterScheme(Scheme):
    """Weakly compressible SPH with a free surface: Tait EOS, continuity density with delta-SPH,
    symmetric forces with Monaghan viscosity, Adami walls, gravity; fixed h."""

    struct_name = "WaterParticles"
    fields = FIELDS
    integrated = ("rho", "drho_dt", "rho_pred")
    conservation = Conservation(
        momentum=False, energy="dissipated",
        note="gravity and the walls act on the fluid, so its momentum is not conserved and is "
             "not reported; the total energy (kinetic + elastic + potential) falls through the "
             "viscosity and must never rise")

    def __init__(self, physics: WaterPhysics, model: Model):
        #: h as the run's precision holds it (the kernels' value, for the time step and grid)
        self.h = float(np.asarray(physics.h, dtype=model.numpy_dtype))
        grid = BuildNeighbourGrid(model, physics.smoothing, h=self.h)
        stages = (grid, TaitEOS(model, physics))
        if model.n_moving < model.n:
            stages += (AdamiWalls(model, physics, grid),)
        stages += (ContinuityDensity(model, physics, grid), WaterForces(model, physics, grid))
        time_step = WaterTimeStep(h=self.h, c0=physics.c0, alpha=physics.alpha, dim=physics.dim,
                                  n_fluid=model.n_moving, cfl=physics.cfl,
                                  force_factor=physics.force_factor)
        super().__init__(physics, model, stages, time_step)

    def initial_fields(self, ic: InitialConditions) -> dict[str, np.ndarray]:
        if ic.rho is None:
            raise ValueError("water needs the initial density rho")
        if np.any(ic.h != self.physics.h):
            raise ValueError(f"water has a fixed h = eta dx = {self.physics.h:g} for every particle")
        kind = np.zeros(len(ic.m), np.int32) if ic.kind is None else ic.kind
        return {**super().initial_fields(ic), "kind": kind, "rho": ic.rho, "rho_pred": ic.rho}

    def host(self, p) -> dict[str, np.ndarray]:
        """The common names; rho is the fluid's integrated density and the walls' extrapolated
        one, h the fixed h."""
        view = super().host(p)
        n = self.model.n_moving
        view["rho"] = np.concatenate([view["rho"][:n], view["rho_pred"][n:]])
        view["h"] = np.full(len(view["m"]), self.h, dtype=self.model.numpy_dtype)
        return view

    def energies(self, view: dict[str, np.ndarray], n: int) -> tuple[float, float]:
        """(elastic, potential) energy of the fluid: sum m e(rho) with de = P/rho^2 drho,
        e = B/rho0 (((rho/rho0)^6 - 1)/6 + rho0/rho - 1), and -sum m g . x."""
        ph = self.physics
        m = view["m"][:n].astype(np.float64)
        s = view["rho"][:n].astype(np.float64) / ph.rho0
        e = ph.tait_b / ph.rho0 * ((s**6 - 1.0) / 6.0 + 1.0 / s - 1.0)
        g = np.asarray(ph.gravity, dtype=np.float64)
        return float(m @ e), float(-(m @ (view["x"][:n].astype(np.float64) @ g)))


def water_initial(physics: WaterPhysics, fluid: np.ndarray, walls: np.ndarray,
                  surface: float) -> InitialConditions:
    """Fluid at hydrostatic density below ``surface`` followed by wall particles, at rest."""
    dim = physics.dim
    x = np.concatenate([fluid, walls])
    n, n_fluid = len(x), len(fluid)
    kind = np.zeros(n, dtype=np.int32)
    kind[n_fluid:] = 1
    rho = np.full(n, physics.rho0)
    rho[:n_fluid] = physics.hydrostatic_density(surface - fluid[:, dim - 1])
    return InitialConditions(x=x, v=np.zeros((n, 3)), m=np.full(n, physics.rho0 * physics.dx**dim),
                             h=np.full(n, physics.h), rho=rho, kind=kind)
