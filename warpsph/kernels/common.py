"""Shared helpers for the kernel factories: scalar types and module names."""

import functools
from types import SimpleNamespace

import warp as wp

from ..config import Precision, SmoothingKind

SCALARS = {Precision.FLOAT32: wp.float32, Precision.FLOAT64: wp.float64}


def scalar_type(precision: Precision):
    """The Warp scalar type of a precision."""
    return SCALARS[precision]


def vector_type(scalar, length: int = 3):
    """The vector type of ``length`` (3: vec3f or vec3d) over a Warp scalar type."""
    return wp.types.vector(length, scalar)


@functools.cache
def vector_maps(scalar, length: int) -> SimpleNamespace:
    """``vector`` (the vector of ``length`` components over ``scalar``), ``narrow(x)`` (a vec3's
    first ``length`` components) and ``widen(y)`` (back to a vec3, zeros after): for a pass
    that works in the problem's dimension while the particles keep vec3 fields (warp's hash
    grid, the outputs)."""
    if length not in (1, 2, 3):
        raise ValueError(f"vectors of 1, 2 or 3 components, not {length}")
    V, W = vector_type(scalar), vector_type(scalar, length)
    zero = scalar(0.0)

    @wp.func
    def narrow(x: V) -> W:
        if wp.static(length == 3):
            return x
        elif wp.static(length == 2):
            return W(x[0], x[1])
        else:
            return W(x[0])

    @wp.func
    def widen(y: W) -> V:
        if wp.static(length == 3):
            return y
        elif wp.static(length == 2):
            return V(y[0], y[1], zero)
        else:
            return V(y[0], zero, zero)

    return SimpleNamespace(vector=W, narrow=narrow, widen=widen)


def matrix_type(scalar):
    """The 3x3 matrix type over a Warp scalar type (mat33f or mat33d)."""
    return wp.types.matrix((3, 3), scalar)


def precision_of(scalar) -> Precision:
    return next(p for p, s in SCALARS.items() if s is scalar)


def module_name(scalar, dim: int | None = None, kind: SmoothingKind | None = None) -> str:
    """One Warp module per (smoothing kind, dimension, precision): one compilation each."""
    parts = ["warpsph"]
    if kind is not None:
        parts.append(kind.value)
    if dim is not None:
        parts.append(f"{dim}d")
    parts.append(precision_of(scalar).value)
    return "_".join(parts)


@wp.func
def is_ghost(owned: wp.array(dtype=wp.int32), i: int) -> bool:
    """Whether particle i is another rank's, held here as a ghost (``owned`` empty on one
    rank): a neighbour pass skips it, its owner's results are copied onto it
    (warpsph.parallel.halo)."""
    if owned.shape[0] == 0:
        return False
    return owned[i] == 0
