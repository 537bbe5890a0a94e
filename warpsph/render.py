"""Off-screen rendering of a run's frames with pyvista (no display needed), and a movie.

One plotter serves the whole series: the particle meshes are created once and only their
points and scalars change from frame to frame, so a series renders at the speed of VTK.
"""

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


def _scalars(mesh, field: str) -> np.ndarray:
    values = np.asarray(mesh.point_data[field], dtype=np.float64)
    return np.linalg.norm(values, axis=1) if values.ndim == 2 else values


def render_run(run_dir: Path, field: str = "density", every: int = 1,
               window_size: tuple[int, int] = (1024, 768)) -> list[Path]:
    """Render every ``every``-th frame (and the last) to ``run_dir/render/<field>_NNNNN.png``.

    Fluid particles are coloured by ``field`` on one colour range for the whole series (vectors
    by magnitude) with a labelled scalar bar and the time in the corner; boundary particles
    (kind 1) are grey, see-through in 3-D. 1-D and 2-D runs are seen face-on, 3-D isometric.
    """
    import pyvista as pv

    pv.OFF_SCREEN = True
    series = read_series(run_dir)
    picked = sorted(set(range(0, len(series), max(every, 1))) | {len(series) - 1})
    meshes = {k: pv.read(series[k][1]) for k in picked}
    first = meshes[picked[0]]
    if field not in first.point_data:
        raise KeyError(f"no field {field!r}; fields: {', '.join(first.point_data.keys())}")
    kind = np.asarray(first.point_data["kind"])
    fluid, walls = kind == 0, kind == 1
    values = np.concatenate([_scalars(m, field)[fluid] for m in meshes.values()])
    clim = [float(values.min()), float(values.max())]
    if clim[0] == clim[1]:
        clim = [clim[0] - 0.5, clim[1] + 0.5]
    points = np.concatenate([m.points for m in meshes.values()])
    extent = points.max(axis=0) - points.min(axis=0)
    flat = extent[2] <= 1e-12 * max(extent.max(), 1e-300)
    n = max(int(fluid.sum()), 1)
    size = float(np.clip(0.6 * window_size[0] / n ** (0.5 if flat else 1 / 3), 2, 12))

    plotter = pv.Plotter(off_screen=True, window_size=window_size)
    plotter.set_background("white")
    fluid_cloud = pv.PolyData(first.points[fluid].copy())
    fluid_cloud.point_data[field] = _scalars(first, field)[fluid]
    label = field.replace("_", " ") + (" |v|" if field == "velocity" else "")
    plotter.add_mesh(fluid_cloud, scalars=field, clim=clim, cmap="viridis", point_size=size,
                     render_points_as_spheres=True,
                     scalar_bar_args=dict(title=label, color="black", vertical=True, fmt="%.5g"))
    wall_cloud = None
    if walls.any():
        wall_cloud = pv.PolyData(first.points[walls].copy())
        plotter.add_mesh(wall_cloud, color="grey", point_size=size, render_points_as_spheres=True,
                         opacity=1.0 if flat else 0.08)
    clock = plotter.add_text("", position=(20, window_size[1] - 50), color="black", font_size=14)
    # one camera for the whole series, fitted to every frame's particles
    bounds = pv.PolyData(np.vstack([points.min(axis=0), points.max(axis=0)]))
    if flat:
        plotter.view_xy()
    else:
        plotter.view_isometric()
    plotter.reset_camera(bounds=bounds.bounds)

    out_dir = Path(run_dir) / "render"
    out_dir.mkdir(exist_ok=True)
    written = []
    for k in picked:
        mesh = meshes[k]
        fluid_cloud.points = mesh.points[fluid]
        fluid_cloud.point_data[field] = _scalars(mesh, field)[fluid]
        if wall_cloud is not None:
            wall_cloud.points = mesh.points[walls]
        clock.SetInput(f"t = {series[k][0]:.4g}")
        path = out_dir / f"{field}_{k:05d}.png"
        plotter.render()
        plotter.screenshot(str(path))
        written.append(path)
    plotter.close()
    return written


def write_movie(frames: list[Path], path: Path, fps: int = 10) -> Path:
    """An mp4 (H.264 through imageio-ffmpeg) of the PNGs; a GIF where ffmpeg is unavailable."""
    import imageio.v2 as iio

    images = [iio.imread(f)[..., :3] for f in frames]
    try:
        with iio.get_writer(path.with_suffix(".mp4"), fps=fps, codec="libx264",
                            macro_block_size=16, quality=7) as writer:
            for image in images:
                writer.append_data(image)
        return path.with_suffix(".mp4")
    except (ImportError, OSError, RuntimeError):
        path.with_suffix(".mp4").unlink(missing_ok=True)
        iio.mimsave(path.with_suffix(".gif"), images, duration=1.0 / fps, loop=0)
        return path.with_suffix(".gif")
