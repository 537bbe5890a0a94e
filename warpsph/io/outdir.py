"""Output directories: made with a marker, replaced only where warpsph wrote them.

Every directory warpsph writes a run or a study into holds a marker file (``MARKER``). With
``overwrite`` an existing directory is reused only if it holds that marker, and only warpsph's
own outputs in it (the names in ``OUTPUTS``, the files of warpsph's folders that match their
patterns, the nested runs of a study, which carry the marker too, and leftover temporary files
of an interrupted write) are removed first: anything else a user put there survives, symbolic
links are never followed nor removed. The current directory, any directory above it, the home
directory and the root are refused whatever they hold.
"""

from __future__ import annotations

import datetime
import fnmatch
import json
import os
from pathlib import Path

from .. import __version__
from ..config import ConfigError

MARKER = ".warpsph-output"

#: files warpsph writes at the top of a run or study directory
OUTPUTS = ("config.json", "report.json", "diagnostics.csv", "probes.csv", "frames.pvd",
           "comparison.png", "study.csv", "study.json", "study.png", MARKER)
#: warpsph's folders and the files it writes in them
FOLDERS = {"frames": ("frame_*.vtu",), "snapshots": ("snapshot_*.h5", "interrupted_*.h5"),
           "render": ("*_[0-9][0-9][0-9][0-9][0-9].png", "*.mp4", "*.gif")}
#: temporary names of io.atomic_path, left behind only by a killed process
TEMPORARY = ".*.tmp[0-9]*"
#: folder of a study's nested runs (each a marked directory, possibly nested again)
NESTED = "runs"


def _protected(path: Path) -> str | None:
    """Why ``path`` (resolved) may never be replaced, or None."""
    cwd = Path.cwd().resolve()
    if path == Path(path.anchor):
        return "the root directory"
    if path == Path.home().resolve():
        return "the home directory"
    if path == cwd:
        return "the current directory"
    if path in cwd.parents:
        return "a parent of the current directory"
    return None


def _matches(name: str, patterns) -> bool:
    return any(fnmatch.fnmatchcase(name, p) for p in patterns)


def remove_outputs(directory: Path) -> None:
    """Remove warpsph's outputs from a marked ``directory`` (see the module docstring)."""
    for entry in directory.iterdir():
        if entry.is_symlink():
            continue
        name = entry.name
        if entry.is_file() and (name in OUTPUTS or _matches(name, (TEMPORARY,))):
            entry.unlink()
        elif entry.is_dir() and name in FOLDERS:
            for item in entry.iterdir():
                if item.is_file() and not item.is_symlink() and _matches(
                        item.name, FOLDERS[name] + (TEMPORARY,)):
                    item.unlink()
            _remove_if_empty(entry)
        elif entry.is_dir() and name == NESTED:
            _remove_nested(entry)
    (directory / MARKER).unlink(missing_ok=True)


def _remove_nested(folder: Path) -> None:
    for entry in folder.iterdir():
        if entry.is_dir() and not entry.is_symlink():
            if (entry / MARKER).is_file():
                remove_outputs(entry)
                _remove_if_empty(entry)
            else:
                _remove_nested(entry)  # DIR/runs/NAME=VALUE/repeat-K
                _remove_if_empty(entry)
    _remove_if_empty(folder)


def _remove_if_empty(folder: Path) -> None:
    if not any(folder.iterdir()):
        folder.rmdir()


def prepare_output_dir(out: Path, overwrite: bool) -> Path:
    """Check ``out`` and make it ready for a run or study: created (with parents) if missing;
    an existing non-empty directory only with ``overwrite`` and only if warpsph wrote it (its
    outputs removed, see the module docstring). Raises ConfigError (one line) before touching
    anything it refuses."""
    out = Path(out)
    target = out.resolve()
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: exists and is not a directory")
    reason = _protected(target)
    if reason is not None:
        raise ConfigError(f"--out {out}: is {reason}; give a new or a warpsph output directory")
    contents = [p.name for p in out.iterdir()] if out.is_dir() else []
    if contents and contents != [MARKER]:
        if not overwrite:
            raise ConfigError(f"--out {out}: directory is not empty (use --overwrite to replace "
                              "an earlier warpsph run there)")
        if MARKER not in contents:
            raise ConfigError(f"--out {out}: not a warpsph output directory (no {MARKER}); "
                              "--overwrite replaces only what warpsph wrote")
        remove_outputs(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        marker = {"warpsph": __version__, "created": datetime.datetime.now().isoformat(
            timespec="seconds"), "pid": os.getpid()}
        (out / MARKER).write_text(json.dumps(marker) + "\n")
    except OSError as err:
        raise ConfigError(f"--out {out}: cannot write there ({err.strerror or err})") from None
    return out
