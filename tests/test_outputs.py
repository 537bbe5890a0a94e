"""The output contract of DESIGN.md: config, report, diagnostics, VTK frames, HDF5 snapshots."""

import csv
import json

import numpy as np
import pytest

from warpsph.cli import main
from warpsph.io.snapshot import read_snapshot

OUTPUTS = 3


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("outputs") / "tube"
    code = main(["run", "shock-tube", "--out", str(out), "--set", "n_left=60", "--set", "t_end=0.03",
                 "--outputs", str(OUTPUTS), "--precision", "float64", "--quiet", "--render"])
    assert code == 0
    return out


def test_report_fields(small_run):
    report = json.loads((small_run / "report.json").read_text())
    for key in ("scene", "n_particles", "steps", "t_final", "wall_time_s", "stepping_time_s",
                "setup_time_s", "errors", "conservation", "status"):
        assert key in report
    assert report["status"] == "completed" and report["t_final"] == pytest.approx(0.03)
    assert report["steps"] == sum(report["dt_limiters"].values())
    assert report["errors"]["l1_density"] > 0


def test_diagnostics_rows_per_step(small_run):
    rows = list(csv.DictReader(open(small_run / "diagnostics.csv")))
    report = json.loads((small_run / "report.json").read_text())
    assert len(rows) == report["steps"] + 1
    for col in ("step", "t", "dt", "dt_limiter", "mass", "momentum_x", "momentum_y", "momentum_z",
                "kinetic_energy", "internal_energy", "potential_energy", "total_energy",
                "rho_min", "rho_max", "h_min", "h_max"):
        assert col in rows[0]
    assert {r["dt_limiter"] for r in rows[1:]} <= {"cfl", "force", "output"}
    t = np.array([float(r["t"]) for r in rows])
    assert np.all(np.diff(t) > 0)


def test_frames_readable_by_pyvista(small_run):
    import pyvista as pv

    from warpsph.render import read_series

    series = read_series(small_run)
    assert len(series) == OUTPUTS + 1
    np.testing.assert_allclose([t for t, _ in series], np.linspace(0, 0.03, OUTPUTS + 1))
    mesh = pv.read(series[-1][1])
    for name in ("density", "pressure", "velocity", "internal_energy", "smoothing_length", "mass",
                 "id", "kind"):
        assert name in mesh.point_data
    assert mesh.point_data["velocity"].shape == (mesh.n_points, 3)
    assert mesh.n_cells == mesh.n_points


@pytest.mark.parametrize("n", [7, 0])
def test_a_frame_keeps_every_value(tmp_path, n):
    """warpsph writes VTK's XML itself (raw appended arrays): pyvista reads back the points, each
    field's values and type, and one vertex cell per point; an empty frame too; a field of the
    wrong length is refused before anything is written."""
    import pyvista as pv

    from warpsph.io.vtk import write_vtu

    rng = np.random.default_rng(1)
    points = rng.normal(size=(n, 3)).astype(np.float32)
    fields = {"density": rng.normal(size=n).astype(np.float32), "pressure": rng.normal(size=n),
              "velocity": rng.normal(size=(n, 3)).astype(np.float32),
              "id": np.arange(n, dtype=np.int64) + 2**40, "kind": np.arange(n, dtype=np.int32)}
    write_vtu(tmp_path / "f.vtu", points, fields)
    mesh = pv.read(tmp_path / "f.vtu")
    assert mesh.n_points == n and mesh.n_cells == n
    np.testing.assert_array_equal(mesh.points, points.astype(np.float64).reshape(n, 3))
    for name, values in fields.items():
        assert mesh.point_data[name].dtype == values.dtype
        np.testing.assert_array_equal(mesh.point_data[name], values)
    if n:
        assert set(mesh.celltypes) == {pv.CellType.VERTEX}
        np.testing.assert_array_equal(mesh.cell_connectivity, np.arange(n))
    with pytest.raises(ValueError, match="3 values for"):
        write_vtu(tmp_path / "g.vtu", points, {"density": np.zeros(3)})
    assert not (tmp_path / "g.vtu").exists()


GADGET_HEADER = {  # attribute -> (shape, dtype kind) of GADGET-2's HDF5 header
    "NumPart_ThisFile": ((6,), "u"), "NumPart_Total": ((6,), "u"),
    "NumPart_Total_HighWord": ((6,), "u"), "MassTable": ((6,), "f"), "Time": ((), "f"),
    "Redshift": ((), "f"), "BoxSize": ((), "f"), "NumFilesPerSnapshot": ((), "i"),
    "Omega0": ((), "f"), "OmegaLambda": ((), "f"), "HubbleParam": ((), "f"),
    "Flag_Sfr": ((), "i"), "Flag_Cooling": ((), "i"), "Flag_StellarAge": ((), "i"),
    "Flag_Metals": ((), "i"), "Flag_Feedback": ((), "i"), "Flag_DoublePrecision": ((), "i"),
}


def test_snapshots_in_gadget_layout(small_run):
    files = sorted((small_run / "snapshots").glob("snapshot_*.h5"))
    assert len(files) == OUTPUTS + 1
    header, groups = read_snapshot(files[-1])
    for name, (shape, kind) in GADGET_HEADER.items():
        value = np.asarray(header[name])
        assert value.shape == shape and value.dtype.kind == kind, name
    assert header["Time"] == pytest.approx(0.03) and header["Dimension"] == 1
    assert header["Scene"] == "shock-tube" and header["Flag_DoublePrecision"] == 1
    assert header["OmegaLambda"] == 0 and header["HubbleParam"] == 1  # not cosmological
    n = header["NumPart_Total"][0]
    assert list(header["NumPart_ThisFile"]) == [n, 0, 0, 0, 0, 0] and header["MassTable"].sum() == 0
    part = groups["PartType0"]
    assert part["Coordinates"].shape == (n, 3) and part["Velocities"].shape == (n, 3)
    for name in ("Masses", "Density", "Pressure", "InternalEnergy", "SmoothingLength", "KernelH",
                 "SoundSpeed", "ParticleIDs"):
        assert part[name].shape == (n,)
    # GADGET's SmoothingLength is the kernel's support radius: 2 h for the cubic spline
    assert header["SmoothingKernel"] == "cubic_spline" and header["KernelSupport"] == 2.0
    np.testing.assert_array_equal(part["SmoothingLength"], 2.0 * part["KernelH"])
    assert "PartType1" not in groups  # no walls in a shock tube
    assert groups["Units"]["attrs"]["UnitLength_in_cm"] == 1.0  # code units
    # the final snapshot is the final state: pressure = (gamma - 1) rho u
    np.testing.assert_allclose(part["Pressure"], 0.4 * part["Density"] * part["InternalEnergy"],
                               rtol=1e-12)
    assert sorted(part["ParticleIDs"]) == list(range(n))


def test_no_temporary_files_left(small_run):
    assert not [p for p in small_run.rglob("*") if ".tmp" in p.name]


def test_render_writes_pngs(small_run):
    pngs = sorted((small_run / "render").glob("density_*.png"))
    assert pngs and pngs[-1].stat().st_size > 5000
    assert pngs[-1].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
