"""The water scheme's parameters: every default written once, here.

:class:`WaterNumerics` is what a free-surface scene inherits; :class:`WaterPhysics` adds what the
scene decides (dimension, water height, particle spacing) and the constants that follow: the
speed of sound c0, gravity, the Tait constant B = c0^2 rho0 / 7 and the fixed h.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ...config import NeighbourMode, PressureSolver, SmoothingKind, param
from ...kernels.smoothing import SUPPORT


@dataclass(frozen=True)
class WaterNumerics:
    """Numerical parameters shared by the free-surface (weakly compressible) scenes."""

    smoothing: SmoothingKind = param(SmoothingKind.WENDLAND_C2, "smoothing function: "
                                     + ", ".join(k.value for k in SmoothingKind))
    eta: float = param(1.5, "fixed h = eta (m/rho0)^(1/d) = eta dx", gt=0.5, le=3.0)
    alpha: float = param(0.02, "Monaghan viscosity alpha (no beta)", ge=0.0, le=1.0)
    wall_viscosity: bool = param(True, "the artificial viscosity also between fluid and wall "
                                 "particles: a no-slip friction of nu = alpha h c0 / (2 (d + 2)) "
                                 "(off: free-slip walls)")
    wall_contact: float = param(0.25, "how close to a wall's surface (in dx) a fluid particle's "
                                "centre comes before its velocity towards the wall is removed "
                                "(the walls' no-penetration condition; fluid at rest stands 0.5 "
                                "dx from a wall)", gt=0.0, le=0.5)
    delta: float = param(0.1, "delta-SPH density diffusion coefficient", ge=0.0, le=1.0)
    c0_factor: float = param(10.0, "c0 = c0_factor sqrt(2 g H), H the water height", gt=1.0)
    cfl: float = param(0.25, "Courant factor on h / (c0 + max |v|) (stable below ~0.4)", gt=0.0,
                       le=10.0)
    force_factor: float = param(0.25, "factor of the acceleration criterion sqrt(h/|a|)", gt=0.0,
                                le=1.0)
    rho0: float = param(1000.0, "reference density", "kg/m^d", gt=0.0)
    g: float = param(9.81, "gravity", "m/s^2", gt=0.0)
    neighbours: NeighbourMode = param(NeighbourMode.LIST, "neighbour search: list (Verlet list "
                                      "with a skin, reused over steps) or grid (every step)")
    skin: float = param(0.3, "the Verlet list's skin, in units of h", gt=0.0, le=2.0)
    solver: PressureSolver = param(PressureSolver.WCSPH, "pressure solver: wcsph (weakly "
                                   "compressible, the Tait equation) or dfsph (incompressible: "
                                   "divergence-free SPH, Bender & Koschier 2017)")
    density_error: float = param(0.05, "dfsph: the density solver's tolerance on the fluid's "
                                 "mean density excess", "%", gt=0.0, le=10.0)
    divergence_error: float = param(0.1, "dfsph: the divergence solver's tolerance on the "
                                    "fluid's mean density rate times dt", "%", gt=0.0, le=10.0)
    min_iterations: int = param(2, "dfsph: the fewest iterations of the density solver", ge=1,
                                le=100)
    max_iterations: int = param(100, "dfsph: the most iterations of either solver (a solve "
                                "that has not converged by then stops the run)", ge=1, le=10000)
    relaxation: float | None = param(None, "dfsph: the share of its Jacobi step each iteration "
                                     "takes; auto: 1 in 2-D (Bender & Koschier's), 0.5 in 3-D "
                                     "(larger ones gained energy there at eta 1.5, 113 "
                                     "neighbours)", gt=0.0, le=1.0)
    dfsph_cfl: float = param(0.4, "dfsph: dt = dfsph_cfl dx / max |v| (SPlisHSPlasH's rule, "
                             "0.4 particle diameters at its dam break's cflFactor 1)", gt=0.0,
                             le=1.0)
    dt_max: float = param(0.005, "dfsph: the largest time step", "s", gt=0.0)

    def water_physics(self, dim: int, height: float, dx: float) -> WaterPhysics:
        """The physics of a scene with these numerics, water ``height`` deep at rest, particles
        ``dx`` apart."""
        numerics = {f.name: getattr(self, f.name) for f in dataclasses.fields(WaterNumerics)}
        return WaterPhysics(dim=dim, height=height, dx=dx, **numerics)

    def wall_layers(self) -> int:
        """The wall layers, dx apart, that fill the kernel support of a fluid particle at rest
        at the wall (its centre dx/2 from the surface, layer k's (k + 1) dx from it): those
        closer than the support (Wendland C2 at eta 1.5: 2; a third, 3 dx away, would add
        nothing at rest and under 3e-4 of W(0) to fluid at the contact distance dx/4)."""
        return math.ceil(SUPPORT[self.smoothing] * self.eta - 1.0 - 1e-9)


@dataclass(frozen=True, kw_only=True)
class WaterPhysics(WaterNumerics):
    """Free-surface water: Tait EOS, continuity density with delta-SPH, walls, gravity."""

    dim: int
    height: float  # H of c0 = c0_factor sqrt(2 g H)
    dx: float  # particle spacing
    c0: float = field(init=False)
    gravity: tuple[float, float, float] = field(init=False)  # -g along the last axis in use

    def __post_init__(self):
        gravity = [0.0, 0.0, 0.0]
        gravity[self.dim - 1] = -self.g
        object.__setattr__(self, "c0", self.c0_factor * math.sqrt(2.0 * self.g * self.height))
        object.__setattr__(self, "gravity", tuple(gravity))

    @property
    def tait_b(self) -> float:
        """B of the Tait equation P = B ((rho/rho0)^7 - 1): c0^2 rho0 / 7."""
        return self.c0**2 * self.rho0 / 7.0

    @property
    def h(self) -> float:
        """The fixed smoothing length, eta dx."""
        return self.eta * self.dx

    @property
    def jacobi_relaxation(self) -> float:
        """``relaxation``, or its default for the dimension: 1 in 2-D, 0.5 in 3-D (the 3-D dam
        break at a/20 gained energy at 1 and ran at 0.85-0.5; the dam break onto a box gained 1 %
        of its energy at the impact at 0.7, at dx 0.04 and 0.0275, and ran at 0.5; in 2-D 0.7
        took twice the iterations of 1 and 0.5 stalled)."""
        if self.relaxation is not None:
            return self.relaxation
        return 1.0 if self.dim < 3 else 0.5

    @property
    def nu(self) -> float:
        """The kinematic viscosity of the artificial viscosity, alpha h c0 / (2 (d + 2))
        (Monaghan 2005, eq. 4.7); the incompressible solver's laminar viscosity."""
        return self.alpha * self.h * self.c0 / (2 * (self.dim + 2))

    def hydrostatic_series(self, dtype) -> bool:
        """Whether the delta-SPH hydrostatic correction's argument rho0 g . x_ji / B stays within
        the range of its series in precision ``dtype`` for every pair (|x_ji| < support h)."""
        from .terms import SERIES_LIMIT

        bound = self.rho0 * self.g * SUPPORT[self.smoothing] * self.h / self.tait_b
        return bound < SERIES_LIMIT[np.dtype(dtype).itemsize]

    def hydrostatic_density(self, depth):
        """Density of water at rest ``depth`` below a free surface: dp/dz = -rho g with the Tait
        equation, integrated exactly, rho = rho0 (1 + (6/7) rho0 g depth / B)^(1/6) (the
        incompressible p = rho0 g depth instead leaves the water heavier than its pressure
        holds by rho - rho0: a still tank started from it settled 0.5 % above rho0 g depth).
        Incompressible water (``solver=dfsph``): rho0."""
        if self.solver is PressureSolver.DFSPH:
            return np.full_like(np.asarray(depth, dtype=float), self.rho0)
        return self.rho0 * (1.0 + 6.0 / 7.0 * self.rho0 * self.g * depth / self.tait_b) ** (1.0 / 6.0)

    def hydrostatic_pressure(self, depth):
        """The Tait pressure of :meth:`hydrostatic_density`: B ((rho/rho0)^7 - 1), which is
        rho0 g depth (1 + g depth / (2 c0^2)) to second order; incompressible water's
        rho0 g depth."""
        if self.solver is PressureSolver.DFSPH:
            return self.rho0 * self.g * np.asarray(depth, dtype=float)
        return self.tait_b * ((self.hydrostatic_density(depth) / self.rho0) ** 7 - 1.0)

    def scheme(self, model, solids: tuple = ()):
        """The water scheme for ``model``, its walls filling ``solids`` (warpsph.geometry.Box)."""
        if self.solver is PressureSolver.DFSPH:
            from ..dfsph.scheme import DFSPHScheme

            return DFSPHScheme(self, model, solids)
        from .scheme import WaterScheme

        return WaterScheme(self, model, solids)
