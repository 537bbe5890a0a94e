"""Kernels of the incompressible scheme (DFSPH) against NumPy: the summation density and the
stiffness factor alpha_i, the density rate, the iteration's stiffness b_i and the velocity
correction, the laminar viscosity; and a solve that cannot converge stops with its message."""

import numpy as np
import pytest

from warpsph.config import Precision, PressureSolver
from warpsph.errors import SimulationError
from warpsph.particles import InitialConditions, Model

from ..device import DEVICE
from . import reference
from .test_water import DX, RHO0, water

DT = 1.0e-3


def dfsph_state(dim, seed=0, **changes):
    """The DFSPH scheme on disordered fluid above a floor of wall particles, random velocities,
    the densities, factors and pair table computed (float64)."""
    rng = np.random.default_rng(seed)
    n_side = 7
    axes = [np.arange(n_side) * DX] * dim
    fluid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    fluid += rng.uniform(-0.2, 0.2, fluid.shape) * DX
    fluid[:, dim - 1] += 0.5 * DX
    floor = [np.arange(-3, n_side + 3) * DX] * (dim - 1) + [np.array([-0.5, -1.5]) * DX]
    walls = np.stack(np.meshgrid(*floor, indexing="ij"), -1).reshape(-1, dim)
    n_fluid, n = len(fluid), len(fluid) + len(walls)
    x = np.zeros((n, 3))
    x[:n_fluid, :dim], x[n_fluid:, :dim] = fluid, walls
    kind = np.r_[np.zeros(n_fluid, np.int32), np.ones(len(walls), np.int32)]
    v = np.zeros((n, 3))
    v[:n_fluid, :dim] = rng.normal(size=(n_fluid, dim))
    physics = water(dim, solver=PressureSolver.DFSPH, **changes)
    m = np.full(n, RHO0 * DX**dim) * rng.uniform(0.95, 1.05, n)
    ic = InitialConditions(x=x, v=v, m=m, h=np.full(n, physics.h), kind=kind,
                           rho=np.full(n, RHO0))
    model = Model(dim, n, Precision.FLOAT64, DEVICE, n_fluid=n_fluid)
    scheme = physics.scheme(model)
    state = scheme.allocate(ic)
    scheme.leapfrog.dt.assign(np.array([DT, DT / 2, 0.0]))
    scheme.densities(state)
    return model, scheme, state, ic


def gradients(ic, h, dim):
    """grad_i W_ij (zero for i = j) and W_ij of every pair (Wendland C2)."""
    dx, r = reference.pair_geometry(ic.x)
    w, dwdr = reference.wendland_c2(r, h, dim)
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = np.where(r[..., None] > 0, dx * (dwdr / r)[..., None], 0.0)
    return w, grad


@pytest.mark.parametrize("dim", [2, 3])
def test_density_and_stiffness_factor_match_numpy(dim):
    model, scheme, state, ic = dfsph_state(dim, seed=dim)
    nf = model.n_fluid
    w, grad = gradients(ic, scheme.physics.h, dim)
    rho = (ic.m[None, :] * w).sum(axis=1)[:nf]
    mg = ic.m[None, :, None] * grad
    fluid = (ic.kind == 0)[None, :, None]
    g_fluid, g_walls = (mg * fluid).sum(axis=1), (mg * ~fluid).sum(axis=1)
    # a wall mirrors the fluid particle's stiffness: twice its share in the correction
    squares = (np.einsum("ia,ia->i", g_fluid + 2 * g_walls, g_fluid + g_walls)
               + ((mg * fluid) ** 2).sum(axis=(1, 2)))
    np.testing.assert_allclose(state.wall_grad.numpy()[:nf], g_walls[:nf], rtol=1e-11,
                               atol=1e-12 * np.abs(g_walls).max())
    np.testing.assert_allclose(state.rho.numpy()[:nf], rho, rtol=1e-12)
    np.testing.assert_allclose(state.alpha.numpy()[:nf], 1.0 / squares[:nf], rtol=1e-11)
    support = 2 * scheme.physics.h
    _, r = reference.pair_geometry(ic.x)
    np.testing.assert_array_equal(state.neighbours.numpy()[:nf],
                                  ((r > 0) & (r < support)).sum(axis=1)[:nf])


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("constant_density", [0, 1])
def test_rate_stiffness_and_correction_match_numpy(dim, constant_density):
    model, scheme, state, ic = dfsph_state(dim, seed=10 + dim)
    nf, k = model.n_fluid, scheme.k
    w, grad = gradients(ic, scheme.physics.h, dim)
    q = scheme.table.arguments(state, state.v)
    model.launch(k["rate"], nf, [q, scheme.params, scheme.leapfrog.dt, constant_density])
    v = ic.v
    rate = np.einsum("j,ija,ija->i", ic.m, v[:, None, :] - v[None, :, :], grad)[:nf]
    np.testing.assert_allclose(state.drho_dt.numpy()[:nf], rate, rtol=1e-10,
                               atol=1e-12 * np.abs(rate).max())
    rho, alpha = state.rho.numpy()[:nf], state.alpha.numpy()[:nf]
    omega = scheme.physics.jacobi_relaxation
    if constant_density:
        b = omega * np.maximum(rho + DT * rate - RHO0, 0) * alpha / DT**2
    else:
        growth = np.where(state.neighbours.numpy()[:nf] >= scheme.params.min_neighbours,
                          np.maximum(rate, 0), 0)
        b = omega * growth * alpha / DT
    assert (b > 0).sum() > 5 and (b == 0).sum() > 5  # both branches of the clamp
    np.testing.assert_allclose(state.b.numpy()[:nf], b, rtol=1e-9, atol=1e-12 * b.max())
    b_all = np.r_[b, np.zeros(model.n - nf)]
    kappa = state.pressure_term
    kappa.zero_()
    model.launch(k["correct"], nf, [q, scheme.leapfrog.dt, kappa])
    # a wall mirrors b_i: 2 b_i
    fluid = ic.kind == 0
    pair_b = np.where(fluid[None, :], b_all[:, None] + b_all[None, :], 2 * b_all[:, None])
    push = np.einsum("j,ija,ij->ia", ic.m, grad, pair_b)[:nf]
    np.testing.assert_allclose(state.v.numpy()[:nf], v[:nf] - DT * push, rtol=1e-10,
                               atol=1e-12 * np.abs(v).max())
    np.testing.assert_allclose(kappa.numpy()[:nf], b, rtol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_viscosity_matches_numpy(dim):
    model, scheme, state, ic = dfsph_state(dim, seed=20 + dim)
    nf, ph = model.n_fluid, scheme.physics
    model.launch(scheme.k["viscosity"], nf, [scheme.table.struct, state, scheme.params])
    w, grad = gradients(ic, ph.h, dim)
    dx, r = reference.pair_geometry(ic.x)
    rho = np.r_[state.rho.numpy()[:nf], np.full(model.n - nf, RHO0)]
    vr = np.einsum("ija,ija->ij", ic.v[:, None, :] - ic.v[None, :, :], dx)
    term = 2 * (dim + 2) * ph.nu * (ic.m / rho)[None, :] * vr / (r**2 + 0.01 * ph.h**2)
    a = np.einsum("ij,ija->ia", term, grad)[:nf] + np.array(ph.gravity)
    np.testing.assert_allclose(state.accel.numpy()[:nf], a, rtol=1e-10,
                               atol=1e-12 * np.abs(a).max())


def test_a_solve_that_cannot_converge_stops_with_its_message():
    model, scheme, state, ic = dfsph_state(2, seed=3, max_iterations=2, density_error=1e-6)
    with pytest.raises(SimulationError, match=r"density solver did not converge: mean error "
                                              r".* after 2 iterations"):
        scheme.constant_density(state, state.v, state.pressure_term)
