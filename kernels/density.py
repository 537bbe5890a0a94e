"""Summation density with the smoothing length adapted to a neighbour target, and grad-h terms.

Springel & Hernquist (2002), eqs. 5-6, and Price (2012), sec. 3.1: h_i solves
    rho_i(h_i) = sum_j m_j W(|x_i - x_j|, h_i) = m_i (eta / h_i)^d
by Newton-Raphson on f(h) = rho(h) - m (eta/h)^d, f'(h) = drho/dh + d m (eta/h)^d / h, with a
bounded step and a fixed-point fallback where f' <= 0. The pass that meets the tolerance gives
rho, the grad-h factor Omega_i = 1 + h_i / (d rho_i) sum_j m_j dW_ij/dh (Price 2012, eq. 31)
and, at the final h, the velocity gradient
    (dv^a/dx^b)_i = -1 / (Omega_i rho_i) sum_j m_j v_ij^a d_b W_ij(h_i)
(Price 2012, eq. 79 with the grad-h factor), with div v its trace and |curl v| the length of its
antisymmetric part (Monaghan 1992, eq. 4.5; the Balsara switch); the matrix itself feeds the
reconstructed viscosity of the force kernel.

The hash-grid query returns i itself: the self term m_i W(0, h_i) is part of rho_i, and it has
no gradient (r = 0 is skipped in the velocity derivatives).

Each pass also records, in ``h_reach[j]``, the largest h_i of any i whose support holds j, so the
force loop of j can find every i that sees it (r < support max(h_i, h_j)). The max is
order-independent, so the result is deterministic.
"""

import functools

import warp as wp

from ..config import SmoothingKind
from .common import matrix_type, module_name, vector_type, water_struct
from .smoothing import smoothing


@functools.cache
def density_struct(T):
    @wp.struct
    class DensityParams:
        eta: T  # h = eta (m / rho)^(1/d)
        tolerance: T  # relative change of h that counts as converged
        max_iterations: int

    return DensityParams


@functools.cache
def density_kernel(kind: SmoothingKind, dim: int, T, gradient: bool = False):
    """Kernel: adaptive-h summation density. Writes h, rho, omega, div_v, curl_v, h_reach,
    ``iterations`` (passes used, or -1 where the iteration did not converge) and, if
    ``gradient``, the velocity gradient grad_v (else div and curl are summed directly, and no
    grad_v array is needed)."""
    V = vector_type(T)
    M = matrix_type(T)
    sm = smoothing(kind, dim, T)
    shape, dshape, norm = sm.f, sm.df, sm.norm
    support = T(sm.support)
    d = T(float(dim))
    inv_d = T(1.0 / dim)
    Params = density_struct(T)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def summation_density(
        offset: int,
        grid: wp.uint64,
        x: wp.array(dtype=V),
        v: wp.array(dtype=V),
        m: wp.array(dtype=T),
        params: Params,
        h: wp.array(dtype=T),
        rho: wp.array(dtype=T),
        omega: wp.array(dtype=T),
        div_v: wp.array(dtype=T),
        curl_v: wp.array(dtype=T),
        grad_v: wp.array(dtype=M),
        h_reach: wp.array(dtype=T),
        iterations: wp.array(dtype=wp.int32),
    ):
        i = wp.tid() + offset
        xi = x[i]
        vi = v[i]
        mi = m[i]
        hi = h[i]
        rho_i = T(0.0)
        drho_dh = T(0.0)
        div = T(0.0)
        curl = V(T(0.0), T(0.0), T(0.0))
        grad = M()
        used = int(-1)
        for it in range(params.max_iterations):
            # sums of m_j f(q), m_j (d f + q f') and -m_j f'/r v_ij x_ij^T (or its trace and
            # antisymmetric part): the factors sigma/h^d and 1/h are applied once, after the loop
            sum_f = T(0.0)
            sum_dh = T(0.0)
            div = T(0.0)
            curl = V(T(0.0), T(0.0), T(0.0))
            grad = M()
            inv_h = T(1.0) / hi
            radius = support * hi
            radius2 = radius * radius
            for j in wp.hash_grid_query(grid, xi, radius):
                dx = xi - x[j]
                r2 = wp.dot(dx, dx)
                if r2 < radius2:  # no square root for the candidates outside the support
                    r = wp.sqrt(r2)
                    q = r * inv_h
                    fq = shape(q)
                    dfq = dshape(q)
                    mj = m[j]
                    sum_f += mj * fq
                    sum_dh += mj * (d * fq + q * dfq)
                    wp.atomic_max(h_reach, j, hi)
                    if r > T(0.0):
                        g = mj * dfq / r
                        dv = vi - v[j]
                        if wp.static(gradient):
                            grad -= g * wp.outer(dv, dx)
                        else:
                            div -= g * wp.dot(dv, dx)
                            curl += g * wp.cross(dv, dx)
            w_norm = norm(inv_h)
            rho_i = w_norm * sum_f
            drho_dh = -w_norm * inv_h * sum_dh
            div = div * (w_norm * inv_h)
            curl = curl * (w_norm * inv_h)
            grad = grad * (w_norm * inv_h)
            rho_h = mi * wp.pow(params.eta / hi, d)
            f = rho_i - rho_h
            fp = drho_dh + d * rho_h / hi
            h_new = params.eta * wp.pow(mi / rho_i, inv_d)
            if fp > T(0.0):
                h_new = hi - f / fp
            h_new = wp.clamp(h_new, T(0.8) * hi, T(1.25) * hi)
            if wp.abs(h_new - hi) <= params.tolerance * hi:
                used = it + 1
                break
            hi = h_new
        om = T(1.0) + hi / (d * rho_i) * drho_dh
        h[i] = hi
        rho[i] = rho_i
        omega[i] = om
        if wp.static(gradient):
            grad = grad / (om * rho_i)
            grad_v[i] = grad
            div_v[i] = wp.trace(grad)
            curl_v[i] = wp.length(V(grad[2, 1] - grad[1, 2], grad[0, 2] - grad[2, 0],
                                    grad[1, 0] - grad[0, 1]))
        else:
            div_v[i] = div / (om * rho_i)
            curl_v[i] = wp.length(curl) / (om * rho_i)
        iterations[i] = used

    return summation_density


@functools.cache
def continuity_kernel(kind: SmoothingKind, dim: int, T, diffusion: bool):
    """Kernel: D rho_i / Dt = sum_j m_j v_ij . grad_i W_ij (Monaghan 1992, eq. 3.4), plus, if
    ``diffusion``, the delta-SPH term of Molteni & Colagrossi (2009), eq. 8, with the
    hydrostatic correction of Fourtakas et al. (2019), eq. 9, between fluid particles:
        delta h c0 sum_j 2 (rho_j - rho_i - rho^H_ji) x_ji . grad_i W_ij / (r^2 + 0.01 h^2) m_j/rho_j,
        rho^H_ji = rho0 ((1 + rho0 g . x_ji / B)^(1/7) - 1).
    Fixed, uniform h. Launched over the fluid particles (stored first)."""
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    dw_dr = sm.dw_dr
    support = T(sm.support)
    Params = water_struct(T)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def continuity(
        offset: int,
        grid: wp.uint64,
        x: wp.array(dtype=V),
        v: wp.array(dtype=V),
        m: wp.array(dtype=T),
        h: wp.array(dtype=T),
        rho: wp.array(dtype=T),
        particle_kind: wp.array(dtype=wp.int32),
        params: Params,
        drho_dt: wp.array(dtype=T),
    ):
        i = wp.tid() + offset
        xi = x[i]
        vi = v[i]
        hi = h[i]
        rho_i = rho[i]
        radius = support * hi
        radius2 = radius * radius
        rate = T(0.0)
        diff = T(0.0)
        for j in wp.hash_grid_query(grid, xi, radius):
            dx = xi - x[j]
            r2 = wp.dot(dx, dx)
            if r2 < radius2 and r2 > T(0.0):
                r = wp.sqrt(r2)
                grad = dx * (dw_dr(r, hi) / r)
                rate += m[j] * wp.dot(vi - v[j], grad)
                if wp.static(diffusion):
                    if particle_kind[j] == 0:
                        rho_j = rho[j]
                        rho_h = params.rho0 * (wp.pow(
                            T(1.0) + params.rho0 * wp.dot(params.gravity, -dx) / params.tait_b,
                            T(1.0 / 7.0)) - T(1.0))
                        diff += T(2.0) * (rho_j - rho_i - rho_h) * wp.dot(-dx, grad) / (
                            r * r + T(0.01) * hi * hi) * m[j] / rho_j
        if wp.static(diffusion):
            rate += params.delta * hi * params.c0 * diff
        drho_dt[i] = rate

    return continuity
