"""Off-screen rendering of a run's frames with pyvista (no display needed), and a movie.

One plotter serves the whole series: the actors are created once and only their data change
from frame to frame, so a series renders at the speed of VTK.

What a frame shows (see :func:`render_run`): 1-D and 2-D runs face-on, every particle; 3-D gas
runs (Sedov, Noh) cut open at the centre, the octant facing the viewer removed, so the inside
(the blast shell) is seen on the three cut faces; 3-D liquid runs (dam break, hydrostatic) their
free surface, reconstructed from the fluid particles with splashsurf (``pip install
warpsph[render3d]``) or, without it, the fluid particles, whose outer layer is the surface; the
tank's far walls faint. Every frame has the time with its unit, axes with ticks and the unit of
length, and a colour bar titled with the field and its unit (:class:`warpsph.units.Units`).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import json
import os
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .units import Units

#: the modes of a 3-D frame (``view`` of :func:`render_run`)
VIEWS = ("auto", "cut", "surface", "particles")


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


@functools.lru_cache(maxsize=1)
def _egl_usable() -> bool:
    """Whether EGL can open a display on a device, as VTK's ``vtkEGLRenderWindow`` does
    (``eglQueryDevicesEXT``, ``eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT)``)."""
    try:
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        egl.eglInitialize.argtypes = [ctypes.c_void_p] + [ctypes.POINTER(ctypes.c_int)] * 2
        egl.eglTerminate.argtypes = [ctypes.c_void_p]
        query = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
        get_display = egl.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
        if not (query and get_display):
            return False
        query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                                 ctypes.POINTER(ctypes.c_int))(query)
        get_display = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                                       ctypes.c_void_p)(get_display)
        devices, count = (ctypes.c_void_p * 4)(), ctypes.c_int(0)
        if not query(4, devices, ctypes.byref(count)) or count.value < 1:
            return False
        display = get_display(0x313F, devices[0], None)  # EGL_PLATFORM_DEVICE_EXT
        major, minor = ctypes.c_int(), ctypes.c_int()
        if not display or not egl.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
            return False
        egl.eglTerminate(display)
        return True
    except (OSError, AttributeError, TypeError):
        return False


def _headless_window() -> str | None:
    """The off-screen VTK window to ask for on Linux without a display: EGL where it works,
    else OSMesa where it is installed (VTK's own order after X), else None."""
    if _egl_usable():
        return "vtkEGLRenderWindow"
    if ctypes.util.find_library("OSMesa"):
        return "vtkOSOpenGLRenderWindow"
    return None


@contextlib.contextmanager
def _offscreen_window():
    """Create VTK's render window off-screen without the X attempt that cannot succeed.

    VTK (9.4 and later) on Linux tries an X window first and, when there is no X display, prints
    a coloured "bad X server connection. DISPLAY=" warning before it falls back to EGL (then
    OSMesa). Rendering here is off-screen on purpose, so without a display VTK is asked for the
    off-screen window it would fall back to (:func:`_headless_window`) directly, through
    ``VTK_DEFAULT_OPENGL_WINDOW`` (read when a window is created; restored afterwards). A
    ``VTK_DEFAULT_OPENGL_WINDOW`` of the user's, a display, or no off-screen window leave VTK's
    own choice and all its messages (then meaningful) alone: nothing is muted.
    """
    key = "VTK_DEFAULT_OPENGL_WINDOW"
    window = None
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY") and key not in os.environ:
        window = _headless_window()
    if window is None:
        yield
        return
    os.environ[key] = window
    try:
        yield
    finally:
        os.environ.pop(key, None)


def _read_config(run_dir: Path) -> dict:
    path = Path(run_dir) / "config.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def _units(config: dict) -> Units:
    try:
        return Units(**config.get("units", {}))
    except TypeError:
        return Units()


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076"
                                            "\u2077\u2078\u2079")


def _superscripts(text: str) -> str:
    """Exponents as superscripts: "kg m^-3" -> "kg m⁻³"."""
    return re.sub(r"\^(-?\d+)", lambda m: m.group(1).translate(_SUPERSCRIPT), text)


def frame_texts(config: dict, field: str, vector: bool = False) -> dict[str, str]:
    """The words on a frame of a run with this ``config.json``: "bar", the colour bar's title
    (the field and its unit, "density [kg m⁻³]", "density (code units)"; a vector by its
    magnitude, "velocity magnitude [m s⁻¹]"), "x", "y", "z", the axes' titles ("x [m]", or "x"
    in code units), and "time", the clock's format ("t = {:.4g} s", or "t = {:.4g}")."""
    units, dim = _units(config), int(config.get("dimension", 3))
    name = field.replace("_", " ")
    try:
        bar = units.label(field, dim)
    except KeyError:  # a field without a unit of its own (id, kind)
        bar = name
    if vector:
        bar = bar.replace(name, f"{name} magnitude", 1)
    length, time = units.of("position", dim), units.of("time", dim)
    texts = {a: f"{a} [{length}]" if length else a for a in "xyz"}
    texts.update(bar=bar, time="t = {:.4g}" + (f" {time}" if time else ""))
    return {key: _superscripts(text) for key, text in texts.items()}


@functools.lru_cache(maxsize=1)
def _font_file() -> str | None:
    """DejaVu Sans, shipped with matplotlib: VTK's own Arial draws "[" as "(" and has no
    superscripts."""
    try:
        import matplotlib
    except ImportError:
        return None
    path = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    return str(path) if path.is_file() else None


def _font(*properties) -> None:
    """Draw these vtkTextProperty's in DejaVu Sans where matplotlib has it, upright, not bold."""
    from vtkmodules.vtkCommonCore import VTK_FONT_FILE

    for prop in properties:
        if _font_file():
            prop.SetFontFamily(VTK_FONT_FILE)
            prop.SetFontFile(_font_file())
        prop.ItalicOff()
        prop.BoldOff()


def _splashsurf():
    try:
        import pysplashsurf
    except ImportError:
        return None
    return pysplashsurf


def _surface(splashsurf, points: np.ndarray, values: np.ndarray, spacing: float, h: float,
             rest_density: float):
    """The free surface of the fluid particles (splashsurf), coloured by ``values``: a
    triangle mesh (pyvista) with the field as point data and smooth normals, or None where
    there is no surface (too few particles).

    Parameters follow from the particle spacing ``spacing`` (the particle radius is half of it)
    and the SPH smoothing length ``h`` of the run; the iso-surface is splashsurf's default
    (0.6 of the interior colour field), the marching-cubes cell a quarter of the spacing, 10
    weighted Laplacian smoothing passes. The field on the surface is the Shepard (normalised
    SPH) average of the particles' values: splashsurf's plain SPH interpolation is low by the
    missing neighbours at the surface (near 0.6 of the interior value there).
    """
    import pyvista as pv

    radius = 0.5 * spacing
    reconstruction = splashsurf.reconstruction_pipeline(
        np.ascontiguousarray(points, dtype=np.float64),
        attributes_to_interpolate={"value": np.ascontiguousarray(values, dtype=np.float64),
                                   "one": np.ones(len(points))},
        particle_radius=radius, rest_density=rest_density, smoothing_length=h / radius,
        cube_size=0.5, iso_surface_threshold=0.6, mesh_smoothing_iters=10,
        mesh_smoothing_weights=True, compute_normals=True)
    mesh = reconstruction[0] if isinstance(reconstruction, tuple) else reconstruction
    vertices = np.asarray(mesh.mesh.vertices, dtype=np.float64)
    triangles = np.asarray(mesh.mesh.triangles, dtype=np.int64)
    if len(triangles) == 0:
        return None
    faces = np.column_stack([np.full(len(triangles), 3), triangles]).ravel()
    surface = pv.PolyData(vertices, faces)
    attributes = mesh.point_attributes
    weight = np.asarray(attributes["one"], dtype=np.float64)
    value = np.asarray(attributes["value"], dtype=np.float64) / np.maximum(weight, 1e-12)
    surface.point_data["value"] = np.clip(value, values.min(), values.max())
    if "normals" in attributes:
        surface.point_data.active_normals = np.asarray(attributes["normals"], dtype=np.float64)
    return surface


def _cutaway(lo: np.ndarray, hi: np.ndarray, centre: np.ndarray, spacing: float):
    """The surface of the box ``lo``..``hi`` less its octant beyond ``centre`` (in x, y and z),
    finely triangulated (edges at most about a third of ``spacing``, or 1/64 of a half box),
    and the box's feature edges (its outline and the cut's)."""
    import pyvista as pv
    from vtkmodules.vtkFiltersGeometry import vtkDataSetSurfaceFilter

    grid = pv.RectilinearGrid(*[np.array([lo[i], centre[i], hi[i]]) for i in range(3)])
    keep = np.flatnonzero(~np.all(grid.cell_centers().points > centre, axis=1))
    surface_filter = vtkDataSetSurfaceFilter()
    surface_filter.SetInputData(grid.extract_cells(keep))
    surface_filter.Update()
    solid = pv.wrap(surface_filter.GetOutput()).triangulate()
    edges = solid.extract_feature_edges(feature_angle=30, boundary_edges=False,
                                        non_manifold_edges=False, manifold_edges=False)
    half = float(np.max(np.maximum(hi - centre, centre - lo)))
    levels = int(np.clip(np.ceil(np.log2(3 * half / max(spacing, 1e-300))), 0, 6))
    return (solid.subdivide(levels, subfilter="linear") if levels else solid), edges


def _nearest(surface, cloud, values: np.ndarray, h: np.ndarray) -> np.ndarray:
    """At every point of ``surface``, the value of the nearest particle of ``cloud`` (a Voronoi
    mosaic of the particles, VTK's point interpolator); NaN (left out) farther than that
    particle's smoothing length from it (outside the gas)."""
    import pyvista as pv
    from vtkmodules.vtkFiltersPoints import vtkPointInterpolator, vtkVoronoiKernel

    source = pv.PolyData(np.asarray(cloud, dtype=np.float64))
    source.point_data["value"] = values
    source.point_data["h"] = h
    source.point_data["x"] = source.points
    interpolator = vtkPointInterpolator()
    interpolator.SetInputData(surface)
    interpolator.SetSourceData(source)
    interpolator.SetKernel(vtkVoronoiKernel())
    interpolator.PassPointArraysOff()  # the surface's own arrays (its last "value") stay out
    interpolator.PassCellArraysOff()
    interpolator.PassFieldArraysOff()
    interpolator.Update()
    out = pv.wrap(interpolator.GetOutput())
    far = np.linalg.norm(out.point_data["x"] - surface.points, axis=1) > out.point_data["h"]
    return np.where(far, np.nan, out.point_data["value"])


def _bar_ticks(scalar_bar, clim) -> None:
    """The colour bar's labels at round values inside its range (matplotlib's MaxNLocator)."""
    from matplotlib.ticker import MaxNLocator
    from vtkmodules.vtkCommonCore import vtkDoubleArray

    slack = 1e-9 * (clim[1] - clim[0])
    ticks = [t for t in MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]).tick_values(*clim)
             if clim[0] - slack <= t <= clim[1] + slack]
    if len(ticks) < 2:
        return
    decimals = _decimals(float(np.min(np.diff(ticks))))
    labels = vtkDoubleArray()
    for t in ticks:
        labels.InsertNextValue(round(t, decimals + 2))
    scalar_bar.SetUseCustomLabels(True)
    scalar_bar.SetCustomLabels(labels)
    scalar_bar.SetLabelFormat(f"%.{decimals}f")


def _decimals(step: float) -> int:
    """The decimals that write multiples of ``step`` exactly: 0.25 -> 2, 0.2 -> 1, 5 -> 0."""
    decimals = 0
    while decimals < 12 and abs(round(step, decimals) - step) > 1e-9 * abs(step):
        decimals += 1
    return decimals


def _tick_text(value: float, step: float) -> str:
    """A tick's label with the decimals its step needs: 0.2 -> "0.2", -1e-17 -> "0"."""
    decimals = _decimals(step) if step > 0 else 3
    text = f"{round(value, decimals):.{decimals}f}"
    return "0" if float(text) == 0 else text


def _add_axes(plotter, lo: np.ndarray, hi: np.ndarray, dim: int, texts: dict) -> None:
    """Coordinate axes along edges of the box ``lo``..``hi``, for the plotter's final camera:
    ticks at round values (matplotlib's MaxNLocator, about one per 90 pixels), each axis line
    from its first tick to its last, off the box; the labels on the side away from the box on
    screen and the title (``texts["x"]``, "x [m]") beyond them. In 1-D x below the particles,
    in 2-D x below and y left (its title above it); in 3-D (seen from +x +y +z) on three
    outline edges that share no corner, so no two axes' labels meet."""
    from matplotlib.ticker import MaxNLocator

    renderer = plotter.renderer
    camera = plotter.camera
    kept = (camera.position, camera.focal_point, camera.up, camera.view_angle,
            camera.parallel_scale)

    def display(point):
        renderer.SetWorldPoint(*point, 1.0)
        renderer.WorldToDisplay()
        return np.array(renderer.GetDisplayPoint()[:2])

    middle = 0.5 * (lo + hi)
    size = float(np.max(hi - lo))
    # (axis, a corner of the box on the edge along that axis)
    if dim == 1:
        edges = [(0, np.array([lo[0], middle[1] - 0.04 * size, middle[2]]))]
    elif dim == 2:
        edges = [(0, lo), (1, lo)]
    else:
        edges = [(0, np.array([lo[0], hi[1], lo[2]])), (1, np.array([lo[0], lo[1], hi[2]])),
                 (2, np.array([hi[0], lo[1], lo[2]]))]
    labels, lines = [], []
    for axis, corner in edges:
        a, b = corner.astype(np.float64), corner.astype(np.float64)
        a[axis], b[axis] = lo[axis], hi[axis]
        length = float(np.linalg.norm(display(b) - display(a)))
        ticks = MaxNLocator(nbins=int(np.clip(length / 90, 2, 6)), steps=[1, 2, 5, 10]
                            ).tick_values(lo[axis], hi[axis])
        slack = 1e-9 * (hi[axis] - lo[axis])
        ticks = [t for t in ticks if lo[axis] - slack <= t <= hi[axis] + slack]
        if len(ticks) < 2:
            ticks = [lo[axis], hi[axis]]
        a[axis], b[axis] = ticks[0], ticks[-1]
        # off the box by 2 % of its size, away from its middle
        away = a - middle
        away[axis] = 0.0
        if np.linalg.norm(away) > 0:
            a = a + 0.02 * size * away / np.linalg.norm(away)
            b = b + 0.02 * size * away / np.linalg.norm(away)
        inner = middle.copy()  # the box's middle abreast of the axis' middle
        inner[axis] = 0.5 * (a[axis] + b[axis])
        outward = display(0.5 * (a + b)) - display(inner)
        outward /= max(np.linalg.norm(outward), 1e-300)
        # VTK draws the ticks on the right of the direction a -> b on screen: outward
        direction = display(b) - display(a)
        if direction[1] * outward[0] - direction[0] * outward[1] < 0:
            a, b = b, a
        lines.append((a, b, len(ticks)))
        step = float(np.min(np.diff(ticks))) if len(ticks) > 1 else 0.0
        width = 0.0
        for t in ticks:
            point = a.copy()
            point[axis] = t
            text = _tick_text(t, step)
            labels.append((text, display(point) + 12 * outward, outward, 18))
            width = max(width, len(text))
        # the title beyond the labels (30 pixels above the box, over a 2-D y axis)
        if dim == 2 and axis == 1:
            point = a.copy()
            point[axis] = hi[axis]
            place = display(point) + (0.0, 30.0)
        else:
            reach = abs(outward[0]) * 10 * width + abs(outward[1]) * 20  # the labels' extent
            point = 0.5 * (a + b)
            place = display(point) + (24 + reach) * outward
        labels.append((texts["xyz"[axis]], place, outward if dim != 2 or axis != 1 else
                       np.array([0.0, 1.0]), 22))
    for a, b, count in lines:
        ruler = plotter.add_ruler(a, b, title="", show_labels=False, number_labels=count,
                                  tick_length=6, tick_color="black")
        ruler.GetProperty().SetLineWidth(1.5)
    # add_ruler fits the camera to the scene: back to the frame's camera
    camera.position, camera.focal_point, camera.up = kept[:3]
    camera.view_angle, camera.parallel_scale = kept[3:]
    for text, place, outward, font_size in labels:
        actor = plotter.add_text(text, position=tuple(float(c) for c in place),
                                 font_size=font_size, color="black")
        prop = actor.GetTextProperty()
        prop.SetFontSize(font_size)
        # anchored on the side towards the axis: the text grows away from it
        if outward[0] > 0.5:
            prop.SetJustificationToLeft()
        elif outward[0] < -0.5:
            prop.SetJustificationToRight()
        else:
            prop.SetJustificationToCentered()
        if outward[1] > 0.5:
            prop.SetVerticalJustificationToBottom()
        elif outward[1] < -0.5:
            prop.SetVerticalJustificationToTop()
        else:
            prop.SetVerticalJustificationToCentered()
        _font(prop)


def render_run(run_dir: Path, field: str = "density", every: int = 1,
               window_size: tuple[int, int] = (1024, 768), view: str = "auto") -> list[Path]:
    """Render every ``every``-th frame (and the last) to ``run_dir/render/<field>_NNNNN.png``.

    The fluid is coloured by ``field`` on one colour range for the whole series (vectors by
    magnitude), with a horizontal colour bar at the bottom titled with the field and its unit;
    the time with its unit and a line saying what is shown are at the top left, axes with
    ticks and the unit of length (``x [m]``; no unit in code units) frame the particles' bounds
    over the series. Wall particles (kind 1) are grey. 1-D and 2-D runs are seen face-on, every
    particle drawn.

    3-D runs are seen isometrically, from +x +y +z; ``view`` says how ("auto" picks by scene):

    * "cut" (auto for a gas, whose ``config.json`` physics has ``gamma``: its outside shows
      little of what happens inside): the box around the fluid with the octant facing the viewer
      (beyond the centre of the fluid's initial bounding box in x, y and z) cut away, its faces
      coloured by the nearest fluid particle (:func:`_nearest`; left out farther than that
      particle's h, outside the gas) and outlined in black. The three cut faces show the inside
      through the centre: Sedov's shell is a quarter ring on each around the blast's origin at
      the inner corner.
    * "surface" (auto for a liquid, where pysplashsurf is installed): the free surface that
      splashsurf reconstructs from the fluid particles (:func:`_surface`), coloured by the
      Shepard average of the field. Without pysplashsurf, "particles".
    * "particles": every fluid particle as a sphere (for a liquid, the outer layer is its free
      surface).

    With "surface" and "particles" the wall particles between the camera and the fluid are left
    out (beyond the fluid's extent over the series in +x or +y, above its bottom), the others
    drawn faint (see-through grey). Without a ``config.json`` a run with walls counts as a
    liquid, one without as a gas.
    """
    import pyvista as pv

    if view not in VIEWS:
        raise ValueError(f"view {view!r}: one of {', '.join(VIEWS)}")
    pv.OFF_SCREEN = True
    run_dir = Path(run_dir)
    series = read_series(run_dir)
    picked = sorted(set(range(0, len(series), max(every, 1))) | {len(series) - 1})
    meshes = {k: pv.read(series[k][1]) for k in picked}
    first = meshes[picked[0]]
    if field not in first.point_data:
        raise KeyError(f"no field {field!r}; fields: {', '.join(first.point_data.keys())}")
    config = _read_config(run_dir)
    kind = np.asarray(first.point_data["kind"])
    fluid, walls = kind == 0, kind == 1
    values = np.concatenate([_scalars(m, field)[fluid] for m in meshes.values()])
    clim = [float(values.min()), float(values.max())]
    if clim[0] == clim[1]:
        clim = [clim[0] - 0.5, clim[1] + 0.5]
    points = np.concatenate([m.points for m in meshes.values()])
    lo, hi = points.min(axis=0), points.max(axis=0)
    extent = hi - lo
    flat = extent <= 1e-12 * max(extent.max(), 1e-300)
    dim = int(config.get("dimension") or 3 - int(flat[1]) - int(flat[2]))
    texts = frame_texts({**config, "dimension": dim}, field,
                        vector=np.asarray(first.point_data[field]).ndim == 2)
    gas = "gamma" in config["physics"] if "physics" in config else not walls.any()
    mode = "face-on"
    splashsurf = None
    if dim == 3:
        mode = view if view != "auto" else ("cut" if gas else "surface")
        if mode == "surface":
            splashsurf = _splashsurf()
            if splashsurf is None:
                mode = "particles"
    n = max(int(fluid.sum()), 1)
    size = float(np.clip(0.6 * window_size[0] / n ** (1 / max(dim, 2)), 2, 12))
    # the particle spacing from the fluid's volume per particle (mass / density)
    mass = np.asarray(first.point_data["mass"], dtype=np.float64)[fluid]
    density0 = np.asarray(first.point_data["density"], dtype=np.float64)[fluid]
    spacing = float(np.median(mass / density0)) ** (1 / max(dim, 1))
    h0 = float(np.median(np.asarray(first.point_data["smoothing_length"])[fluid]))
    centre = 0.5 * (first.points[fluid].min(axis=0) + first.points[fluid].max(axis=0))

    fluid_points = np.concatenate([m.points[fluid] for m in meshes.values()])
    fluid_lo, fluid_hi = fluid_points.min(axis=0), fluid_points.max(axis=0)

    def hidden(x):
        """The wall particles left out: the cut octant; in 3-D the walls between the camera and
        the fluid: beyond the fluid's extent over the series in +x (and not behind it in -y) or
        in +y (and not behind it in -x), above its bottom."""
        if mode == "cut":
            return np.all(x > centre, axis=1)
        if dim < 3:
            return np.zeros(len(x), bool)
        s, (flo, fhi) = 0.5 * spacing, (fluid_lo, fluid_hi)
        front_x = (x[:, 0] > fhi[0] + s) & (x[:, 1] > flo[1] - s)
        front_y = (x[:, 1] > fhi[1] + s) & (x[:, 0] > flo[0] - s)
        return (front_x | front_y) & (x[:, 2] > flo[2] - s)

    cut_box = None
    if mode == "cut":
        cut_box, cut_edges = _cutaway(fluid_lo, fluid_hi, centre, spacing)

    def fluid_data(mesh):
        """This frame's fluid with the field as "value": the cut box, a surface or particles."""
        x, value = mesh.points[fluid], _scalars(mesh, field)[fluid]
        if mode == "cut":
            h = np.asarray(mesh.point_data["smoothing_length"], dtype=np.float64)[fluid]
            nearest = _nearest(cut_box, x, value, h)
            triangles = cut_box.faces.reshape(-1, 4)
            inside = np.isfinite(nearest)[triangles[:, 1:]].all(axis=1)
            shown = pv.PolyData(cut_box.points, triangles[inside].ravel())
            shown.point_data["value"] = nearest
            return shown
        if mode == "surface":
            surface = _surface(splashsurf, x, value, spacing, h0, float(np.median(density0)))
            if surface is not None:
                return surface
        cloud = pv.PolyData(np.array(x))
        cloud.point_data["value"] = value
        return cloud

    with _offscreen_window():
        plotter = pv.Plotter(off_screen=True, window_size=window_size)
    plotter.set_background("white")
    bar = dict(title=texts["bar"], color="black", vertical=False, fmt="%.5g", n_labels=5,
               position_x=0.2, position_y=0.05, width=0.6, height=0.075,
               title_font_size=21, label_font_size=19, unconstrained_font_size=True)
    fluid_mesh = fluid_data(first)
    if mode == "cut":
        style = dict(lighting=False)  # the colours as in the bar
    elif fluid_mesh.GetNumberOfPolys():
        style = dict(ambient=0.2, diffuse=0.8, specular=0.3)
    else:
        style = dict(point_size=size, render_points_as_spheres=True)
    actor = plotter.add_mesh(fluid_mesh, scalars="value", clim=clim, cmap="viridis",
                             scalar_bar_args=bar, **style)
    # the labels under the bar, its title under them: apart, inside the picture; the labels
    # at round values
    scalar_bar = plotter.scalar_bar
    scalar_bar.SetTextPositionToPrecedeScalarBar()
    _bar_ticks(scalar_bar, clim)
    # its title, under the labels, drawn apart so that VTK's layout cannot squeeze the two
    scalar_bar.SetTitle("")
    bar_title = plotter.add_text(texts["bar"], position=(window_size[0] / 2, 8), font_size=10,
                                 color="black")
    bar_title.GetTextProperty().SetFontSize(21)
    bar_title.GetTextProperty().SetJustificationToCentered()
    bar_title.GetTextProperty().SetVerticalJustificationToBottom()
    _font(scalar_bar.GetLabelTextProperty(), bar_title.GetTextProperty())
    if mode == "cut":
        # the outline drawn over the faces it bounds (faces pushed back in depth)
        actor.mapper.SetRelativeCoincidentTopologyPolygonOffsetParameters(2, 2)
        plotter.add_mesh(cut_edges, color="black", line_width=2)
    wall_mesh = None
    if walls.any():
        wall_mesh = pv.PolyData(np.array(first.points[walls & ~hidden(first.points)]))
        plotter.add_mesh(wall_mesh, color="grey", point_size=size, render_points_as_spheres=True,
                         opacity=1.0 if dim < 3 else 0.15)
    for box in config.get("obstacles", []):  # solid bodies drawn as what they are: solids
        bounds = [c for k in range(3) for c in (box["lower"][k], box["upper"][k])]
        plotter.add_mesh(pv.Box(bounds=bounds), color="dimgrey", ambient=0.3, diffuse=0.7)
    faint = ", walls faint" if walls.any() else ""
    caption = {"face-on": f"{dim}-D, every particle",
               "cut": "3-D, the octant facing you cut away at the centre; "
                      "faces coloured by the nearest particle",
               "surface": "3-D, free surface reconstructed by splashsurf" + faint,
               "particles": "3-D, every particle" + faint}[mode]
    scene = config.get("scene", "")
    note = plotter.add_text(f"{scene}: {caption}" if scene else caption,
                            position=(20, window_size[1] - 72), color="dimgrey", font_size=10)
    clock = plotter.add_text("", position=(20, window_size[1] - 44), color="black", font_size=15)
    _font(note.GetTextProperty(), clock.GetTextProperty())
    # one camera for the whole series, fitted to every frame's particles
    if dim < 3:
        plotter.view_xy()
    else:
        plotter.view_isometric()
    plotter.reset_camera(bounds=[lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]])
    camera = plotter.camera
    camera.zoom(0.72 if dim == 3 else 0.85)
    # lift the picture clear of the colour bar at the bottom (the text is at the top)
    up = np.asarray(camera.up, dtype=np.float64)
    up /= np.linalg.norm(up)
    height = (2 * camera.parallel_scale if camera.parallel_projection else 2
              * camera.distance * np.tan(np.radians(camera.view_angle / 2)))
    shift = (0.035 if dim == 3 else 0.05) * height * up
    camera.position = tuple(np.asarray(camera.position) - shift)
    camera.focal_point = tuple(np.asarray(camera.focal_point) - shift)
    _add_axes(plotter, lo, hi, dim, texts)

    out_dir = run_dir / "render"
    out_dir.mkdir(exist_ok=True)
    written = []
    for k in picked:
        mesh = meshes[k]
        if k != picked[0]:
            fluid_mesh.copy_from(fluid_data(mesh))
            if wall_mesh is not None:
                shown = walls & ~hidden(mesh.points)
                wall_mesh.copy_from(pv.PolyData(np.array(mesh.points[shown])))
        clock.SetInput(texts["time"].format(series[k][0]))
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
