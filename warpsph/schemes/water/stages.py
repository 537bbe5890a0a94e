"""The water scheme's stages: a launcher around one kernel each."""

from __future__ import annotations

import warp as wp

from ...kernels.solids import no_penetration_kernel, solid_boxes
from ...launch import STREAMING_CHUNK
from ...particles import Model
from ..stages import FindNeighbours, PassViews
from .kernels import (fluid_kernel, fluid_structs, fluid_view_kernel, tait_kernel, wall_kernel,
                      water_struct)
from .parameters import WaterPhysics


def water_params(model: Model, physics: WaterPhysics):
    """The WaterParams struct of ``physics``."""
    T = model.scalar
    p = water_struct(T)()
    p.rho0, p.c0, p.tait_b = T(physics.rho0), T(physics.c0), T(physics.tait_b)
    p.gravity = model.vector(*physics.gravity)
    p.delta, p.h = T(physics.delta), T(physics.h)
    p.alpha, p.epsilon = T(physics.alpha), T(0.01)
    p.soft2, p.rho0_over_b = T(0.01 * physics.h**2), T(physics.rho0 / physics.tait_b)
    return p


class _WaterStage:
    def __init__(self, model: Model, physics: WaterPhysics, kernel):
        self.model, self.physics, self.kernel = model, physics, kernel
        self.kernels = (kernel,)
        self.params = water_params(model, physics)


class TaitEOS(_WaterStage):
    name = "eos"
    refresh_on_output = True

    def __init__(self, model: Model, physics: WaterPhysics):
        super().__init__(model, physics, tait_kernel(model.scalar))

    def describe(self) -> str:
        ph = self.physics
        return (f"Tait P = B ((rho/rho0)^7 - 1), B = c0^2 rho0 / 7, c0 = {ph.c0:.4g}, "
                f"rho0 = {ph.rho0:g}")

    def __call__(self, p) -> None:
        self.model.launch(self.kernel, self.model.n_moving, [p, self.params],
                          min_chunk=STREAMING_CHUNK)


class _NeighbourStage(_WaterStage):
    def __init__(self, model: Model, physics: WaterPhysics, neighbours: FindNeighbours, kernel):
        super().__init__(model, physics, kernel)
        self.search = neighbours.search


class AdamiWalls(_NeighbourStage):
    name = "walls"
    refresh_on_output = True
    #: what the pass writes that the neighbours' later passes read (a ghost's copy, on ranks)
    writes = ("pressure", "rho_pred", "pressure_term", "sound_speed")

    def __init__(self, model: Model, physics: WaterPhysics, neighbours: FindNeighbours):
        super().__init__(model, physics, neighbours,
                         wall_kernel(physics.smoothing, model.dim, model.scalar,
                                     neighbours.search.mode))

    def describe(self) -> str:
        return ("fixed wall particles: pressure extrapolated from the fluid with the hydrostatic "
                "term (Adami, Hu & Adams 2012), density from the inverse Tait equation")

    def __call__(self, p) -> None:
        n_wall = self.model.n - self.model.n_moving
        self.model.launch(self.kernel, n_wall, [self.search.struct, p, self.params],
                          start=self.model.n_moving)


def bind_fluid(q, views, p) -> None:
    """The fluid pass's arguments (:func:`fluid_structs`): the views and the rates it writes."""
    q.view, q.drho_dt, q.accel = views, p.drho_dt, p.accel


class FluidPass(_NeighbourStage):
    """Continuity with delta-SPH and the pressure and viscous forces, in one neighbour loop."""

    name = "fluid"
    refresh_on_output = False
    writes = ("drho_dt", "accel")

    def __init__(self, model: Model, physics: WaterPhysics, neighbours: FindNeighbours,
                 scatter: bool | None = None):
        """``scatter``: over a half list, each pair once and the partner's share added to the
        partner, slab by slab (the default on the CPU); False (the default on CUDA, where a
        thread per slab would leave most of a GPU idle): the gather over the grid the list was
        built on, queried with the skin (the same neighbours, every pair twice)."""
        if scatter is None:
            scatter = not wp.get_device(model.device).is_cuda
        self.symmetric = scatter and neighbours.search.mode == "list"
        kernel = fluid_kernel(physics.smoothing, model.dim, model.scalar, physics.delta > 0,
                              "list" if self.symmetric else "grid", physics.wall_viscosity,
                              physics.hydrostatic_series(model.numpy_dtype))
        super().__init__(model, physics, neighbours, kernel)
        self.view_kernel = fluid_view_kernel(physics.smoothing, model.dim, model.scalar)
        self.kernels = (*(kernel if self.symmetric else (kernel,)), self.view_kernel)
        self.views = PassViews(model, *fluid_structs(model.scalar, model.dim), bind_fluid)

    @property
    def bytes_per_particle(self) -> int:
        """The particles' views (:func:`fluid_structs`)."""
        return self.views.bytes_per_particle

    def describe(self) -> str:
        ph = self.physics
        diffusion = (f" with delta-SPH density diffusion, delta = {ph.delta:g} (Molteni & "
                     "Colagrossi 2009, hydrostatic correction of Fourtakas et al. 2019)"
                     if ph.delta > 0 else "")
        g = tuple(float(c) for c in ph.gravity)
        walls = "with the walls too (no-slip)" if ph.wall_viscosity else "between fluid particles"
        return (f"continuity equation D rho/Dt{diffusion}; symmetric pressure force, Monaghan "
                f"viscosity alpha = {ph.alpha:g} (no beta) {walls}, gravity g = {g}; "
                "one loop, fixed h")

    def __call__(self, p) -> None:
        launch, n = self.model.launch, self.model.n_moving
        q = self.views.arguments(p)
        launch(self.view_kernel, self.model.n, [p, q, self.model.scalar(self.physics.rho0)], min_chunk=STREAMING_CHUNK)
        if not self.symmetric:
            launch(self.kernel, n, [self.search.struct, p, self.params, q])
            return
        start, slabs = self.kernel
        launch(start, n, [p, self.params], min_chunk=STREAMING_CHUNK)
        for colour, site in ((0, "even slabs"), (1, "odd slabs")):
            launch(slabs, n, [colour, self.search.struct, self.params, q], site=site)


class NoPenetration:
    """The walls' no-penetration condition after each kick (:mod:`warpsph.kernels.solids`): a
    fluid particle closer than ``contact`` to a solid's surface loses its velocity towards it.
    ``swept`` (the step's dt array): closer than ``contact`` after a drift of dt (the
    incompressible solver's steps; its kernel built in ``module``)."""

    name = "no-penetration"

    def __init__(self, model: Model, solids: tuple, contact: float, swept=None,
                 module: str | None = None):
        self.model, self.contact, self.dt = model, contact, swept
        self.kernel = no_penetration_kernel(model.scalar, swept is not None, module)
        self.kernels = (self.kernel,)
        self.boxes, self.count = solid_boxes(solids, model.device)

    def describe(self) -> str:
        where = "whose drift would take it within" if self.dt is not None else "within"
        return (f"no-penetration: a fluid particle {where} {self.contact:.4g} of a "
                f"wall's surface ({self.count} solid boxes) loses its velocity towards it")

    def __call__(self, p, velocities=None) -> None:
        """On ``velocities`` (default p.v)."""
        args = [p.x, self.boxes, self.count, float(self.contact),
                p.v if velocities is None else velocities]
        self.model.launch(self.kernel, self.model.n_moving,
                          args if self.dt is None else [*args, self.dt],
                          min_chunk=STREAMING_CHUNK)
