"""The water scheme assembled: stages, fields, time step, energies, outputs."""

from __future__ import annotations

import numpy as np

from ...kernels.smoothing import SUPPORT
from ...config import PressureSolver
from ...geometry import Lattice
from ...particles import InitialConditions, Model
from ..base import Conservation, Scheme
from ..stages import FindNeighbours
from .parameters import WaterPhysics
from .particles import FIELDS
from .report import CRITERIA, report_functions, report_params
from .kernels import pressure_probe_kernel
from .stages import AdamiWalls, FluidPass, NoPenetration, TaitEOS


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
             "viscosity and must never rise (the walls' no-penetration condition only removes "
             "kinetic energy)")
    criteria = CRITERIA

    def __init__(self, physics: WaterPhysics, model: Model, solids: tuple = ()):
        #: h as the run's precision holds it (the kernels' value, for the time step and grid)
        self.h = float(np.asarray(physics.h, dtype=model.numpy_dtype))
        support = SUPPORT[physics.smoothing]
        neighbours = FindNeighbours(model, physics.smoothing, physics.neighbours.value,
                                    radius=support * self.h, skin=physics.skin * self.h)
        stages = (neighbours, TaitEOS(model, physics))
        if model.n_moving < model.n:
            stages += (AdamiWalls(model, physics, neighbours),)
        stages += (FluidPass(model, physics, neighbours),)
        empty = frozenset() if physics.neighbours.value == "list" else frozenset({"x_build"})
        super().__init__(physics, model, stages, empty)
        if solids:
            self.constraints = (NoPenetration(model, solids, physics.wall_contact * physics.dx),)

    @property
    def point_probe_kernel(self):
        return pressure_probe_kernel(self.physics.smoothing, self.model.dim, self.model.scalar)

    def point_probes(self, p, points, normals, values) -> None:
        """``values[k]``: the fluid's pressure at ``points[k]``, from the fluid on the side of
        ``normals[k]`` (warpsph.probes.PressureAt)."""
        self.model.launch(self.point_probe_kernel, points.shape[0],
                          [self.neighbours.struct, p, self.stage("fluid").params, points, normals,
                           values], split=False)

    def report_functions(self):
        return report_functions(self.model.scalar)

    def report_params(self):
        return report_params(self.physics, self.h)

    def initial_fields(self, ic: InitialConditions) -> dict[str, np.ndarray]:
        kind = water_kinds(ic, self.physics)
        return {**super().initial_fields(ic), "kind": kind, "rho": ic.rho, "rho_pred": ic.rho}

    def host(self, p) -> dict[str, np.ndarray]:
        """The common names; rho is the fluid's integrated density and the walls' extrapolated
        one, h the fixed h."""
        view = super().host(p)
        n = self.model.n_moving
        view["rho"] = np.concatenate([view["rho"][:n], view["rho_pred"][n:]])
        view["h"] = np.full(len(view["m"]), self.h, dtype=self.model.numpy_dtype)
        return view


def water_kinds(ic: InitialConditions, physics: WaterPhysics) -> np.ndarray:
    """The particles' kinds (0 fluid, 1 wall) of water's initial conditions, which must give
    every density and the one fixed h."""
    if ic.rho is None:
        raise ValueError("water needs the initial density rho")
    if np.any(ic.h != physics.h):
        raise ValueError(f"water has a fixed h = eta dx = {physics.h:g} for every particle")
    return np.zeros(len(ic.m), np.int32) if ic.kind is None else ic.kind


def water_initial(physics: WaterPhysics, fluid: Lattice, walls: Lattice,
                  surface: float) -> InitialConditions:
    """Fluid at hydrostatic density below ``surface`` followed by wall particles, at rest. A
    fluid particle's mass is its density times its lattice cell's volume (m / rho is then the
    volume it fills: with rho0 instead, the still tank's pressure came out 1.4 % high at the
    bottom, the particles' volumes short of the lattice by the hydrostatic compression); a wall
    particle's is rho0 times its cell's (its volume in the fluid pass, :func:`fluid_view_kernel`)."""
    if physics.solver is PressureSolver.DFSPH:
        from ..dfsph.scheme import dfsph_initial

        return dfsph_initial(physics, fluid, walls)
    dim = physics.dim
    x = np.concatenate([fluid.x, walls.x])
    n, n_fluid = len(x), len(fluid)
    kind = np.zeros(n, dtype=np.int32)
    kind[n_fluid:] = 1
    rho = np.full(n, physics.rho0)
    rho[:n_fluid] = physics.hydrostatic_density(surface - fluid.x[:, dim - 1])
    m = np.concatenate([rho[:n_fluid] * fluid.volume, physics.rho0 * walls.volume])
    return InitialConditions(x=x, v=np.zeros((n, 3)), m=m, h=np.full(n, physics.h), rho=rho,
                             kind=kind)
