"""Force, viscosity and energy equation against NumPy; pairwise antisymmetry; drift and kick."""

import numpy as np
import pytest

from warpsph.config import Precision, SmoothingKind
from warpsph.integrator import Leapfrog, TimeStepControl
from warpsph.stages import BuildNeighbourGrid, GasForces
from warpsph.state import InitialConditions, Model, State

from . import reference
from .test_density import disordered_particles, physics


def force_state(dim, n, seed, precision=Precision.FLOAT64, equal_mass=False, balsara=False):
    x, v, m, h = disordered_particles(n, dim, seed)
    if equal_mass:
        m = np.full(n, 1.0 / n)
    rng = np.random.default_rng(seed + 100)
    model = Model(dim, n, precision, "cpu")
    state = State.from_initial(model, InitialConditions(x, v, np.ones(n), m, h))
    fields = dict(rho=rng.uniform(0.5, 2.0, n), omega=rng.uniform(0.8, 1.2, n),
                  pressure=rng.uniform(0.1, 1.0, n), sound_speed=rng.uniform(0.5, 1.5, n),
                  div_v=rng.normal(size=n), curl_v=rng.uniform(0, 1, n))
    for name, values in fields.items():
        getattr(state, name).assign(values.astype(model.numpy_dtype))
    _, r = reference.pair_geometry(x)
    state.h_reach.assign(np.where(r < 2 * h[:, None], h[:, None], 0).max(axis=0).astype(model.numpy_dtype))
    grid = BuildNeighbourGrid(model, SmoothingKind.CUBIC_SPLINE)
    grid(state)
    ph = physics(dim)
    if balsara:
        ph = type(ph)(**{**ph.__dict__, "balsara": True})
    GasForces(model, ph, grid)(state)
    return state, dict(x=x, v=v, m=m, h=h, **fields)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_forces_match_brute_force(dim):
    state, f = force_state(dim, 150, seed=dim)
    acc, du, vsig = reference.gas_forces(f["x"], f["v"], f["m"], f["h"], f["rho"], f["omega"],
                                         f["pressure"], f["sound_speed"], 1.0, 2.0, dim)
    scale = np.abs(acc).max()
    np.testing.assert_allclose(state.accel.numpy(), acc, rtol=1e-10, atol=1e-12 * scale)
    np.testing.assert_allclose(state.du_dt.numpy(), du, rtol=1e-10, atol=1e-12 * np.abs(du).max())
    np.testing.assert_allclose(state.v_signal.numpy(), vsig, rtol=1e-12)


def test_balsara_switch_matches_brute_force():
    state, f = force_state(3, 150, seed=5, balsara=True)
    acc, du, _ = reference.gas_forces(f["x"], f["v"], f["m"], f["h"], f["rho"], f["omega"],
                                      f["pressure"], f["sound_speed"], 1.0, 2.0, 3,
                                      div=f["div_v"], curl=f["curl_v"])
    plain, _ = force_state(3, 150, seed=5)
    assert not np.allclose(plain.accel.numpy(), acc)  # the switch matters on these inputs
    np.testing.assert_allclose(state.accel.numpy(), acc, rtol=1e-10, atol=1e-12 * np.abs(acc).max())
    np.testing.assert_allclose(state.du_dt.numpy(), du, rtol=1e-10, atol=1e-12 * np.abs(du).max())


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_pair_forces_cancel_to_round_off(dim):
    """Equal masses: total momentum change sum_i m a_i vanishes to float64 round-off."""
    state, f = force_state(dim, 300, seed=20 + dim, equal_mass=True)
    ma = f["m"][:, None] * state.accel.numpy()
    assert np.abs(ma.sum(axis=0)).max() <= 1e-14 * np.abs(ma).sum()


def test_two_particle_forces_are_exactly_opposite():
    model = Model(3, 2, Precision.FLOAT64, "cpu")
    x = np.array([[0.0, 0.0, 0.0], [0.13, -0.07, 0.05]])
    v = np.array([[0.3, 0.1, 0.0], [-0.2, 0.0, 0.4]])
    state = State.from_initial(model, InitialConditions(x, v, np.ones(2), np.full(2, 0.01),
                                                        np.array([0.1, 0.14])))
    for name, values in dict(rho=[1.0, 1.3], omega=[0.9, 1.1], pressure=[0.4, 0.9],
                             sound_speed=[1.0, 1.2], h_reach=[0.14, 0.14]).items():
        getattr(state, name).assign(np.array(values))
    grid = BuildNeighbourGrid(model, SmoothingKind.CUBIC_SPLINE)
    grid(state)
    GasForces(model, physics(3), grid)(state)
    a = state.accel.numpy()
    assert np.any(a != 0)
    np.testing.assert_array_equal(a[0], -a[1])


def test_drift_predict_kick_are_exact():
    n = 5
    model = Model(3, n, Precision.FLOAT64, "cpu")
    rng = np.random.default_rng(0)
    x, v, a = rng.normal(size=(3, n, 3))
    u, du = rng.uniform(1, 2, n), rng.normal(size=n)
    state = State.from_initial(model, InitialConditions(x, v, u, np.ones(n), np.ones(n)))
    state.accel.assign(a)
    state.du_dt.assign(du)
    lf = Leapfrog(model, TimeStepControl())
    dt = 0.125
    lf.drift(state, dt)
    np.testing.assert_array_equal(state.x.numpy(), x + v * dt)
    lf.predict(state, dt)
    np.testing.assert_array_equal(state.v_pred.numpy(), v + a * dt)
    np.testing.assert_array_equal(state.u_pred.numpy(), u + du * dt)
    lf.kick(state, dt)
    np.testing.assert_array_equal(state.v.numpy(), v + a * dt)
    np.testing.assert_array_equal(state.u.numpy(), u + du * dt)


def test_time_step_picks_the_smallest_criterion():
    n = 4
    model = Model(1, n, Precision.FLOAT64, "cpu")
    state = State.from_initial(model, InitialConditions(np.zeros((n, 3)), np.zeros((n, 3)),
                                                        np.ones(n), np.ones(n), np.full(n, 0.01)))
    state.v_signal.assign(np.array([1.0, 2.0, 1.0, 1.0]))
    control = TimeStepControl(cfl=0.3, force_factor=0.25)
    dt, limiter = control(state)  # zero acceleration: the Courant condition
    assert limiter == "cfl" and dt == pytest.approx(0.3 * 0.01 / 2.0)
    state.accel.assign(np.array([[0, 0, 0], [1e3, 0, 0], [0, 0, 0], [0, 0, 0]], dtype=float))
    dt, limiter = control(state)
    assert limiter == "force" and dt == pytest.approx(0.25 * np.sqrt(0.01 / 1e3))
