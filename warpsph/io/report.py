"""Tables as CSV, written atomically (``diagnostics.csv``, ``probes.csv``)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from . import atomic_path


class CsvTable:
    """Rows formatted once, when added; ``write`` rewrites the file atomically with every row
    (a run rewrites its tables at every output: formatting them anew each time grew with the
    square of the steps)."""

    def __init__(self, header: list[str], digits: int):
        self.header, self.digits = list(header), digits
        self.lines: list[str] = []
        self._float = f"{{:.{digits}g}}".format
        self._buffer = io.StringIO()
        self._writer = csv.writer(self._buffer)  # one writer for every row

    def append(self, values) -> None:
        buffer = self._buffer
        buffer.seek(0)
        buffer.truncate()
        self._writer.writerow([self._float(v) if isinstance(v, float) else v for v in values])
        self.lines.append(buffer.getvalue())

    def write(self, path: Path) -> None:
        head = io.StringIO()
        csv.writer(head).writerow(self.header)
        with atomic_path(path) as tmp:
            tmp.write_text(head.getvalue() + "".join(self.lines))
