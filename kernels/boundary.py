"""Fixed wall particles: pressure extrapolated from the fluid (Adami, Hu & Adams 2012).

Adami et al. (2012), eq. 27, for a wall at rest:
    p_w = (sum_f p_f W_wf + g . sum_f rho_f (x_w - x_f) W_wf) / sum_f W_wf,
then rho_w from the inverse Tait equation and c_w = c0 (rho_w/rho0)^3. p_w is floored at zero
so that a wall never pulls fluid towards itself (no negative wall pressure at a free surface).
Wall particles keep their own velocity (zero) in the viscous and continuity terms. Launched over
the wall particles, which are stored after the fluid: particle ``offset + tid``.
"""

import functools

import warp as wp

from ..config import SmoothingKind
from .common import module_name, vector_type, water_struct
from .smoothing import smoothing


@functools.cache
def adami_wall_kernel(kind: SmoothingKind, dim: int, T):
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    w_fn = sm.w
    support = T(sm.support)
    Params = water_struct(T)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def adami_walls(
        offset: int,
        grid: wp.uint64,
        x: wp.array(dtype=V),
        h: wp.array(dtype=T),
        particle_kind: wp.array(dtype=wp.int32),
        params: Params,
        rho: wp.array(dtype=T),
        pressure: wp.array(dtype=T),
        sound_speed: wp.array(dtype=T),
    ):
        k = wp.tid() + offset
        xk = x[k]
        hk = h[k]
        radius = support * hk
        radius2 = radius * radius
        sum_w = T(0.0)
        sum_p = T(0.0)
        sum_rho_r = V(T(0.0), T(0.0), T(0.0))
        for f in wp.hash_grid_query(grid, xk, radius):
            if particle_kind[f] == 0:
                dx = xk - x[f]
                r2 = wp.dot(dx, dx)
                if r2 < radius2:
                    w = w_fn(wp.sqrt(r2), hk)
                    sum_w += w
                    sum_p += pressure[f] * w
                    sum_rho_r += dx * (rho[f] * w)
        p = T(0.0)
        if sum_w > T(0.0):
            p = wp.max((sum_p + wp.dot(params.gravity, sum_rho_r)) / sum_w, T(0.0))
        s = wp.pow(p / params.tait_b + T(1.0), T(1.0 / 7.0))
        pressure[k] = p
        rho[k] = params.rho0 * s
        sound_speed[k] = params.c0 * s * s * s

    return adami_walls
