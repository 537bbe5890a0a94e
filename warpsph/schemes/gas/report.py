"""The gas scheme's part of the step report (warpsph.kernels.reduce): h, u and the internal
energy sum m u; the time step dt = min(cfl min h / v_sig, force_factor sqrt(min h / |a|))
(Courant with the viscous signal velocity, Monaghan 1997; acceleration, Monaghan 1992,
sec. 10.3), criterion 0 (cfl) or 1 (force)."""


import functools

import warp as wp

from ...kernels.reduce import Totals
from .kernels import gas_particles

CRITERIA = ("cfl", "force")


@wp.struct
class GasReportParams:
    cfl: wp.float64
    force_factor: wp.float64


@functools.cache
def report_functions(T):
    Particles = gas_particles(T)

    @wp.func
    def fold(p: Particles, params: GasReportParams, i: int, w: wp.float64, acc: Totals) -> Totals:
        h = wp.float64(p.h[i])
        u = wp.float64(p.u[i])
        acc.h_min = wp.min(acc.h_min, h)
        acc.h_max = wp.max(acc.h_max, h)
        acc.h_sum += w * h
        acc.u_min = wp.min(acc.u_min, u)
        acc.internal += w * wp.float64(p.m[i]) * u
        acc.finite *= int(wp.isfinite(h)) * int(wp.isfinite(u))
        a = wp.length(wp.vec3d(p.accel[i]))
        acc.criteria[0] = wp.min(acc.criteria[0], h / wp.float64(p.v_signal[i]))
        acc.criteria[1] = wp.min(acc.criteria[1], h / a)
        return acc

    @wp.func
    def time_step(tot: Totals, params: GasReportParams) -> wp.vec2d:
        dt_cfl = params.cfl * tot.criteria[0]
        dt_force = params.force_factor * wp.sqrt(tot.criteria[1])
        if wp.isfinite(dt_force) and (dt_force < dt_cfl or not wp.isfinite(dt_cfl)):
            return wp.vec2d(dt_force, wp.float64(1.0))
        return wp.vec2d(dt_cfl, wp.float64(0.0))

    return fold, time_step, Particles, GasReportParams


def report_params(physics) -> GasReportParams:
    p = GasReportParams()
    p.cfl, p.force_factor = physics.cfl, physics.force_factor
    return p
