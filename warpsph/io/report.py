"""Per-step diagnostics (``diagnostics.csv``) and the conservation summary of ``report.json``."""

from __future__ import annotations

import csv
from dataclasses import astuple, dataclass, fields
from pathlib import Path

import numpy as np

from . import atomic_path


@dataclass(frozen=True)
class DiagnosticsRow:
    step: int
    t: float
    dt: float
    dt_limiter: str
    mass: float
    momentum_x: float
    momentum_y: float
    momentum_z: float
    momentum_abs_sum: float  # sum m |v|, the scale for relative momentum errors
    kinetic_energy: float
    internal_energy: float
    potential_energy: float
    total_energy: float
    rho_min: float
    rho_max: float
    h_min: float
    h_max: float

    @classmethod
    def of(cls, host: dict[str, np.ndarray], n_fluid: int, energies, step: int, t: float,
           dt: float, limiter: str) -> DiagnosticsRow:
        """Totals over the fluid (the first ``n_fluid`` particles); ``energies(host, n)`` gives
        the scheme's (internal, potential) energy."""
        m = host["m"][:n_fluid].astype(np.float64)
        v = host["v"][:n_fluid].astype(np.float64)
        rho, h = host["rho"][:n_fluid], host["h"][:n_fluid]
        p = m @ v
        kinetic = 0.5 * float(m @ np.einsum("ij,ij->i", v, v))
        internal, potential = energies(host, n_fluid)
        return cls(step, t, dt, limiter, float(m.sum()), *map(float, p),
                   float(m @ np.linalg.norm(v, axis=1)), kinetic, internal, potential,
                   kinetic + internal + potential,
                   float(rho.min()), float(rho.max()), float(h.min()), float(h.max()))


class Diagnostics:
    """Collects rows in memory; ``flush()`` rewrites the CSV atomically."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.rows: list[DiagnosticsRow] = []

    def record(self, row: DiagnosticsRow) -> None:
        self.rows.append(row)

    def flush(self) -> None:
        with atomic_path(self.path) as tmp:
            with open(tmp, "w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow([fl.name for fl in fields(DiagnosticsRow)])
                for row in self.rows:
                    writer.writerow([f"{v:.17g}" if isinstance(v, float) else v for v in astuple(row)])

    def conservation(self) -> dict:
        """Relative drifts of mass, momentum and total energy from the first row."""
        if not self.rows:
            return {}
        first, last = self.rows[0], self.rows[-1]

        def momentum_error(r: DiagnosticsRow) -> float:
            p = np.hypot(np.hypot(r.momentum_x - first.momentum_x, r.momentum_y - first.momentum_y),
                         r.momentum_z - first.momentum_z)
            return float(p / r.momentum_abs_sum) if r.momentum_abs_sum > 0 else 0.0

        energy = np.array([r.total_energy for r in self.rows])
        scale = abs(first.total_energy) or 1.0
        return {
            "mass_rel_change": abs(last.mass - first.mass) / first.mass,
            "momentum_rel_error": momentum_error(last),
            "momentum_rel_error_max": max(momentum_error(r) for r in self.rows),
            "energy_rel_change": abs(last.total_energy - first.total_energy) / scale,
            "energy_rel_change_max": float(np.max(np.abs(energy - first.total_energy)) / scale),
            "energy_rel_growth_max": float(np.max(energy - first.total_energy) / scale),
            "rho_min_run": float(min(r.rho_min for r in self.rows)),
            "rho_max_run": float(max(r.rho_max for r in self.rows)),
            "definitions": "momentum: |sum m v - (sum m v)_0| / sum m |v|; energy: "
                           "|E - E_0| / |E_0| (growth: signed), E = kinetic + internal + potential; "
                           "rho_min/max_run: over every step, fluid only",
        }


def write_rows(path: Path, rows: list[dict]) -> None:
    """A list of same-keyed dicts as CSV, atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            for row in rows:
                writer.writerow({k: f"{v:.10g}" if isinstance(v, float) else v for k, v in row.items()})
