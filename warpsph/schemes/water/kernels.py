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
  predicted state). P / rho^2 is stored per particle by the EOS and the walls, once. Over
  a half Verlet list each fluid pair is computed once and both particles take their shares.
The fluid is stored first and launched over [0, n_fluid), the walls after it.
"""

import functools

import warp as wp

from ...config import SmoothingKind
from ...kernels.common import is_ghost, module_name, vector_maps, vector_type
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
        s = T(1.0)  # a wall beside no fluid, or under none of its pressure
        if sums.w > T(0.0):
            pk = wp.max((sums.p + wp.dot(params.gravity, sums.rho_r)) / sums.w, T(0.0))
            if pk > T(0.0):
                s = wp.pow(pk / params.tait_b + T(1.0), seventh)
        rho = params.rho0 * s
        p.pressure[k] = pk
        p.rho_pred[k] = rho
        p.pressure_term[k] = pk / (rho * rho)
        p.sound_speed[k] = params.c0 * s * s * s

    return adami_walls


@functools.cache
def fluid_structs(T, dim: int):
    """``(FluidView, FluidParticles)``: what the fluid pass reads of a particle, side by side in
    one struct with its vectors of ``dim`` components (one address per neighbour instead of one
    per field, and no third component in 2-D; the main job's fluid pass 2.01 -> 1.48 ms with
    the neighbour loop's changes, benchmarks/RESULTS.md), and the arrays the pass works on: the
    view, and the rates it writes."""
    V, W = vector_type(T), vector_type(T, dim)

    @wp.struct
    class FluidView:
        x: W
        v: W  # the predicted velocity
        rho: T  # the predicted density (the walls': extrapolated)
        m: T
        a: T  # P / rho^2
        c: T  # the sound speed
        kind: wp.int32  # 0: fluid

    @wp.struct
    class FluidParticles:
        view: wp.array(dtype=FluidView)
        drho_dt: wp.array(dtype=T)
        accel: wp.array(dtype=V)

    return FluidView, FluidParticles


@functools.cache
def fluid_view_kernel(kind: SmoothingKind, dim: int, T):
    """Kernel: each particle's :func:`fluid_structs` view, from the fields the EOS, the walls
    and the leapfrog's prediction wrote; a wall particle's mass there is rho_w V_w, its cell's
    volume V_w = m / rho0 at the density rho_w of its extrapolated pressure (Adami, Hu & Adams
    2012 give a wall particle its own volume and that density), so that m / rho is the volume
    it fills whatever its pressure."""
    Particles = water_particles(T)
    FluidView, FluidParticles = fluid_structs(T, dim)
    narrow = vector_maps(T, dim).narrow

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def fluid_view(offset: int, p: Particles, q: FluidParticles, rho0: T):
        i = wp.tid() + offset
        o = FluidView()
        o.x = narrow(p.x[i])
        o.v = narrow(p.v_pred[i])
        o.rho = p.rho_pred[i]
        o.m = p.m[i]
        if p.kind[i] != 0:  # a wall fills its cell, m / rho0, at the density of its pressure
            o.m = p.m[i] * (p.rho_pred[i] / rho0)
        o.a = p.pressure_term[i]
        o.c = p.sound_speed[i]
        o.kind = p.kind[i]
        q.view[i] = o

    return fluid_view


@functools.cache
def fluid_pair(kind: SmoothingKind, dim: int, T, diffusion: bool, wall_viscosity: bool,
               symmetric: bool, series: bool = False):
    """The fluid pass's pair function and its structs, over the particles' views
    (:func:`fluid_structs`, vectors of ``dim`` components): D rho/Dt (continuity, delta-SPH)
    and dv/dt (symmetric pressure, Monaghan viscosity) read the same predicted state, so one
    loop serves both. The viscosity acts between fluid particles only, unless
    ``wall_viscosity`` (then the walls, at rest, add the friction of a no-slip wall with the
    artificial viscosity's nu). ``symmetric`` (a half list): the pair also adds the fluid
    partner's share, the same terms with i and j swapped (x_ji = -x_ij, v_ji = -v_ij, grad_j W
    = -grad_i W: exactly the numbers the partner's own row would have summed), to the
    partner's D rho/Dt and dv/dt. ``series``: the hydrostatic correction's argument never
    leaves the range of its series (:meth:`WaterPhysics.hydrostatic_series`), which then
    serves alone: no branch and no pow in the pair."""
    W = vector_type(T, dim)
    sm = smoothing(kind, dim, T)
    dshape = sm.df
    zero = T(0.0)
    Params = water_struct(T)
    _, FluidParticles = fluid_structs(T, dim)
    water = water_terms(T)
    widen = vector_maps(T, dim).widen
    seventh_roots = water.seventh_root_series if series else water.seventh_root_pair

    @wp.struct
    class FluidSelf:
        v: W
        rho: T
        m: T
        volume: T  # m_i / rho_i
        c: T
        a: T  # P_i / rho_i^2
        gravity: W
        inv_h: T
        dw_norm: T  # dW/dr = dw_norm f'(r / h)
        k_delta: T  # delta h c0, the diffusion's factor
        alpha_h: T  # alpha h and eps h^2, the viscosity's
        eps_h2: T

    @wp.struct
    class FluidSums:
        rate: T
        diffusion: T
        accel: W

    @wp.func
    def pair(q: FluidParticles, params: Params, me: FluidSelf, j: int, dx: W, r2: T,
             acc: FluidSums) -> FluidSums:
        if r2 > zero:
            o = q.view[j]
            r = wp.sqrt(r2)
            inv_r = T(1.0) / r
            fluid_j = o.kind == 0
            dw = me.dw_norm * dshape(r * me.inv_h)
            dw_r = dw * inv_r  # grad_i W_ij = dw_r x_ij
            v_ij = me.v - o.v
            vr = wp.dot(v_ij, dx)
            acc.rate += water.continuity(o.m, vr, dw_r)
            factor = zero
            root_ij = zero  # the partner's hydrostatic correction (a half list's)
            if wp.static(diffusion):
                if fluid_j:
                    factor = water.diffusion_factor(r2, dw_r, params.soft2)
                    roots = seventh_roots(wp.dot(me.gravity, -dx) * params.rho0_over_b)
                    root_ij = roots[1]
                    acc.diffusion += water.delta_sph(me.rho, o.rho, o.m / o.rho, factor,
                                                     roots[0], params.rho0)
            visc = water.viscosity(vr, r2, me.c + o.c, me.rho + o.rho, me.alpha_h, me.eps_h2)
            if wp.static(not wall_viscosity):
                if not fluid_j:
                    visc = zero
            s = water.symmetric_pressure(me.a, o.a, dw) + visc * dw
            acc.accel = acc.accel - dx * (o.m * s * inv_r)
            if fluid_j:
                if wp.static(symmetric):
                    rate_j = water.continuity(me.m, vr, dw_r)  # v_ji . grad_j W = v_ij . grad_i W
                    if wp.static(diffusion):
                        rate_j += me.k_delta * water.delta_sph(o.rho, me.rho, me.volume, factor,
                                                               root_ij, params.rho0)
                    q.drho_dt[j] += rate_j
                    q.accel[j] += widen(dx * (me.m * s * inv_r))
        return acc

    return pair, FluidSelf, FluidSums


@functools.cache
def fluid_kernel(kind: SmoothingKind, dim: int, T, diffusion: bool, iterator: str,
                 wall_viscosity: bool = False, series: bool = False):
    """The fluid's one neighbour pass, over the views of :func:`fluid_view_kernel`. Over the
    grid: a gather kernel over the fluid, each particle summing all its neighbours. Over a
    (half) Verlet list: ``(start, slabs)``, the kernel that sets D rho/Dt = 0 and dv/dt = g,
    then the one that visits the slabs of one colour (:mod:`warpsph.kernels.lists`), launched
    for each colour in turn over all rows: each pair once, its partner's share added to the
    partner."""
    symmetric = iterator == "list"
    sm = smoothing(kind, dim, T)
    norm = sm.norm
    support = T(sm.support)
    Particles, Params = water_particles(T), water_struct(T)
    _, FluidParticles = fluid_structs(T, dim)
    maps = vector_maps(T, dim)
    W = maps.vector
    pair, FluidSelf, FluidSums = fluid_pair(kind, dim, T, diffusion, wall_viscosity, symmetric,
                                            series)

    @wp.func
    def position(q: FluidParticles, j: int) -> W:
        return q.view[j].x

    loop = neighbour_loop(pair, FluidParticles, Params, FluidSelf, FluidSums, T, iterator,
                          position, dim)

    @wp.func
    def load(q: FluidParticles, params: Params, i: int) -> FluidSelf:
        o = q.view[i]
        me = FluidSelf()
        me.v = o.v
        me.rho = o.rho
        me.m = o.m
        me.volume = o.m / o.rho
        me.c = o.c
        me.a = o.a
        me.gravity = maps.narrow(params.gravity)
        me.inv_h = T(1.0) / params.h
        me.dw_norm = norm(me.inv_h) * me.inv_h
        me.k_delta = params.delta * params.h * params.c0
        me.alpha_h = params.alpha * params.h
        me.eps_h2 = params.epsilon * params.h * params.h
        return me

    @wp.func
    def row(nb: Neighbours, q: FluidParticles, params: Params, i: int) -> FluidSums:
        """Particle i's sums over its neighbours (a half list's row: the partners' shares
        scattered to them), the density diffusion folded into the rate."""
        me = load(q, params, i)
        sums = loop(nb, q, params, me, i, q.view[i].x, support * params.h, FluidSums())
        if wp.static(diffusion):
            sums.rate += me.k_delta * sums.diffusion
        return sums

    if not symmetric:
        @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
        def fluid(offset: int, nb: Neighbours, p: Particles, params: Params, q: FluidParticles):
            i = wp.tid() + offset
            if is_ghost(p.owned, i):
                return
            sums = row(nb, q, params, i)
            q.drho_dt[i] = sums.rate
            q.accel[i] = maps.widen(sums.accel) + params.gravity

        return fluid

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def fluid_start(offset: int, p: Particles, params: Params):
        i = wp.tid() + offset
        p.drho_dt[i] = T(0.0)
        p.accel[i] = params.gravity

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def fluid_slabs(offset: int, colour: int, nb: Neighbours, params: Params,
                    q: FluidParticles):
        """The slabs of this colour that begin in this launch's positions of ``nb.rows``, each
        whole."""
        t = wp.tid() + offset
        s = nb.slab[nb.rows[t]]
        if slab_colour(s) != colour or not slab_start(nb, t):
            return
        while t < nb.n_moving and nb.slab[nb.rows[t]] == s:
            i = nb.rows[t]
            sums = row(nb, q, params, i)
            q.drho_dt[i] += sums.rate
            q.accel[i] += maps.widen(sums.accel)
            t += 1

    return fluid_start, fluid_slabs


@functools.cache
def pressure_probe_kernel(kind: SmoothingKind, dim: int, T, Particles=None,
                          module: str | None = None):
    """Kernel: the fluid's pressure at each probe point, extrapolated from the fluid around it as
    a wall particle's is (Adami, Hu & Adams 2012, eq. 27, at rest): (sum_f p_f W + g . sum_f
    rho_f (x - x_f) W) / sum_f W over the fluid on the side of the point's normal (every fluid
    particle where the normal is zero), through the grid's query, widened by a list's skin
    where there is one (the build's grid finds the fluid that has moved since); NaN where no
    fluid reaches the point. ``Particles``: another scheme's particle struct with the fields
    it reads (x, kind, pressure, rho_pred), its kernel built in ``module`` (default the water
    particles, in the water scheme's module)."""
    V = vector_type(T)
    sm = smoothing(kind, dim, T)
    shape, norm = sm.f, sm.norm
    support = T(sm.support)
    Params = water_struct(T)
    Particles = Particles or water_particles(T)
    module = module or module_name(T, dim, kind)

    @wp.struct
    class ProbeSelf:
        w_norm: T
        normal: V

    @wp.struct
    class ProbeSums:
        w: wp.float64
        p: wp.float64
        rho_r: wp.vec3d

    @wp.func
    def probe_pair(p: Particles, params: Params, me: ProbeSelf, j: int, dx: V, r2: T,
                   acc: ProbeSums) -> ProbeSums:
        if p.kind[j] == 0 and wp.dot(dx, me.normal) <= T(0.0):
            w = wp.float64(me.w_norm * shape(wp.sqrt(r2) / params.h))
            acc.w += w
            acc.p += w * wp.float64(p.pressure[j])
            acc.rho_r += wp.vec3d(dx) * (w * wp.float64(p.rho_pred[j]))
        return acc

    loop = neighbour_loop(probe_pair, Particles, Params, ProbeSelf, ProbeSums, T, "grid")

    @wp.kernel(module=module, enable_backward=False)
    def pressure_at(offset: int, nb: Neighbours, p: Particles, params: Params,
                    points: wp.array(dtype=V), normals: wp.array(dtype=V),
                    values: wp.array(dtype=wp.float64)):
        k = wp.tid() + offset
        me = ProbeSelf()
        me.w_norm = norm(T(1.0) / params.h)
        me.normal = normals[k]
        sums = loop(nb, p, params, me, 0, points[k], support * params.h, ProbeSums())
        value = wp.float64(wp.nan)
        if sums.w > wp.float64(0.0):
            value = (sums.p + wp.dot(wp.vec3d(params.gravity), sums.rho_r)) / sums.w
        values[k] = value

    return pressure_at
