"""The water scheme's kernels (weakly compressible SPH with a fixed, uniform h).

- Tait (Batchelor 1967; Monaghan 1994, eq. 3.4): P = B ((rho/rho0)^7 - 1), c = c0 (rho/rho0)^3,
  on the predicted density of the fluid.
- Walls (Adami, Hu & Adams 2012, eq. 27, a wall at rest): p_w = (sum_f p_f W_wf + g . sum_f
  rho_f (x_w - x_f) W_wf) / sum_f W_wf over the fluid neighbours, floored at zero (a wall never
  pulls fluid towards itself at a free surface), then rho_w from the inverse Tait equation and
  c_w = c0 (rho_w/rho0)^3. Walls keep their own velocity (zero) in the other kernels.
- Continuity with delta-SPH (:mod:`.terms`) over all neighbours, diffusion between fluid pairs.
- Forces: the symmetric pressure force and Monaghan's viscosity without beta (Monaghan 1994,
  eq. 2.6) over all neighbours, plus gravity.
The fluid is stored first and launched over [0, n_fluid), the walls after it.
"""

import functools

import warp as wp

from ...config import SmoothingKind
from ...kernels.common import module_name, vector_type
from ...kernels.loop import neighbour_loop
from ...kernels.smoothing import smoothing
from ...kernels.terms import shared_terms
from ...particles import particle_struct
from .particles import FIELDS
from .terms import water_terms


def water_particles(T):
    return particle_struct("WaterParticles", FIELDS, T)


@functools.cache
def water_struct(T):
    @wp.struct
    class WaterParams:
        rho0: T
        c0: T
        tait_b: T  # B = c0^2 rho0 / 7
        gravity: wp.types.vector(3, T)
        delta: T  # delta-SPH coefficient
        h: T  # the fixed smoothing length
        alpha: T  # Monaghan viscosity
        epsilon: T  # softening of mu_ij, 0.01

    return WaterParams


@functools.cache
def tait_kernel(T):
    Particles, Params = water_particles(T), water_struct(T)

    @wp.kernel(module=module_name(T), enable_backward=False)
    def tait(offset: int, p: Particles, params: Params):
        i = wp.tid() + offset
        s = p.rho_pred[i] / params.rho0
        s3 = s * s * s
        p.pressure[i] = params.tait_b * (s3 * s3 * s - T(1.0))
        p.sound_speed[i] = params.c0 * s3

    return tait


@functools.cache
def wall_kernel(kind: SmoothingKind, dim: int, T):
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    shape, norm = sm.f, sm.norm
    support = T(sm.support)
    Particles, Params = water_particles(T), water_struct(T)

    @wp.struct
    class WallSelf:
        w_norm: T  # sigma / h^d

    @wp.struct
    class WallSums:
        w: T
        p: T
        rho_r: V

    @wp.func
    def wall_pair(p: Particles, params: Params, me: WallSelf, f: int, dx: V, r2: T,
                  acc: WallSums) -> WallSums:
        if p.kind[f] == 0:
            w = me.w_norm * shape(wp.sqrt(r2) / params.h)
            acc.w += w
            acc.p += p.pressure[f] * w
            acc.rho_r += dx * (p.rho_pred[f] * w)
        return acc

    loop = neighbour_loop(wall_pair, Particles, Params, WallSelf, WallSums, T)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def adami_walls(offset: int, grid: wp.uint64, p: Particles, params: Params):
        k = wp.tid() + offset
        me = WallSelf()
        me.w_norm = norm(T(1.0) / params.h)
        sums = loop(grid, p, params, me, p.x[k], support * params.h, WallSums())
        pk = T(0.0)
        if sums.w > T(0.0):
            pk = wp.max((sums.p + wp.dot(params.gravity, sums.rho_r)) / sums.w, T(0.0))
        s = wp.pow(pk / params.tait_b + T(1.0), T(1.0 / 7.0))
        p.pressure[k] = pk
        p.rho_pred[k] = params.rho0 * s
        p.sound_speed[k] = params.c0 * s * s * s

    return adami_walls


@functools.cache
def continuity_kernel(kind: SmoothingKind, dim: int, T, diffusion: bool):
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    dshape, norm = sm.df, sm.norm
    support = T(sm.support)
    Particles, Params = water_particles(T), water_struct(T)
    water = water_terms(T)

    @wp.struct
    class ContinuitySelf:
        v: V
        rho: T
        dw_norm: T  # dW/dr = dw_norm f'(r / h)

    @wp.struct
    class ContinuitySums:
        rate: T
        diffusion: T

    @wp.func
    def continuity_pair(p: Particles, params: Params, me: ContinuitySelf, j: int, dx: V, r2: T,
                        acc: ContinuitySums) -> ContinuitySums:
        if r2 > T(0.0):
            r = wp.sqrt(r2)
            grad = dx * (me.dw_norm * dshape(r / params.h) / r)
            acc.rate += water.continuity(p.m[j], me.v - p.v_pred[j], grad)
            if wp.static(diffusion):
                if p.kind[j] == 0:
                    acc.diffusion += water.delta_sph(me.rho, p.rho_pred[j], p.m[j], dx, r, grad,
                                                     params.h, params.rho0, params.tait_b,
                                                     params.gravity)
        return acc

    loop = neighbour_loop(continuity_pair, Particles, Params, ContinuitySelf, ContinuitySums, T)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def continuity(offset: int, grid: wp.uint64, p: Particles, params: Params):
        i = wp.tid() + offset
        me = ContinuitySelf()
        me.v = p.v_pred[i]
        me.rho = p.rho_pred[i]
        me.dw_norm = norm(T(1.0) / params.h) / params.h
        sums = loop(grid, p, params, me, p.x[i], support * params.h, ContinuitySums())
        rate = sums.rate
        if wp.static(diffusion):
            rate += params.delta * params.h * params.c0 * sums.diffusion
        p.drho_dt[i] = rate

    return continuity


@functools.cache
def force_kernel(kind: SmoothingKind, dim: int, T):
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    dshape, norm = sm.df, sm.norm
    support = T(sm.support)
    zero = T(0.0)
    Particles, Params = water_particles(T), water_struct(T)
    shared, water = shared_terms(T), water_terms(T)

    @wp.struct
    class ForceSelf:
        v: V
        rho: T
        c: T
        a: T  # P_i / rho_i^2
        inv_h: T
        dw_norm: T  # dW/dr = dw_norm f'(r / h)

    @wp.func
    def force_pair(p: Particles, params: Params, me: ForceSelf, j: int, dx: V, r2: T,
                   acc: V) -> V:
        if r2 > zero:
            r = wp.sqrt(r2)
            rho_j = p.rho_pred[j]
            cj = p.sound_speed[j]
            a_j = p.pressure[j] / (rho_j * rho_j)
            dw = me.dw_norm * dshape(r * me.inv_h)
            vr = wp.dot(me.v - p.v_pred[j], dx)
            visc = zero
            if vr < zero:
                mu = shared.monaghan_mu(vr, r, params.h, params.epsilon)
                visc = shared.monaghan_viscosity(mu, me.c, cj, me.rho, rho_j, params.alpha, zero)
            s = water.symmetric_pressure(me.a, a_j, dw) + visc * dw
            acc = acc - dx * (p.m[j] * s / r)
        return acc

    loop = neighbour_loop(force_pair, Particles, Params, ForceSelf, V, T)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def water_forces(offset: int, grid: wp.uint64, p: Particles, params: Params):
        i = wp.tid() + offset
        me = ForceSelf()
        me.v = p.v_pred[i]
        me.rho = p.rho_pred[i]
        me.c = p.sound_speed[i]
        me.a = p.pressure[i] / (me.rho * me.rho)
        me.inv_h = T(1.0) / params.h
        me.dw_norm = norm(me.inv_h) * me.inv_h
        acc = loop(grid, p, params, me, p.x[i], support * params.h, V(zero, zero, zero))
        p.accel[i] = acc + params.gravity

    return water_forces
