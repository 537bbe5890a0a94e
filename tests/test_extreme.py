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
