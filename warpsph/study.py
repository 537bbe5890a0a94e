"""Convergence and work-precision studies: one scene run over several values of a parameter.

Each run is an ordinary scene run (its own output directory under ``DIR/runs``), so the errors
of a study are exactly the numbers of the scenes' reports. The stepping time is the median over
``repeat`` runs; set-up and compile time are kept apart.
"""

from __future__ import annotations

import csv
import math
import statistics
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .config import ConfigError, RunOptions, apply_overrides, to_jsonable
from .io import atomic_path, write_json
from .runner import run_scene
from .scene import Scene


@dataclass(frozen=True)
class StudyRow:
    value: object
    n_particles: int
    n_fluid: int
    dim: int
    steps: int
    stepping_time_s: float  # median over repeats
    setup_time_s: float  # of the first repeat (includes compilation when not cached)
    errors: dict

    @property
    def spacing(self) -> float:
        """Mean particle spacing up to a constant: N_fluid^(-1/d)."""
        return self.n_fluid ** (-1.0 / self.dim)


def parse_vary(text: str) -> tuple[str, list[str]]:
    name, sep, values = text.partition("=")
    items = [v.strip() for v in values.split(",") if v.strip()]
    if not sep or not name.strip() or len(items) < 2:
        raise ConfigError(f"--vary {text!r}: expected NAME=V1,V2[,...] with at least two values")
    return name.strip(), items


@dataclass(frozen=True)
class StudyPlan:
    """Every run of a study, its parameters checked and its particles set up."""

    scene: Scene
    name: str
    values: list
    params: list
    setups: list


def plan_study(scene: Scene, base_sets: list[str], name: str, values: list[str]) -> StudyPlan:
    """Check every value (type, range, consistency) before anything runs or is written."""
    params = [apply_overrides(scene.defaults(), [*base_sets, f"{name}={v}"]) for v in values]
    return StudyPlan(scene, name, values, params, [scene.build(p) for p in params])


def run_study(plan: StudyPlan, options: RunOptions, out_dir: Path, repeat: int = 1,
              progress=print) -> list[StudyRow]:
    """Run the plan's scene for every value of its parameter."""
    scene, name = plan.scene, plan.name
    values, params, setups = plan.values, plan.params, plan.setups
    rows = []
    for value, p, setup in zip(values, params, setups):
        times, first = [], None
        for k in range(repeat):
            run_dir = Path(out_dir) / "runs" / f"{name}={value}" / f"repeat-{k}"
            result = run_scene(scene, p, replace(options, quiet=True), run_dir, setup=setup)
            if not result.ok:
                raise RuntimeError(f"{name}={value}: {result.status}")
            first = first or result.report
            times.append(result.report["stepping_time_s"])
        errors = {k: v for k, v in first["errors"].items() if isinstance(v, (int, float))}
        row = StudyRow(getattr(p, name), first["n_particles"], setup.initial.n_fluid,
                       first["dimension"], first["steps"], statistics.median(times),
                       first["setup_time_s"], errors)
        rows.append(row)
        progress(f"  {name} = {value}: {row.n_particles} particles, {row.steps} steps, "
                 f"{row.stepping_time_s:.2f} s")
    return rows


def fitted_order(rows: list[StudyRow], metric: str) -> float:
    """Order p of error ~ spacing^p, least squares in log-log."""
    x = np.log([r.spacing for r in rows])
    y = np.log([r.errors[metric] for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def metrics_of(rows: list[StudyRow]) -> list[str]:
    """Error metrics present and positive in every row (the ones that can be plotted)."""
    names = [k for k in rows[0].errors if all(k in r.errors for r in rows)]
    return [k for k in names if all(r.errors[k] > 0 and math.isfinite(r.errors[k]) for r in rows)
            and ("error" in k or k.startswith("l1_"))]


def write_study(rows: list[StudyRow], name: str, out_dir: Path, scene: Scene,
                precision: str) -> dict:
    out_dir = Path(out_dir)
    metrics = metrics_of(rows)
    spacings = np.array([r.spacing for r in rows])
    varies = np.ptp(spacings) > 1e-9 * spacings.max()  # a resolution study, not e.g. a cfl one
    orders = {m: fitted_order(rows, m) for m in metrics} if varies else {}
    columns = [name, "n_particles", "n_fluid", "steps", "stepping_time_s", "setup_time_s",
               "spacing", *sorted({k for r in rows for k in r.errors})]
    with atomic_path(out_dir / "study.csv") as tmp:
        with open(tmp, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(columns)
            for r in rows:
                base = [r.value, r.n_particles, r.n_fluid, r.steps, f"{r.stepping_time_s:.6g}",
                        f"{r.setup_time_s:.6g}", f"{r.spacing:.6g}"]
                writer.writerow(base + [f"{r.errors[c]:.6g}" if c in r.errors else ""
                                        for c in columns[7:]])
    summary = {"scene": scene.name, "varied": name, "precision": precision,
               "spacing": "N_fluid^(-1/d)", "fitted_orders": orders,
               "rows": [{name: to_jsonable(r.value), "n_particles": r.n_particles,
                         "n_fluid": r.n_fluid, "steps": r.steps,
                         "stepping_time_s": r.stepping_time_s, "setup_time_s": r.setup_time_s,
                         "spacing": r.spacing, "errors": r.errors} for r in rows]}
    write_json(out_dir / "study.json", summary)
    plot_study(rows, metrics, orders, name, out_dir / "study.png", scene.name, varies)
    return summary


def plot_study(rows, metrics, orders, name, path: Path, title: str, resolution: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5))
    times = [r.stepping_time_s for r in rows]
    x = [r.spacing for r in rows] if resolution else [float(r.value) for r in rows]
    for m in metrics:
        err = [r.errors[m] for r in rows]
        left.loglog(times, err, "o-", label=m)
        right.loglog(x, err, "o-", label=f"{m}: order {orders[m]:.2f}" if m in orders else m)
    left.set_xlabel("stepping wall time [s]")
    left.set_ylabel("error")
    left.set_title("work-precision")
    right.set_xlabel("particle spacing N^(-1/d)" if resolution else name)
    right.set_title(f"convergence over {name}" if resolution else f"error against {name}")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight", format="png")
    plt.close(fig)


def format_table(rows: list[StudyRow], name: str, orders: dict) -> str:
    metrics = metrics_of(rows)
    head = f"{name:>10s} {'N':>8s} {'steps':>7s} {'step s':>8s} " + " ".join(f"{m[:24]:>24s}" for m in metrics)
    lines = [head]
    for r in rows:
        lines.append(f"{str(r.value):>10s} {r.n_particles:8d} {r.steps:7d} {r.stepping_time_s:8.2f} "
                     + " ".join(f"{r.errors[m]:24.4g}" for m in metrics))
    if orders:
        lines.append(f"{'order':>10s} {'':>8s} {'':>7s} {'':>8s} "
                     + " ".join(f"{orders[m]:24.2f}" for m in metrics))
    return "\n".join(lines)
