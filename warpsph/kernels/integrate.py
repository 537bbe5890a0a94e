"""Drift, prediction and kick of the kick-drift-kick / drift-kick-drift leapfrog.

Springel (2005), sec. 4, DKD form: x_{n+1/2} = x_n + dt/2 v_n, with v and u predicted to the
half step for the force evaluation (v_n + dt/2 a_{n-1/2}, u_n + dt/2 (du/dt)_{n-1/2});
v_{n+1} = v_n + dt a_{n+1/2}, u_{n+1} = u_n + dt (du/dt)_{n+1/2}; x_{n+1} = x_{n+1/2} + dt/2 v_{n+1}.

The step lives on the device: every kernel reads its time step from the array ``dt`` (see
:data:`STEPS`), which the time-step kernel of the step report writes, so no step needs a value
from the host.
"""

import functools

import warp as wp

from .common import module_name, vector_type

#: entries of the time-step array: the full step, its half, and zero (a refresh's prediction)
STEPS = {"full": 0, "half": 1, "zero": 2}


@functools.cache
def integrate_kernels(T):
    """The (drift, predict, kick) kernels over scalar type T."""
    V = vector_type(T)
    mod = module_name(T)

    @wp.kernel(module=mod, enable_backward=False)
    def drift(offset: int, v: wp.array(dtype=V), dt: wp.array(dtype=T), k: int,
              x: wp.array(dtype=V)):
        i = wp.tid() + offset
        x[i] = x[i] + v[i] * dt[k]

    @wp.kernel(module=mod, enable_backward=False)
    def predict(offset: int, v: wp.array(dtype=V), a: wp.array(dtype=V), u: wp.array(dtype=T),
                du_dt: wp.array(dtype=T), dt: wp.array(dtype=T), k: int,
                v_pred: wp.array(dtype=V), u_pred: wp.array(dtype=T)):
        i = wp.tid() + offset
        h = dt[k]
        v_pred[i] = v[i] + a[i] * h
        u_pred[i] = u[i] + du_dt[i] * h

    @wp.kernel(module=mod, enable_backward=False)
    def kick(offset: int, a: wp.array(dtype=V), du_dt: wp.array(dtype=T), dt: wp.array(dtype=T),
             k: int, v: wp.array(dtype=V), u: wp.array(dtype=T)):
        i = wp.tid() + offset
        h = dt[k]
        v[i] = v[i] + a[i] * h
        u[i] = u[i] + du_dt[i] * h

    return drift, predict, kick
