"""The incompressible solver (``solver=dfsph``) on the main job, beside the weakly compressible
scheme: Martin & Moyce's front, the density it holds, its steps, energy and walls."""

import numpy as np

from warpsph.io.snapshot import read_snapshot

from .test_dam_break import FINE, assert_3d_front_matches_2d, assert_no_leaks, probes

DFSPH = [*FINE, "solver=dfsph"]


def test_dfsph_main_job_matches_martin_moyce_as_well_as_the_weakly_compressible_scheme(scene_run):
    """Issue 34's bar: the front errors within those of today's scheme (as run, and after the
    fitted shift; measured 10.2 % / 2.02 % against 11.3 % / 2.06 %), in a tenth of its steps
    (measured 408 against 6095), the density held to the solver's tolerance (mean compression
    at the end below 0.1 %: measured 0.02 %; the solver holds the predicted mean excess to
    0.05 %)."""
    report_w, _ = scene_run("dam-break", FINE, outputs=20)
    report, out = scene_run("dam-break", DFSPH, outputs=20)
    e, e_w = report["errors"], report_w["errors"]
    assert e["front_points"] >= 10 and abs(e["time_shift_T"]) <= 0.5
    assert e["front_rel_error_rms"] <= e_w["front_rel_error_rms"]
    assert e["front_rel_error_rms_aligned"] <= e_w["front_rel_error_rms_aligned"]
    assert e["ritter_excess_max"] <= 1e-6
    assert report["steps"] <= 0.1 * report_w["steps"]
    _, groups = read_snapshot(out / "snapshots" / "snapshot_00020.h5")
    rho = groups["PartType0"]["Density"].astype(np.float64)
    assert np.mean(np.maximum(rho / 1000.0 - 1.0, 0.0)) <= 1e-3
    c = report["conservation"]
    # the largest compression of any particle over the run (measured 3.1 %: the impact on the
    # far wall); summation density reads low at the free surface, so no lower bound
    assert c["rho_max_run"] <= 1.05 * 1000
    assert c["mass_rel_change"] == 0.0
    # kinetic + potential energy never grows (measured: not once); the projections and the
    # viscosity only remove it
    assert c["energy_rel_growth_max"] <= 1e-5 and c["energy_rel_change"] > 1e-2
    solvers = report["pressure_solvers"]
    assert solvers["density"]["solves"] == report["steps"]
    assert solvers["density"]["mean"] <= 10 and solvers["divergence"]["mean"] <= 5
    assert_no_leaks(out, (4.0, None), 2)
    T, front, height = probes(out)
    assert np.all(np.diff(front) >= 0) and height[-1] < 0.6 * height[0]


def test_dfsph_3d_matches_its_2d_front(scene_run):
    """A coarse 3-D run (a/10) to T = 3: no leaks, its front within 10 % of the 2-D run at
    a/25 (the weakly compressible scheme's bar in test_dam_break_3d_matches_2d)."""
    report, out3 = scene_run("dam-break", ["dim=3", "dx=0.1", "solver=dfsph"], outputs=20)
    _, out2 = scene_run("dam-break", ["dx=0.04", "solver=dfsph"], outputs=20)
    assert_3d_front_matches_2d(report, out3, out2)
