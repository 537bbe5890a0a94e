"""Smoothing functions W(r, h) = sigma_d / h^d f(q), q = r / h, and their derivatives.

- Cubic spline M4 (Monaghan & Lattanzio 1985; Monaghan 1992, eq. 2.6), support 2h:
  f(q) = (2-q)_+^3 / 4 - (1-q)_+^3, sigma = 2/3, 10/(7 pi), 1/pi in 1, 2, 3-D.
- Wendland C2 (Wendland 1995; Dehnen & Aly 2012, table 1), support H = 2h, s = q/2:
  3-D and 2-D: (1-s)_+^4 (1+4s), C = 21/(2 pi), 7/pi; 1-D: (1-s)_+^3 (1+3s), C = 5/4;
  sigma = C / 2^d with respect to h.
- Quintic spline M6 (Morris, Fox & Zhu 1997, eq. 16), support 3h:
  f(q) = (3-q)_+^5 - 6 (2-q)_+^5 + 15 (1-q)_+^5, sigma = 1/120, 7/(478 pi), 1/(120 pi).

Written branch-free with (x)_+ = max(x, 0). The dimension only enters through sigma_d and the
power h^d (``wp.static``), so one code path serves 1, 2 and 3-D.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from ..config import SmoothingKind
from .common import module_name

SUPPORT = {SmoothingKind.CUBIC_SPLINE: 2.0, SmoothingKind.WENDLAND_C2: 2.0,
           SmoothingKind.QUINTIC_SPLINE: 3.0}

_SIGMA = {
    SmoothingKind.CUBIC_SPLINE: {1: 2.0 / 3.0, 2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi},
    SmoothingKind.WENDLAND_C2: {1: 5.0 / 4.0 / 2.0, 2: 7.0 / math.pi / 4.0,
                                3: 21.0 / (2.0 * math.pi) / 8.0},
    SmoothingKind.QUINTIC_SPLINE: {1: 1.0 / 120.0, 2: 7.0 / (478.0 * math.pi),
                                   3: 1.0 / (120.0 * math.pi)},
}


def sigma(kind: SmoothingKind, dim: int) -> float:
    """Normalisation constant sigma_d of W = sigma_d / h^d f(r/h)."""
    return _SIGMA[kind][dim]


@dataclass(frozen=True)
class Smoothing:
    """The Warp functions of one smoothing kind in one dimension and precision.

    ``w(r, h)``, ``dw_dr(r, h)`` (so grad_i W_ij = dw_dr * x_ij / r) and ``dw_dh(r, h)``,
    each zero for r >= support * h.
    """

    kind: SmoothingKind
    dim: int
    support: float
    w: object
    dw_dr: object
    dw_dh: object
    #: ``f(q)`` and ``df(q)``, and ``norm(1/h)`` = sigma_d / h^d: for hot loops that hoist
    #: 1/h out of the neighbour loop (W = norm f, dW/dr = norm/h df, dW/dh = -norm/h (d f + q df))
    f: object
    df: object
    norm: object


def _shape_functions(kind: SmoothingKind, dim: int, T, module: str):
    """f(q) and f'(q) of a smoothing kind as Warp functions over scalar type T."""
    if kind is SmoothingKind.CUBIC_SPLINE:
        @wp.func(module=module)
        def f(q: T) -> T:
            a = wp.max(T(2.0) - q, T(0.0))
            b = wp.max(T(1.0) - q, T(0.0))
            return T(0.25) * a * a * a - b * b * b

        @wp.func(module=module)
        def df(q: T) -> T:
            a = wp.max(T(2.0) - q, T(0.0))
            b = wp.max(T(1.0) - q, T(0.0))
            return T(-0.75) * a * a + T(3.0) * b * b

    elif kind is SmoothingKind.QUINTIC_SPLINE:
        @wp.func(module=module)
        def f(q: T) -> T:
            a = wp.max(T(3.0) - q, T(0.0))
            b = wp.max(T(2.0) - q, T(0.0))
            c = wp.max(T(1.0) - q, T(0.0))
            a2 = a * a
            b2 = b * b
            c2 = c * c
            return a2 * a2 * a - T(6.0) * b2 * b2 * b + T(15.0) * c2 * c2 * c

        @wp.func(module=module)
        def df(q: T) -> T:
            a = wp.max(T(3.0) - q, T(0.0))
            b = wp.max(T(2.0) - q, T(0.0))
            c = wp.max(T(1.0) - q, T(0.0))
            a2 = a * a
            b2 = b * b
            c2 = c * c
            return T(-5.0) * a2 * a2 + T(30.0) * b2 * b2 - T(75.0) * c2 * c2

    elif kind is SmoothingKind.WENDLAND_C2:
        @wp.func(module=module)
        def f(q: T) -> T:
            s = T(0.5) * q
            a = wp.max(T(1.0) - s, T(0.0))
            if wp.static(dim == 1):
                return a * a * a * (T(1.0) + T(3.0) * s)
            else:
                return a * a * a * a * (T(1.0) + T(4.0) * s)

        @wp.func(module=module)
        def df(q: T) -> T:
            s = T(0.5) * q
            a = wp.max(T(1.0) - s, T(0.0))
            if wp.static(dim == 1):
                return T(-6.0) * s * a * a  # d/dq of (1-s)^3 (1+3s) = -12 s (1-s)^2 / 2
            else:
                return T(-10.0) * s * a * a * a  # d/dq of (1-s)^4 (1+4s) = -20 s (1-s)^3 / 2

    else:  # pragma: no cover - enum is closed
        raise ValueError(kind)
    return f, df


@functools.cache
def smoothing(kind: SmoothingKind, dim: int, T) -> Smoothing:
    """Build (once) the smoothing functions of ``kind`` in ``dim`` dimensions over scalar ``T``."""
    if dim not in (1, 2, 3):
        raise ValueError(f"dimension must be 1, 2 or 3, not {dim}")
    module = module_name(T, dim, kind)
    f, df = _shape_functions(kind, dim, T, module)
    norm = T(sigma(kind, dim))
    d = T(float(dim))

    @wp.func(module=module)
    def norm_of(inv: T) -> T:
        """sigma_d / h^d from 1/h."""
        if wp.static(dim == 1):
            return norm * inv
        elif wp.static(dim == 2):
            return norm * inv * inv
        else:
            return norm * inv * inv * inv

    @wp.func(module=module)
    def inv_h_d(h: T) -> T:
        """sigma_d / h^d."""
        return norm_of(T(1.0) / h)

    @wp.func(module=module)
    def w(r: T, h: T) -> T:
        return inv_h_d(h) * f(r / h)

    @wp.func(module=module)
    def dw_dr(r: T, h: T) -> T:
        return inv_h_d(h) / h * df(r / h)

    @wp.func(module=module)
    def dw_dh(r: T, h: T) -> T:
        q = r / h
        return -inv_h_d(h) / h * (d * f(q) + q * df(q))

    return Smoothing(kind, dim, SUPPORT[kind], w, dw_dr, dw_dh, f, df, norm_of)


def host_w(kind: SmoothingKind, dim: int, r: np.ndarray, h) -> np.ndarray:
    """W(r, h) in NumPy, for set-up work on the host (same formulas as the Warp functions)."""
    q = np.asarray(r, dtype=np.float64) / h
    if kind is SmoothingKind.CUBIC_SPLINE:
        f = 0.25 * np.maximum(2.0 - q, 0.0) ** 3 - np.maximum(1.0 - q, 0.0) ** 3
    elif kind is SmoothingKind.QUINTIC_SPLINE:
        f = (np.maximum(3.0 - q, 0.0) ** 5 - 6.0 * np.maximum(2.0 - q, 0.0) ** 5
             + 15.0 * np.maximum(1.0 - q, 0.0) ** 5)
    else:
        s = 0.5 * q
        a = np.maximum(1.0 - s, 0.0)
        f = a**3 * (1.0 + 3.0 * s) if dim == 1 else a**4 * (1.0 + 4.0 * s)
    return sigma(kind, dim) / np.asarray(h, dtype=np.float64) ** dim * f


def lattice_density_factor(kind: SmoothingKind, eta: float) -> float:
    """S = rho_SPH dx / m on an infinite uniform 1-D lattice, with h adapted (rho h = eta m).

    The discrete sum differs from 1 (1.0018 for the cubic spline at eta = 1.2): a tube set up
    with m = rho dx would start with every density, and so every pressure, off by that much.
    """
    k = np.arange(-int(4 * SUPPORT[kind] * eta) - 4, int(4 * SUPPORT[kind] * eta) + 5)
    s = eta
    for _ in range(200):
        density = float(host_w(kind, 1, np.abs(k), s).sum())
        s_new = eta / density
        if abs(s_new - s) < 1e-14 * s:
            break
        s = s_new
    return density
