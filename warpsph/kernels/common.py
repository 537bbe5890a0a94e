"""Shared helpers for the kernel factories: scalar types and module names."""

import warp as wp

from ..config import Precision, SmoothingKind

SCALARS = {Precision.FLOAT32: wp.float32, Precision.FLOAT64: wp.float64}


def scalar_type(precision: Precision):
    """The Warp scalar type of a precision."""
    return SCALARS[precision]


def vector_type(scalar):
    """The vec3 type over a Warp scalar type (vec3f or vec3d)."""
    return wp.types.vector(3, scalar)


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
