"""Equations of state.

Ideal gas: P = (gamma - 1) rho u, c = sqrt(gamma (gamma - 1) u) (e.g. Springel 2010, eq. 4),
evaluated on the predicted internal energy of the DKD step.
Tait (Batchelor 1967; Monaghan 1994, eq. 3.4): P = B ((rho/rho0)^7 - 1), B = c0^2 rho0 / 7,
c = c0 (rho/rho0)^3, evaluated on the predicted density.
"""

import functools

import warp as wp

from .common import module_name


@functools.cache
def ideal_gas_kernel(T):
    @wp.kernel(module=module_name(T), enable_backward=False)
    def ideal_gas(
        offset: int,
        rho: wp.array(dtype=T),
        u: wp.array(dtype=T),
        gamma: T,
        pressure: wp.array(dtype=T),
        sound_speed: wp.array(dtype=T),
    ):
        i = wp.tid() + offset
        ui = u[i]
        pressure[i] = (gamma - T(1.0)) * rho[i] * ui
        sound_speed[i] = wp.sqrt(gamma * (gamma - T(1.0)) * ui)

    return ideal_gas


@functools.cache
def tait_kernel(T):
    @wp.kernel(module=module_name(T), enable_backward=False)
    def tait(
        offset: int,
        rho: wp.array(dtype=T),
        rho0: T,
        c0: T,
        pressure: wp.array(dtype=T),
        sound_speed: wp.array(dtype=T),
    ):
        i = wp.tid() + offset
        s = rho[i] / rho0
        s3 = s * s * s
        pressure[i] = c0 * c0 * rho0 / T(7.0) * (s3 * s3 * s - T(1.0))
        sound_speed[i] = c0 * s3

    return tait
