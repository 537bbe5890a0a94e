"""ParaView time series: one ``.vtu`` of vertex cells per frame and a ``frames.pvd`` index."""

from __future__ import annotations

import math
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from . import atomic_path

POINT_FIELDS = ("density", "pressure", "velocity", "internal_energy", "smoothing_length", "mass",
                "id", "kind")


#: VTK's names of the NumPy types a frame holds
VTK_TYPES = {np.dtype(t): name for t, name in (
    (np.float32, "Float32"), (np.float64, "Float64"), (np.int8, "Int8"), (np.int16, "Int16"),
    (np.int32, "Int32"), (np.int64, "Int64"), (np.uint8, "UInt8"), (np.uint16, "UInt16"),
    (np.uint32, "UInt32"), (np.uint64, "UInt64"))}
VTK_VERTEX = 1


def _little_endian(values) -> np.ndarray:
    values = np.asarray(values)
    return np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("<"))


def _columns(values) -> np.ndarray:
    """Per-point values as one column, or one row of components per point."""
    values = np.asarray(values)
    return values if values.ndim <= 2 else values.reshape(len(values), math.prod(values.shape[1:]))


def _data_array(name: str | None, values: np.ndarray, offset: int) -> str:
    named = f" Name={quoteattr(name)}" if name is not None else ""
    components = 1 if values.ndim == 1 else values.shape[1]
    return (f'<DataArray type="{VTK_TYPES[values.dtype.newbyteorder("=")]}"{named} '
            f'NumberOfComponents="{components}" format="appended" offset="{offset}"/>')


def write_vtu(path: Path, points: np.ndarray, fields: dict[str, np.ndarray]) -> None:
    """``path``: one vertex cell per particle with the given point data, as VTK's XML
    UnstructuredGrid (version 1.0) with the arrays appended raw (little-endian, each after its
    UInt64 byte count): what ParaView, VTK and pyvista read, written with NumPy alone (a frame
    through pyvista cost 25 ms of the main job's 6518 particles, and pyvista's import 0.3 s)."""
    n = len(points)
    for name, values in fields.items():
        if len(values) != n:
            raise ValueError(f"field {name!r} has {len(values)} values for {n} points")
    sections = {"PointData": [(name, _little_endian(_columns(v))) for name, v in fields.items()],
                "Points": [(None, _little_endian(np.asarray(points, dtype=np.float64)))],
                "Cells": [("connectivity", np.arange(n, dtype="<i8")),
                          ("offsets", np.arange(1, n + 1, dtype="<i8")),
                          ("types", np.full(n, VTK_VERTEX, dtype=np.uint8))]}
    offset, lines, blobs = 0, [], []
    for section, arrays in sections.items():
        lines.append(f"      <{section}>")
        for name, values in arrays:
            lines.append(f"        {_data_array(name, values, offset)}")
            blobs.append(values)
            offset += 8 + values.nbytes
        lines.append(f"      </{section}>")
    head = ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" '
            'byte_order="LittleEndian" header_type="UInt64">\n  <UnstructuredGrid>\n'
            f'    <Piece NumberOfPoints="{n}" NumberOfCells="{n}">\n' + "\n".join(lines)
            + '\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding="raw">\n   _')
    with open(path, "wb") as f:
        f.write(head.encode())
        for values in blobs:
            f.write(np.uint64(values.nbytes).astype("<u8").tobytes())
            f.write(values.tobytes())
        f.write(b"\n  </AppendedData>\n</VTKFile>\n")


class FrameWriter:
    """Writes ``frames/frame_NNNNN.vtu`` and keeps ``frames.pvd`` listing them with their times."""

    def __init__(self, out_dir: Path):
        self.out_dir = Path(out_dir)
        self.frames_dir = self.out_dir / "frames"
        self.entries: list[tuple[float, str]] = []

    def write(self, index: int, time: float, points: np.ndarray, fields: dict[str, np.ndarray]) -> Path:
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        path = self.frames_dir / f"frame_{index:05d}.vtu"
        with atomic_path(path) as tmp:
            write_vtu(tmp, points, fields)
        self.entries.append((time, f"frames/{path.name}"))
        self._write_pvd()
        return path

    def _write_pvd(self) -> None:
        rows = "\n".join(f'    <DataSet timestep="{t:.9g}" part="0" file={quoteattr(f)}/>'
                         for t, f in self.entries)
        text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")
        with atomic_path(self.out_dir / "frames.pvd") as tmp:
            tmp.write_text(text)
