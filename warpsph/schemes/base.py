"""The interface between the runner and a scheme.

A scheme owns everything physical of one family of methods: its parameters (the physics it is
built from), the fields of its particles, its stages (the force evaluation), the leapfrog's
integrated scalar, its time-step criteria, its energies and what its report may claim, and the
names its outputs give its fields. The runner owns the loop and the output cadence and calls
only what is defined here (cf. SWIFT's per-scheme ``hydro.h`` / ``hydro_iact.h`` /
``hydro_io.h``, and ``Solver.step`` of NVIDIA Newton):

    particles = scheme.allocate(initial)    # and the grid set up for them
    scheme.start(particles)                 # zero-length drift, first force evaluation
    scheme.step(particles)                  # drift, predict, forces, kick (and its
                                            # constraints), drift; dt on the device
    scheme.refresh(particles)               # density and pressure at the current positions
    view = scheme.host(particles)           # host arrays under the common names below

Its step report (warpsph.step_report) takes the scheme's ``report_functions()`` (the
device-side time-step criteria ``criteria`` and energies) and ``report_params()``; it writes
the time step into ``scheme.leapfrog.dt`` and reads ``scheme.newton_failed``.

The common names of :meth:`Scheme.host` (what scenes' probes and references read): x, v, m, h,
rho, pressure, sound_speed, id, kind (0 fluid, 1 wall) and, for a gas, u.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import warp as wp

from .. import particles as fields_
from ..integrator import Leapfrog
from ..kernels.smoothing import SUPPORT
from ..particles import Field, InitialConditions, Model


@dataclass(frozen=True)
class Conservation:
    """Which conservation figures mean something for a scheme, and how to read them."""

    momentum: bool  # false where walls and gravity act on the fluid
    energy: str  # "conserved" or "dissipated" (never gained)
    note: str = ""


class Scheme:
    """A scheme's common machinery; subclasses set the class attributes and build their stages
    and time step in ``__init__``."""

    struct_name: str
    fields: tuple[Field, ...]
    #: (integrated scalar, its rate, its prediction), e.g. ("u", "du_dt", "u_pred")
    integrated: tuple[str, str, str]
    conservation: Conservation

    #: names of the time-step criteria, by the codes the report's time_step returns
    criteria: tuple[str, ...]

    #: whether a step may be recorded once and replayed (warpsph.step_graph): not where the
    #: step reads results back to decide its launches
    graphable = True

    #: kinematic conditions on the velocities after each kick (each a callable of the
    #: particles with ``name``, ``describe()`` and ``kernels``: the walls' no-penetration)
    constraints: tuple = ()

    def __init__(self, physics, model: Model, stages: tuple, empty: frozenset[str] = frozenset()):
        self.physics, self.model = physics, model
        self.stages = stages
        #: fields this configuration never reads: allocated empty (``owned`` on one rank)
        self.empty = empty if model.ghosts else empty | {"owned"}
        self.leapfrog = Leapfrog(model, self.integrated)
        self.support = SUPPORT[physics.smoothing]
        #: set on the device by a density iteration that failed; read and reset by the report
        self.newton_failed = wp.zeros(1, dtype=int, device=model.device)

    @property
    def neighbours(self):
        """The NeighbourSearch of the step's passes."""
        return self.stage("neighbours").search

    @property
    def grid(self):
        return self.neighbours.grid

    # -- particles ----------------------------------------------------------------------------
    def initial_fields(self, ic: InitialConditions) -> dict[str, np.ndarray]:
        """The arrays of ``ic`` by field name (what a scheme does not carry is left out)."""
        values = {"x": ic.x, "v": ic.v, "m": ic.m, "h": ic.h, "id": np.arange(len(ic.m)),
                  "v_pred": ic.v}
        return {name: a for name, a in values.items() if any(f.name == name for f in self.fields)}

    def allocate(self, ic: InitialConditions):
        """The particles of ``ic`` on the device, and the grid configured for them."""
        lower, upper = ic.x.min(axis=0), ic.x.max(axis=0)
        h = ic.h.astype(self.model.numpy_dtype)  # as the device holds it
        self.grid.configure(self.grid.cell_size(h), lower, upper)
        self.neighbours.scale(float(h.min()))
        return fields_.allocate(self.struct_name, self.fields, self.model, self.initial_fields(ic),
                                self.empty)

    def bytes_per_particle(self) -> int:
        """The fields' bytes per particle, and those of any stage's own per-particle arrays
        (a stage's ``bytes_per_particle``)."""
        return (fields_.bytes_per_particle(self.fields, self.model.precision, self.empty)
                + sum(getattr(stage, "bytes_per_particle", 0) for stage in self.stages))

    def restart_fields(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields if f.restart and f.name not in self.empty)

    def permute(self, p, order: np.ndarray) -> None:
        fields_.permute(p, self.fields, order)

    def host(self, p) -> dict[str, np.ndarray]:
        """Host arrays (views on the CPU) in memory order under the common names."""
        return fields_.host(p, self.fields)

    def memory(self, p) -> dict[str, np.ndarray]:
        """Every allocated field on the host, by field name (for restarts)."""
        return fields_.host(p, self.fields)

    point_probe_kernel = None  # a scheme that can probe the pressure at points has one

    def point_probes(self, p, points, normals, values) -> None:
        raise NotImplementedError(f"{type(self).__name__} has no point probes")

    def newton_failed_ids(self, p, among=None) -> np.ndarray:
        return np.zeros(0, dtype=np.int32)

    def newton_failure(self, p, ids=None):
        """The error of a failed smoothing-length iteration (schemes with adaptive h), naming
        the particles ``ids`` where given (every rank's)."""
        from ..errors import SimulationError

        return SimulationError("smoothing-length iteration failed")

    def stage(self, name: str):
        """The stage called ``name`` (for tests and benchmarks that run one alone)."""
        return next(s for s in self.stages if s.name == name)

    # -- the step -----------------------------------------------------------------------------
    #: on several ranks, the halo whose ghosts take their owners' results after each neighbour
    #: pass (warpsph.parallel.halo.Halo); None on one rank
    halo = None

    def run_stage(self, stage, p, output: bool = False) -> None:
        """One stage (``output``: its pass for an output, the stage's ``output`` method where it
        has one: fields only outputs read)."""
        (getattr(stage, "output", stage) if output else stage)(p)
        if self.halo is not None:
            n = self.model.n
            for name in getattr(stage, "scatters", ()):
                self.halo.reduce_max(getattr(p, name))
            self.halo.update([a for a in (getattr(p, name) for name in getattr(stage, "writes", ()))
                              if a.shape[0] == n])

    def derivatives(self, p) -> None:
        for stage in self.stages:
            self.run_stage(stage, p)

    def start(self, p) -> None:
        """The first force evaluation, after a zero-length drift (so a and dq/dt exist)."""
        self.leapfrog.predict(p, "zero")
        self.derivatives(p)

    def step(self, p) -> None:
        """Advance by the dt on the device (DKD leapfrog, :mod:`warpsph.integrator`)."""
        self.leapfrog.drift(p, "half")
        self.leapfrog.predict(p, "half")
        self.derivatives(p)
        self.leapfrog.kick(p)
        for constraint in self.constraints:
            constraint(p)
        self.leapfrog.drift(p, "half")

    def refresh(self, p) -> None:
        """Density, h and pressure at the current positions and velocities (for output)."""
        self.leapfrog.predict(p, "zero")
        for stage in self.stages:
            if stage.refresh_on_output:
                self.run_stage(stage, p, output=True)

    def run_report(self) -> dict:
        """What the scheme adds to the run's report (report.json): nothing here."""
        return {}

    # -- description --------------------------------------------------------------------------
    @property
    def kernels(self) -> list:
        return ([k for stage in (*self.stages, *self.constraints) for k in stage.kernels]
                + self.leapfrog.kernels)

    def stage_lines(self) -> list[str]:
        """Every stage of one step, in execution order, for ``warpsph show``."""
        lines = [self.leapfrog.describe_drift(first=True)]
        lines += [f"{s.name}: {s.describe()}" for s in self.stages]
        lines += [self.leapfrog.describe_kick()]
        lines += [c.describe() for c in self.constraints]
        lines += [self.leapfrog.describe_drift(first=False)]
        return lines

    def frame_fields(self, view: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Point data of a frame (VTK), from a host view in id order."""
        names = {"density": "rho", "pressure": "pressure", "velocity": "v", "internal_energy": "u",
                 "smoothing_length": "h", "mass": "m", "id": "id", "kind": "kind"}
        return {name: view[key] for name, key in names.items() if key in view}

