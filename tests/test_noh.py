"""Noh (1987) implosion in 2-D and 3-D against its exact solution (an extreme, infinitely strong
shock), with the viscosity on reconstructed velocities (the scene's default)."""

import numpy as np
import pytest

from warpsph.scenes.noh import NohParams, setup


@pytest.mark.parametrize("dim,n,radius", [(2, 33, 0.5), (2, 100, 0.45), (3, 21, 0.5)])
def test_noh_lattice_is_symmetric_with_no_particle_at_the_centre(dim, n, radius):
    """An odd n used to put a particle on the centre, where -v0 x / |x| has no direction (it got
    a unit velocity along round-off's choice)."""
    initial = setup(NohParams(dim=dim, n=n, radius=radius)).initial
    r = np.linalg.norm(initial.x, axis=1)
    assert r.min() > 0.5 / n and r.max() < radius
    assert np.abs(initial.x.sum(axis=0)).max() < 1e-10  # mirror-symmetric about the centre
    np.testing.assert_allclose(initial.v, -initial.x / r[:, None], rtol=0, atol=1e-15)


def test_noh_2d(scene_run):
    """100 x 100 (float64; float32 runs at 200 x 200 below): issue 6's plateau criterion."""
    report, _ = scene_run("noh", precision="float64", outputs=4)
    e, c = report["errors"], report["conservation"]
    assert e["plateau_density_exact"] == 16.0
    # median density in 0.3 r_s < r < 0.8 r_s within 10 % of 16 at 100 x 100 (issue 6; measured
    # 15.24, 4.8 % low)
    assert e["plateau_rel_error"] <= 0.10
    assert e["plateau_particles"] > 1000
    # shock radius measured 0.1051 (+5.1 %): the front leads by 0.51 dx (see the next test), so
    # issue 6's 3 % needs r_s >= 17 dx; the bound guards the measured value at r_s = 10 dx
    assert e["shock_radius_rel_error"] <= 0.06
    assert c["energy_rel_change"] < 1e-3 and c["momentum_rel_error_max"] < 1e-12


def test_noh_2d_shock_radius_converges(scene_run):
    """200 x 200 (float32, 31428 particles, about 3.5 minutes on 2 threads): the shock radius
    within issue 6's 3 %, and first-order convergence against 100 x 100.

    The front leads t/3 by a fixed 0.5 dx once the shock has formed (0.50 / 0.49 / 0.54 / 0.51 dx
    at t = 0.10 / 0.15 / 0.25 / 0.30 at n 100; 0.51 dx at n 150, 0.52 at n 200), independent of
    eta (1.0-1.5), the smoothing function (cubic, quintic), alpha (0.5-2), the Courant factor
    (0.15-0.3), the lattice (square, hexagonal, rings of spacing dx/2) and of starting from the
    exact solution at t = 0.1 (the lead grows back from 0.13 to 0.5 dx). Gas shocked at r met
    the inflow density at r + 0.5 dx, so the plateau is 16 - 12 (0.5 dx) / r (measured within
    2 % in 0.05 < r < 0.1 at n 100 and 200; denser inside, shocked while the lead was still
    growing). The relative error is therefore 0.5 dx / r_s: halving dx halves it."""
    fine, _ = scene_run("noh", ["n=200"], precision="float32", outputs=2)
    coarse, _ = scene_run("noh", precision="float64", outputs=4)
    e, c = fine["errors"], fine["conservation"]
    # measured 0.1026 (+2.6 %); issue 6: shock positions within 3 %
    assert e["shock_radius_rel_error"] <= 0.03
    # measured 15.57 (2.7 % low)
    assert e["plateau_rel_error"] <= 0.10
    # first order: 5.1 % / 2.6 % = 1.98 measured; a second-order error would give 4 and an
    # error that does not fall with dx 1 (the bounds leave 15 % for the bins' noise)
    ratio = coarse["errors"]["shock_radius_rel_error"] / e["shock_radius_rel_error"]
    assert 1.7 <= ratio <= 2.3
    # momentum: round-off of the pair forces summed in float32 (measured 1.1e-9 at n 100)
    assert c["energy_rel_change"] < 1e-3 and c["momentum_rel_error_max"] < 1e-7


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
    error falls with 1/n (32 / 48 / 64 / 100: 21.5 / 13.6 / 9.9 / 4.2 %), so this coarse run
    checks the measured values: plateau 50.26 (21.5 % low), radius 0.1089 (+8.9 %). The radius
    stays at 8-11 % up to n 100 (8.1 %, an hour): the particles' entropies behind the shock
    scatter by a factor 4 at every n, the hot ones take extra volume and the front leads by a
    growing 0.3-0.8 dx, so issue 6's 3 % is not reached in 3-D. The plain viscosity gives 24.0
    here (62 % low): it preheats the inflow to u = 0.03 ahead of the shock, 6 % of the shocked
    0.5."""
    report, _ = scene_run("noh", ["dim=3", "n=32"], precision="float32", outputs=2)
    e, c = report["errors"], report["conservation"]
    assert e["plateau_density_exact"] == 64.0
    # measured 21.5 % and 8.9 %; the bounds leave 2 points for round-off in other orders
    assert e["plateau_rel_error"] <= 0.235
    assert e["shock_radius_rel_error"] <= 0.11
    assert c["energy_rel_change"] < 1e-3
