"""The time loop and the output cadence; everything physical is the scheme's.

    particles = scheme.allocate(initial)     # or restored from a snapshot
    start: sort by cell, first force evaluation, output 0
    loop:  scheme.step (dt on the device); the step report (one small record read back: the
           guard's statistics, the diagnostics, the probes, the next dt and whether it lands
           on an output); sort every K steps; at an output: refresh, report, frame, snapshot
The step stays on the device: on CUDA the step and its report are captured once as a CUDA graph
and replayed until the grid changes; on several CPU threads, over a Verlet list, as one graph
per thread (warpsph.thread_graphs). A Ctrl-C finishes the current step and writes
``snapshots/interrupted_step_NNNNNNN.h5``, from which ``--restart`` continues exactly (the
regular outputs keep their numbers).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import warp as wp
from threadpoolctl import threadpool_limits

from . import __version__
from .config import ConfigError, Precision, RunOptions, to_jsonable
from .errors import SimulationError
from .guard import Guard, check_precision
from .interrupt import StopRequest
from .io import write_json
from .io.outdir import prepare_output_dir
from .io.run_outputs import RunOutputs
from .kernels import sync
from .launch import available_cores
from .memory import check_memory
from .ordering import MemoryOrder
from .parallel.comm import Ranks, local_rank, local_size, world
from .parallel.domain import gather_owned
from .parallel.rank_share import LocalRun, RankShare
from .particles import Model
from .progress import Progress
from .restart import RunCounters, read_restart, restart_group, restore
from .run_report import RunClock, RunResult, run_report
from .scene import Scene, SceneSetup
from .schemes import Scheme, build_scheme
from .step_graph import StepGraph
from .step_report import StepReport, Summary


def output_times(t_end: float, outputs: int) -> np.ndarray:
    return np.linspace(0.0, t_end, outputs + 1)


def check_options(options: RunOptions) -> None:
    """Refuse, before anything is written, run options that cannot work."""
    if options.threads is not None:
        if options.threads < 1:
            raise ConfigError(f"--threads {options.threads}: must be at least 1")
        if options.threads > available_cores():
            raise ConfigError(f"--threads {options.threads}: this process may run on "
                              f"{available_cores()} cores (more threads would only compete "
                              "for them)")
        ranks = local_size()
        if ranks > 1 and ranks * options.threads > available_cores():
            raise ConfigError(f"--threads {options.threads} on each of the {ranks} ranks of this "
                              f"machine: {ranks * options.threads} threads for "
                              f"{available_cores()} cores")


def make_model(setup: SceneSetup, options: RunOptions, ranks: Ranks = Ranks()) -> Model:
    """The model of all the particles; on several ranks, the ranks of a machine share its
    cores equally unless --threads says how many, and ``--device cuda`` gives each its own GPU
    (local rank modulo the GPUs)."""
    ic = setup.initial
    device = options.device
    if ranks.parallel and device == "cuda" and wp.get_cuda_device_count() > 1:
        device = f"cuda:{local_rank() % wp.get_cuda_device_count()}"
    threads = (max(1, available_cores() // local_size()) if options.threads is None
               else options.threads)
    return Model(dim=setup.physics.dim, n=len(ic.m), precision=options.precision,
                 device=device, n_fluid=ic.n_fluid, threads=threads)


class Simulation:
    """One run of a scene: its scheme and particles, and the time loop; what the run writes is
    its :class:`RunOutputs`', the split over ranks its :class:`RankShare`'s."""

    def __init__(self, scene: Scene, params, setup: SceneSetup, options: RunOptions,
                 out_dir: Path):
        """Allocates the particles (after checking they fit in memory); writes nothing."""
        self.scene, self.setup, self.options = scene, setup, options
        #: what a restart must match
        self.run_identity = {"parameters": to_jsonable(params), "outputs": options.outputs}
        self.out_dir = Path(out_dir)
        self.ranks = world()
        ic = setup.initial
        self.n_total = len(ic.m)
        self.model = make_model(setup, options, self.ranks)
        self.scheme: Scheme = build_scheme(setup.physics, self.model, setup.solids)
        self.guard = Guard(self.model.n_moving, options.precision, setup.domain, setup.solids)
        #: cell edge of the memory order: fixed for the run, so that the order is canonical;
        #: a Verlet list's radius where it has one (its build then visits the candidates of a
        #: row nearly in index order)
        order_cell = self.scheme.grid.reach * self.scheme.support * float(np.median(ic.h))
        self.share: RankShare | None = None
        if self.ranks.parallel:  # this rank's share and halo (warpsph.parallel)
            self.share = RankShare(self.ranks, setup, self.model, self.scheme, order_cell,
                                   options.reorder_every)
            x = ic.x.astype(self.model.numpy_dtype)
            h = ic.h.astype(self.model.numpy_dtype)
            self.adopt(self.share.distribute_all(
                self.scheme.initial_fields(ic), self.scheme.grid.cell_size(h),
                x.min(axis=0), x.max(axis=0), float(h.max())))
        else:
            check_memory(self.model, self.scheme.bytes_per_particle())
            self.particles = self.scheme.allocate(ic)
            self.order = MemoryOrder(self.scheme, order_cell, options.reorder_every)
            self.report = StepReport(self.scheme, setup.probes, setup.solids)
        self.graph = StepGraph(self) if StepGraph.wanted(self) else None
        self.outputs = RunOutputs(self.out_dir, self.scheme.conservation, self.ranks.root)
        self.counters = RunCounters()
        #: dt and limiter of the last step (the final progress line's)
        self.last_step: tuple[float, str] = (0.0, "-")
        self.resumed = False

    def adopt(self, run: LocalRun) -> None:
        """This rank's particles and the objects of their count (several ranks)."""
        self.model, self.scheme, self.particles = run.model, run.scheme, run.particles
        self.order, self.report, self.keys = run.order, run.report, run.keys

    def local(self) -> LocalRun:
        return LocalRun(self.model, self.scheme, self.particles, self.order, self.report,
                        self.keys)

    def sort(self, lower, upper) -> None:
        """Sort by cell (on several ranks: the halo follows, and the keys are kept)."""
        self.order.sort(self.particles, lower, upper)
        self.scheme.neighbours.sorted(self.order.device_order, self.model.launch)
        if self.share is not None and self.order.every:
            order, self.keys = self.order.last_order()
            self.scheme.halo.permute(order)

    @property
    def owned(self) -> np.ndarray:
        """Which of this rank's particles it owns (the others are ghosts), from the device."""
        return self.particles.owned.numpy() == 1

    def restore(self, snapshot: Path) -> None:
        """Continue exactly from a snapshot of the same scene and parameters (warpsph.restart);
        on several ranks, whatever the rank count of the run that wrote it."""
        share = self.share
        model = share.whole_model if share else self.model
        scheme = share.whole_scheme if share else self.scheme
        values, self.counters = read_restart(snapshot, self.scene.name, self.n_total,
                                             scheme.restart_fields(), model.numpy_dtype,
                                             self.run_identity)
        if share:
            fields = {k: np.asarray(v)[values["id"]]
                      for k, v in scheme.initial_fields(self.setup.initial).items()}
            fields.update(values)
            x = values["x"]
            self.adopt(share.distribute_all(
                fields, self.counters.grid_cell, x.min(axis=0), x.max(axis=0),
                float(np.max(values.get("h", self.setup.initial.h))), self.counters.list_valid))
        else:
            restore(self.particles, values)
            self.scheme.neighbours.build_where_built(self.particles, self.model.launch,
                                                     keep=self.counters.list_valid)
        self.outputs.diagnostics.record(self.counters.first_diagnostics)
        self.resumed = True

    # -- the step report ----------------------------------------------------------------------
    def summarize(self) -> Summary:
        """The step report of the current particles (the only copy from the device)."""
        self.report.reduce(self.particles)
        return self.report.read()

    def check(self, summary: Summary, step: int) -> None:
        """A failed smoothing-length iteration or a guard that fires stops the run (every rank
        with the same message)."""
        if summary.newton_failed:
            if self.share is None:
                raise self.scheme.newton_failure(self.particles)
            ids = self.ranks.allgather(self.scheme.newton_failed_ids(self.particles, self.owned))
            error = self.scheme.newton_failure(self.particles, np.concatenate(ids))
            raise SimulationError(f"{error} on {self.share.named([len(i) > 0 for i in ids])}")
        try:
            self.guard.check(summary, step, summary.t, self.global_view)
        except SimulationError as error:
            named = getattr(error, "ids", None)
            if self.share is None or named is None:
                raise
            mine = np.isin(self.particles.id.numpy()[self.owned], named).any()
            raise SimulationError(f"{error} on {self.share.named(self.ranks.allgather(mine))}") \
                from None

    # -- state on the host --------------------------------------------------------------------
    def view(self) -> dict[str, np.ndarray]:
        """The scheme's host view in memory order."""
        return self.scheme.host(self.particles)

    def view_by_id(self, everywhere: bool = False) -> dict[str, np.ndarray] | None:
        """The host view of every particle in id order; on several ranks, the owned particles
        of every rank gathered on rank 0 (None elsewhere) or, with ``everywhere``, on all."""
        view = self.view()
        if self.share is not None:
            owned = view.pop("owned") == 1
            return gather_owned(self.ranks, view, owned, "id", everywhere)
        by_id = np.argsort(view["id"])
        return {name: values[by_id] for name, values in view.items()}

    def global_view(self) -> dict[str, np.ndarray]:
        """Every particle's host view on every rank (the guard's, to name particles): memory
        order on one rank, id order on several."""
        return self.view() if self.share is None else self.view_by_id(everywhere=True)

    # -- what a step writes -------------------------------------------------------------------
    def record(self, summary: Summary, step: int, dt: float, limiter: str, output: bool) -> None:
        """The step's diagnostics row and probe values (:meth:`RunOutputs.record`)."""
        self.outputs.record(summary, step, dt, limiter, self.counters.probe_rows)

    def write_snapshot(self, path: Path, view: dict[str, np.ndarray] | None) -> None:
        """Rank 0 writes it (every particle: the ranks' owned ones gathered, the restart fields
        in the memory order of one rank); ``view``: :meth:`view_by_id` (None off rank 0)."""
        c = self.counters
        c.first_diagnostics = self.outputs.diagnostics.rows[0]
        c.list_valid = self.scheme.neighbours.list_valid
        memory = self.scheme.memory(self.particles)
        if self.share is not None:
            c.list_valid = not self.ranks.any(not c.list_valid)
            owned = memory.pop("owned") == 1
            memory = gather_owned(self.ranks, {**memory, "_key": self.keys}, owned, "_key")
        if not self.ranks.root:
            return
        restart = restart_group(memory, self.scheme.restart_fields(), c, self.run_identity)
        self.outputs.snapshot(path, view, time=c.t, step=c.step, dim=self.model.dim,
                              scene=self.scene.name, support=self.scheme.support,
                              kernel=self.setup.physics.smoothing.value, units=self.scene.units,
                              restart=restart)

    def write_output(self, index: int) -> None:
        """Frame and snapshot ``index`` of the current (refreshed) state (rank 0 writes)."""
        view = self.view_by_id()
        if self.ranks.root:
            self.outputs.frame(index, self.counters.t, view["x"], self.scheme.frame_fields(view))
        self.write_snapshot(self.outputs.snapshots / f"snapshot_{index:05d}.h5", view)
        self.outputs.flush()

    def compile(self) -> None:
        """Load (compiling where not cached) every Warp module the run launches."""
        device = wp.get_device(self.model.device)
        kernels = self.scheme.kernels + self.report.kernels + self.order.kernels
        if self.graph is not None and device.is_cpu:
            kernels += sync.KERNELS
        # a CPU launch runs a module built for blocks of 1 thread (Warp's default there), not
        # the module's default of 256, which a plain load() would build in vain
        block_dim = 1 if device.is_cpu else None
        for module in {k.module.name: k.module for k in kernels}.values():
            module.load(device, block_dim=block_dim)

    # -- the loop -----------------------------------------------------------------------------
    def run(self) -> RunResult:
        """The run from its start (or its snapshot) to t_end, an interrupt or a failure; the
        report is written in every case."""
        times = output_times(self.setup.t_end, self.options.outputs)
        clock = RunClock(time.perf_counter())
        status, failure_step = "completed", None
        progress = self.progress()
        # --threads N means N busy threads: NumPy's BLAS must not start its own on the host
        with StopRequest() as stop, threadpool_limits(limits=1):
            try:
                summary = self.begin(times, clock)
                progress = self.progress()
                clock.step_start = time.perf_counter()
                stopping = self.ranks.any(stop.requested)
                while self.counters.next_output < len(times) and not stopping:
                    summary = self.next_step(summary, times, progress)
                    stopping = self.ranks.any(stop.requested)
                if stopping and self.counters.next_output < len(times):
                    status = self.interrupted()
                clock.stepping = clock.since_start()
            except SimulationError as err:
                status, failure_step = f"failed: {err}", self.counters.step
                clock.stepping = clock.since_start()
                self.outputs.flush()
            except KeyboardInterrupt:  # a second Ctrl-C: stop now, keep the last whole snapshot
                status = self.interrupted_at()
                clock.stepping = clock.since_start()
        c = self.counters
        progress(c.step, c.t, *self.last_step, force=True)
        return RunResult(status, self.report_json(status, clock, failure_step))

    def progress(self) -> Progress:
        quiet = self.options.quiet or not self.ranks.root
        return Progress(quiet, self.setup.t_end, t_start=self.counters.t)

    def begin(self, times: np.ndarray, clock: RunClock) -> Summary:
        """Compile; then the first force evaluation and output 0, or a snapshot's state (its
        grid, then its report: the next step's dt); the grid adapted. The report the first step
        starts from."""
        compile_start = time.perf_counter()
        self.compile()
        clock.compile = time.perf_counter() - compile_start
        c, scheme = self.counters, self.scheme
        if not self.resumed:
            x = self.setup.initial.x.astype(self.model.numpy_dtype)
            self.sort(x.min(axis=0), x.max(axis=0))
            scheme.start(self.particles)
            self.report.set_clock(0.0, times[1])
            self.check(self.summarize(), 0)
            scheme.refresh(self.particles)
            summary = self.summarize()
            self.record(summary, 0, 0.0, "initial", output=True)
            self.write_output(0)
        else:
            self.report.set_clock(c.t, times[c.next_output])
            summary = self.summarize()
            scheme.grid.configure(c.grid_cell, summary.all_lower, summary.all_upper)
        if self.adapt_grid(summary):
            scheme.neighbours.invalidate()
        clock.setup = time.perf_counter() - clock.wall_start
        return summary

    def next_step(self, summary: Summary, times: np.ndarray, progress: Progress) -> Summary:
        """One step from the report ``summary``: advance, check, sort where due, refresh and
        write at an output, record, adapt the grid, redistribute over ranks where due. The
        report the next step starts from."""
        c = self.counters
        dt, limiter, output = summary.dt_next, summary.limiter_next, summary.landing
        if not (dt > 0 and math.isfinite(dt)):
            raise SimulationError(f"time step {dt} at step {c.step} (t = {c.t:.6g})")
        summary = self.advance()
        c.step += 1
        c.t = summary.t
        c.limiters = {**c.limiters, limiter: c.limiters.get(limiter, 0) + 1}
        self.last_step = (dt, limiter)
        self.check(summary, c.step)
        resorted = output or self.ranks.any(self.order.due(
            c.step, c.last_sort, self.scheme.neighbours.rebuild_due(summary)))
        if resorted:
            self.sort(summary.all_lower, summary.all_upper)
            c.last_sort = c.step
            self.scheme.neighbours.invalidate()  # a list's indices moved
        if output:
            c.next_output += 1
            self.scheme.refresh(self.particles)
            self.report.set_output_time(times[min(c.next_output, len(times) - 1)])
            summary = self.summarize()
        self.record(summary, c.step, dt, limiter, output)
        progress(c.step, c.t, dt, limiter)
        regridded = self.adapt_grid(summary)
        if regridded and self.graph is not None:
            self.graph.invalidate()
        self.scheme.neighbours.after_step(summary, resorted, regridded)
        if output:
            self.write_output(c.next_output - 1)
        if self.share is not None and c.next_output < len(times):
            domain = self.share.domain
            domain.advanced(dt, summary.speed_max)
            if domain.due(summary.h_max, summary.dt_next, summary.speed_max):
                self.adopt(self.share.redistribute(self.local(), summary))
                self.report.set_clock(c.t, times[c.next_output])
                summary = self.summarize()
        return summary

    def adapt_grid(self, summary: Summary) -> bool:
        """The grid's cells adapted to the report's h and box; whether they changed."""
        grid = self.scheme.grid
        changed = grid.adapt(summary.h_max, summary.h_mean, summary.all_lower, summary.all_upper)
        self.counters.grid_cell = grid.cell
        return changed

    def interrupted(self) -> str:
        """A Ctrl-C between two steps: the state after a whole step to
        ``interrupted_step_N.h5``, from which a restart continues exactly."""
        c = self.counters
        self.write_snapshot(self.outputs.snapshots / f"interrupted_step_{c.step:07d}.h5",
                            self.view_by_id())
        self.outputs.flush()
        return self.interrupted_at()

    def interrupted_at(self) -> str:
        return f"interrupted at step {self.counters.step} (t = {self.counters.t:.6g})"

    def advance(self) -> Summary:
        """One step with the dt on the device, the clock advanced, and the step's report (a
        CUDA graph where there is one)."""
        if self.graph is not None:
            self.graph.launch()
        else:
            self.scheme.step(self.particles)
            self.report.advance()
            self.report.reduce(self.particles)
        return self.report.read()

    def report_json(self, status: str, clock: RunClock, failure_step: int | None) -> dict:
        """The run's report (:func:`run_report`), written to ``report.json`` by rank 0."""
        c = self.counters
        errors = {}
        if status == "completed" and self.setup.reference is not None:
            view = self.view_by_id()
            if self.ranks.root:
                errors = self.setup.reference.errors(view, c.t, c.probe_rows)
        report = run_report(self.scene.name, status, self.n_total, self.model, c, clock,
                            self.scheme.bytes_per_particle(), errors,
                            self.outputs.diagnostics.conservation())
        if self.model.precision is Precision.FLOAT32:
            report["float32_resolution_max"] = self.guard.resolution_max
        if failure_step is not None:
            report["failed_at_step"] = failure_step
        report.update(self.scheme.run_report())
        report.update({"ranks": 1} if self.share is None else self.share.report(
            self.local(), int(np.count_nonzero(self.owned)), clock.stepping))
        if self.ranks.root:
            write_json(self.out_dir / "report.json", to_jsonable(report))
        return report


def write_config(out_dir: Path, scene: Scene, params, setup: SceneSetup, options: RunOptions,
                 scheme_lines: list[str]) -> None:
    config = {
        "scene": scene.name,
        "parameters": to_jsonable(params),
        "physics": to_jsonable(setup.physics),
        "run": to_jsonable(options),
        "t_end": setup.t_end,
        "dimension": setup.physics.dim,
        "units": to_jsonable(scene.units),
        "obstacles": [{"lower": list(box.lower) + [0.0] * (3 - len(box.lower)),
                       "upper": list(box.upper) + [0.0] * (3 - len(box.upper))}
                      for box in setup.solids if not box.wall],  # the bodies a render draws
        "scheme": scheme_lines,
        "versions": {"warpsph": __version__, "warp": wp.config.version, "numpy": np.__version__,
                     "python": sys.version.split()[0]},
    }
    write_json(Path(out_dir) / "config.json", config)


def run_scene(scene: Scene, params, options: RunOptions, out_dir: Path,
              setup: SceneSetup | None = None, restart: Path | None = None,
              overwrite: bool = False) -> RunResult:
    """Set up and run ``scene`` with ``params``, writing every output into ``out_dir`` (new,
    empty, or with ``overwrite`` an earlier run's: see :mod:`warpsph.io.outdir`); with
    ``restart``, continue from that snapshot of an earlier run of the same parameters."""
    setup = scene.build(params) if setup is None else setup
    check_options(options)
    check_precision(setup.initial.x, setup.initial.h, options.precision)
    sim = Simulation(scene, params, setup, options, out_dir)
    if restart is not None:  # a bad snapshot is an input error: before anything is written
        sim.restore(restart)
    ranks = sim.ranks
    refusal = None
    if ranks.root:  # rank 0 writes every output; the others learn whether it may
        try:
            prepare_output_dir(sim.out_dir, overwrite)
            write_config(sim.out_dir, scene, params, setup, options, sim.scheme.stage_lines())
        except ConfigError as err:
            refusal = str(err)
    refusal = ranks.bcast(refusal)
    if refusal is not None:
        raise ConfigError(refusal)
    return sim.run()
