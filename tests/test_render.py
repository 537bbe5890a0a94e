"""Headless rendering, the movie, comparison plots and the progress display."""

import json
import os
import subprocess
import sys

import imageio.v2 as iio
import matplotlib
import numpy as np
import pytest

from warpsph import render
from warpsph.cli import main
from warpsph.plot import plot_run

FRAMES = 4
PICTURE = slice(90, 670)  # the rows between the text at the top and the colour bar
VIRIDIS = matplotlib.colormaps["viridis"](np.linspace(0, 1, 256))[:, :3] * 255


def colour_values(image, tolerance=10):
    """Each pixel's place on the colour bar (0 low ... 1 high) where it has a viridis colour,
    else NaN: the field, read back from an unlit picture."""
    colours, pixel_colour = np.unique(image[..., :3].reshape(-1, 3), axis=0, return_inverse=True)
    distance = np.abs(colours[:, None, :].astype(float) - VIRIDIS[None]).max(axis=2)
    t = distance.argmin(axis=1) / 255.0
    t[distance.min(axis=1) > tolerance] = np.nan
    return t[pixel_colour.ravel()].reshape(image.shape[:2])


@pytest.fixture(scope="module")
def blast(tmp_path_factory):
    out = tmp_path_factory.mktemp("render") / "sedov"
    assert main(["run", "sedov", "--out", str(out), "--set", "dim=2", "--set", "n=24",
                 "--set", "t_end=0.01", "--outputs", str(FRAMES - 1), "--quiet", "--render"]) == 0
    return out


def test_frames_render_to_coloured_pngs(blast):
    pngs = sorted((blast / "render").glob("density_*.png"))
    assert len(pngs) == FRAMES
    image = iio.imread(pngs[-1])[..., :3].astype(int)
    assert image.shape == (768, 1024, 3)
    assert image.std() > 20  # not blank
    # the blast has densities from ~0 to ~3: many distinct colours, not one particle colour
    coloured = image[(np.abs(image - image.mean(axis=2, keepdims=True)).max(axis=2) > 30)]
    assert len({tuple(c) for c in coloured[::7]}) > 50


def test_dense_and_rarefied_particles_get_different_colours(blast):
    """The first frame is nearly uniform; in the last the shell (dense, yellow end of viridis)
    and the centre (rarefied, purple end) appear: the colour spread grows."""
    pngs = sorted((blast / "render").glob("density_*.png"))

    def spread(path):
        image = iio.imread(path)[..., :3].astype(int)
        saturated = image[np.abs(image - image.mean(axis=2, keepdims=True)).max(axis=2) > 30]
        return int(np.ptp(saturated, axis=0).max())

    assert spread(pngs[-1]) > 150
    yellow = np.array([253, 231, 37])
    last = iio.imread(pngs[-1])[PICTURE, :, :3].astype(int)  # above the colour bar
    first = iio.imread(pngs[0])[PICTURE, :, :3].astype(int)
    near_yellow = lambda im: int((np.abs(im - yellow).max(axis=2) < 40).sum())
    assert near_yellow(last) > 10 * max(near_yellow(first), 1)


def test_movie_has_every_frame(blast):
    movie = blast / "render" / "density.mp4"
    assert movie.is_file()
    assert iio.get_reader(movie).count_frames() == FRAMES


def test_render_command_other_field_and_every(blast, capsys):
    assert main(["render", str(blast), "--field", "pressure", "--every", "2"]) == 0
    assert sorted(p.name for p in (blast / "render").glob("pressure_*.png")) == [
        "pressure_00000.png", "pressure_00002.png", "pressure_00003.png"]
    assert main(["render", str(blast), "--field", "nonsense"]) == 2
    assert "no field 'nonsense'" in capsys.readouterr().err


def test_comparison_plots(blast, scene_run):
    assert (blast / "comparison.png").is_file()  # written by `run`
    _, out = scene_run("dam-break", ["dx=0.04"], outputs=20)
    for run in (blast, out):
        path = plot_run(run)
        image = iio.imread(path)
        assert image.shape[0] > 300 and image[..., :3].std() > 10


def test_colour_bar_and_texts_inside_the_picture(blast):
    """The colour bar lies along the bottom with its labels and title under it, all inside the
    picture (the old vertical bar cut its title off at the right edge)."""
    image = iio.imread(sorted((blast / "render").glob("density_*.png"))[-1])[..., :3].astype(int)
    bar_rows = np.flatnonzero((~np.isnan(colour_values(image))).sum(axis=1) > 500)
    assert len(bar_rows) > 10 and bar_rows.min() > PICTURE.stop  # the bar: wide, at the bottom
    text = np.argwhere(image[bar_rows.max() + 1:].max(axis=2) < 100)  # dark: labels and title
    assert len(text) > 200
    rows, cols = text[:, 0] + bar_rows.max() + 1, text[:, 1]
    assert rows.max() < image.shape[0] - 5 and cols.min() > 5 and cols.max() < image.shape[1] - 5
    assert rows.max() - rows.min() > 25  # two lines: the labels, then the title


def test_frame_texts_name_the_field_and_its_unit(blast, tmp_path):
    config = json.loads((blast / "config.json").read_text())
    assert render.frame_texts(config, "density") == {
        "bar": "density (code units)", "x": "x", "y": "y", "z": "z", "time": "t = {:.4g}"}
    water = {"dimension": 3, "units": {"length": "m", "mass": "kg", "time": "s"}}
    texts = render.frame_texts(water, "velocity", vector=True)
    assert texts["bar"] == "velocity magnitude [m s\u207b\u00b9]"  # m s^-1
    assert render.frame_texts(water, "density")["bar"] == "density [kg m\u207b\u00b3]"
    pressure_2d = render.frame_texts({**water, "dimension": 2}, "pressure")["bar"]
    assert pressure_2d == "pressure [kg s\u207b\u00b2]"  # a force per length
    assert texts["x"] == "x [m]" and texts["time"].format(0.34) == "t = 0.34 s"
    assert render.frame_texts(water, "id")["bar"] == "id"  # no unit of its own


def test_render_prints_no_x_server_warning(blast):
    """Off-screen on a machine without a display, VTK is asked for its off-screen window: no
    "bad X server connection" (nor any other VTK warning) on stderr, and a real picture."""
    if render._headless_window() is None:
        pytest.skip("neither EGL nor OSMesa here: VTK's fallback warnings are then meaningful")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")}
    proc = subprocess.run([sys.executable, "-m", "warpsph", "render", str(blast), "--field",
                           "smoothing_length", "--every", "100"],
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "X server" not in proc.stderr and "WARN" not in proc.stderr, proc.stderr
    image = iio.imread(blast / "render" / f"smoothing_length_{FRAMES - 1:05d}.png")[PICTURE]
    assert np.count_nonzero(~np.isnan(colour_values(image, tolerance=60))) > 5000


def test_offscreen_window_leaves_a_display_or_a_users_choice_alone(monkeypatch):
    key = "VTK_DEFAULT_OPENGL_WINDOW"
    monkeypatch.setattr(render, "_headless_window", lambda: "vtkEGLRenderWindow")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv(key, raising=False)
    with render._offscreen_window():
        assert os.environ[key] == "vtkEGLRenderWindow"
    assert key not in os.environ  # restored
    monkeypatch.setenv(key, "vtkOSOpenGLRenderWindow")
    with render._offscreen_window():
        assert os.environ[key] == "vtkOSOpenGLRenderWindow"
    monkeypatch.delenv(key)
    monkeypatch.setenv("DISPLAY", ":0")
    with render._offscreen_window():
        assert key not in os.environ


@pytest.fixture(scope="module")
def blast3d(scene_run):
    _, out = scene_run("sedov", ["n=16", "t_end=0.02"], outputs=1)
    return out


def test_3d_gas_is_cut_open_to_show_the_blast(blast3d):
    """Sedov in 3-D: the octant facing the viewer cut away. The picture's colours, read back
    through the colour map, show the dense shell as a ring around the rarefied centre at the
    cut's inner corner; with every particle drawn instead, only the uniform outside shows."""
    render.render_run(blast3d, every=10)  # auto: a gas is cut open
    cut = colour_values(iio.imread(blast3d / "render" / "density_00001.png")[PICTURE])
    render.render_run(blast3d, every=10, view="particles")
    outside = colour_values(iio.imread(blast3d / "render" / "density_00001.png")[PICTURE])
    dense = np.argwhere(cut > 0.6)
    assert len(dense) > 1000 and np.count_nonzero(outside > 0.6) < 0.1 * len(dense)
    # the shell around the corner: its pixels' centroid is the middle of the cube's picture
    body = np.argwhere(~np.isnan(cut))
    middle = 0.5 * (body.min(axis=0) + body.max(axis=0))
    centroid = dense.mean(axis=0)
    assert np.linalg.norm(centroid - middle) < 30
    # rarefied inside the shell: low density within 15 pixels of the corner, dense 50-150 out
    r = np.linalg.norm(np.argwhere(np.ones_like(cut, bool)) - centroid, axis=1).reshape(cut.shape)
    assert np.nanmean(cut[r < 15]) < 0.3
    assert np.nanmax(cut[(r > 30) & (r < 150)]) > 0.8


@pytest.fixture(scope="module")
def water3d(scene_run):
    _, out = scene_run("dam-break", ["dim=3", "dx=0.1", "t_end=0.05"], outputs=1)
    return out


def test_free_surface_of_the_water_column(water3d):
    """splashsurf's surface of the initial 1 m x 1 m x 2 m column: closed, enclosing the
    particles' volume (sum of m / rho) within 5 %, coloured within the particles' range."""
    splashsurf = pytest.importorskip("pysplashsurf")
    import pyvista as pv

    frame = pv.read(render.read_series(water3d)[0][1])
    fluid = np.asarray(frame.point_data["kind"]) == 0
    density = np.asarray(frame.point_data["density"], dtype=float)[fluid]
    volume = float(np.sum(np.asarray(frame.point_data["mass"])[fluid] / density))
    surface = render._surface(splashsurf, np.asarray(frame.points)[fluid], density, 0.1,
                              float(np.median(frame.point_data["smoothing_length"])), 1000.0)
    assert surface.is_manifold
    assert surface.volume == pytest.approx(volume, rel=0.05)
    assert 8.5 < surface.area < 10.5  # 10 m^2 for sharp edges, a little less rounded
    values = surface.point_data["value"]
    assert density.min() <= values.min() and values.max() <= density.max()


def test_water_renders_its_surface_or_without_splashsurf_its_particles(water3d, monkeypatch):
    pytest.importorskip("pysplashsurf")
    render.render_run(water3d, every=10)
    surface = iio.imread(water3d / "render" / "density_00001.png")[PICTURE]
    monkeypatch.setitem(sys.modules, "pysplashsurf", None)  # import fails: not installed
    render.render_run(water3d, every=10)
    particles = iio.imread(water3d / "render" / "density_00001.png")[PICTURE]
    for image in (surface, particles):  # the fluid: lit, so near but not on the colour map
        assert np.count_nonzero(~np.isnan(colour_values(image, tolerance=60))) > 3000
    # two different pictures of the same fluid: a smooth surface, spheres
    changed = np.abs(surface.astype(int) - particles.astype(int)).max(axis=2) > 30
    assert np.count_nonzero(changed) > 2000


def test_water_without_splashsurf_still_renders(water3d, monkeypatch):
    monkeypatch.setitem(sys.modules, "pysplashsurf", None)
    paths = render.render_run(water3d, every=10)
    image = iio.imread(paths[-1])[PICTURE]
    assert np.count_nonzero(~np.isnan(colour_values(image, tolerance=60))) > 3000
