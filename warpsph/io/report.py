"""Tables as CSV, written atomically (``diagnostics.csv``, ``probes.csv``)."""

from __future__ import annotations

import csv
from pathlib import Path

from . import atomic_path


def write_table(path: Path, header: list[str], rows: list[list]) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(header)
            writer.writerows(rows)


def write_rows(path: Path, rows: list[dict]) -> None:
    """A list of same-keyed dicts as CSV, atomically (floats to 10 digits)."""
    write_table(path, list(rows[0]), [[f"{v:.10g}" if isinstance(v, float) else v
                                       for v in row.values()] for row in rows])
