"""Off-screen rendering of a run's frames with pyvista (no display needed)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np


def read_series(run_dir: Path) -> list[tuple[float, Path]]:
    """(time, file) of every frame listed in ``frames.pvd``."""
    run_dir = Path(run_dir)
    pvd = run_dir / "frames.pvd"
    if not pvd.is_file():
        raise FileNotFoundError(f"{run_dir}: no frames.pvd")
    root = ET.parse(pvd).getroot()
    return [(float(e.get("timestep")), run_dir / e.get("file")) for e in root.iter("DataSet")]


def render_run(run_dir: Path, field: str = "density", every: int = 1,
               window_size: tuple[int, int] = (1024, 768)) -> list[Path]:
    """Render every ``every``-th frame (and the last) to ``run_dir/render/<field>_NNNNN.png``.

    Fluid particles are coloured by ``field`` on one colour range for the whole series (vectors
    by magnitude); boundary particles (kind 1) are grey. 1-D and 2-D runs are seen face-on.
    """
    import pyvista as pv

    pv.OFF_SCREEN = True
    series = read_series(run_dir)
    picked = sorted(set(range(0, len(series), max(every, 1))) | {len(series) - 1})
    meshes = {k: pv.read(series[k][1]) for k in picked}
    first = meshes[picked[0]]
    if field not in first.point_data:
        raise KeyError(f"no field {field!r}; fields: {', '.join(first.point_data.keys())}")

    def scalars(mesh):
        values = np.asarray(mesh.point_data[field], dtype=np.float64)
        return np.linalg.norm(values, axis=1) if values.ndim == 2 else values

    fluid_values = np.concatenate([scalars(m)[m.point_data["kind"] == 0] for m in meshes.values()])
    clim = (float(fluid_values.min()), float(fluid_values.max()))
    if clim[0] == clim[1]:
        clim = (clim[0] - 0.5, clim[1] + 0.5)
    points = np.concatenate([m.points for m in meshes.values()])
    extent = points.max(axis=0) - points.min(axis=0)
    flat = extent[2] <= 1e-12 * max(extent.max(), 1e-300)
    n_points = first.n_points
    size = float(np.clip(window_size[0] / max(n_points, 1) ** (0.5 if flat else 1 / 3) * 0.6, 2, 12))

    out_dir = Path(run_dir) / "render"
    out_dir.mkdir(exist_ok=True)
    written = []
    for k in picked:
        t, _ = series[k]
        mesh = meshes[k]
        kind = np.asarray(mesh.point_data["kind"])
        plotter = pv.Plotter(off_screen=True, window_size=window_size)
        plotter.set_background("white")
        fluid = mesh.extract_points(kind == 0, adjacent_cells=False)
        label = field.replace("_", " ") + (" |v|" if field == "velocity" else "")
        plotter.add_mesh(pv.PolyData(fluid.points), scalars=scalars(fluid), clim=clim,
                         cmap="viridis", point_size=size, render_points_as_spheres=True,
                         scalar_bar_args=dict(title=label, color="black", vertical=True, fmt="%.5g"))
        if (kind == 1).any():  # walls: grey, see-through in 3-D so they do not hide the fluid
            walls = mesh.extract_points(kind == 1, adjacent_cells=False)
            plotter.add_mesh(pv.PolyData(walls.points), color="grey", point_size=size,
                             render_points_as_spheres=True, opacity=1.0 if flat else 0.08)
        plotter.add_text(f"t = {t:.4g}", position=(20, window_size[1] - 50), color="black",
                         font_size=14)
        if flat:
            plotter.view_xy()
        else:
            plotter.view_isometric()
        plotter.reset_camera()
        path = out_dir / f"{field}_{k:05d}.png"
        plotter.screenshot(str(path))
        plotter.close()
        written.append(path)
    return written
