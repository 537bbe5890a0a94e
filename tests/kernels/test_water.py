"""Kernels of the weakly compressible scheme against NumPy: Tait EOS, continuity with
delta-SPH, Adami wall pressure, gravity."""

import numpy as np
import pytest

from warpsph.config import Precision, SmoothingKind
from warpsph.scheme import WeaklyCompressiblePhysics
from warpsph.stages import AdamiWalls, BuildNeighbourGrid, ContinuityDensity, Gravity, TaitEOS
from warpsph.state import InitialConditions, Model, State

from . import reference

C0, RHO0 = 20.0, 1000.0


def water(dim, delta=0.1, c0=C0):
    g = np.zeros(3)
    g[dim - 1] = -9.81
    return WeaklyCompressiblePhysics(dim=dim, smoothing=SmoothingKind.WENDLAND_C2, rho0=RHO0, c0=c0,
                                     gravity=tuple(g), alpha=0.02, delta=delta, cfl=0.25,
                                     force_factor=0.25)


def water_state(dim, seed=0):
    """Disordered fluid above a floor of wall particles, random velocities and densities."""
    rng = np.random.default_rng(seed)
    dx = 0.1
    n_side = 8
    axes = [np.arange(n_side) * dx] * dim
    fluid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    fluid += rng.uniform(-0.2, 0.2, fluid.shape) * dx
    fluid[:, dim - 1] += 0.5 * dx
    floor_axes = [np.arange(-3, n_side + 3) * dx] * (dim - 1) + [np.array([-0.5, -1.5, -2.5]) * dx]
    walls = np.stack(np.meshgrid(*floor_axes, indexing="ij"), -1).reshape(-1, dim)
    x = np.zeros((len(fluid) + len(walls), 3))
    x[:len(fluid), :dim] = fluid
    x[len(fluid):, :dim] = walls
    n, n_fluid = len(x), len(fluid)
    kind = np.r_[np.zeros(n_fluid, np.int32), np.ones(len(walls), np.int32)]
    v = np.zeros((n, 3))
    v[:n_fluid, :dim] = rng.normal(size=(n_fluid, dim))
    rho = np.full(n, RHO0)
    rho[:n_fluid] *= rng.uniform(0.99, 1.02, n_fluid)
    ic = InitialConditions(x=x, v=v, u=np.zeros(n), m=np.full(n, RHO0 * dx**dim),
                           h=np.full(n, 1.3 * dx), kind=kind, rho=rho)
    model = Model(dim, n, Precision.FLOAT64, "cpu", n_fluid=n_fluid)
    state = State.from_initial(model, ic)
    grid = BuildNeighbourGrid(model, SmoothingKind.WENDLAND_C2)
    grid(state)
    return model, state, grid, ic


@pytest.mark.parametrize("dim", [2, 3])
def test_tait_and_adami_walls_match_numpy(dim):
    model, state, grid, ic = water_state(dim, seed=dim)
    ph = water(dim)
    TaitEOS(model, ph)(state)
    s = ic.rho[:model.n_fluid] / RHO0
    p_fluid = C0**2 * RHO0 / 7 * (s**7 - 1)
    # P = B (s^7 - 1) cancels near s = 1: absolute round-off of order 1e-15 B
    np.testing.assert_allclose(state.pressure.numpy()[:model.n_fluid], p_fluid, rtol=1e-12,
                               atol=1e-13 * C0**2 * RHO0)
    np.testing.assert_allclose(state.sound_speed.numpy()[:model.n_fluid], C0 * s**3, rtol=1e-12)
    AdamiWalls(model, ph, grid)(state)
    p = np.r_[p_fluid, np.zeros(model.n - model.n_fluid)]
    pw, rw, cw = reference.adami_walls(ic.x, ic.h, ic.kind, ic.rho, p, C0, RHO0, np.array(ph.gravity), dim)
    walls = slice(model.n_fluid, None)
    assert (pw[walls] > 0).sum() > 10  # walls under the fluid carry pressure
    np.testing.assert_allclose(state.pressure.numpy()[walls], pw[walls], rtol=1e-10, atol=1e-9)
    # p_w agrees to summation-order round-off (1e-10); rho_w and c_w = c0 (rho_w/rho0)^3 go
    # through wp.pow, which agrees with NumPy's to about 1e-9 in float64
    np.testing.assert_allclose(state.rho_pred.numpy()[walls], rw[walls], rtol=1e-8)
    np.testing.assert_allclose(state.sound_speed.numpy()[walls], cw[walls], rtol=1e-8)


@pytest.mark.parametrize("delta", [0.0, 0.1])
def test_continuity_with_delta_sph_matches_numpy(delta):
    model, state, grid, ic = water_state(2, seed=4)
    ph = water(2, delta=delta)
    ContinuityDensity(model, ph, grid)(state)
    expected = reference.continuity(ic.x, ic.v, ic.m, ic.h, ic.rho, ic.kind, C0, RHO0,
                                    np.array(ph.gravity), delta, 2)
    got = state.drho_dt.numpy()[:model.n_fluid]
    # rho^H goes through wp.pow (about 1e-9 relative against NumPy in float64)
    np.testing.assert_allclose(got, expected[:model.n_fluid], rtol=1e-8,
                               atol=1e-10 * np.abs(expected).max())


def test_delta_sph_leaves_the_hydrostatic_profile_alone():
    """Fourtakas et al. (2019): with rho(z) hydrostatic and no motion, the diffusion vanishes up
    to the difference between rho^H_ji and the exact rho_j - rho_i, second order in
    rho0 g H / B (1.7e-3 here, with c0 = 200): under 1 % of the uncorrected term."""
    model, state, grid, ic = water_state(2, seed=5)
    c0 = 200.0
    ph = water(2, c0=c0)
    b = c0**2 * RHO0 / 7
    z = ic.x[:, 1]
    rho = RHO0 * (1 + RHO0 * 9.81 * (1.0 - z) / b) ** (1 / 7)
    state.rho_pred.assign(rho)
    state.v_pred.zero_()
    ContinuityDensity(model, ph, grid)(state)
    corrected = np.abs(state.drho_dt.numpy()[:model.n_fluid]).max()
    plain = np.abs(reference.continuity(ic.x, np.zeros_like(ic.v), ic.m, ic.h, rho, ic.kind, c0,
                                        RHO0, np.zeros(3), 0.1, 2)[:model.n_fluid]).max()
    assert plain > 1.0
    assert corrected < 1e-2 * plain


def test_gravity_adds_g_to_fluid_only():
    model, state, grid, ic = water_state(2)
    state.accel.zero_()
    Gravity(model, (0.0, -9.81, 0.0))(state)
    a = state.accel.numpy()
    np.testing.assert_array_equal(a[:model.n_fluid], np.tile([0.0, -9.81, 0.0], (model.n_fluid, 1)))
    assert not a[model.n_fluid:].any()
