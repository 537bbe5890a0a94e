"""The gas scheme assembled: stages, fields, time step, energies, outputs."""

from __future__ import annotations

import numpy as np

from ...particles import InitialConditions, Model
from ..base import Conservation, Scheme
from ..stages import BuildNeighbourGrid
from .parameters import GasPhysics
from .particles import FIELDS
from .stages import AdaptiveSummationDensity, GasForces, IdealGasEOS
from .timestep import GasTimeStep


class GasScheme(Scheme):
    """Adaptive-h summation density with grad-h terms, ideal gas, symmetric forces with
    Monaghan viscosity, energy equation (GADGET-2 style; Springel 2005)."""

    struct_name = "GasParticles"
    fields = FIELDS
    integrated = ("u", "du_dt", "u_pred")
    conservation = Conservation(momentum=True, energy="conserved")

    def __init__(self, physics: GasPhysics, model: Model):
        grid = BuildNeighbourGrid(model, physics.smoothing)
        stages = (grid, AdaptiveSummationDensity(model, physics, grid),
                  IdealGasEOS(model, physics), GasForces(model, physics, grid))
        empty = frozenset() if physics.reconstruct else frozenset({"grad_v"})
        super().__init__(physics, model, stages, GasTimeStep(physics.cfl, physics.force_factor),
                         empty)

    def initial_fields(self, ic: InitialConditions) -> dict[str, np.ndarray]:
        if ic.u is None:
            raise ValueError("a gas needs the initial internal energy u")
        return {**super().initial_fields(ic), "u": ic.u, "u_pred": ic.u,
                "omega": np.ones(len(ic.m))}

    def host(self, p) -> dict[str, np.ndarray]:
        view = super().host(p)
        view["kind"] = np.zeros(len(view["m"]), dtype=np.int32)
        return view

    def energies(self, view: dict[str, np.ndarray], n: int) -> tuple[float, float]:
        """(internal, potential): sum m u, no potential."""
        return float(view["m"][:n].astype(np.float64) @ view["u"][:n].astype(np.float64)), 0.0
