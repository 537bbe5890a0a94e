"""Sedov-Taylor blast waves against the similarity solution (Sedov 1959; Kamm & Timmes 2007)."""

import pytest


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_sedov_3d_default(scene_run, precision):
    report, _ = scene_run("sedov", precision=precision)
    e, c = report["errors"], report["conservation"]
    assert e["shock_radius_exact"] == pytest.approx(0.3475, abs=1e-4)
    # shock radius within 5 % of R(0.05) (measured 0.8 %)
    assert e["shock_radius_rel_error"] <= 0.05
    # peak density: the exact jump is 4; SPH at 32^3 smooths it over ~2h (measured 2.74)
    assert 1.8 <= e["peak_density"] <= 4.2
    # total energy to 1e-3 relative (measured 5e-4, set by the leapfrog's dt^2 error)
    assert c["energy_rel_change"] <= 1e-3
    assert c["mass_rel_change"] == 0.0
    if precision == "float64":
        assert c["momentum_rel_error_max"] < 1e-12


def test_sedov_2d(scene_run):
    report, _ = scene_run("sedov", ["dim=2", "n=100", "t_end=0.1"], precision="float64")
    e, c = report["errors"], report["conservation"]
    assert e["shock_radius_exact"] == pytest.approx(0.3649, abs=1e-4)
    # within 3 % of R(0.1) (measured 0.5 %)
    assert e["shock_radius_rel_error"] <= 0.03
    assert 1.8 <= e["peak_density"] <= 4.2
    assert c["energy_rel_change"] <= 1e-3
    assert c["momentum_rel_error_max"] < 1e-12
