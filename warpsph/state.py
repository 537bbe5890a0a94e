"""Static per-run data (:class:`Model`) and the per-step device arrays (:class:`State`)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields

import numpy as np
import warp as wp

from .config import Precision
from .kernels.common import matrix_type, scalar_type, vector_type
from .launch import Launcher, until_done

_launcher = functools.cache(Launcher)

FLUID, BOUNDARY = 0, 1


@dataclass(frozen=True)
class Model:
    """What does not change during a run: dimension, particle count, precision, device."""

    dim: int
    n: int
    precision: Precision
    device: str
    n_fluid: int | None = None  # fluid particles come first; None: all of them
    threads: int = 1  # CPU threads each launch is split over (warpsph.launch)

    @property
    def launch(self) -> Launcher:
        """Runs a kernel over a particle range on this model's device and threads."""
        return _launcher(self.device, self.threads)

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
    u: np.ndarray
    m: np.ndarray
    h: np.ndarray
    kind: np.ndarray | None = None  # 0 fluid, 1 boundary; None: all fluid
    rho: np.ndarray | None = None  # initial density where it is integrated (continuity)

    def __post_init__(self):
        n = len(self.m)
        for name in ("x", "v"):
            if getattr(self, name).shape != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3)")
        for name in ("u", "h"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")
        if self.kind is not None and np.any(np.diff(self.kind) < 0):
            raise ValueError("fluid particles (kind 0) must come before boundary particles")
        if self.rho is not None and self.rho.shape != (n,):
            raise ValueError(f"rho must have shape ({n},)")

    @property
    def n_fluid(self) -> int:
        return len(self.m) if self.kind is None else int(np.count_nonzero(self.kind == FLUID))


@dataclass
class State:
    """Device arrays of all particles. Vectors are vec3 (unused components stay zero)."""

    x: wp.array  # position
    v: wp.array  # velocity
    u: wp.array  # specific internal energy
    m: wp.array  # mass
    h: wp.array  # smoothing length
    id: wp.array  # particle id (int32), fixed at creation
    kind: wp.array  # 0 fluid, 1 boundary (int32)
    rho: wp.array  # density
    pressure: wp.array
    sound_speed: wp.array
    accel: wp.array  # dv/dt of the last force evaluation
    du_dt: wp.array  # du/dt of the last force evaluation
    v_pred: wp.array  # velocity predicted to the force evaluation time
    u_pred: wp.array  # internal energy predicted to the force evaluation time
    omega: wp.array  # grad-h factor Omega_i
    div_v: wp.array
    curl_v: wp.array  # |curl v|
    grad_v: wp.array  # velocity gradient dv^a/dx^b (3x3), for a reconstructed viscosity only
    v_signal: wp.array  # max signal velocity over neighbours
    h_reach: wp.array  # largest h_j of any j whose support holds i
    h_iterations: wp.array  # Newton passes used by the last density evaluation (-1: failed)
    drho_dt: wp.array  # continuity equation (weakly compressible scheme)
    rho_pred: wp.array  # density predicted to the force evaluation time (continuity scheme)

    @classmethod
    def from_initial(cls, model: Model, ic: InitialConditions,
                     velocity_gradient: bool = False) -> State:
        """The arrays of ``ic``; ``grad_v`` is empty unless ``velocity_gradient`` (36 B per
        particle in float32 that only the reconstructed viscosity reads)."""
        n, dev, T, V = model.n, model.device, model.scalar, model.vector
        f = model.numpy_dtype

        def scalar(values=None):
            return wp.zeros(n, dtype=T, device=dev) if values is None else wp.array(
                np.asarray(values, dtype=f), dtype=T, device=dev)

        def vector(values=None):
            return wp.zeros(n, dtype=V, device=dev) if values is None else wp.array(
                np.asarray(values, dtype=f), dtype=V, device=dev)

        kind = np.zeros(n, np.int32) if ic.kind is None else ic.kind.astype(np.int32)
        return cls(
            x=vector(ic.x), v=vector(ic.v), u=scalar(ic.u), m=scalar(ic.m), h=scalar(ic.h),
            id=wp.array(np.arange(n, dtype=np.int32), dtype=wp.int32, device=dev),
            kind=wp.array(kind, dtype=wp.int32, device=dev),
            rho=scalar(ic.rho), pressure=scalar(), sound_speed=scalar(), accel=vector(), du_dt=scalar(),
            v_pred=vector(ic.v), u_pred=scalar(ic.u), omega=scalar(np.ones(n)), div_v=scalar(),
            curl_v=scalar(),
            grad_v=wp.zeros(n if velocity_gradient else 0, dtype=matrix_type(T), device=dev),
            v_signal=scalar(), h_reach=scalar(),
            h_iterations=wp.zeros(n, dtype=wp.int32, device=dev),
            drho_dt=scalar(), rho_pred=scalar(ic.rho),
        )

    def permute(self, order: np.ndarray) -> None:
        """Reorder every particle array: new particle k is old particle ``order[k]``. All or
        nothing: a Ctrl-C during the copies is raised after the last one."""
        permuted = [(getattr(self, name), values[order]) for name, values in self.host().items()]
        interrupt = None
        for array, values in permuted:  # assign is safe to repeat
            interrupt = until_done(lambda: array.assign(values)) or interrupt
        if interrupt is not None:
            raise interrupt

    def host(self) -> dict[str, np.ndarray]:
        """Host copies of every per-particle array (views on the CPU), by field name (an empty
        ``grad_v`` is left out)."""
        n = self.m.shape[0]
        arrays = {f.name: getattr(self, f.name) for f in fields(self)}
        return {name: a.numpy() for name, a in arrays.items() if a.shape[0] == n}
