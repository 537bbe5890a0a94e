"""Noh (1987) implosion in 2-D against its exact solution (an extreme, infinitely strong shock)."""

import pytest


# momentum: round-off of the pair forces summed in each precision (float32 measured 1.1e-9)
@pytest.mark.parametrize("precision,momentum", [("float64", 1e-12), ("float32", 1e-7)])
def test_noh_2d(scene_run, precision, momentum):
    """Both precisions: float32 gives the same plateau (14.975) and radius (2.5 %)."""
    report, _ = scene_run("noh", precision=precision, outputs=4)
    e, c = report["errors"], report["conservation"]
    assert e["plateau_density_exact"] == 16.0
    # median density in 0.3 r_s < r < 0.8 r_s within 10 % of 16 at 100 x 100 (measured 14.98:
    # SPH's wall heating lowers the density towards the centre)
    assert e["plateau_rel_error"] <= 0.10
    assert e["plateau_particles"] > 1000
    # shock position within 3 % of t/3 (measured 2.5 %, half a bin of dx/2)
    assert e["shock_radius_rel_error"] <= 0.03
    assert c["energy_rel_change"] < 1e-3 and c["momentum_rel_error_max"] < momentum
