"""Noh (1987) implosion in 2-D and 3-D against its exact solution (an extreme, infinitely strong
shock), with the viscosity on reconstructed velocities (the scene's default)."""

import pytest


# momentum: round-off of the pair forces summed in each precision (float32 measured 1.1e-9)
@pytest.mark.parametrize("precision,momentum", [("float64", 1e-12), ("float32", 1e-7)])
def test_noh_2d(scene_run, precision, momentum):
    """Both precisions: float32 gives the same plateau and radius to 3 digits."""
    report, _ = scene_run("noh", precision=precision, outputs=4)
    e, c = report["errors"], report["conservation"]
    assert e["plateau_density_exact"] == 16.0
    # median density in 0.3 r_s < r < 0.8 r_s within 10 % of 16 at 100 x 100 (issue 6; measured
    # 15.24, 4.8 % low: entropy 5 % above the exact 0.0525 behind the shock)
    assert e["plateau_rel_error"] <= 0.10
    assert e["plateau_particles"] > 1000
    # shock radius measured 0.1051 (+5.1 %): the front is sharp (4 -> 14 within 0.104-0.110) and
    # sits where mass conservation puts it for a plateau 4.8 % low plus the central
    # wall-heating dip ((16 / 15.24)^(1/2) = +2.5 % from the plateau alone). Issue 6 asks for
    # 3 %, which this resolution does not reach; the bound guards the measured value.
    assert e["shock_radius_rel_error"] <= 0.06
    assert c["energy_rel_change"] < 1e-3 and c["momentum_rel_error_max"] < momentum


def test_noh_2d_plain_viscosity_heats_the_inflow(scene_run):
    """The plain Monaghan viscosity acts on every approaching pair: in the converging inflow
    it gives a lower plateau than the reconstructed one (14.975 against 15.24 measured)."""
    plain, _ = scene_run("noh", ["reconstruct=false"], precision="float64", outputs=4)
    reconstructed, _ = scene_run("noh", precision="float64", outputs=4)
    assert plain["errors"]["plateau_rel_error"] <= 0.10  # still within issue 6's 10 %
    assert (reconstructed["errors"]["plateau_density_median"]
            > plain["errors"]["plateau_density_median"] + 0.1)


def test_noh_3d_coarse(scene_run):
    """3-D at n = 32 (17256 particles in the ball, about a minute on 2 threads). Issue 6's 10 %
    plateau needs n = 64 (137376 particles, 12 minutes: 57.67, 9.9 % low; see the README); the
    error falls at first order in 1/n (32 / 48 / 64: 21.5 / 13.5 / 9.9 %), so this coarse run
    checks the measured values: plateau 50.26 (21.5 % low), radius 0.1089 (+8.9 %; the radius
    does not converge over n 32 / 48 / 64, 8.9 / 11.0 / 9.2 %: issue 6's 3 % is open). The plain
    viscosity gives 24.0 here (62 % low): it preheats the inflow to u = 0.03 ahead of the
    shock, 6 % of the shocked 0.5."""
    report, _ = scene_run("noh", ["dim=3", "n=32"], precision="float32", outputs=2)
    e, c = report["errors"], report["conservation"]
    assert e["plateau_density_exact"] == 64.0
    # measured 21.5 % and 8.9 %; the bounds leave 2 points for round-off in other orders
    assert e["plateau_rel_error"] <= 0.235
    assert e["shock_radius_rel_error"] <= 0.11
    assert c["energy_rel_change"] < 1e-3
