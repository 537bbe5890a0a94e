"""``benchmarks/RESULTS.md`` is shared: each benchmark rewrites only its own section, between
markers, and leaves the others (and text written by hand) as they are."""

from __future__ import annotations

import os
import platform
from pathlib import Path

import warp as wp

from warpsph.io import atomic_path


def machine() -> str:
    """The CPU's model, the cores, Python's and Warp's versions, in one line."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"Warp {wp.config.version}")


def table(header: list[str], rows: list[list]) -> list[str]:
    """A Markdown table."""
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + [
        "| " + " | ".join(str(c) for c in row) + " |" for row in rows]


def write_section(path: Path, name: str, lines: list[str]) -> None:
    """Replace the section ``name`` of ``path`` by ``lines`` (appended if it has none yet)."""
    begin, end = f"<!-- {name}: written by a benchmark script -->", f"<!-- /{name} -->"
    text = path.read_text() if path.exists() else "# Benchmarks\n"
    block = "\n".join([begin, *lines, end])
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        text = head + block + rest.split(end, 1)[1]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text)
