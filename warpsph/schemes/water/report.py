"""The water scheme's part of the step report (warpsph.kernels.reduce): the fixed h, the
elastic energy sum m e(rho) with de = P/rho^2 drho, e = B/rho0 (((rho/rho0)^6 - 1)/6 +
rho0/rho - 1), the potential energy -sum m g . x; the time step over the fluid, the smallest of
the Courant condition cfl h / (c0 + max |v|), the acceleration criterion force_factor
sqrt(min h / |a|) (Monaghan 1992, sec. 10.3) and the viscous 0.125 h^2 / nu with
nu = alpha h c0 / (2 (d + 2)) (Monaghan 2005, eq. 4.7): criterion 0, 1 or 2."""


import functools

import warp as wp

from ...kernels.reduce import Totals
from .kernels import water_particles

CRITERIA = ("cfl", "force", "viscous")


@wp.struct
class WaterReportParams:
    h: wp.float64  # the fixed h, as the run's precision holds it
    c0: wp.float64
    cfl: wp.float64
    force_factor: wp.float64
    dt_viscous: wp.float64  # 0.125 h^2 / nu (inf without viscosity)
    rho0: wp.float64
    tait_b: wp.float64
    gravity: wp.vec3d


@wp.func
def fold_fixed_h(acc: Totals, w: wp.float64, h: wp.float64, m: wp.float64, x: wp.vec3d,
                 a: wp.vec3d, v: wp.vec3d, gravity: wp.vec3d) -> Totals:
    """One water particle's potential energy -m g . x, the fixed h's range and sum, and the
    time step's h / |a| and |v| (both water schemes' folds)."""
    acc.potential -= w * m * wp.dot(gravity, x)
    acc.h_min = wp.min(acc.h_min, h)
    acc.h_max = wp.max(acc.h_max, h)
    acc.h_sum += w * h
    acc.criteria[1] = wp.min(acc.criteria[1], h / wp.length(a))
    acc.criteria[2] = wp.max(acc.criteria[2], wp.length(v))
    return acc


@functools.cache
def report_functions(T):
    Particles = water_particles(T)

    @wp.func
    def fold(p: Particles, params: WaterReportParams, i: int, w: wp.float64,
             acc: Totals) -> Totals:
        h = params.h
        m = wp.float64(p.m[i])
        s = wp.float64(p.rho[i]) / params.rho0
        s3 = s * s * s
        e = params.tait_b / params.rho0 * ((s3 * s3 - wp.float64(1.0)) / wp.float64(6.0)
                                           + wp.float64(1.0) / s - wp.float64(1.0))
        acc.internal += w * m * e
        return fold_fixed_h(acc, w, h, m, wp.vec3d(p.x[i]), wp.vec3d(p.accel[i]),
                            wp.vec3d(p.v[i]), params.gravity)

    @wp.func
    def time_step(tot: Totals, params: WaterReportParams) -> wp.vec2d:
        dt = params.cfl * params.h / (params.c0 + tot.criteria[2])
        code = wp.float64(0.0)
        dt_force = params.force_factor * wp.sqrt(tot.criteria[1])
        if wp.isfinite(dt_force) and (dt_force < dt or not wp.isfinite(dt)):
            dt = dt_force
            code = wp.float64(1.0)
        if wp.isfinite(params.dt_viscous) and (params.dt_viscous < dt or not wp.isfinite(dt)):
            dt = params.dt_viscous
            code = wp.float64(2.0)
        return wp.vec2d(dt, code)

    return fold, time_step, Particles, WaterReportParams


def report_params(physics, h: float) -> WaterReportParams:
    p = WaterReportParams()
    nu = physics.alpha * h * physics.c0 / (2 * (physics.dim + 2))
    p.h, p.c0, p.cfl, p.force_factor = h, physics.c0, physics.cfl, physics.force_factor
    p.dt_viscous = 0.125 * h * h / nu if nu > 0 else float("inf")
    p.rho0, p.tait_b = physics.rho0, physics.tait_b
    p.gravity = wp.vec3d(*physics.gravity)
    return p
