"""ParaView time series: one ``.vtu`` of vertex cells per frame and a ``frames.pvd`` index."""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from . import atomic_path

POINT_FIELDS = ("density", "pressure", "velocity", "internal_energy", "smoothing_length", "mass",
                "id", "kind")


def particle_mesh(points: np.ndarray, fields: dict[str, np.ndarray]):
    """A pyvista UnstructuredGrid with one vertex cell per particle and the given point data."""
    import pyvista as pv

    n = len(points)
    cells = np.column_stack([np.ones(n, dtype=np.int64), np.arange(n, dtype=np.int64)]).ravel()
    types = np.full(n, pv.CellType.VERTEX, dtype=np.uint8)
    mesh = pv.UnstructuredGrid(cells, types, np.asarray(points, dtype=np.float64))
    for name, values in fields.items():
        mesh.point_data[name] = values
    return mesh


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
            particle_mesh(points, fields).save(tmp, binary=True)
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
