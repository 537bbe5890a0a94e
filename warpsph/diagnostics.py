"""Per-step diagnostics (``diagnostics.csv``) and the conservation summary of ``report.json``.

One row per step: totals over the fluid (mass, momentum, kinetic / internal / potential / total
energy, density and h ranges). The summary reports what the scheme says is meaningful
(:class:`warpsph.schemes.base.Conservation`): momentum only where nothing external acts on the
fluid, energy as a drift (a gas) or as dissipation that must never turn into a gain (water).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from .io.report import CsvTable
from .schemes.base import Conservation

#: relative growth of the total energy that stops a run (normal runs: below 1e-3): neither
#: scheme creates energy, so growth means an unstable time step
ENERGY_GROWTH_LIMIT = 0.01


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
    def from_summary(cls, s, step: int, dt: float, limiter: str) -> DiagnosticsRow:
        """The row of a step report (warpsph.step_report.Summary): sums on the device."""
        return cls(step, s.t, dt, limiter, s.mass, *s.momentum, s.momentum_abs_sum,
                   s.kinetic_energy, s.internal_energy, s.potential_energy, s.total_energy,
                   s.rho_min, s.rho_max, s.h_min, s.h_max)


class Diagnostics:
    """Collects rows in memory; ``flush()`` rewrites the CSV atomically."""

    def __init__(self, path: Path, conservation: Conservation):
        self.path = Path(path)
        self.conservation_laws = conservation
        self.rows: list[DiagnosticsRow] = []
        self.names = tuple(fl.name for fl in fields(DiagnosticsRow))
        self.table = CsvTable(list(self.names), digits=17)

    def record(self, row: DiagnosticsRow) -> float:
        """Add ``row``; its total energy's growth since the first row (signed, relative)."""
        self.rows.append(row)
        self.table.append([getattr(row, name) for name in self.names])  # astuple: 10x slower
        e0 = self.rows[0].total_energy
        return (row.total_energy - e0) / abs(e0) if e0 else 0.0

    def flush(self) -> None:
        self.table.write(self.path)

    def conservation(self) -> dict:
        """Relative drifts of mass, momentum (where conserved) and total energy from the first
        row, and what they mean for this scheme."""
        if not self.rows:
            return {}
        first, last = self.rows[0], self.rows[-1]
        energy = np.array([r.total_energy for r in self.rows])
        scale = abs(first.total_energy) or 1.0
        out = {"mass_rel_change": abs(last.mass - first.mass) / first.mass}
        laws = self.conservation_laws
        if laws.momentum:
            def momentum_error(r: DiagnosticsRow) -> float:
                p = np.hypot(np.hypot(r.momentum_x - first.momentum_x,
                                      r.momentum_y - first.momentum_y),
                             r.momentum_z - first.momentum_z)
                return float(p / r.momentum_abs_sum) if r.momentum_abs_sum > 0 else 0.0

            out.update(momentum_rel_error=momentum_error(last),
                       momentum_rel_error_max=max(momentum_error(r) for r in self.rows))
        out.update(
            energy_rel_change=abs(last.total_energy - first.total_energy) / scale,
            energy_rel_change_max=float(np.max(np.abs(energy - first.total_energy)) / scale),
            energy_rel_growth_max=float(np.max(energy - first.total_energy) / scale),
            energy=laws.energy,
            rho_min_run=float(min(r.rho_min for r in self.rows)),
            rho_max_run=float(max(r.rho_max for r in self.rows)),
            definitions=("momentum: |sum m v - (sum m v)_0| / sum m |v|; " if laws.momentum else "")
            + "energy: |E - E_0| / |E_0| (growth: signed), E = kinetic + internal + potential; "
              "rho_min/max_run: over every step, fluid only" + (f"; {laws.note}" if laws.note else ""),
        )
        return out
