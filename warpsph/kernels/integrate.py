"""Drift, prediction and kick of the kick-drift-kick / drift-kick-drift leapfrog.

Springel (2005), sec. 4, DKD form: x_{n+1/2} = x_n + dt/2 v_n, with v and u predicted to the
half step for the force evaluation (v_n + dt/2 a_{n-1/2}, u_n + dt/2 (du/dt)_{n-1/2});
v_{n+1} = v_n + dt a_{n+1/2}, u_{n+1} = u_n + dt (du/dt)_{n+1/2}; x_{n+1} = x_{n+1/2} + dt/2 v_{n+1}.
"""

import functools

import warp as wp

from .common import module_name, vector_type


@functools.cache
def integrate_kernels(T):
    """The (drift, predict, kick) kernels over scalar type T."""
    V = vector_type(T)
    mod = module_name(T)

    @wp.kernel(module=mod, enable_backward=False)
    def drift(offset: int, v: wp.array(dtype=V), dt: T, x: wp.array(dtype=V)):
        i = wp.tid() + offset
        x[i] = x[i] + v[i] * dt

    @wp.kernel(module=mod, enable_backward=False)
    def predict(offset: int, v: wp.array(dtype=V), a: wp.array(dtype=V), u: wp.array(dtype=T),
                du_dt: wp.array(dtype=T), dt: T,
                v_pred: wp.array(dtype=V), u_pred: wp.array(dtype=T)):
        i = wp.tid() + offset
        v_pred[i] = v[i] + a[i] * dt
        u_pred[i] = u[i] + du_dt[i] * dt

    @wp.kernel(module=mod, enable_backward=False)
    def kick(offset: int, a: wp.array(dtype=V), du_dt: wp.array(dtype=T), dt: T,
             v: wp.array(dtype=V), u: wp.array(dtype=T)):
        i = wp.tid() + offset
        v[i] = v[i] + a[i] * dt
        u[i] = u[i] + du_dt[i] * dt

    return drift, predict, kick
