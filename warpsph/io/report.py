"""Tables as CSV, written atomically (``diagnostics.csv``, ``probes.csv``)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from . import atomic_path


class CsvTable:
    """Rows kept as added and formatted once, at the first ``write`` after them; ``write``
    rewrites the file atomically with every row (a run rewrites its tables at every output:
    formatting them anew each time grew with the square of the steps; formatting each row as
    it came, between two steps, took 3x as long as formatting them together at an output, the
    interpreter's caches cold after the step's kernels)."""

    def __init__(self, header: list[str], digits: int):
        self.header, self.digits = list(header), digits
        self.lines: list[str] = []
        self._pending: list[list] = []
        self._float = f"{{:.{digits}g}}".format

    def append(self, values) -> None:
        self._pending.append(list(values))

    def write(self, path: Path) -> None:
        buffer = io.StringIO()
        writer = csv.writer(buffer)
        writer.writerow(self.header)
        head = buffer.getvalue()
        buffer.seek(0)
        buffer.truncate()
        if self._pending:
            fmt = self._float
            writer.writerows([fmt(v) if isinstance(v, float) else v for v in row]
                             for row in self._pending)
            self.lines.append(buffer.getvalue())  # (the rows since the last write, one string)
            self._pending.clear()
        with atomic_path(path) as tmp:
            tmp.write_text(head + "".join(self.lines))
