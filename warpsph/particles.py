"""Particle arrays: each scheme declares the fields its particles carry, once.

A scheme lists its fields as :class:`Field` s (name, element type, meaning, whether a restart
needs it). From that one table come the ``@wp.struct`` that its kernels take (one argument
instead of long positional lists; :func:`particle_struct`), the allocation from a scene's
initial conditions, the memory per particle, host copies, and the permutation by cell. A field
the scheme does not use in a given configuration (the velocity gradient without a reconstructed
viscosity) is allocated empty: zero bytes, and the kernels compiled for that configuration never
index it.
"""

from __future__ import annotations

import enum
import functools
from dataclasses import dataclass

import numpy as np
import warp as wp

from .config import Precision
from .kernels.common import matrix_type, scalar_type, vector_type
from .launch import Launcher, pair_loop_chunk, until_done

_launcher = functools.cache(Launcher)

FLUID, WALL = 0, 1


class Element(enum.Enum):
    """What one particle holds in a field."""

    SCALAR = "scalar"  # the run's precision
    VECTOR = "vector"  # vec3 of it (unused components stay zero)
    MATRIX = "matrix"  # 3x3 of it
    INT = "int32"

    def warp_type(self, T):
        return {Element.SCALAR: T, Element.VECTOR: vector_type(T), Element.MATRIX: matrix_type(T),
                Element.INT: wp.int32}[self]

    def numpy_shape(self) -> tuple[int, ...]:
        return {Element.SCALAR: (), Element.VECTOR: (3,), Element.MATRIX: (3, 3),
                Element.INT: ()}[self]

    def nbytes(self, precision: Precision) -> int:
        if self is Element.INT:
            return 4
        size = 4 if precision is Precision.FLOAT32 else 8
        return size * int(np.prod(self.numpy_shape(), dtype=int))


@dataclass(frozen=True)
class Field:
    """One per-particle array of a scheme."""

    name: str
    element: Element
    doc: str
    #: carried from one step to the next (what a restart must restore bit for bit); the others
    #: are recomputed by the next force evaluation
    restart: bool = False


def scalar(name: str, doc: str, restart: bool = False) -> Field:
    return Field(name, Element.SCALAR, doc, restart)


def vector(name: str, doc: str, restart: bool = False) -> Field:
    return Field(name, Element.VECTOR, doc, restart)


@dataclass(frozen=True)
class Model:
    """What does not change during a run: dimension, particle count, precision, device."""

    dim: int
    n: int
    precision: Precision
    device: str
    n_fluid: int | None = None  # fluid particles come first; None: all of them
    threads: int = 1  # CPU threads each launch is split over (warpsph.launch)
    #: one of several ranks: the particles include ghosts (warpsph.parallel)
    ghosts: bool = False

    @property
    def launch(self) -> Launcher:
        """Runs a kernel over a particle range on this model's device and threads."""
        return _launcher(self.device, self.threads, pair_loop_chunk(self.dim))

    @property
    def n_moving(self) -> int:
        """Particles the integrator moves: the fluid, stored before the fixed walls."""
        return self.n if self.n_fluid is None else self.n_fluid

    @property
    def scalar(self):
        return scalar_type(self.precision)

    @property
    def vector(self):
        return vector_type(self.scalar)

    @property
    def numpy_dtype(self):
        return np.float32 if self.precision is Precision.FLOAT32 else np.float64


@dataclass(frozen=True)
class InitialConditions:
    """Particle data a scene builds on the host (positions (N, 3), unused components zero)."""

    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    h: np.ndarray
    u: np.ndarray | None = None  # specific internal energy (gas)
    rho: np.ndarray | None = None  # initial density where it is integrated (continuity)
    kind: np.ndarray | None = None  # 0 fluid, 1 wall; None: all fluid

    def __post_init__(self):
        n = len(self.m)
        for name in ("x", "v"):
            if getattr(self, name).shape != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3)")
        for name in ("h", "u", "rho"):
            values = getattr(self, name)
            if values is not None and values.shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")
        if self.kind is not None and np.any(np.diff(self.kind) < 0):
            raise ValueError("fluid particles (kind 0) must come before wall particles")

    @property
    def n_fluid(self) -> int:
        return len(self.m) if self.kind is None else int(np.count_nonzero(self.kind == FLUID))


@functools.cache
def particle_struct(name: str, fields: tuple[Field, ...], T):
    """The ``@wp.struct`` with one array per field, over scalar type T (one per precision)."""
    annotations = {f.name: wp.array(dtype=f.element.warp_type(T)) for f in fields}
    cls = type(name, (), {"__annotations__": annotations, "__module__": __name__,
                          "__qualname__": name, "__doc__": "; ".join(
                              f"{f.name}: {f.doc}" for f in fields)})
    return wp.struct(cls)


def allocate(name: str, fields: tuple[Field, ...], model: Model, initial: dict[str, np.ndarray],
             empty: frozenset[str] = frozenset()):
    """A struct instance of ``fields`` on the model's device: each field filled from ``initial``
    where given (by name), else zero; the fields named in ``empty`` have length 0."""
    struct = particle_struct(name, fields, model.scalar)()
    for f in fields:
        dtype = f.element.warp_type(model.scalar)
        if f.name in empty:
            array = wp.zeros(0, dtype=dtype, device=model.device)
        elif f.name in initial:
            values = np.asarray(initial[f.name], dtype=np.int32 if f.element is Element.INT
                                else model.numpy_dtype)
            array = wp.array(values, dtype=dtype, device=model.device)
        else:
            array = wp.zeros(model.n, dtype=dtype, device=model.device)
        setattr(struct, f.name, array)
    return struct


def arrays(particles, fields: tuple[Field, ...]) -> dict[str, wp.array]:
    """The allocated (non-empty) arrays of ``particles`` by field name."""
    out = {f.name: getattr(particles, f.name) for f in fields}
    n = max(a.shape[0] for a in out.values())
    return {name: a for name, a in out.items() if a.shape[0] == n}


def host(particles, fields: tuple[Field, ...]) -> dict[str, np.ndarray]:
    """Host copies (views on the CPU) of every allocated field, by name, in memory order."""
    return {name: a.numpy() for name, a in arrays(particles, fields).items()}


def permute(particles, fields: tuple[Field, ...], order: np.ndarray) -> None:
    """Reorder every particle array: new particle k is old particle ``order[k]``. All or
    nothing: a Ctrl-C during the copies is raised after the last one."""
    permuted = [(a, a.numpy()[order]) for a in arrays(particles, fields).values()]
    interrupt = None
    for array, values in permuted:  # assign is safe to repeat
        interrupt = until_done(lambda: array.assign(values)) or interrupt
    if interrupt is not None:
        raise interrupt


def bytes_per_particle(fields: tuple[Field, ...], precision: Precision,
                       empty: frozenset[str] = frozenset()) -> int:
    """Memory of one particle's allocated fields."""
    return sum(f.element.nbytes(precision) for f in fields if f.name not in empty)
