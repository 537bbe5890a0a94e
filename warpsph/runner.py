"""The time loop: leapfrog steps, output cadence, diagnostics, the non-finite guard and the report."""

from __future__ import annotations

import json
import math
import sys
import time
from collections import Counter
from dataclasses import astuple, dataclass, field
from pathlib import Path

import numpy as np
import warp as wp

from . import __version__
from .config import ConfigError, Precision, RunOptions, to_jsonable
from .io import write_json
from .io.outdir import prepare_output_dir
from .io.report import Diagnostics, DiagnosticsRow, write_rows
from .io.snapshot import DATASETS, GROUPS, RESTART, read_snapshot, write_snapshot
from .io.vtk import FrameWriter
from .launch import available_cores
from .kernels.smoothing import SUPPORT
from .neighbours import cell_order
from .progress import Progress
from .scene import Scene, SceneSetup
from .scheme import Scheme, build_scheme
from .stages import SimulationError
from .state import Model, State


@dataclass
class RunResult:
    status: str  # "completed" or "failed: ..."
    report: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "completed"


#: relative growth of the total energy that stops a run (normal runs: below 1e-3)
ENERGY_GROWTH_LIMIT = 0.01


def output_times(t_end: float, outputs: int) -> np.ndarray:
    return np.linspace(0.0, t_end, outputs + 1)


#: Largest float32 rounding of a coordinate, in units of the smallest h, that a float32 run
#: accepts. Measured on Sod (n_left 400) moved away from the origin: the L1 density error grows
#: by 3 % at 1.3e-3 h, 2.3x at 5e-3 h and 20x at 8e-2 h, with no guard tripping.
FLOAT32_RESOLUTION_LIMIT = 2e-3


def float32_resolution(x: np.ndarray, h: np.ndarray) -> float:
    """Spacing of float32 numbers at the largest coordinate over the smallest h."""
    return float(np.spacing(np.float32(np.abs(x).max())) / np.min(h))


def float32_resolution_message(x: np.ndarray, h: np.ndarray) -> str:
    return (f"float32 resolves positions near |x| = {np.abs(x).max():.4g} only to "
            f"{float32_resolution(x, h):.2g} h_min (limit {FLOAT32_RESOLUTION_LIMIT:g}): use "
            "--precision float64 or move the scene towards the origin")


def check_options(options: RunOptions) -> None:
    """Refuse, before anything is written, run options that cannot work."""
    if options.threads is not None:
        if options.threads < 1:
            raise ConfigError(f"--threads {options.threads}: must be at least 1")
        if options.threads > available_cores():
            raise ConfigError(f"--threads {options.threads}: this process may run on "
                              f"{available_cores()} cores (more threads would only compete "
                              "for them)")


def check_precision(setup: SceneSetup, options: RunOptions) -> None:
    """Refuse, before anything is written, a float32 run that cannot resolve its particles."""
    ic = setup.initial
    if options.precision is Precision.FLOAT32 and (
            float32_resolution(ic.x, ic.h) > FLOAT32_RESOLUTION_LIMIT):
        raise ConfigError(float32_resolution_message(ic.x, ic.h))


class Simulation:
    """One run of a scene: state, scheme and the bookkeeping of outputs."""

    def __init__(self, scene: Scene, params, setup: SceneSetup, options: RunOptions, out_dir: Path):
        self.scene, self.params, self.setup, self.options = scene, params, setup, options
        self.out_dir = Path(out_dir)
        ic = setup.initial
        threads = available_cores() if options.threads is None else options.threads
        self.model = Model(dim=setup.physics.dim, n=len(ic.m), precision=options.precision,
                           device=options.device, n_fluid=ic.n_fluid, threads=threads)
        self.scheme: Scheme = build_scheme(setup.physics, self.model)
        self.state = State.from_initial(self.model, ic,
                                        velocity_gradient=self.scheme.uses_velocity_gradient)
        self.frames = FrameWriter(self.out_dir)
        self.diagnostics = Diagnostics(self.out_dir / "diagnostics.csv")
        self.snapshots_dir = self.out_dir / "snapshots"
        self.snapshots_dir.mkdir(parents=True, exist_ok=True)
        self.probe_rows: list[dict] = []  # every step, for the reference
        self.probe_outputs: list[dict] = []  # at output times -> probes.csv
        self.limiters: Counter[str] = Counter()
        self.resume: tuple[int, float, int] | None = None  # (step, t, next output) of a restart
        self.resolution_max = 0.0  # float32 runs: largest float32_resolution seen
        #: cell edge of the memory order: fixed for the run, so that the order is canonical
        self.sort_cell = SUPPORT[setup.physics.smoothing] * float(np.median(ic.h))

    def restore(self, snapshot: Path) -> None:
        """Continue from a snapshot of the same scene and parameters (see io.snapshot)."""
        header, groups = read_snapshot(snapshot)
        if header["Scene"] != self.scene.name:
            raise ConfigError(f"--restart {snapshot}: a snapshot of {header['Scene']!r}, not "
                              f"{self.scene.name!r}")
        if "Restart" not in groups:
            raise ConfigError(f"--restart {snapshot}: the snapshot has no restart data")
        parts = [groups[g] for g in GROUPS.values() if g in groups]
        ids = np.concatenate([p["ParticleIDs"] for p in parts])
        if len(ids) != self.model.n or np.any(ids != np.arange(self.model.n)):
            raise ConfigError(f"--restart {snapshot}: {len(ids)} particles, the scene has "
                              f"{self.model.n} (different parameters?)")
        s = self.state
        for name, key in DATASETS.items():
            if key not in ("id", "pressure", "sound_speed"):
                getattr(s, key).assign(np.concatenate([p[name] for p in parts]))
        s.rho_pred.assign(s.rho)
        extra = groups["Restart"]
        for name, key in RESTART.items():
            getattr(s, key).assign(extra[name])
        attrs = extra["attrs"]
        self.diagnostics.record(DiagnosticsRow(*json.loads(attrs["FirstDiagnostics"])))
        self.limiters.update(json.loads(attrs["Limiters"]))
        columns = json.loads(attrs["ProbeColumns"])
        self.probe_rows = [dict(zip(columns, map(float, row))) for row in extra["Probes"]]
        self.resume = (int(header["Step"]), float(header["Time"]), int(attrs["NextOutput"]))

    # -- force evaluation -------------------------------------------------------------------
    def derivatives(self) -> None:
        for stage in self.scheme.derivatives:
            stage(self.state)

    def refresh(self) -> None:
        """Density, h and pressure at the current positions and velocities (for output)."""
        self.scheme.integrator.predict(self.state, 0.0)
        for stage in self.scheme.derivatives:
            if stage.refresh_on_output:
                stage(self.state)

    # -- outputs ------------------------------------------------------------------------------
    def host(self) -> dict[str, np.ndarray]:
        """Host arrays in particle-id order, ``rho`` holding every particle's density (walls
        included)."""
        host = self.state.host()
        host["rho"] = host[self.scheme.output_density]
        by_id = np.argsort(host["id"])
        return {name: values[by_id] for name, values in host.items()}

    def reorder(self) -> None:
        """Sort the particle arrays by grid cell (:func:`warpsph.neighbours.cell_order`): at the
        start, at every output (where a restart begins) and every ``reorder_every`` steps."""
        if not self.options.reorder_every:
            return
        s, n, n_moving = self.state, self.model.n, self.model.n_moving
        order = cell_order(s.x.numpy(), s.id.numpy(), self.sort_cell, [(0, n_moving), (n_moving, n)])
        s.permute(order)

    def record(self, step: int, t: float, dt: float, limiter: str, output: bool) -> None:
        """Diagnostics row and probe values of the current state; stops a run whose total
        energy grows (neither scheme creates energy: growth means an unstable time step)."""
        host = self.state.host()
        row = DiagnosticsRow.of(host, self.model.n_moving, self.scheme.energies, step, t, dt, limiter)
        self.diagnostics.record(row)
        e0 = self.diagnostics.rows[0].total_energy
        growth = (row.total_energy - e0) / abs(e0) if e0 else 0.0
        if growth > ENERGY_GROWTH_LIMIT:
            raise SimulationError(
                f"total energy grew by {100 * growth:.2f} % at step {step} (t = {t:.6g}), above "
                f"{100 * ENERGY_GROWTH_LIMIT:g} %: the time step is too large for a stable run "
                f"(dt = {dt:.3g}, set by {limiter})")
        if self.setup.probes is not None:
            row = {"t": t, **self.setup.probes(host, self.model.n_moving)}
            self.probe_rows.append(row)
            if output:
                self.probe_outputs.append(row)

    def write_output(self, index: int, t: float, step: int) -> None:
        host = self.host()
        fields = {
            "density": host["rho"], "pressure": host["pressure"], "velocity": host["v"],
            "internal_energy": host["u"], "smoothing_length": host["h"], "mass": host["m"],
            "id": host["id"], "kind": host["kind"],
        }
        self.frames.write(index, t, host["x"], fields)
        restart = {"NextOutput": index + 1,
                   "FirstDiagnostics": json.dumps(astuple(self.diagnostics.rows[0])),
                   "Limiters": json.dumps(dict(self.limiters)),
                   "ProbeColumns": json.dumps(list(self.probe_rows[0]) if self.probe_rows else []),
                   "Probes": np.array([list(r.values()) for r in self.probe_rows], dtype=np.float64)}
        write_snapshot(self.snapshots_dir / f"snapshot_{index:05d}.h5", host, time=t, step=step,
                       dim=self.model.dim, scene=self.scene.name, restart=restart)
        self.diagnostics.flush()
        if self.probe_outputs:
            write_rows(self.out_dir / "probes.csv", self.probe_outputs)

    def check_finite(self, step: int, t: float) -> None:
        """The run's guard: non-finite values, then non-positive density or h, h larger than
        half the particle cloud, negative u (never clamped: the run stops and says where), a
        particle outside the scene's domain."""
        s, n = self.state, self.model.n_moving
        arrays = {"x": s.x, "v": s.v, "u": s.u, "rho": s.rho, "h": s.h, "pressure": s.pressure}
        arrays = {name: a.numpy()[:n].reshape(n, -1) for name, a in arrays.items()}
        non_finite = [name for name, a in arrays.items() if not np.isfinite(a.sum())]
        if non_finite:
            problems = [("non-finite " + ", ".join(non_finite),
                         lambda: ~np.all([np.isfinite(a).all(axis=1) for a in arrays.values()],
                                         axis=0))]
        else:
            # one reduction per test; a mask only for a test that fails (to name the particles)
            x, rho, h, u = arrays["x"], arrays["rho"][:, 0], arrays["h"][:, 0], arrays["u"][:, 0]
            lower, upper = x.min(axis=0), x.max(axis=0)
            h_min, h_max = float(h.min()), float(h.max())
            half_extent = 0.5 * float((upper - lower).max())
            problems = [
                ("non-positive density", lambda: rho <= 0) if rho.min() <= 0 else None,
                ("non-positive smoothing length", lambda: h <= 0) if h_min <= 0 else None,
                ("smoothing-length blow-up (h above half the particles' extent)",
                 lambda: h > half_extent) if h_max > half_extent else None,
                ("negative internal energy", lambda: u < 0) if u.min() < 0 else None]
            domain = self.setup.domain
            if domain is not None and domain.outside(np.stack([lower, upper])).any():
                problems.append((f"particle outside the domain {domain.describe()}",
                                 lambda: domain.outside(x)))
        for problem in problems:
            if problem is not None:
                what, mask = problem[0], problem[1]()
                ids = s.id.numpy()[:n][mask]
                raise SimulationError(f"{what} at step {step} (t = {t:.6g}) in {ids.size} "
                                      f"particle(s), ids {ids[:10].tolist()}")
        if self.model.precision is Precision.FLOAT32:  # h > 0 and finite here
            resolution = float32_resolution(np.concatenate([lower, upper]), h_min)
            self.resolution_max = max(self.resolution_max, resolution)
            if resolution > FLOAT32_RESOLUTION_LIMIT:
                raise SimulationError(f"at step {step} (t = {t:.6g}) "
                                      + float32_resolution_message(x, h))

    def compile(self) -> None:
        """Load (compiling where not cached) every Warp module the scheme launches."""
        kernels = [getattr(stage, "kernel", None) for stage in self.scheme.derivatives]
        kernels += self.scheme.integrator.kernels
        device = wp.get_device(self.model.device)
        for module in {k.module.name: k.module for k in kernels if k is not None}.values():
            module.load(device)

    # -- the loop -----------------------------------------------------------------------------
    def run(self) -> RunResult:
        wall_start = time.perf_counter()
        t_end = self.setup.t_end
        times = output_times(t_end, self.options.outputs)
        integrator = self.scheme.integrator
        progress = Progress(self.options.quiet, t_end)
        limiters = self.limiters
        step, t, dt, limiter = 0, 0.0, 0.0, "-"
        status = "completed"
        failure_step = None
        setup_time = compile_time = float("nan")
        step_start = None
        try:
            compile_start = time.perf_counter()
            self.compile()
            compile_time = time.perf_counter() - compile_start
            self.reorder()
            if self.resume is None:
                integrator.predict(self.state, 0.0)  # zero-length drift
                self.derivatives()
                wp.synchronize_device(self.model.device)
                setup_time = time.perf_counter() - wall_start
                self.check_finite(0, 0.0)
                self.refresh()
                self.record(0, 0.0, 0.0, "initial", output=True)
                self.write_output(0, 0.0, 0)
                next_output = 1
            else:  # the state is the snapshot's: refresh what the step after an output reads
                step, t, next_output = self.resume
                self.refresh()
                setup_time = time.perf_counter() - wall_start
            progress = Progress(self.options.quiet, t_end, t_start=t)
            step_start = time.perf_counter()
            while next_output < len(times):
                dt, limiter = integrator.control(self.state)
                if not (dt > 0 and math.isfinite(dt)):
                    raise SimulationError(f"time step {dt} at step {step} (t = {t:.6g})")
                remaining = times[next_output] - t
                if dt >= remaining * (1.0 - 1e-9):
                    dt, limiter = remaining, "output"
                elif dt > 0.5 * remaining:  # split evenly rather than leave a sliver
                    dt = 0.5 * remaining
                integrator.step(self.state, dt, self.derivatives)
                step += 1
                t = times[next_output] if limiter == "output" else t + dt
                limiters[limiter] += 1
                output = limiter == "output"
                self.check_finite(step, t)
                if output or (self.options.reorder_every and step % self.options.reorder_every == 0):
                    self.reorder()
                if output:
                    self.refresh()
                self.record(step, t, dt, limiter, output)
                progress(step, t, dt, limiter)
                if output:
                    self.write_output(next_output, t, step)
                    next_output += 1
            stepping_time = time.perf_counter() - step_start
        except SimulationError as err:
            status = f"failed: {err}"
            failure_step = step
            stepping_time = time.perf_counter() - (step_start or wall_start)
            self.diagnostics.flush()
        except KeyboardInterrupt:  # Ctrl-C: keep what was computed, say so
            status = f"interrupted at step {step} (t = {t:.6g})"
            stepping_time = time.perf_counter() - (step_start or wall_start)
            if step_start is not None:
                self.refresh()
                self.write_output(next_output, t, step)
        progress(step, t, dt, limiter, force=True)

        errors = {}
        if status == "completed" and self.setup.reference is not None:
            errors = self.setup.reference.errors(self.host(), t, self.probe_rows)
        report = {
            "scene": self.scene.name,
            "status": status,
            "n_particles": self.model.n,
            "dimension": self.model.dim,
            "precision": self.options.precision.value,
            "device": self.model.device,
            "threads": self.model.launch.threads,
            "steps": step,
            "t_final": t,
            "wall_time_s": time.perf_counter() - wall_start,
            "stepping_time_s": stepping_time,
            "setup_time_s": setup_time,
            "compile_time_s": compile_time,
            "seconds_per_step": stepping_time / max(step, 1),
            "dt_limiters": dict(limiters),
            "errors": errors,
            "conservation": self.diagnostics.conservation(),
        }
        if self.model.precision is Precision.FLOAT32:
            report["float32_resolution_max"] = self.resolution_max
        if failure_step is not None:
            report["failed_at_step"] = failure_step
        write_json(self.out_dir / "report.json", to_jsonable(report))
        return RunResult(status, report)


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
    check_precision(setup, options)
    out_dir = prepare_output_dir(Path(out_dir), overwrite)
    sim = Simulation(scene, params, setup, options, out_dir)
    if restart is not None:
        sim.restore(restart)
    write_config(out_dir, scene, params, setup, options, sim.scheme.stage_lines())
    return sim.run()
