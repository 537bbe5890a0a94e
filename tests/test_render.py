"""Headless rendering, the movie, comparison plots and the progress display."""

import io

import imageio.v2 as iio
import numpy as np
import pytest

from warpsph.cli import main
from warpsph.plot import plot_run

FRAMES = 4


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
    last = iio.imread(pngs[-1])[:, :880, :3].astype(int)  # left of the scalar bar
    first = iio.imread(pngs[0])[:, :880, :3].astype(int)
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
