"""Dam break against Martin & Moyce (1952) and Ritter's dry-bed bound; walls, mass, energy."""

import csv

import numpy as np

from warpsph.io.snapshot import read_snapshot

FINE = ["dx=0.02"]  # a / 50, the default
COARSE = ["dx=0.04"]  # a / 25
RUN_3D = ["dim=3", "dx=0.1"]  # a / 10


def probes(out, T=np.linspace(0.0, 3.0, 31)):
    """The front and the column's height, from probes.csv (every step), at the times T."""
    rows = list(csv.DictReader(open(out / "probes.csv")))
    T_run = np.array([float(r["t"]) for r in rows]) * np.sqrt(2 * 9.81 / 1.0)
    front, height = (np.array([float(r[k]) for r in rows]) for k in ("front_x", "column_height"))
    return T, np.interp(T, T_run, front), np.interp(T, T_run, height)


def assert_no_leaks(out, tank, dim, slack=0.0):
    """Every fluid particle of every snapshot is inside the tank's inner faces (or, with
    ``slack``, no further than that beyond them)."""
    for path in sorted((out / "snapshots").glob("*.h5")):
        _, groups = read_snapshot(path)
        x = groups["PartType0"]["Coordinates"]
        assert x[:, 0].min() > -slack and x[:, 0].max() < tank[0] + slack, path.name
        assert x[:, dim - 1].min() > -slack, path.name
        if dim == 3:
            assert x[:, 1].min() > -slack and x[:, 1].max() < tank[1] + slack, path.name


def test_dam_break_2d_against_martin_moyce(scene_run):
    report, out = scene_run("dam-break", FINE, outputs=20)
    e, c = report["errors"], report["conservation"]
    # Front within 10 % of Martin & Moyce for 1 <= T <= 3 after one fitted time shift (the
    # gate of the experiment delays its start; measured shift 0.22 in T, errors 3.8 % max,
    # 2.0 % rms). Unaligned the SPH front leads by 11 % on average (reported, not asserted).
    assert e["front_points"] >= 10
    assert abs(e["time_shift_T"]) <= 0.5
    assert e["front_rel_error_max_aligned"] <= 0.10
    # never ahead of Ritter's dry-bed solution Z = 1 + 2T (float32 positions: 1e-6)
    assert e["ritter_excess_max"] <= 1e-6
    # weak compressibility: density within 3 % of rho0 during the whole run (measured 0.5 %)
    assert 0.97 * 1000 <= c["rho_min_run"] and c["rho_max_run"] <= 1.03 * 1000
    assert c["mass_rel_change"] == 0.0
    # total energy (kinetic + potential + Tait) does not grow: viscosity only removes it
    assert c["energy_rel_growth_max"] <= 1e-5
    assert_no_leaks(out, (4.0, None), 2)
    # the column at the wall drops (residual height) while the front advances
    T, front, height = probes(out)
    assert np.all(np.diff(front) >= 0) and height[-1] < 0.6 * height[0]


def test_dam_break_converges_with_resolution(scene_run):
    """dx = a/25 against a/50: front within 5 % for 1 <= T <= 3 (measured 2 %)."""
    _, fine = scene_run("dam-break", FINE, outputs=20)
    _, coarse = scene_run("dam-break", COARSE, outputs=20)
    T, z_fine, _ = probes(fine)
    Tc, z_coarse, _ = probes(coarse)
    np.testing.assert_allclose(Tc, T)
    window = (T >= 1.0) & (T <= 3.0)
    assert np.max(np.abs(z_coarse[window] / z_fine[window] - 1)) <= 0.05


def test_dam_break_3d_matches_2d(scene_run):
    """A coarse 3-D run (a/10, column across the tank) to T = 3: no leaks, front within 10 %
    of the 2-D result (measured 4.5 % lower at T = 3: wall friction on the side walls)."""
    report, out3 = scene_run("dam-break", RUN_3D, outputs=20)
    _, out2 = scene_run("dam-break", COARSE, outputs=20)
    assert_3d_front_matches_2d(report, out3, out2)
    assert report["errors"]["ritter_excess_max"] <= 1e-6


def assert_3d_front_matches_2d(report3, out3, out2):
    """A 3-D run to T = 3 without leaks, its front within 10 % of a 2-D run's for 1 <= T <= 3."""
    assert report3["errors"]["T_final"] >= 3.0
    assert_no_leaks(out3, (4.0, 1.0), 3)
    T, z3, _ = probes(out3)
    _, z2, _ = probes(out2)
    window = (T >= 1.0) & (T <= 3.0)
    assert np.max(np.abs(z3[window] / z2[window] - 1)) <= 0.10


def test_dam_break_outputs_probes_and_walls(scene_run):
    report, out = scene_run("dam-break", COARSE, outputs=20)
    with open(out / "probes.csv") as f:
        assert f.readline().strip() == "t,front_x,column_height"
    rows = list(csv.DictReader(open(out / "probes.csv")))  # every step, the start included
    assert len(rows) == report["steps"] + 1 and float(rows[-1]["t"]) == report["t_final"]
    header, groups = read_snapshot(out / "snapshots" / "snapshot_00020.h5")
    n_fluid, n_wall = header["NumPart_Total"][:2]
    assert n_fluid == 25 * 50 and n_wall > 0 and n_fluid + n_wall == report["n_particles"]
    assert "InternalEnergy" not in groups["PartType0"]  # water carries no internal energy
    walls = groups["PartType1"]
    assert walls["Coordinates"].shape == (n_wall, 3)
    assert (walls["Pressure"] >= 0).all() and walls["Pressure"].max() > 1000 * 9.81 * 0.1
    assert (walls["Velocities"] == 0).all()


def test_dam_break_report_claims_only_what_applies(scene_run):
    """Gravity and the walls act on the water: no momentum figure; the energy is dissipated
    (never gained) and the report says so."""
    report, _ = scene_run("dam-break", COARSE, outputs=20)
    c = report["conservation"]
    assert "momentum_rel_error" not in c and "momentum_rel_error_max" not in c
    assert c["energy"] == "dissipated" and "momentum is not conserved" in c["definitions"]
    # lost, never gained: the only rise is the float32 rounding of the state's energy during
    # the acoustic start (measured 1.2e-6 of E_0); an unstable step gains percents
    assert c["energy_rel_growth_max"] <= 1e-5 and c["energy_rel_change"] > 1e-2
