"""SPH pair terms in their general form: Monaghan's artificial viscosity (with beta and a pair's
h_ij) and the signal velocity, which the gas scheme composes (the water scheme, with one fixed h
and no beta, has its own one-division form of the viscosity: warpsph.schemes.water.terms).

Each is a ``@wp.func`` of one pair's scalars (x_ij = x_i - x_j, v_ij = v_i - v_j,
v_ij . x_ij = ``vr``), over scalar type T (:func:`shared_terms`); a scheme's pair function
composes them. The arithmetic of each is written in one order, which the tests pin bit for bit.
"""

import functools
from types import SimpleNamespace

import warp as wp


@functools.cache
def shared_terms(T) -> SimpleNamespace:
    half = T(0.5)

    @wp.func
    def monaghan_mu(vr: T, r: T, h_ij: T, epsilon: T) -> T:
        """mu_ij = h_ij v_ij . x_ij / (r^2 + eps h_ij^2) (Monaghan 1992, eq. 4.2)."""
        return h_ij * vr / (r * r + epsilon * h_ij * h_ij)

    @wp.func
    def monaghan_viscosity(mu: T, ci: T, cj: T, rho_i: T, rho_j: T, alpha: T, beta: T) -> T:
        """Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij with the pair means c_ij and
        rho_ij (Monaghan 1992, eq. 4.1); the caller applies it to approaching pairs only."""
        return (-alpha * half * (ci + cj) * mu + beta * mu * mu) / (half * (rho_i + rho_j))

    @wp.func
    def signal_velocity(ci: T, cj: T, vr: T, r: T) -> T:
        """v_sig,ij = c_i + c_j - 3 min(0, v_ij . x_ij / r) (Monaghan 1997, eq. 4.9; Springel
        2005, eq. 13), for the Courant condition."""
        if vr < T(0.0):
            return ci + cj - T(3.0) * vr / r
        return ci + cj

    return SimpleNamespace(monaghan_mu=monaghan_mu, monaghan_viscosity=monaghan_viscosity,
                           signal_velocity=signal_velocity)
