"""Equations of state.

Ideal gas: P = (gamma - 1) rho u, c = sqrt(gamma (gamma - 1) u) (e.g. Springel 2010, eq. 4),
evaluated on the predicted internal energy of the DKD step.
"""

import functools

import warp as wp

from .common import module_name


@functools.cache
def ideal_gas_kernel(T):
    @wp.kernel(module=module_name(T), enable_backward=False)
    def ideal_gas(
        rho: wp.array(dtype=T),
        u: wp.array(dtype=T),
        gamma: T,
        pressure: wp.array(dtype=T),
        sound_speed: wp.array(dtype=T),
    ):
        i = wp.tid()
        ui = u[i]
        pressure[i] = (gamma - T(1.0)) * rho[i] * ui
        sound_speed[i] = wp.sqrt(gamma * (gamma - T(1.0)) * ui)

    return ideal_gas
