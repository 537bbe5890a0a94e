"""The DFSPH kernels: divergence-free SPH (Bender & Koschier 2015; 2017, sec. 4), with a fixed,
uniform h and fixed wall particles.

Every pass is a gather over the fluid (stored first, launched over [0, n_fluid)); a wall
particle j counts with its mass m_j = rho0 V_j / S (its lattice cell's volume; S the lattice
sum) at rest, and mirrors the fluid particle's pressure (p_w = p_i, rho_w = rho_i: Akinci et
al. 2012). With grad W_ij = grad_i W(x_i - x_j, h), G_f and G_w the sums of m_j grad W_ij over
the fluid and the wall neighbours:

- density and stiffness factor (the density pass, through the neighbour loop over cells, which
  also writes the step's pair table: each fluid neighbour f and m_f grad W_if, and G_w):
  rho_i = sum_j m_j W_ij (itself included), alpha_i = 1 / ((G_f + 2 G_w) . (G_f + G_w) +
  sum_f |m_f grad W_if|^2) (2017, eq. 9, written for kappa = P / rho^2 and the mirrored walls:
  b_i alone changes rho_i by -dt^2 b_i / alpha_i; 0 where the sum vanishes: a lone particle);
- non-pressure acceleration: gravity and the laminar viscosity of Monaghan (2005, eq. 4.7
  with the pair term of eq. 4.6), 2 (d + 2) nu sum_j (m_j / rho_j) (v_ij . x_ij) / (r^2 +
  0.01 h^2) grad W_ij over the fluid's table and, where ``wall_viscosity``, the walls (at
  rest, rho0) through a matrix the density pass summed, linear in v_i;
- the density rate D rho_i / Dt = sum_f m_f (v_i - v_f) . grad W_if + v_i . G_w and, from it,
  the iteration's stiffness: the divergence solver's b_i = omega max(D rho_i / Dt, 0) alpha_i /
  dt (zero where fewer than ``min_neighbours``: a free surface), the density solver's
  b_i = omega max(rho_i + dt D rho_i / Dt - rho0, 0) alpha_i / dt^2 (eq. 12 and 16; omega the
  Jacobi relaxation);
- the correction of the velocities (eq. 13): v_i -= dt (sum_f m_f (b_i + b_f) grad W_if +
  2 b_i G_w).
The solvers' iterations read the pair table, not the neighbour loop: their pair terms are a dot
product and a scaled vector of its gradients (SPlisHSPlasH precomputes V_j grad W_ij likewise).
"""

import functools

import warp as wp

from ...config import SmoothingKind
from ...kernels.common import is_ghost, module_name, vector_maps, vector_type
from ...kernels.loop import Neighbours, neighbour_loop
from ...kernels.smoothing import smoothing
from ...particles import particle_struct
from .particles import FIELDS


def dfsph_particles(T):
    return particle_struct("DFSPHParticles", FIELDS, T)


@functools.cache
def dfsph_struct(T):
    @wp.struct
    class DFSPHParams:
        rho0: T
        h: T
        viscosity: T  # 2 (d + 2) nu
        eps_h2: T  # 0.01 h^2
        gravity: wp.types.vector(3, T)
        wall_viscosity: int  # 1: the viscosity acts between fluid and walls too
        min_neighbours: int  # fewer: the divergence solver leaves the particle alone
        relaxation: T  # the Jacobi iteration's step, a share of its b_i

    return DFSPHParams


def dfsph_module(T, dim: int, kind: SmoothingKind) -> str:
    return module_name(T, dim, kind) + "_dfsph"


@functools.cache
def dfsph_kernels(kind: SmoothingKind, dim: int, T):
    """The scheme's kernels, by name: ``density`` (over the cells the pair table bins),
    ``viscosity`` (over the table's rows), ``predict``, ``rate``, ``correct``, ``warm``,
    ``mean_error``, ``pressure``, ``adopt``; and ``Table``, their view of the pair table
    (warpsph.schemes.dfsph.rows)."""
    V = vector_type(T)
    M = wp.types.matrix((3, 3), T)
    maps = vector_maps(T, dim)
    W, narrow, widen = maps.vector, maps.narrow, maps.widen
    sm = smoothing(kind, dim, T)
    f, df, norm = sm.f, sm.df, sm.norm
    support = T(sm.support)
    zero = T(0.0)
    Particles, Params = dfsph_particles(T), dfsph_struct(T)
    module = dfsph_module(T, dim, kind)

    @wp.struct
    class Me:
        v: V
        inv_h: T
        w_norm: T  # W = w_norm f(r / h)
        dw_norm: T  # dW/dr = dw_norm f'(r / h)

    @wp.func
    def me_of(params: Params, v: V) -> Me:
        me = Me()
        me.v = v
        me.inv_h = T(1.0) / params.h
        me.w_norm = norm(me.inv_h)
        me.dw_norm = me.w_norm * me.inv_h
        return me

    @wp.func
    def gradient(me: Me, dx: V, r2: T) -> V:
        """grad_i W_ij."""
        r = wp.sqrt(r2)
        return dx * (me.dw_norm * df(r * me.inv_h) / r)

    # -- density, stiffness factor and the pair table ----------------------------------------
    @wp.struct
    class Table:
        p: Particles
        v: wp.array(dtype=V)  # the velocities a pass reads (and the solvers correct)
        index: wp.array(dtype=wp.int32)  # the rows (warpsph.schemes.dfsph.rows)
        grad: wp.array(dtype=W)  # m_j grad W_ij
        count: wp.array(dtype=wp.int32)
        room: int
        overflow: wp.array(dtype=wp.int32)  # set where a row outgrew its room

    @wp.struct
    class DensitySums:
        rho: T
        fluid: V  # sum_f m_f grad W_if
        walls: V  # sum_w m_w grad W_iw
        grad2: T  # sum_f |m_f grad W_if|^2
        friction: M  # sum_w m_w grad W_iw x_iw^T / (rho0 (r^2 + 0.01 h^2))
        n_walls: int
        k: int  # the row's next entry
        end: int  # the end of the row's room

    @wp.func
    def filling_position(q: Table, j: int) -> V:
        return q.p.x[j]

    @wp.func
    def density_pair(q: Table, params: Params, me: Me, j: int, dx: V, r2: T,
                     acc: DensitySums) -> DensitySums:
        m = q.p.m[j]
        acc.rho += m * me.w_norm * f(wp.sqrt(r2) * me.inv_h)
        if r2 > zero:
            g = gradient(me, dx, r2) * m
            if q.p.kind[j] == 0:
                acc.fluid += g
                acc.grad2 += wp.dot(g, g)
                if acc.k < acc.end:
                    q.index[acc.k] = j
                    q.grad[acc.k] = narrow(g)
                acc.k += 1
            else:
                acc.walls += g
                acc.n_walls += 1
                acc.friction += wp.outer(g, dx) * (T(1.0) / (params.rho0 * (r2 + params.eps_h2)))
        return acc

    density_loop = neighbour_loop(density_pair, Table, Params, Me, DensitySums, T, "cells",
                                  filling_position)

    @wp.kernel(module=module, enable_backward=False)
    def density(offset: int, nb: Neighbours, q: Table, params: Params):
        """rho_i, alpha_i, the walls' sums and row i of the pair table."""
        i = wp.tid() + offset
        p = q.p
        if is_ghost(p.owned, i):
            return
        me = me_of(params, p.v[i])
        acc = DensitySums()
        acc.k = i * q.room
        acc.end = acc.k + q.room
        s = density_loop(nb, q, params, me, i, p.x[i], support * params.h, acc)
        p.rho[i] = s.rho
        p.rho_pred[i] = s.rho
        count = s.k - i * q.room
        p.neighbours[i] = count + s.n_walls
        if count > q.room:
            q.overflow[0] = 1
            count = q.room
        q.count[i] = count
        p.wall_grad[i] = s.walls
        p.wall_friction[i] = s.friction
        squares = wp.dot(s.fluid + s.walls * T(2.0), s.fluid + s.walls) + s.grad2
        scale = p.m[i] * me.dw_norm
        alpha = zero
        if squares > T(1.0e-6) * scale * scale:
            alpha = T(1.0) / squares
        p.alpha[i] = alpha

    # -- non-pressure acceleration ----------------------------------------------------------
    @wp.struct
    class Accel:
        a: V

    @wp.func
    def viscosity_pair(p: Particles, params: Params, me: Me, j: int, dx: V, r2: T,
                       acc: Accel) -> Accel:
        if r2 > zero:  # (the table's rows: fluid neighbours only)
            volume = p.m[j] / p.rho[j]
            acc.a += gradient(me, dx, r2) * (params.viscosity * volume
                                              * wp.dot(me.v - p.v[j], dx) / (r2 + params.eps_h2))
        return acc

    viscosity_loop = neighbour_loop(viscosity_pair, Particles, Params, Me, Accel, T, "list")

    @wp.kernel(module=module, enable_backward=False)
    def viscosity(offset: int, nb: Neighbours, p: Particles, params: Params):
        """a_i: gravity and the viscosity, the walls' (at rest) through the density pass's
        sum, linear in v_i."""
        i = wp.tid() + offset
        if is_ghost(p.owned, i):
            return
        me = me_of(params, p.v[i])
        a = viscosity_loop(nb, p, params, me, i, p.x[i], support * params.h, Accel()).a
        if params.wall_viscosity != 0:
            a += (p.wall_friction[i] * p.v[i]) * params.viscosity
        p.accel[i] = a + params.gravity

    @wp.kernel(module=module, enable_backward=False)
    def predict(offset: int, p: Particles, dt: wp.array(dtype=T)):
        """v_pred = v + dt a (the non-pressure acceleration)."""
        i = wp.tid() + offset
        p.v_pred[i] = p.v[i] + p.accel[i] * dt[0]

    # -- the solvers' iteration, over the pair table --------------------------------------------
    @wp.kernel(module=module, enable_backward=False)
    def rate(offset: int, q: Table, params: Params, dt: wp.array(dtype=T),
             constant_density: int):
        """D rho_i / Dt and the iteration's b_i and error_i (the density solver's where
        ``constant_density``, else the divergence solver's)."""
        i = wp.tid() + offset
        p = q.p
        if is_ghost(p.owned, i):
            return
        vi = narrow(q.v[i])
        r = zero
        k = i * q.room
        stop = k + q.count[i]
        while k < stop:
            j = q.index[k]
            r += wp.dot(vi - narrow(q.v[j]), q.grad[k])
            k += 1
        r += wp.dot(q.v[i], p.wall_grad[i])  # the walls, at rest
        p.drho_dt[i] = r
        h = dt[0]
        if constant_density != 0:
            excess = wp.max(p.rho[i] + h * r - params.rho0, zero)
            p.b[i] = params.relaxation * excess * p.alpha[i] / (h * h)
            p.error[i] = excess / params.rho0
        else:
            growth = wp.max(r, zero)
            if p.neighbours[i] < params.min_neighbours:
                growth = zero
            p.b[i] = params.relaxation * growth * p.alpha[i] / h
            p.error[i] = growth * h / params.rho0

    @wp.kernel(module=module, enable_backward=False)
    def correct(offset: int, q: Table, dt: wp.array(dtype=T), kappa: wp.array(dtype=T)):
        """v_i -= dt (sum_f (b_i + b_f) m_f grad W_if + 2 b_i sum_w m_w grad W_iw) (a wall
        mirrors the fluid particle's stiffness); kappa_i += b_i."""
        i = wp.tid() + offset
        p = q.p
        if is_ghost(p.owned, i):
            return
        bi = p.b[i]
        push = narrow(V())
        k = i * q.room
        stop = k + q.count[i]
        while k < stop:
            push += q.grad[k] * (bi + p.b[q.index[k]])
            k += 1
        q.v[i] = q.v[i] - (widen(push) + p.wall_grad[i] * (T(2.0) * bi)) * dt[0]
        kappa[i] = kappa[i] + bi

    @wp.kernel(module=module, enable_backward=False)
    def warm(offset: int, p: Particles, kappa: wp.array(dtype=T), share: T):
        """The warm start: b = share kappa (the last step's stiffness), kappa = 0 (the
        correction then adds b back). (Only where the particle is compressed at the start, as
        SPlisHSPlasH does, cost a pass and gave the same steps and 10-50 % more iterations.)"""
        i = wp.tid() + offset
        p.b[i] = share * kappa[i]
        kappa[i] = zero

    @wp.kernel(module=module, enable_backward=False)
    def mean_error(offset: int, p: Particles, n: int, out: wp.array(dtype=wp.float64)):
        """The fluid's mean error, in float64, by one thread in index order (the same sum on
        any number of threads)."""
        total = wp.float64(0.0)
        for i in range(n):
            if not is_ghost(p.owned, i):
                total += wp.float64(p.error[i])
        out[0] = total / wp.float64(wp.max(n, 1))

    @wp.kernel(module=module, enable_backward=False)
    def pressure(offset: int, p: Particles):
        """P = kappa rho^2."""
        i = wp.tid() + offset
        p.pressure[i] = p.pressure_term[i] * p.rho[i] * p.rho[i]

    @wp.kernel(module=module, enable_backward=False)
    def adopt(offset: int, p: Particles):
        """v = v_pred (the density solver's velocities)."""
        i = wp.tid() + offset
        p.v[i] = p.v_pred[i]

    return dict(density=density, viscosity=viscosity, predict=predict, rate=rate,
                correct=correct, warm=warm, mean_error=mean_error, pressure=pressure,
                adopt=adopt, Table=Table)
