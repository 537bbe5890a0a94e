"""Stiff shock tubes through the shock-tube parameters (Toro 2009, table 4.1), both precisions."""

import pytest

STRONG_BLAST = ["p_l=1000", "p_r=0.01", "rho_r=1", "t_end=0.012"]  # Toro test 3: ratio 1e5
DOUBLE_RAREFACTION = ["v_l=-2", "v_r=2", "p_l=0.4", "p_r=0.4", "rho_r=1", "t_end=0.15"]  # test 2


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_strong_blast_pressure_ratio_1e5(scene_run, precision):
    report, _ = scene_run("shock-tube", STRONG_BLAST, precision=precision, outputs=2)
    e = report["errors"]
    # shock position within 3 % of its travel (measured 0.03 %), plateau within 10 % (1e-5)
    assert e["shock_position_rel_error"] <= 0.03
    assert e["p_star_rel_error"] <= 0.10 and e["u_star_rel_error"] <= 0.10
    assert e["l1_density"] <= 2e-2  # measured 7.4e-3
    assert report["conservation"]["energy_rel_change"] < 1e-3


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_near_vacuum_double_rarefaction(scene_run, precision):
    """Star pressure 0.0019 (p drops 200-fold): it runs without a guard tripping (u stays
    positive, h finite) and matches the exact profiles (measured L1 rho 2.1e-3, u 7e-3)."""
    report, _ = scene_run("shock-tube", DOUBLE_RAREFACTION, precision=precision, outputs=2)
    e = report["errors"]
    assert e["l1_density"] <= 1e-2 and e["l1_velocity"] <= 3e-2 and e["l1_pressure"] <= 1e-2


SINGLE_PARTICLE = ["dim=2", "n=51", "t_end=0.1", "single_particle=true", "p0=1e-8"]


def test_single_particle_sedov_has_the_required_contrast():
    from warpsph.config import apply_overrides
    from warpsph.scene import load_scene

    scene = load_scene("sedov")
    u = scene.setup(apply_overrides(scene.defaults(), SINGLE_PARTICLE)).initial.u
    assert (u > 1e-6).sum() == 1 and u.max() / u.min() > 1e10  # 1.7e11


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_sedov_with_the_energy_in_one_particle(scene_run, precision):
    """Energy contrast 1.7e11 between one particle and the rest: the Courant condition on the
    signal velocity holds it without tuning; radius within 3 % (measured 0.2 %), energy 4e-4."""
    report, _ = scene_run("sedov", SINGLE_PARTICLE, precision=precision, outputs=2)
    e = report["errors"]
    assert e["shock_radius_rel_error"] <= 0.03
    assert 1.8 <= e["peak_density"] <= 4.6  # a single-particle start overshoots 4 (measured 4.3)
    assert report["conservation"]["energy_rel_change"] <= 1e-3


def test_stiff_dam_break_past_the_impact(scene_run):
    """c0 = 40 sqrt(g H) (c0_factor 28.3), run to T = 8, well past the impact on the far wall
    (T ~ 3.1; the run-up reaches z = 4 m, so the walls are 5 m high here): the time-step criteria
    hold it without tuning, density within 3 % (measured 984.7-1014.9), the total energy never
    grows, and no fluid particle passes the first layer of wall particles (dx/2 behind the
    inner face; when the returning wave hits the left wall at T ~ 8 a particle centre comes to
    0.35 dx/2 beyond the face)."""
    from .test_dam_break import assert_no_leaks

    report, out = scene_run("dam-break", ["dx=0.04", "c0_factor=28.3", "t_end=1.81",
                                          "tank_height=5"], outputs=8)
    e, c = report["errors"], report["conservation"]
    assert e["T_final"] >= 8.0
    assert 970.0 <= c["rho_min_run"] and c["rho_max_run"] <= 1030.0
    assert c["energy_rel_growth_max"] <= 1e-5
    assert e["front_rel_error_max_aligned"] <= 0.10
    assert_no_leaks(out, (4.0, None), 2, slack=0.5 * 0.04)
