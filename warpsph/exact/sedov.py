"""Sedov-Taylor similarity solution of a point explosion in a uniform, cold ideal gas.

Sedov (1959), ch. IV; Kamm & Timmes (2007), LA-UR-07-2849. With R(t) = xi0 (E t^2/rho0)^(1/(d+2)),
U = dR/dt = delta R / t, delta = 2/(d+2), and xi = r/R, the flow is u = U v(xi),
rho = rho0 g(xi), p = rho0 U^2 pi(xi). The Euler equations reduce to the ODEs
    (v - xi) v' + pi'/g                 = -(1 - 1/delta) v
    g v' + (v - xi) g'                  = -(d - 1) g v / xi
    (v - xi) (pi'/pi - gamma g'/g)      = -2 (1 - 1/delta)
(derived here from mass, momentum and entropy conservation along particle paths), integrated
with classical RK4 in ln xi inward from the strong-shock (Rankine-Hugoniot) state at xi = 1:
v = 2/(gamma+1), g = (gamma+1)/(gamma-1), pi = 2/(gamma+1). The energy integral
E = rho0 U^2 R^d S_d int_0^1 (g v^2/2 + pi/(gamma-1)) xi^(d-1) dxi gives
xi0 = (delta^2 S_d I)^(-1/(d+2)), with S_d = 2, 2 pi, 4 pi.
"""

from __future__ import annotations

import functools
import math

import numpy as np

_SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


def _rhs(log_xi: float, y: np.ndarray, d: int, gamma: float) -> np.ndarray:
    xi = math.exp(log_xi)
    v, g, pi = y
    delta = 2.0 / (d + 2)
    k = 1.0 - 1.0 / delta  # (delta - 1) / delta
    w = v - xi
    # the first ODE with g' and pi' eliminated through the other two
    dv = (-k * v + pi / (g * w) * (gamma * (d - 1) * v / xi + 2.0 * k)) / (w - gamma * pi / (g * w))
    dg = -(g * dv + (d - 1) * g * v / xi) / w
    dpi = pi * (gamma * dg / g - 2.0 * k / w)
    return xi * np.array([dv, dg, dpi])  # d/d(ln xi) = xi d/dxi


@functools.cache
def _profile(d: int, gamma: float, steps: int = 20000, xi_min: float = 1e-6):
    """Tabulated (xi, v, g, pi) from xi = 1 inward, and xi0."""
    y = np.array([2.0 / (gamma + 1.0), (gamma + 1.0) / (gamma - 1.0), 2.0 / (gamma + 1.0)])
    s = np.linspace(0.0, math.log(xi_min), steps + 1)
    ys = np.empty((steps + 1, 3))
    ys[0] = y
    for n in range(steps):
        hstep = s[n + 1] - s[n]
        k1 = _rhs(s[n], y, d, gamma)
        k2 = _rhs(s[n] + 0.5 * hstep, y + 0.5 * hstep * k1, d, gamma)
        k3 = _rhs(s[n] + 0.5 * hstep, y + 0.5 * hstep * k2, d, gamma)
        k4 = _rhs(s[n] + hstep, y + hstep * k3, d, gamma)
        y = y + hstep / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        ys[n + 1] = y
    xi = np.exp(s)
    v, g, pi = ys.T
    integrand = (0.5 * g * v * v + pi / (gamma - 1.0)) * xi ** (d - 1)
    # integrate over xi (tabulated from 1 down to xi_min; the rest contributes < xi_min^d)
    integral = float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * (xi[:-1] - xi[1:])))
    delta = 2.0 / (d + 2)
    xi0 = (delta * delta * _SURFACE[d] * integral) ** (-1.0 / (d + 2))
    return xi[::-1].copy(), v[::-1].copy(), g[::-1].copy(), pi[::-1].copy(), xi0


class SedovSolution:
    """The blast wave of energy E in gas of density rho0 and adiabatic index gamma, d = 1, 2, 3."""

    def __init__(self, dim: int, gamma: float, energy: float = 1.0, rho0: float = 1.0):
        if dim not in (1, 2, 3):
            raise ValueError("dim must be 1, 2 or 3")
        if gamma <= 1.0 or energy <= 0 or rho0 <= 0:
            raise ValueError("need gamma > 1, energy > 0, rho0 > 0")
        self.dim, self.gamma, self.energy, self.rho0 = dim, gamma, energy, rho0
        self._xi, self._v, self._g, self._pi, self.xi0 = _profile(dim, float(gamma))

    def shock_radius(self, t: float) -> float:
        return self.xi0 * (self.energy * t * t / self.rho0) ** (1.0 / (self.dim + 2))

    def shock_speed(self, t: float) -> float:
        return 2.0 / (self.dim + 2) * self.shock_radius(t) / t

    def profiles(self, r: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Density, radial velocity and pressure at radii ``r`` (ambient, cold gas outside R)."""
        r = np.asarray(r, dtype=float)
        R, U = self.shock_radius(t), self.shock_speed(t)
        xi = r / R
        inside = xi < 1.0
        rho = np.full_like(r, self.rho0)
        u = np.zeros_like(r)
        p = np.zeros_like(r)
        xs = xi[inside]
        rho[inside] = self.rho0 * np.interp(xs, self._xi, self._g)
        u[inside] = U * np.interp(xs, self._xi, self._v)
        p[inside] = self.rho0 * U * U * np.interp(xs, self._xi, self._pi)
        return rho, u, p
