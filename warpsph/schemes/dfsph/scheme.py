"""The incompressible water scheme assembled: divergence-free SPH (Bender & Koschier 2015; 2017,
Algorithm 2), with the water scheme's parameters, wall particles, probes and outputs.

One step, from positions x^n and velocities v^n (the 2017 paper's loop, begun at its
neighbour search):

    neighbours at x^n; rho_i and alpha_i                          (density)
    divergence solver: v^n made divergence-free                   (divergence)
    v* = v^n + dt (g + viscous acceleration)                      (viscosity)
    density solver: v* corrected until rho* = rho + dt D rho/Dt
        is rho0 to the tolerance                                  (constant density)
    the walls' no-penetration on v*; x^{n+1} = x^n + dt v*; v^{n+1} = v*

Each solver is a Jacobi iteration (:class:`Solve`): a warm start with its stiffness of the last
step, then per iteration the density rate and each particle's stiffness b_i, the fluid's mean
error (one float64 read back), and the velocities' correction; at least ``min_iterations`` (the
density solver) and at most ``max_iterations``: a solve that has not converged by then stops
the run with its error. dt comes from the step report (warpsph.schemes.dfsph.report) on the
flow speed: no sound speed.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

from ...errors import SimulationError
from ...kernels.smoothing import SUPPORT, host_w
from ...launch import STREAMING_CHUNK
from ...particles import InitialConditions, Model
from ..base import Conservation, Scheme
from ..stages import FindNeighbours
from ..water.kernels import pressure_probe_kernel
from ..water.parameters import WaterPhysics
from ..water.scheme import water_kinds
from ..water.stages import NoPenetration, water_params
from .kernels import dfsph_kernels, dfsph_module, dfsph_particles, dfsph_struct
from .particles import FIELDS
from .report import CRITERIA, report_functions, report_params
from .rows import PairTable, arrays_of

#: the share of its last stiffness a solver starts from (Bender & Koschier 2017, sec. 4.3:
#: the warm start; SPlisHSPlasH's DFSPH halves it)
WARM_SHARE = 0.5


def dfsph_params(model: Model, physics: WaterPhysics, min_neighbours: int):
    T = model.scalar
    p = dfsph_struct(T)()
    p.rho0, p.h = T(physics.rho0), T(physics.h)
    p.viscosity = T(2 * (physics.dim + 2) * physics.nu)
    p.eps_h2 = T(0.01 * physics.h**2)
    p.gravity = model.vector(*physics.gravity)
    p.wall_viscosity = int(physics.wall_viscosity)
    p.min_neighbours = min_neighbours
    p.relaxation = T(physics.jacobi_relaxation)
    return p


def lattice_distances(physics: WaterPhysics) -> np.ndarray:
    """The distances, in dx, from a lattice site to every site of the cube about it that holds
    its kernel's support (itself included: 0)."""
    reach = math.ceil(SUPPORT[physics.smoothing] * physics.eta)
    k = np.arange(-reach, reach + 1)
    grids = np.meshgrid(*([k] * physics.dim), indexing="ij")
    return np.sqrt(sum(g.astype(float) ** 2 for g in grids)).ravel()


def lattice_neighbours(physics: WaterPhysics) -> int:
    """The neighbours within the support of a particle inside a full lattice (itself
    excluded)."""
    r = lattice_distances(physics)
    return int(np.count_nonzero((r > 0) & (r < SUPPORT[physics.smoothing] * physics.eta)))


def graphs_replay(launch) -> bool:
    """Whether the Launcher's blocks may be replayed as thread graphs (one thread, or barriers
    that can yield: warpsph.thread_graphs.YIELDS)."""
    from ... import thread_graphs

    return launch.threads == 1 or thread_graphs.YIELDS


class Solve:
    """One of the two pressure solvers: its warm start, iterations and convergence."""

    def __init__(self, name: str, model: Model, kernels: dict, params, table: PairTable, dt,
                 tolerance: float, min_iterations: int, max_iterations: int,
                 constant_density: bool):
        self.name, self.model, self.k, self.params, self.table = (name, model, kernels, params,
                                                                  table)
        self.dt, self.tolerance = dt, tolerance
        self.min_iterations, self.max_iterations = min_iterations, max_iterations
        self.constant_density = int(constant_density)
        self.error = wp.zeros(1, dtype=wp.float64, device=model.device)
        self.iterations = 0  # over the run
        self.solves = 0
        self.most = 0  # the most iterations of one solve
        self._graphs = None  # (the arrays' key, start, iterate) recorded (blocks)

    def __call__(self, p, velocities: wp.array, kappa: wp.array) -> int:
        """Correct ``velocities`` until the mean error is within the tolerance; ``kappa``: the
        solver's stiffness (in: the last step's, out: this step's). The iterations."""
        start, iterate = self.blocks(p, velocities, kappa)
        start()
        iteration = 0
        while True:
            error = float(self.error.numpy()[0])
            if not math.isfinite(error):
                raise SimulationError(f"{self.name} solver: non-finite error after "
                                      f"{iteration} iterations")
            if error <= self.tolerance and iteration >= self.min_iterations:
                break
            if iteration == self.max_iterations:
                raise SimulationError(
                    f"{self.name} solver did not converge: mean error {100 * error:.3g} % after "
                    f"{iteration} iterations (tolerance {100 * self.tolerance:.3g} %; raise "
                    "max_iterations or lower dfsph_cfl)")
            iterate()
            iteration += 1
        self.iterations += iteration
        self.solves += 1
        self.most = max(self.most, iteration)
        return iteration

    def blocks(self, p, velocities: wp.array, kappa: wp.array):
        """``(start, iterate)``: the warm start, its correction and the first error; one
        iteration (correction, rate, error). On the CPU each is recorded once as one graph per
        thread (warpsph.thread_graphs: one hand-off per iteration instead of one per launch)
        and replayed while the arrays it was recorded over are the same."""
        launch, n = self.model.launch, self.model.n_moving
        q = self.table.arguments(p, velocities)

        def measure() -> None:
            launch(self.k["rate"], n, [q, self.params, self.dt, self.constant_density])
            launch(self.k["mean_error"], 1, [p, n, self.error], split=False)

        def start() -> None:
            launch(self.k["warm"], n, [p, kappa, self.model.scalar(WARM_SHARE)],
                   min_chunk=STREAMING_CHUNK)
            launch(self.k["correct"], n, [q, self.dt, kappa])
            measure()

        def iterate() -> None:
            launch(self.k["correct"], n, [q, self.dt, kappa])
            measure()

        if not wp.get_device(self.model.device).is_cpu or not graphs_replay(launch):
            return start, iterate
        key = (arrays_of(p), velocities.ptr, kappa.ptr, self.table.grad.ptr)
        if self._graphs is None or self._graphs[0] != key:
            self._graphs = (key, launch.capture(start).launch, launch.capture(iterate).launch)
        return self._graphs[1], self._graphs[2]

    def summary(self) -> dict:
        return {"solves": self.solves, "iterations": self.iterations, "most": self.most,
                "mean": self.iterations / max(self.solves, 1)}


class _Stage:
    refresh_on_output = False

    def __init__(self, name: str, text: str, kernels: tuple):
        self.name, self.text, self.kernels = name, text, kernels

    def describe(self) -> str:
        return self.text


class DFSPHScheme(Scheme):
    """Divergence-free SPH: incompressible water with a free surface, wall particles, gravity
    and a laminar viscosity; fixed h."""

    struct_name = "DFSPHParticles"
    fields = FIELDS
    integrated = ("rho", "drho_dt", "rho_pred")
    conservation = Conservation(
        momentum=False, energy="dissipated",
        note="gravity and the walls act on the fluid, so its momentum is not conserved and is "
             "not reported; the total energy (kinetic + potential: incompressible, no elastic "
             "energy) falls through the viscosity and the pressure solvers' projections")
    criteria = CRITERIA
    graphable = False  # a solve reads its error back every iteration

    def __init__(self, physics: WaterPhysics, model: Model, solids: tuple = ()):
        if model.ghosts:
            from ...config import ConfigError

            raise ConfigError("solver=dfsph runs on one rank: start it without mpiexec "
                              "(--threads N shares the cores)")
        self.h = float(np.asarray(physics.h, dtype=model.numpy_dtype))
        support = SUPPORT[physics.smoothing]
        neighbours = FindNeighbours(model, physics.smoothing, "grid", radius=support * self.h)
        self.k = dfsph_kernels(physics.smoothing, model.dim, model.scalar)
        self.full_neighbours = lattice_neighbours(physics)
        self.table = PairTable(model, self.full_neighbours, support * self.h, self.k["Table"])
        self.params = dfsph_params(model, physics, math.ceil(0.6 * self.full_neighbours))
        k = self.k
        stages = (
            neighbours,
            _Stage("density", "rho_i = sum_j m_j W_ij, the stiffness factor alpha_i = 1 / "
                   "((G_f + 2 G_w) . (G_f + G_w) + sum_f |m_f grad W_if|^2), G_f and G_w the "
                   "fluid's and the walls' sum m_j grad W_ij (Bender & Koschier 2017, eq. 9, "
                   "the walls mirroring the pressure), and the pair table of the step (each "
                   "fluid particle's fluid neighbours with m_j grad W_ij) over cells half the "
                   "support wide, binned each step", (k["density"],)),
            _Stage("divergence", f"divergence solver: D rho/Dt -> 0 to "
                   f"{physics.divergence_error:g} % of rho0 / dt on average (the fluid "
                   f"particles with at least {self.params.min_neighbours} of the "
                   f"{self.full_neighbours} neighbours of a full lattice), warm-started",
                   (k["rate"], k["correct"], k["warm"], k["mean_error"])),
            _Stage("viscosity", f"v* = v + dt (g + laminar viscosity, nu = {physics.nu:.4g} "
                   "m^2/s, Monaghan 2005 eq. 4.7"
                   + (", the walls no-slip)" if physics.wall_viscosity else ")"),
                   (k["viscosity"], k["predict"])),
            _Stage("constant density", f"density solver: rho + dt D rho/Dt -> rho0 to "
                   f"{physics.density_error:g} % on average, {physics.min_iterations} to "
                   f"{physics.max_iterations} iterations, warm-started; P = kappa rho^2",
                   (k["pressure"], k["adopt"])),
        )
        super().__init__(physics, model, stages, frozenset({"x_build"}))
        dt = self.leapfrog.dt
        self.divergence = Solve("divergence", model, k, self.params, self.table, dt,
                                physics.divergence_error / 100, 1, physics.max_iterations,
                                constant_density=False)
        self.constant_density = Solve("density", model, k, self.params, self.table, dt,
                                      physics.density_error / 100, physics.min_iterations,
                                      physics.max_iterations, constant_density=True)
        if solids:
            #: swept over the step (a step moves the fastest particle 0.4 dx: at its position
            #: alone, fluid entered the box of SPHERIC test 2 at its edge)
            self.constraints = (NoPenetration(model, solids, physics.wall_contact * physics.dx,
                                              swept=self.leapfrog.dt, module=dfsph_module(
                                                  model.scalar, model.dim, physics.smoothing)),)
        #: the pressure probes' parameters (the water scheme's kernel)
        self.probe_params = water_params(model, physics)

    # -- the step -----------------------------------------------------------------------------
    def densities(self, p) -> None:
        """Density, stiffness factor and the pair table at the current positions."""
        t = self.table
        t.bin(p, self.grid.lower, self.grid.upper)
        while True:
            self.model.launch(self.k["density"], self.model.n_moving,
                              [t.search, t.arguments(p, p.v), self.params])
            if not t.overflowed():
                return
            t.grow()

    def start(self, p) -> None:
        self.refresh(p)

    def refresh(self, p) -> None:
        self.densities(p)
        self.model.launch(self.k["pressure"], self.model.n_moving, [p],
                          min_chunk=STREAMING_CHUNK)

    def step(self, p) -> None:
        launch, n = self.model.launch, self.model.n_moving
        self.densities(p)
        self.divergence(p, p.v, p.kappa_v)
        launch(self.k["viscosity"], n, [self.table.struct, p, self.params])
        launch(self.k["predict"], n, [p, self.leapfrog.dt], min_chunk=STREAMING_CHUNK)
        self.constant_density(p, p.v_pred, p.pressure_term)
        launch(self.k["pressure"], n, [p], min_chunk=STREAMING_CHUNK)
        for constraint in self.constraints:
            constraint(p, p.v_pred)
        self.leapfrog.drift(p, "full", velocities=p.v_pred)
        launch(self.k["adopt"], n, [p], min_chunk=STREAMING_CHUNK)

    def stage_lines(self) -> list[str]:
        lines = [f"{s.name}: {s.describe()}" for s in self.stages if s.name != "neighbours"]
        lines += [c.describe() for c in self.constraints]
        lines += ["drift: x += dt v*, v = v* (symplectic Euler)"]
        return lines

    def run_report(self) -> dict:
        """The iterations of both solvers over the run."""
        return {"pressure_solvers": {"divergence": self.divergence.summary(),
                                     "density": self.constant_density.summary()}}

    # -- probes, report, particles ------------------------------------------------------------
    @property
    def point_probe_kernel(self):
        ph, m = self.physics, self.model
        return pressure_probe_kernel(ph.smoothing, m.dim, m.scalar, dfsph_particles(m.scalar),
                                     dfsph_module(m.scalar, m.dim, ph.smoothing))

    def point_probes(self, p, points, normals, values) -> None:
        """``values[k]``: the fluid's pressure at ``points[k]`` (warpsph.probes.PressureAt)."""
        self.stage("neighbours")(p)  # the hash grid over the positions now (the probes' query)
        self.model.launch(self.point_probe_kernel, points.shape[0],
                          [self.neighbours.struct, p, self.probe_params, points, normals,
                           values], split=False)

    def bytes_per_particle(self) -> int:
        """The fields', and the pair table's (warpsph.schemes.dfsph.rows)."""
        return super().bytes_per_particle() + self.table.bytes_per_particle

    def report_functions(self):
        return report_functions(self.model.scalar)

    def report_params(self):
        return report_params(self.physics, self.h)

    def initial_fields(self, ic: InitialConditions) -> dict[str, np.ndarray]:
        kind = water_kinds(ic, self.physics)
        rho = np.full(len(ic.m), self.physics.rho0)
        return {**super().initial_fields(ic), "kind": kind, "rho": rho, "rho_pred": rho}

    def host(self, p) -> dict[str, np.ndarray]:
        """The common names; rho the fluid's summation density (rho0 for walls), h the fixed h."""
        view = super().host(p)
        view["h"] = np.full(len(view["m"]), self.h, dtype=self.model.numpy_dtype)
        return view


def lattice_sum(physics: WaterPhysics) -> float:
    """rho dx^d / m inside a full lattice of spacing dx with h = eta dx: the density a
    particle of mass m sums there, as a fraction of m / dx^d (Wendland C2 at eta 1.5: 0.9974)."""
    return float(host_w(physics.smoothing, physics.dim, lattice_distances(physics),
                        physics.eta).sum())


def dfsph_initial(physics: WaterPhysics, fluid, walls) -> InitialConditions:
    """Fluid and wall particles at rest, every mass rho0 V / S (V the lattice cell's volume, S
    :func:`lattice_sum`): incompressible water, so a full lattice sums rho0 exactly."""
    x = np.concatenate([fluid.x, walls.x])
    n, n_fluid = len(x), len(fluid)
    kind = np.zeros(n, dtype=np.int32)
    kind[n_fluid:] = 1
    scale = physics.rho0 / lattice_sum(physics)
    m = scale * np.concatenate([fluid.volume, walls.volume])
    return InitialConditions(x=x, v=np.zeros((n, 3)), m=m, h=np.full(n, physics.h),
                             rho=np.full(n, physics.rho0), kind=kind)
