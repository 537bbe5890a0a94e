"""The water scheme's kernels (weakly compressible SPH with a fixed, uniform h).

- Tait (Batchelor 1967; Monaghan 1994, eq. 3.4): P = B ((rho/rho0)^7 - 1), c = c0 (rho/rho0)^3,
  on the predicted density of the fluid.
- Walls (Adami, Hu & Adams 2012, eq. 27, a wall at rest): p_w = (sum_f p_f W_wf + g . sum_f
  rho_f (x_w - x_f) W_wf) / sum_f W_wf over the fluid neighbours, floored at zero (a wall never
  pulls fluid towards itself at a free surface), then rho_w from the inverse Tait equation and
  c_w = c0 (rho_w/rho0)^3. Walls keep their own velocity (zero) in the other kernels.
- The fluid's pass, over all neighbours: continuity with delta-SPH (:mod:`.terms`; the
  diffusion between fluid pairs) and the symmetric pressure force with Monaghan's viscosity
  without beta (Monaghan 1994, eq. 2.6), plus gravity, in one loop (they read the same
  predicted state), plus the walls' short repulsion (:mod:`.terms`) from wall particles
  closer than r0 < dx. P / rho^2 is stored per particle by the EOS and the walls, once. Over
  a half Verlet list each fluid pair is computed once and both particles take their shares.
The fluid is stored first and launched over [0, n_fluid), the walls after it.
"""

import functools

import warp as wp

from ...config import SmoothingKind
from ...kernels.common import is_ghost, module_name, vector_type
from ...kernels.lists import colour as slab_colour
from ...kernels.lists import slab_start
from ...kernels.loop import Neighbours, neighbour_loop
from ...kernels.smoothing import smoothing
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
        soft2: T  # 0.01 h^2, the softening of the delta-SPH term
        rho0_over_b: T  # rho0 / B
        r0: T  # range of the walls' repulsion (0: none)
        k_wall: T  # its strength K

    return WaterParams


@functools.cache
def tait_kernel(T):
    Particles, Params = water_particles(T), water_struct(T)

    @wp.kernel(module=module_name(T), enable_backward=False)
    def tait(offset: int, p: Particles, params: Params):
        i = wp.tid() + offset
        rho = p.rho_pred[i]
        s = rho / params.rho0
        s3 = s * s * s
        pressure = params.tait_b * (s3 * s3 * s - T(1.0))
        p.pressure[i] = pressure
        p.pressure_term[i] = pressure / (rho * rho)
        p.sound_speed[i] = params.c0 * s3

    return tait


@functools.cache
def wall_kernel(kind: SmoothingKind, dim: int, T, iterator: str):
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    shape, norm = sm.f, sm.norm
    support = T(sm.support)
    Particles, Params = water_particles(T), water_struct(T)
    seventh = T(1.0 / 7.0)  # in Python's float64 (in the kernel it would be a float32 division)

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

    loop = neighbour_loop(wall_pair, Particles, Params, WallSelf, WallSums, T, iterator)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def adami_walls(offset: int, nb: Neighbours, p: Particles, params: Params):
        k = wp.tid() + offset
        if is_ghost(p.owned, k):
            return
        me = WallSelf()
        me.w_norm = norm(T(1.0) / params.h)
        sums = loop(nb, p, params, me, k, p.x[k], support * params.h, WallSums())
        pk = T(0.0)
        if sums.w > T(0.0):
            pk = wp.max((sums.p + wp.dot(params.gravity, sums.rho_r)) / sums.w, T(0.0))
        s = wp.pow(pk / params.tait_b + T(1.0), seventh)
        rho = params.rho0 * s
        p.pressure[k] = pk
        p.rho_pred[k] = rho
        p.pressure_term[k] = pk / (rho * rho)
        p.sound_speed[k] = params.c0 * s * s * s

    return adami_walls


@functools.cache
def fluid_pair(kind: SmoothingKind, dim: int, T, diffusion: bool, wall_viscosity: bool,
               symmetric: bool):
    """The fluid pass's pair function and its structs: D rho/Dt (continuity, delta-SPH) and
    dv/dt (symmetric pressure, Monaghan viscosity) read the same predicted state, so one loop
    serves both. The viscosity acts between fluid particles only, unless ``wall_viscosity``
    (then the walls, at rest, add the friction of a no-slip wall with the artificial
    viscosity's nu). ``symmetric`` (a half list): the pair also adds the fluid partner's share,
    the same terms with i and j swapped (x_ji = -x_ij, v_ji = -v_ij, grad_j W = -grad_i W:
    exactly the numbers the partner's own row would have summed), to the partner's D rho/Dt
    and dv/dt."""
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    dshape = sm.df
    zero = T(0.0)
    Particles, Params = water_particles(T), water_struct(T)
    water = water_terms(T)

    @wp.struct
    class FluidSelf:
        v: V
        rho: T
        m: T
        volume: T  # m_i / rho_i
        c: T
        a: T  # P_i / rho_i^2
        inv_h: T
        dw_norm: T  # dW/dr = dw_norm f'(r / h)
        k_delta: T  # delta h c0, the diffusion's factor
        alpha_h: T  # alpha h and eps h^2, the viscosity's
        eps_h2: T

    @wp.struct
    class FluidSums:
        rate: T
        diffusion: T
        accel: V

    @wp.func
    def pair(p: Particles, params: Params, me: FluidSelf, j: int, dx: V, r2: T,
             acc: FluidSums) -> FluidSums:
        if r2 > zero:
            r = wp.sqrt(r2)
            inv_r = T(1.0) / r
            rho_j = p.rho_pred[j]
            m_j = p.m[j]
            fluid_j = p.kind[j] == 0
            dw = me.dw_norm * dshape(r * me.inv_h)
            grad = dx * (dw * inv_r)
            v_ij = me.v - p.v_pred[j]
            acc.rate += water.continuity(m_j, v_ij, grad)
            factor = zero
            z_ji = zero
            if wp.static(diffusion):
                if fluid_j:
                    factor = water.diffusion_factor(dx, r2, grad, params.soft2)
                    z_ji = wp.dot(params.gravity, -dx) * params.rho0_over_b
                    acc.diffusion += water.delta_sph(me.rho, rho_j, m_j / rho_j, factor, z_ji,
                                                     params.rho0)
            visc = water.viscosity(wp.dot(v_ij, dx), r2, me.c + p.sound_speed[j], me.rho + rho_j,
                                   me.alpha_h, me.eps_h2)
            if wp.static(not wall_viscosity):
                if not fluid_j:
                    visc = zero
            s = water.symmetric_pressure(me.a, p.pressure_term[j], dw) + visc * dw
            acc.accel = acc.accel - dx * (m_j * s * inv_r)
            if fluid_j:
                if wp.static(symmetric):
                    rate_j = water.continuity(me.m, -v_ij, -grad)
                    if wp.static(diffusion):
                        rate_j += me.k_delta * water.delta_sph(rho_j, me.rho, me.volume, factor,
                                                               -z_ji, params.rho0)
                    p.drho_dt[j] += rate_j
                    p.accel[j] += dx * (me.m * s * inv_r)
            elif r < params.r0:
                acc.accel = acc.accel + dx * (water.wall_repulsion(r, params.r0, params.k_wall)
                                              * inv_r)
        return acc

    return pair, FluidSelf, FluidSums


@functools.cache
def fluid_kernel(kind: SmoothingKind, dim: int, T, diffusion: bool, iterator: str,
                 wall_viscosity: bool = False):
    """The fluid's one neighbour pass. Over the grid: a gather kernel over the fluid, each
    particle summing all its neighbours. Over a (half) Verlet list: ``(start, slabs)``, the
    kernel that sets D rho/Dt = 0 and dv/dt = g, then the one that visits the slabs of one
    colour (:mod:`warpsph.kernels.lists`), launched for each colour in turn over all rows: each
    pair once, its partner's share added to the partner."""
    symmetric = iterator == "list"
    sm = smoothing(kind, dim, T)
    norm = sm.norm
    support = T(sm.support)
    Particles, Params = water_particles(T), water_struct(T)
    pair, FluidSelf, FluidSums = fluid_pair(kind, dim, T, diffusion, wall_viscosity, symmetric)
    loop = neighbour_loop(pair, Particles, Params, FluidSelf, FluidSums, T, iterator)

    @wp.func
    def load(p: Particles, params: Params, i: int) -> FluidSelf:
        me = FluidSelf()
        me.v = p.v_pred[i]
        me.rho = p.rho_pred[i]
        me.m = p.m[i]
        me.volume = me.m / me.rho
        me.c = p.sound_speed[i]
        me.a = p.pressure_term[i]
        me.inv_h = T(1.0) / params.h
        me.dw_norm = norm(me.inv_h) * me.inv_h
        me.k_delta = params.delta * params.h * params.c0
        me.alpha_h = params.alpha * params.h
        me.eps_h2 = params.epsilon * params.h * params.h
        return me

    if not symmetric:
        @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
        def fluid(offset: int, nb: Neighbours, p: Particles, params: Params):
            i = wp.tid() + offset
            if is_ghost(p.owned, i):
                return
            me = load(p, params, i)
            sums = loop(nb, p, params, me, i, p.x[i], support * params.h, FluidSums())
            rate = sums.rate
            if wp.static(diffusion):
                rate += me.k_delta * sums.diffusion
            p.drho_dt[i] = rate
            p.accel[i] = sums.accel + params.gravity

        return fluid

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def fluid_start(offset: int, p: Particles, params: Params):
        i = wp.tid() + offset
        p.drho_dt[i] = T(0.0)
        p.accel[i] = params.gravity

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def fluid_slabs(offset: int, colour: int, nb: Neighbours, p: Particles, params: Params):
        """The slabs of this colour that begin in this launch's positions of ``nb.rows``, each
        whole."""
        t = wp.tid() + offset
        s = nb.slab[nb.rows[t]]
        if slab_colour(s) != colour or not slab_start(nb, t):
            return
        while t < nb.n_moving and nb.slab[nb.rows[t]] == s:
            i = nb.rows[t]
            me = load(p, params, i)
            sums = loop(nb, p, params, me, i, p.x[i], support * params.h, FluidSums())
            rate = sums.rate
            if wp.static(diffusion):
                rate += me.k_delta * sums.diffusion
            p.drho_dt[i] += rate
            p.accel[i] += sums.accel
            t += 1

    return fluid_start, fluid_slabs


@functools.cache
def pressure_probe_kernel(kind: SmoothingKind, dim: int, T):
    """Kernel: the Shepard average of the fluid's pressure around each probe point (the grid's
    query, widened by a list's skin where there is one: the build's grid finds the fluid that has
    moved since)."""
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    shape, norm = sm.f, sm.norm
    support = T(sm.support)
    Particles, Params = water_particles(T), water_struct(T)

    @wp.struct
    class ProbeSelf:
        w_norm: T

    @wp.struct
    class ProbeSums:
        w: wp.float64
        p: wp.float64

    @wp.func
    def probe_pair(p: Particles, params: Params, me: ProbeSelf, j: int, dx: V, r2: T,
                   acc: ProbeSums) -> ProbeSums:
        if p.kind[j] == 0:
            w = wp.float64(me.w_norm * shape(wp.sqrt(r2) / params.h))
            acc.w += w
            acc.p += w * wp.float64(p.pressure[j])
        return acc

    loop = neighbour_loop(probe_pair, Particles, Params, ProbeSelf, ProbeSums, T, "grid")

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def pressure_at(offset: int, nb: Neighbours, p: Particles, params: Params,
                    points: wp.array(dtype=V), values: wp.array(dtype=wp.float64)):
        k = wp.tid() + offset
        me = ProbeSelf()
        me.w_norm = norm(T(1.0) / params.h)
        sums = loop(nb, p, params, me, 0, points[k], support * params.h, ProbeSums())
        value = wp.float64(wp.nan)
        if sums.w > wp.float64(0.0):
            value = sums.p / sums.w
        values[k] = value

    return pressure_at
