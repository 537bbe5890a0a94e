"""Smoothing functions: normalisation, derivatives against finite differences, NumPy formulas."""

import math

import numpy as np
import pytest
import warp as wp

from warpsph.config import SmoothingKind
from warpsph.kernels.smoothing import SUPPORT, sigma, smoothing

KINDS = list(SmoothingKind)
DIMS = [1, 2, 3]


def evaluate(kind, dim, r, h, T=wp.float64):
    """W, dW/dr and dW/dh at radii r (NumPy) for one h, through a tiny wrapper kernel."""
    sm = smoothing(kind, dim, T)
    w_f, dr_f, dh_f = sm.w, sm.dw_dr, sm.dw_dh

    @wp.kernel(module="unique", enable_backward=False)
    def wrapper(r: wp.array(dtype=T), h: T, w: wp.array(dtype=T), dwdr: wp.array(dtype=T),
                dwdh: wp.array(dtype=T)):
        i = wp.tid()
        w[i] = w_f(r[i], h)
        dwdr[i] = dr_f(r[i], h)
        dwdh[i] = dh_f(r[i], h)

    np_t = np.float64 if T is wp.float64 else np.float32
    ra = wp.array(np.asarray(r, np_t), dtype=T)
    outs = [wp.zeros(len(r), dtype=T) for _ in range(3)]
    wp.launch(wrapper, dim=len(r), inputs=[ra, T(h)], outputs=outs)
    return [o.numpy().astype(np.float64) for o in outs]


_SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("kind", KINDS)
def test_normalised_to_one(kind, dim):
    """int W dV = 1 (radial quadrature, Simpson on 20001 points: error far below 1e-9)."""
    h = 0.7
    r = np.linspace(0.0, SUPPORT[kind] * h, 20001)
    w, _, _ = evaluate(kind, dim, r, h)
    integrand = _SURFACE[dim] * r ** (dim - 1) * w
    dr = r[1] - r[0]
    simpson = dr / 3.0 * (integrand[0] + integrand[-1] + 4 * integrand[1:-1:2].sum()
                          + 2 * integrand[2:-1:2].sum())
    assert simpson == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("kind", KINDS)
def test_derivatives_match_finite_differences(kind, dim):
    """dW/dr and dW/dh against central differences (step 1e-6: truncation ~1e-12)."""
    h, eps = 0.9, 1e-6
    r = np.linspace(0.01, SUPPORT[kind] * h * 0.999, 401)
    _, dwdr, dwdh = evaluate(kind, dim, r, h)
    w_plus, _, _ = evaluate(kind, dim, r + eps, h)
    w_minus, _, _ = evaluate(kind, dim, r - eps, h)
    scale = np.abs(dwdr).max()
    np.testing.assert_allclose(dwdr, (w_plus - w_minus) / (2 * eps), atol=1e-6 * scale)
    wh_plus, _, _ = evaluate(kind, dim, r, h + eps)
    wh_minus, _, _ = evaluate(kind, dim, r, h - eps)
    np.testing.assert_allclose(dwdh, (wh_plus - wh_minus) / (2 * eps), atol=1e-6 * np.abs(dwdh).max())


@pytest.mark.parametrize("dim", DIMS)
def test_cubic_spline_matches_piecewise_formula(dim):
    """Monaghan (1992) eq. 2.6 written piecewise, and zero beyond the support."""
    h = 1.3
    r = np.linspace(0.0, 3.0 * h, 301)
    q = r / h
    f = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    w, _, _ = evaluate(SmoothingKind.CUBIC_SPLINE, dim, r, h)
    np.testing.assert_allclose(w, sigma(SmoothingKind.CUBIC_SPLINE, dim) / h**dim * f,
                               rtol=1e-12, atol=1e-15)


def test_float32_agrees_with_float64():
    r = np.linspace(0.0, 2.0, 101)
    w64 = evaluate(SmoothingKind.WENDLAND_C2, 3, r, 1.0)[0]
    w32 = evaluate(SmoothingKind.WENDLAND_C2, 3, r, 1.0, T=wp.float32)[0]
    np.testing.assert_allclose(w32, w64, rtol=1e-5, atol=1e-7)
