"""Pressure force, Monaghan artificial viscosity and (for a gas) the energy equation.

Springel & Hernquist (2002), eqs. 7 and 10, with grad-h factors f_i = 1 / Omega_i:
    dv_i/dt = -sum_j m_j [f_i P_i/rho_i^2 grad_i W_ij(h_i) + f_j P_j/rho_j^2 grad_i W_ij(h_j)
                           + Pi_ij grad_i Wbar_ij],
    du_i/dt =  f_i P_i/rho_i^2 sum_j m_j v_ij . grad_i W_ij(h_i)
               + 1/2 sum_j m_j Pi_ij v_ij . grad_i Wbar_ij,
with Wbar_ij = (W(h_i) + W(h_j)) / 2 and the viscosity of Monaghan (1992), eq. 4.1:
    Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij for v_ij . x_ij < 0, else 0,
    mu_ij = h_ij v_ij . x_ij / (r_ij^2 + eps h_ij^2),
optionally multiplied by the Balsara (1995) switch (F_i + F_j)/2,
F_i = |div v_i| / (|div v_i| + |curl v_i| + 1e-4 c_i / h_i).

Optionally (``reconstruct``) mu_ij is taken from the velocities reconstructed linearly to the
pair's midpoint with the velocity gradients G of the density pass (Frontiere, Raskin & Owen
2017, eqs. 34-38; Rosswog 2020, eqs. 22-27):
    v_ij -> v_ij - Phi_ij (G_i + G_j) x_ij / 2,
    Phi_ij = 4 a b / (a + b)^2 if a b > 0 else 0, a = x_ij . G_i x_ij, b = x_ij . G_j x_ij
(the van Leer limiter of the two slopes along x_ij), times exp(-((eta_ij - eta_c) / 0.2)^2)
for pairs closer than eta_c = dx / h (eta_ij = r / max(h_i, h_j)). A linear velocity field,
such as the smooth converging inflow of the Noh problem, then feels no viscosity; at a shock
the two slopes differ (Phi < 1), interpenetrating particles have slopes of opposite sign
(Phi = 0), and pairs closer than the mean spacing get a smoothly growing share of the plain
viscosity. It acts only on pairs that really approach (v_ij . x_ij < 0 as well as the
reconstructed value): the energy equation keeps the true v_ij, so the viscous work balances the
kinetic energy, and heating m_j Pi_ij v_ij . grad W_ij stays >= 0 (no anti-dissipation).

Optionally (``conduction``) an artificial conductivity (Price 2008, eq. 28) with the velocity
signal speed |v_ij . x_ij| / r of Wadsley, Veeravalli & Couchman (2008) / Price et al. (2018),
eq. 43, spreads the entropy excess that a converging shock deposits ("wall heating"):
    du_i/dt += alpha_u sum_j m_j |v_ij . x_ij| / r (u_i - u_j) / rho_ij dWbar_ij/dr,
antisymmetric in (i, j), so the total energy is conserved.

The scalar factor of each pair is built from symmetric sums only, so thread j computes the
same value for (j, i) as thread i for (i, j), bit for bit; with equal masses the pair forces are
exactly opposite and total momentum is conserved to round-off.

With fixed h and Omega = 1 (weakly compressible SPH) the same loop is the symmetric momentum
equation of Monaghan (1994), eq. 2.6; the energy sum is then compiled out (``energy=False``).

Also writes the signal velocity v_sig,i = max_j (c_i + c_j - 3 min(0, v_ij . x_ij / r)) of
Monaghan (1997), eq. 4.9 / Springel (2005), eq. 13, for the Courant condition.
"""

import functools

import warp as wp

from ..config import SmoothingKind
from .common import matrix_type, module_name, vector_type
from .smoothing import smoothing


@functools.cache
def viscosity_struct(T):
    @wp.struct
    class ViscosityParams:
        alpha: T
        beta: T
        epsilon: T  # softening of mu_ij, 0.01
        eta_crit: T  # reconstruction: pairs closer than eta_crit max(h_i, h_j) get less of it
        alpha_u: T  # artificial conductivity

    return ViscosityParams


@functools.cache
def gas_force_kernel(kind: SmoothingKind, dim: int, T, balsara: bool, energy: bool = True,
                     reconstruct: bool = False, conduction: bool = False):
    """Kernel: accelerations, du/dt (if ``energy``) and signal velocities (gather over j)."""
    V = vector_type(T)
    M = matrix_type(T)
    sm = smoothing(kind, dim, T)
    dshape, norm = sm.df, sm.norm
    support = T(sm.support)
    Params = viscosity_struct(T)
    zero = T(0.0)
    half = T(0.5)

    @wp.func(module=module_name(T, dim, kind))
    def balsara_factor(div: T, curl: T, c: T, h: T) -> T:
        a = wp.abs(div)
        return a / (a + curl + T(1.0e-4) * c / h)

    @wp.kernel(module=module_name(T, dim, kind), enable_backward=False)
    def gas_forces(
        offset: int,
        grid: wp.uint64,
        x: wp.array(dtype=V),
        v: wp.array(dtype=V),
        m: wp.array(dtype=T),
        h: wp.array(dtype=T),
        h_reach: wp.array(dtype=T),
        rho: wp.array(dtype=T),
        omega: wp.array(dtype=T),
        pressure: wp.array(dtype=T),
        sound_speed: wp.array(dtype=T),
        u: wp.array(dtype=T),
        div_v: wp.array(dtype=T),
        curl_v: wp.array(dtype=T),
        grad_v: wp.array(dtype=M),
        params: Params,
        accel: wp.array(dtype=V),
        du_dt: wp.array(dtype=T),
        v_signal: wp.array(dtype=T),
    ):
        i = wp.tid() + offset
        xi = x[i]
        vi = v[i]
        hi = h[i]
        rho_i = rho[i]
        ci = sound_speed[i]
        a_i = pressure[i] / (omega[i] * rho_i * rho_i)
        f_i = T(1.0)
        if wp.static(balsara):
            f_i = balsara_factor(div_v[i], curl_v[i], ci, hi)
        acc = V(zero, zero, zero)
        du_pressure = zero
        du_viscous = zero
        du_conduction = zero
        u_i = zero
        if wp.static(conduction):
            u_i = u[i]
        vsig = ci + ci
        inv_hi = T(1.0) / hi
        dw_norm_i = norm(inv_hi) * inv_hi  # dW/dr(h_i) = sigma / h_i^(d+1) f'(r / h_i)
        reach = support * h_reach[i]
        reach2 = reach * reach
        grad_i = M()
        if wp.static(reconstruct):
            grad_i = grad_v[i]
        for j in wp.hash_grid_query(grid, xi, reach):
            dx = xi - x[j]
            r2 = wp.dot(dx, dx)
            if r2 > zero and r2 < reach2:  # no loads or root for candidates beyond every support
                hj = h[j]
                r_max = support * wp.max(hi, hj)
                if r2 < r_max * r_max:
                    r = wp.sqrt(r2)
                    inv_hj = T(1.0) / hj
                    rho_j = rho[j]
                    cj = sound_speed[j]
                    a_j = pressure[j] / (omega[j] * rho_j * rho_j)
                    dwi = dw_norm_i * dshape(r * inv_hi)
                    dwj = norm(inv_hj) * inv_hj * dshape(r * inv_hj)
                    dw_mean = half * (dwi + dwj)
                    dv = vi - v[j]
                    vr = wp.dot(dv, dx)
                    vr_visc = vr  # v_ij . x_ij, or its reconstructed value at the midpoint
                    if wp.static(reconstruct):
                        slope_i = grad_i * dx
                        slope_j = grad_v[j] * dx
                        a = wp.dot(slope_i, dx)
                        b = wp.dot(slope_j, dx)
                        phi = zero
                        if a * b > zero:
                            phi = T(4.0) * a * b / ((a + b) * (a + b))
                        eta_ij = r / wp.max(hi, hj)
                        if eta_ij < params.eta_crit:
                            e = (eta_ij - params.eta_crit) / T(0.2)
                            phi = phi * wp.exp(-e * e)
                        vr_visc = wp.dot(dv - (half * phi) * (slope_i + slope_j), dx)
                    visc = zero
                    if vr < zero and vr_visc < zero:
                        h_ij = half * (hi + hj)
                        mu = h_ij * vr_visc / (r * r + params.epsilon * h_ij * h_ij)
                        visc = (-params.alpha * half * (ci + cj) * mu + params.beta * mu * mu) / (
                            half * (rho_i + rho_j))
                        if wp.static(balsara):
                            visc = visc * half * (f_i + balsara_factor(div_v[j], curl_v[j], cj, hj))
                    if vr < zero:
                        vsig = wp.max(vsig, ci + cj - T(3.0) * vr / r)
                    else:
                        vsig = wp.max(vsig, ci + cj)
                    mj = m[j]
                    s = a_i * dwi + a_j * dwj + visc * dw_mean
                    acc -= dx * (mj * s / r)
                    if wp.static(energy):
                        du_pressure += mj * dwi * vr / r
                        du_viscous += mj * visc * dw_mean * vr / r
                        if wp.static(conduction):
                            du_conduction += mj * wp.abs(vr) / r * (u_i - u[j]) / (
                                half * (rho_i + rho_j)) * dw_mean
        accel[i] = acc
        if wp.static(energy):
            du_dt[i] = a_i * du_pressure + half * du_viscous
            if wp.static(conduction):
                du_dt[i] = du_dt[i] + params.alpha_u * du_conduction
        v_signal[i] = vsig

    return gas_forces


@functools.cache
def body_force_kernel(T):
    """Kernel: a_i += g (gravity), over the fluid particles."""
    V = vector_type(T)

    @wp.kernel(module=module_name(T), enable_backward=False)
    def body_force(offset: int, g: V, accel: wp.array(dtype=V)):
        i = wp.tid() + offset
        accel[i] = accel[i] + g

    return body_force
