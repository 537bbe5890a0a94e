"""Restarts that continue bit for bit: what a snapshot carries in ``/Restart`` and how a run
resumes from it.

Every snapshot holds, in the particles' memory order and at their exact precision, every field
its scheme carries from one step to the next (``Field.restart``: positions, velocities, the
integrated scalar, masses, ids, the last force evaluation's rates, for a gas h and the signal
velocities), plus the counters of the run: the step, the time, the next regular output, the
first diagnostics row (the energy check's reference), the dt limiters so far and the probe
series. Restoring assigns those arrays and nothing else: the particles are then exactly those
of the run that wrote the snapshot at that step, in the same memory order, so the next steps
repeat its arithmetic whether the snapshot was a regular output (written after the output's
refresh) or the one a Ctrl-C writes between two steps (``interrupted_*.h5``).
"""

from __future__ import annotations

import json
from dataclasses import astuple, dataclass, field
from pathlib import Path

import numpy as np

from .config import ConfigError
from .diagnostics import DiagnosticsRow
from .io.snapshot import read_snapshot


@dataclass
class RunCounters:
    """Where a run is, beyond its particles."""

    step: int = 0
    t: float = 0.0
    next_output: int = 1
    first_diagnostics: DiagnosticsRow | None = None
    limiters: dict[str, int] = field(default_factory=dict)
    probe_rows: list[dict] = field(default_factory=list)  # every step (probes.csv)
    grid_cell: float = 0.0  # the neighbour grid's cell edge (it decides the neighbours' order)
    last_sort: int = 0  # the step of the last sort by cell (it decides the next one)
    list_valid: bool = False  # the Verlet list built at x_build serves the next step


def restart_group(memory: dict[str, np.ndarray], names: tuple[str, ...], counters: RunCounters,
                  run: dict) -> dict:
    """The ``/Restart`` datasets and attributes: the fields ``names`` of the host arrays
    ``memory`` (memory order), the counters, and ``run`` (what must not change: the scene's
    parameters and the output count)."""
    columns = list(counters.probe_rows[0]) if counters.probe_rows else []

    def table(rows):
        return np.array([[row[c] for c in columns] for row in rows], dtype=np.float64)

    group = {f"field_{name}": memory[name] for name in names}
    group.update(Step=counters.step, Time=counters.t, NextOutput=counters.next_output,
                 GridCell=counters.grid_cell, LastSort=counters.last_sort,
                 ListValid=int(counters.list_valid),
                 Fields=json.dumps(list(names)), Run=json.dumps(run),
                 FirstDiagnostics=json.dumps(astuple(counters.first_diagnostics)),
                 Limiters=json.dumps(counters.limiters), ProbeColumns=json.dumps(columns),
                 Probes=table(counters.probe_rows))
    return group


def read_restart(path: Path, scene: str, n: int, names: tuple[str, ...], dtype: np.dtype,
                 run: dict) -> tuple[dict[str, np.ndarray], RunCounters]:
    """The restart fields and counters of snapshot ``path``, checked against the run that wants
    them (its scene, particle count, fields, precision, parameters and output count: ``run`` as
    :func:`restart_group` was given it); ConfigError (one line) otherwise."""
    try:
        header, groups = read_snapshot(path)
    except (OSError, KeyError, ValueError) as err:
        raise ConfigError(f"--restart {path}: cannot read the snapshot ({err})") from None
    if header.get("Scene") != scene:
        raise ConfigError(f"--restart {path}: a snapshot of {header.get('Scene')!r}, not {scene!r}")
    extra = groups.get("Restart")
    if extra is None or "Fields" not in extra["attrs"]:
        raise ConfigError(f"--restart {path}: the snapshot has no restart data")
    attrs = extra["attrs"]
    count = len(extra.get("field_id", ()))
    if count != n:
        raise ConfigError(f"--restart {path}: {count} particles, the scene has {n} (run it with "
                          "the parameters of the original run)")
    if tuple(json.loads(attrs["Fields"])) != names:
        raise ConfigError(f"--restart {path}: written by a scheme with other fields "
                          f"({attrs['Fields']}), not {list(names)}")
    precision = extra["field_x"].dtype
    if precision != dtype:
        raise ConfigError(f"--restart {path}: written in {precision}, this run is {np.dtype(dtype)} "
                          "(use the --precision of the original run)")
    written = _flat(json.loads(attrs["Run"]))
    changed = [f"{key}={_python(written.get(key))} (now {_python(value)})"
               for key, value in _flat(run).items() if written.get(key) != value]
    if changed:
        raise ConfigError(f"--restart {path}: written with {', '.join(changed)}; restart with the "
                          "parameters and --outputs of the original run")
    columns = json.loads(attrs["ProbeColumns"])

    def rows(table) -> list[dict]:
        return [dict(zip(columns, map(float, row))) for row in table]

    counters = RunCounters(
        step=int(attrs["Step"]), t=float(attrs["Time"]), next_output=int(attrs["NextOutput"]),
        grid_cell=float(attrs["GridCell"]),
        # snapshots of earlier versions have neither: the list is rebuilt where the run is
        last_sort=int(attrs.get("LastSort", attrs["Step"])),
        list_valid=bool(attrs.get("ListValid", 0)),
        first_diagnostics=DiagnosticsRow(*json.loads(attrs["FirstDiagnostics"])),
        limiters=dict(json.loads(attrs["Limiters"])), probe_rows=rows(extra["Probes"]))
    return {name: extra[f"field_{name}"] for name in names}, counters


def _python(value) -> str:
    """A JSON value as the user wrote it: True, 0.2, 'wendland_c2'."""
    return repr(value)


def _flat(run: dict) -> dict:
    """{"parameters": {"n": 3}, "outputs": 4} -> {"n": 3, "outputs": 4}."""
    flat = {}
    for key, value in run.items():
        flat.update(value if isinstance(value, dict) else {key: value})
    return flat


def restore(particles, values: dict[str, np.ndarray]) -> None:
    """Assign the restart fields to the particle arrays (memory order as written)."""
    for name, array in values.items():
        getattr(particles, name).assign(array)
