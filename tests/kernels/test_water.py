"""Kernels of the weakly compressible scheme against NumPy: Tait EOS, continuity with
delta-SPH, Adami wall pressure, gravity."""

import numpy as np
import pytest
import warp as wp

from warpsph.config import Precision, SmoothingKind
from warpsph.particles import InitialConditions, Model
from warpsph.schemes.water import WaterPhysics
from warpsph.step_report import StepReport

from ..device import DEVICE
from . import reference
from .test_forces import time_step

C0, RHO0, G, DX = 20.0, 1000.0, 9.81, 0.1


def water(dim, c0=C0, **changes):
    """Water with c0 given (c0 = c0_factor sqrt(2 g H) at H = 1); ``changes`` replace fields."""
    values = dict(smoothing=SmoothingKind.WENDLAND_C2, eta=1.3, alpha=0.02, delta=0.1,
                  c0_factor=c0 / np.sqrt(2 * G), cfl=0.25, force_factor=0.25, rho0=RHO0, g=G)
    return WaterPhysics(dim=dim, height=1.0, dx=DX, **{**values, **changes})


def water_state(dim, seed=0, drop=0.0, **physics_changes):
    """The water scheme on disordered fluid above a floor of wall particles, random velocities
    and densities, the grid built; the fluid's lowest row ``drop`` dx closer to the floor."""
    rng = np.random.default_rng(seed)
    dx = DX
    n_side = 8
    axes = [np.arange(n_side) * dx] * dim
    fluid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    fluid += rng.uniform(-0.2, 0.2, fluid.shape) * dx
    fluid[:, dim - 1] += 0.5 * dx - drop * dx * (fluid[:, dim - 1] < 0.5 * dx)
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
    physics = water(dim, **physics_changes)
    ic = InitialConditions(x=x, v=v, m=np.full(n, RHO0 * dx**dim), h=np.full(n, physics.h),
                           kind=kind, rho=rho)
    model = Model(dim, n, Precision.FLOAT64, DEVICE, n_fluid=n_fluid)
    scheme = physics.scheme(model)
    state = scheme.allocate(ic)
    scheme.stage("neighbours")(state)
    return model, scheme, state, ic


@pytest.mark.parametrize("dim", [2, 3])
def test_tait_and_adami_walls_match_numpy(dim):
    model, scheme, state, ic = water_state(dim, seed=dim)
    ph = scheme.physics
    assert ph.c0 == pytest.approx(C0, rel=1e-14)
    scheme.stage("eos")(state)
    s = ic.rho[:model.n_fluid] / RHO0
    p_fluid = C0**2 * RHO0 / 7 * (s**7 - 1)
    # P = B (s^7 - 1) cancels near s = 1: absolute round-off of order 1e-15 B
    np.testing.assert_allclose(state.pressure.numpy()[:model.n_fluid], p_fluid, rtol=1e-12,
                               atol=1e-13 * C0**2 * RHO0)
    np.testing.assert_allclose(state.sound_speed.numpy()[:model.n_fluid], C0 * s**3, rtol=1e-12)
    scheme.stage("walls")(state)
    p = np.r_[p_fluid, np.zeros(model.n - model.n_fluid)]
    pw, rw, cw = reference.adami_walls(ic.x, ic.h, ic.kind, ic.rho, p, C0, RHO0, np.array(ph.gravity), dim)
    walls = slice(model.n_fluid, None)
    assert (pw[walls] > 0).sum() > 10  # walls under the fluid carry pressure
    np.testing.assert_allclose(state.pressure.numpy()[walls], pw[walls], rtol=1e-10, atol=1e-9)
    # p_w agrees to summation-order round-off (1e-10); rho_w and c_w = c0 (rho_w/rho0)^3 go
    # through wp.pow, which agrees with NumPy's to about 1e-9 in float64
    np.testing.assert_allclose(state.rho_pred.numpy()[walls], rw[walls], rtol=1e-8)
    np.testing.assert_allclose(state.sound_speed.numpy()[walls], cw[walls], rtol=1e-8)


@pytest.mark.parametrize("delta,c0", [(0.0, C0), (0.1, C0), (0.1, 10 * C0)])
def test_continuity_with_delta_sph_matches_numpy(delta, c0):
    """At c0 = 20 the hydrostatic correction's argument may leave its series' range (the pass
    takes pow where it does), at c0 = 200 it cannot (the series alone, as in the main job)."""
    model, scheme, state, ic = water_state(2, seed=4, delta=delta, c0=c0)
    ph = scheme.physics
    bound = RHO0 * G * 2.0 * ph.h / ph.tait_b  # |rho0 g . x_ji / B| below it: r < 2 h
    assert ph.hydrostatic_series(np.float64) == (bound < 1e-3) == (c0 > C0)
    scheme.stage("fluid")(state)
    expected = reference.continuity(ic.x, ic.v, ic.m, ic.h, ic.rho, ic.kind, c0, RHO0,
                                    np.array(ph.gravity), delta, 2)
    got = state.drho_dt.numpy()[:model.n_fluid]
    # rho^H goes through wp.pow (about 1e-9 relative against NumPy in float64)
    np.testing.assert_allclose(got, expected[:model.n_fluid], rtol=1e-8,
                               atol=1e-10 * np.abs(expected).max())


def test_delta_sph_leaves_the_hydrostatic_profile_alone():
    """Fourtakas et al. (2019): with rho(z) hydrostatic and no motion, the diffusion vanishes up
    to the difference between rho^H_ji and the exact rho_j - rho_i, second order in
    rho0 g H / B (1.7e-3 here, with c0 = 200): under 1 % of the uncorrected term."""
    c0 = 200.0
    model, scheme, state, ic = water_state(2, seed=5, c0=c0)
    b = c0**2 * RHO0 / 7
    z = ic.x[:, 1]
    rho = RHO0 * (1 + RHO0 * 9.81 * (1.0 - z) / b) ** (1 / 7)
    state.rho_pred.assign(rho)
    state.v_pred.zero_()
    scheme.stage("fluid")(state)
    corrected = np.abs(state.drho_dt.numpy()[:model.n_fluid]).max()
    plain = np.abs(reference.continuity(ic.x, np.zeros_like(ic.v), ic.m, ic.h, rho, ic.kind, c0,
                                        RHO0, np.zeros(3), 0.1, 2)[:model.n_fluid]).max()
    assert plain > 1.0
    assert corrected < 1e-2 * plain


def test_water_forces_match_numpy_and_add_gravity():
    """Symmetric pressure force, Monaghan viscosity (no beta) and g, against the O(N^2) sums."""
    model, scheme, state, ic = water_state(2, seed=6, alpha=0.5)
    for stage in ("eos", "walls", "fluid"):
        scheme.stage(stage)(state)
    rho, p, c = (getattr(state, f).numpy() for f in ("rho_pred", "pressure", "sound_speed"))
    # a wall particle fills its cell m / rho0 at the density of its pressure
    m = np.where(ic.kind == 0, ic.m, ic.m * rho / RHO0)
    assert np.abs(m / ic.m - 1).max() > 1e-4  # the walls carry pressure: it matters
    expected = reference.water_forces(ic.x, ic.v, m, ic.h, rho, p, c, 0.5, 2) + np.array(
        scheme.physics.gravity)
    got = state.accel.numpy()[:model.n_fluid]
    viscous = reference.water_forces(ic.x, ic.v, m, ic.h, rho, p, c, 0.5, 2) - \
        reference.water_forces(ic.x, ic.v, m, ic.h, rho, p, c, 0.0, 2)
    assert np.abs(viscous[:model.n_fluid]).max() > 1e-3 * np.abs(expected).max()  # it matters
    np.testing.assert_allclose(got, expected[:model.n_fluid], rtol=1e-10,
                               atol=1e-12 * np.abs(expected).max())
    assert not state.accel.numpy()[model.n_fluid:].any()  # walls do not move


@pytest.mark.parametrize("swept", [False, True])
@pytest.mark.parametrize("precision", [Precision.FLOAT32, Precision.FLOAT64])
def test_no_penetration_matches_numpy(precision, swept):
    """The walls' no-penetration condition (warpsph.kernels.solids) against NumPy: a tank's
    floor and two walls meeting in a concave corner and a box standing in it (2-D boxes in
    three components, the third unbounded), fluid around them in random positions and
    velocities: the velocity towards each surface closer than the contact distance removed
    (``swept``: that a drift of dt would bring closer along the normal)."""
    import warp as wp

    from warpsph.geometry import Box
    from warpsph.kernels.common import scalar_type
    from warpsph.kernels.solids import UNBOUNDED, no_penetration_kernel, solid_boxes

    rng = np.random.default_rng(11)
    boxes = [Box((-0.3, -0.3), (2.3, 0.0)), Box((-0.3, 0.0), (0.0, 1.0)),
             Box((2.0, 0.0), (2.3, 1.0)), Box((1.0, 0.0), (1.2, 0.3))]
    n, contact = 4000, 0.05
    x = np.zeros((n, 3))
    x[:, :2] = rng.uniform([-0.1, -0.1], [2.1, 0.5], (n, 2))
    v = np.zeros((n, 3))
    v[:, :2] = rng.normal(size=(n, 2))
    dtype = np.float32 if precision is Precision.FLOAT32 else np.float64
    x, v = x.astype(dtype), v.astype(dtype)
    T = scalar_type(precision)
    V = wp.types.vector(3, T)
    device_boxes, count = solid_boxes(boxes, DEVICE)
    xs = wp.array(x, dtype=V, device=DEVICE)
    vs = wp.array(v, dtype=V, device=DEVICE)
    inputs = [0, xs, device_boxes, count, contact, vs]
    dt = 0.0
    if swept:  # what a drift of dt would bring within the contact distance
        dt = 0.125  # (|v| ~ 1: over twice the contact distance)
        inputs.append(wp.array([dt, dt / 2, 0.0], dtype=T, device=DEVICE))
    wp.launch(no_penetration_kernel(T, swept), n, inputs=inputs, device=DEVICE)
    bounds = [(np.r_[b.lower, -UNBOUNDED], np.r_[b.upper, UNBOUNDED]) for b in boxes]
    expected = reference.no_penetration(x.astype(np.float64), v.astype(np.float64), bounds,
                                        contact, dt)
    got = vs.numpy()
    changed = np.any(expected != v, axis=1)
    assert 200 < changed.sum() < n - 200  # many constrained, most free
    corner = np.all((x[:, :2] > 0) & (x[:, :2] < contact) & (v[:, :2] < 0), axis=1)
    assert corner.any() and not got[corner, :2].any()  # both faces of the corner hold
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * np.finfo(dtype).eps)
    speed = np.linalg.norm(got, axis=1)  # a projection: never faster
    assert np.all(speed <= np.linalg.norm(v, axis=1) * (1 + 4 * np.finfo(dtype).eps))


@pytest.mark.parametrize("dim", [2, 3])
def test_pressure_probes_match_numpy(dim):
    """Pressure probes (warpsph.probes.PressureAt) against NumPy: the fluid's pressure carried
    to the point as the walls' is, from all the fluid within the support (zero normal) or from
    the fluid on the side of a wall's normal; NaN where no fluid reaches."""
    model, scheme, state, ic = water_state(dim, seed=9)
    for stage in ("eos", "walls"):
        scheme.stage(stage)(state)
    rho, p = state.rho_pred.numpy(), state.pressure.numpy()
    up = np.eye(3)[dim - 1]
    points = np.array([[0.31, 0.42, 0.27], [0.40, 0.0, 0.0], [0.40, 0.55, 0.0], [5.0, 5.0, 5.0]])
    points[:, dim:] = 0.0
    points[1, dim - 1] = 0.0  # on the floor's surface: the fluid above it
    points[2, 0] = 0.35  # on a plane x = 0.35 inside the fluid: the fluid on its +x side
    normals = np.zeros((4, 3))
    normals[1] = up
    normals[2, 0] = 1.0
    V = model.vector
    values = wp.zeros(8, dtype=wp.float64, device=DEVICE)
    scheme.point_probes(state, wp.array(points, dtype=V, device=DEVICE),
                        wp.array(normals, dtype=V, device=DEVICE), values)
    got = values.numpy()[:4]
    g = np.array(scheme.physics.gravity)
    expected = reference.pressure_at(points, normals, ic.x, ic.h, ic.kind, rho, p, g, dim)
    all_fluid = reference.pressure_at(points, np.zeros((4, 3)), ic.x, ic.h, ic.kind, rho, p, g,
                                      dim)
    assert np.isnan(got[3]) and np.isfinite(got[:3]).all()
    assert abs(all_fluid[2] - expected[2]) > 1.0  # the side taken matters there
    np.testing.assert_allclose(got[:3], expected[:3], rtol=1e-10)


def test_water_time_step_criteria():
    """Courant on c0 + max |v|, acceleration sqrt(h/|a|) and the viscous 0.125 h^2 / nu with
    nu = alpha h c0 / (2 (d + 2)) (Monaghan 2005, eq. 4.7), each where it is the smallest."""
    model, scheme, state, ic = water_state(2, seed=7, alpha=0.02)
    h, c0, n = scheme.h, scheme.physics.c0, model.n_fluid
    v = np.zeros((model.n, 3))
    v[:n, 0] = 3.0
    state.v.assign(v)
    state.accel.zero_()
    dt, limiter = time_step(scheme, state)
    assert limiter == "cfl" and dt == pytest.approx(0.25 * h / (c0 + 3.0), rel=1e-12)
    accel = np.zeros((model.n, 3))
    accel[5, 1] = 1e6
    state.accel.assign(accel)
    dt, limiter = time_step(scheme, state)
    assert limiter == "force" and dt == pytest.approx(0.25 * np.sqrt(h / 1e6), rel=1e-12)
    # with cfl 2 and alpha 1, the viscous 0.125 h^2 / nu = h / c0 is the tighter one
    _, viscous, state, _ = water_state(2, seed=7, alpha=1.0, cfl=2.0)
    state.accel.zero_()
    nu = 1.0 * h * c0 / (2 * (2 + 2))
    dt, limiter = time_step(viscous, state)
    assert limiter == "viscous" and dt == pytest.approx(0.125 * h * h / nu, rel=1e-12)


def test_tait_energies_integrate_the_pressure_work():
    """The step report's elastic energy is sum m e(rho) with e(rho) = int_rho0^rho P/rho'^2
    drho' (checked by quadrature) and its potential energy -sum m g . x, over the fluid only."""
    model, scheme, state, ic = water_state(2, seed=8)
    report = StepReport(scheme)
    report.set_clock(0.0, 1e300)
    report.reduce(state)
    summary = report.read()
    n = model.n_fluid
    b = scheme.physics.tait_b
    expected = 0.0
    for mass, rho in zip(ic.m[:n], ic.rho[:n]):
        r = np.linspace(RHO0, rho, 2001)
        f = b * ((r / RHO0) ** 7 - 1) / r**2
        expected += mass * np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(r))
    assert summary.internal_energy == pytest.approx(expected, rel=1e-6) and expected > 0
    g = np.array(scheme.physics.gravity)
    assert summary.potential_energy == pytest.approx(-np.sum(ic.m[:n] * (ic.x[:n] @ g)),
                                                     rel=1e-14)


@pytest.mark.parametrize("precision", [Precision.FLOAT32, Precision.FLOAT64])
def test_seventh_root_series_is_exact_to_the_precision(precision):
    """The hydrostatic correction's (1 + x)^(1/7) - 1 and (1 - x)^(1/7) - 1 (both particles of a
    pair) against the exact values: the series (small x, its odd and even parts shared) within
    4 roundings of the result; pow beyond, within 4 roundings of 1 (it subtracts 1 from a number
    near 1: the cancellation the series avoids); the series alone equal to the pair's function
    where it applies."""
    import warp as wp

    from warpsph.kernels.common import scalar_type
    from warpsph.schemes.water.terms import SERIES_LIMIT, water_terms

    T = scalar_type(precision)
    terms = water_terms(T)
    pair, series_only = terms.seventh_root_pair, terms.seventh_root_series
    V2 = wp.types.vector(2, T)

    @wp.kernel(module="unique", enable_backward=False)
    def evaluate(x: wp.array(dtype=T), out: wp.array(dtype=V2), alone: wp.array(dtype=V2)):
        i = wp.tid()
        out[i] = pair(x[i])
        alone[i] = series_only(x[i])

    x = np.concatenate([-np.logspace(-9, -0.5, 300), np.logspace(-9, -0.5, 300)])
    dtype = np.float32 if precision is Precision.FLOAT32 else np.float64
    xs = wp.array(x.astype(dtype), dtype=T, device=DEVICE)
    out = wp.zeros(len(x), dtype=V2, device=DEVICE)
    alone = wp.zeros(len(x), dtype=V2, device=DEVICE)
    wp.launch(evaluate, len(x), inputs=[xs, out, alone], device=DEVICE)
    x64 = x.astype(dtype).astype(np.float64)
    exact = np.stack([np.expm1(np.log1p(x64) / 7.0), np.expm1(np.log1p(-x64) / 7.0)], axis=1)
    eps = np.finfo(dtype).eps
    series = np.abs(x.astype(dtype)) < dtype(SERIES_LIMIT[np.dtype(dtype).itemsize])
    assert series.sum() > 400 and (~series).sum() > 20
    got = out.numpy()
    np.testing.assert_allclose(got[series], exact[series], rtol=4 * eps, atol=0)
    np.testing.assert_allclose(got[~series], exact[~series], rtol=0, atol=4 * eps)
    np.testing.assert_array_equal(alone.numpy()[series], got[series])
