"""Sod shock tube against the exact Riemann solution (Toro 2009, ch. 4)."""

import numpy as np
import pytest


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_sod_default_matches_exact_solution(scene_run, precision):
    report, _ = scene_run("shock-tube", precision=precision)
    e = report["errors"]
    # Issue target: L1(rho) <= 1.2e-2 dx-weighted over [-0.5, 0.5]; measured 3.4e-3 (the
    # kernel-smoothed exact profile alone is 2.5e-3-3.8e-3 at this resolution).
    assert e["l1_density"] <= 1.2e-2
    # star plateau: p* within 2 %, u* within 3 % (measured 0.08 % and 0.02 %)
    assert e["p_star_rel_error"] <= 0.02
    assert e["u_star_rel_error"] <= 0.03
    assert e["plateau_particles"] > 50
    assert report["conservation"]["mass_rel_change"] == 0.0
    # the energy equation is conservative: only time-integration error (measured 7e-6)
    assert report["conservation"]["energy_rel_change"] < 1e-4


def test_sod_momentum_conserved_to_round_off(scene_run):
    report, _ = scene_run("shock-tube", precision="float64")
    assert report["conservation"]["momentum_rel_error_max"] < 1e-12


def test_sod_converges_at_first_order(scene_run):
    """n_left 400 -> 1600: fitted order of L1(rho) in [0.6, 1.3] (first order is expected at
    shocks and contacts; measured 1.03)."""
    n = np.array([400, 800, 1600])
    l1 = np.array([scene_run("shock-tube", [f"n_left={k}"], precision="float64", outputs=1)[0]
                   ["errors"]["l1_density"] for k in n])
    order = -np.polyfit(np.log(n), np.log(l1), 1)[0]
    assert 0.6 <= order <= 1.3, (l1, order)
    assert np.all(np.diff(l1) < 0)
