"""Snapshots open in yt's GADGET HDF5 reader with the particles exactly as h5py reads them
(issue 14): 3-D ones with a plain ``yt.load(path)``; 1-D and 2-D ones, whose volume has no
thickness, with the arguments of :func:`warpsph.io.snapshot.yt_arguments` (the scene's units
and a bounding box), which also give 3-D ones their units. Skipped where yt is not installed
(``pip install -e .[yt]``). The runs are those of the scene tests (shared, no extra cost)."""

import numpy as np
import pytest

from warpsph.io.snapshot import read_snapshot, yt_arguments

yt = pytest.importorskip("yt")
yt.set_log_level("error")


def check_particles(ds, groups):
    assert type(ds).__name__ == "GadgetHDF5Dataset"
    ad = ds.all_data()
    for group in ("PartType0", "PartType1"):  # the fluid, and the walls as a type of their own
        if group in groups:
            for name in ("Coordinates", "SmoothingLength", "ParticleIDs"):
                np.testing.assert_array_equal(ad[group, name].d, groups[group][name])
    np.testing.assert_array_equal(ad["PartType0", "Density"].d, groups["PartType0"]["Density"])
    return ad


@pytest.mark.parametrize("scene,sets,outputs", [("sedov", [], 4),
                                                ("dam-break", ["dim=3", "dx=0.1"], 20)])
def test_yt_loads_a_3d_snapshot_without_arguments(scene_run, scene, sets, outputs):
    _, out = scene_run(scene, sets, outputs=outputs)
    path = out / "snapshots" / f"snapshot_{outputs:05d}.h5"
    header, groups = read_snapshot(path)
    ds = yt.load(str(path))
    assert ds.current_time.d == header["Time"]
    check_particles(ds, groups)
    # with the scene's units: the dam break is in SI
    ds = yt.load(str(path), unit_system="mks", **yt_arguments(path))
    density = check_particles(ds, groups)["gas", "density"]
    np.testing.assert_allclose(density.to("code_mass/code_length**3").d,
                               groups["PartType0"]["Density"], rtol=1e-14)
    if scene == "dam-break":
        assert str(density.units) == "kg/m**3"
        assert ds.current_time.to("s").d == pytest.approx(header["Time"], rel=1e-14)


def test_yt_loads_a_2d_snapshot_with_its_bounding_box(scene_run):
    _, out = scene_run("dam-break", ["dx=0.04"], outputs=20)
    path = out / "snapshots" / "snapshot_00020.h5"
    _, groups = read_snapshot(path)
    ds = yt.load(str(path), unit_system="mks", **yt_arguments(path))
    ad = check_particles(ds, groups)
    np.testing.assert_allclose(ad["PartType0", "Coordinates"].to("m").d,
                               groups["PartType0"]["Coordinates"], rtol=1e-14)
    # the slice through the water: SPH-interpolated density near rho0 where there is water
    slc = yt.SlicePlot(ds, "z", ("gas", "density"), center=[0.5, 0.3, 0.0], width=(0.6, "m"))
    image = np.asarray(slc.frb["gas", "density"].d)
    assert 900 < np.median(image[image > 0]) < 1100
