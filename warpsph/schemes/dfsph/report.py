"""The DFSPH scheme's part of the step report (warpsph.kernels.reduce): the fixed h, the
potential energy -sum m g . x (incompressible: no elastic energy); the time step over the
fluid, the smallest of the flow's Courant condition dfsph_cfl dx / max |v| (Bender & Koschier
2017, sec. 5; SPlisHSPlasH's cflFactor 0.5 on 0.4 diameters), the largest step dt_max, the
acceleration criterion force_factor sqrt(h / max |a|) of the non-pressure acceleration and the
viscous 0.125 h^2 / nu: criterion 0, 1, 2 or 3."""

import functools

import warp as wp

from ...kernels.reduce import Totals
from ..water.report import fold_fixed_h
from .kernels import dfsph_particles

CRITERIA = ("cfl", "dt_max", "force", "viscous")


@wp.struct
class DFSPHReportParams:
    h: wp.float64  # the fixed h, as the run's precision holds it
    dx: wp.float64
    cfl: wp.float64
    dt_max: wp.float64
    force_factor: wp.float64
    dt_viscous: wp.float64  # 0.125 h^2 / nu (inf without viscosity)
    gravity: wp.vec3d


@functools.cache
def report_functions(T):
    Particles = dfsph_particles(T)

    @wp.func
    def fold(p: Particles, params: DFSPHReportParams, i: int, w: wp.float64,
             acc: Totals) -> Totals:
        return fold_fixed_h(acc, w, params.h, wp.float64(p.m[i]), wp.vec3d(p.x[i]),
                            wp.vec3d(p.accel[i]), wp.vec3d(p.v[i]), params.gravity)

    @wp.func
    def time_step(tot: Totals, params: DFSPHReportParams) -> wp.vec2d:
        dt = params.dt_max
        code = wp.float64(1.0)
        dt_flow = params.cfl * params.dx / tot.criteria[2]
        if wp.isfinite(dt_flow) and dt_flow < dt:
            dt = dt_flow
            code = wp.float64(0.0)
        dt_force = params.force_factor * wp.sqrt(tot.criteria[1])
        if wp.isfinite(dt_force) and dt_force < dt:
            dt = dt_force
            code = wp.float64(2.0)
        if params.dt_viscous < dt:
            dt = params.dt_viscous
            code = wp.float64(3.0)
        return wp.vec2d(dt, code)

    return fold, time_step, Particles, DFSPHReportParams


def report_params(physics, h: float) -> DFSPHReportParams:
    p = DFSPHReportParams()
    nu = physics.nu
    p.h, p.dx, p.cfl, p.dt_max = h, physics.dx, physics.dfsph_cfl, physics.dt_max
    p.force_factor = physics.force_factor
    p.dt_viscous = 0.125 * h * h / nu if nu > 0 else float("inf")
    p.gravity = wp.vec3d(*physics.gravity)
    return p
