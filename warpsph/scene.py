"""What a scene is (its parameters, initial particles, physics and reference) and how one is found.

A scene module defines ``SCENE = Scene(...)``. Built-in scenes live in ``warpsph.scenes``; any
other Python file defining ``SCENE`` can be run by path.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import math
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Protocol

import numpy as np

from .geometry import Domain

from .config import ConfigError, SmoothingKind, param
from .scheme import GasPhysics, WeaklyCompressiblePhysics
from .state import InitialConditions
from .units import CODE, Units

BUILTIN = {
    "shock-tube": "warpsph.scenes.shock_tube",
    "sedov": "warpsph.scenes.sedov",
    "dam-break": "warpsph.scenes.dam_break",
    "hydrostatic": "warpsph.scenes.hydrostatic",
    "noh": "warpsph.scenes.noh",
}

#: default eta = h (rho/m)^(1/d) per smoothing function (neighbour target)
DEFAULT_ETA = {SmoothingKind.CUBIC_SPLINE: 1.2, SmoothingKind.WENDLAND_C2: 1.3,
               SmoothingKind.QUINTIC_SPLINE: 1.0}


class Reference(Protocol):
    """A scene's exact or experimental reference: errors of the final state (host arrays,
    fluid first) and of the probe series (one dict per step)."""

    def errors(self, host: dict[str, np.ndarray], t: float, probes: list[dict]) -> dict[str, Any]: ...


@dataclass(frozen=True)
class SceneSetup:
    initial: InitialConditions
    physics: GasPhysics | WeaklyCompressiblePhysics
    t_end: float
    reference: Reference | None = None
    #: (host arrays, n_fluid) -> {name: value}, recorded every step, written at outputs; the
    #: arrays are in memory order (sorted by cell), not id order: fluid first, then walls
    probes: Callable[[dict, int], dict] | None = None
    #: the box the moving particles must stay in; leaving it stops the run
    domain: Domain | None = None


@dataclass(frozen=True)
class Scene:
    name: str
    summary: str
    parameters: type  # frozen dataclass with a default for every field
    setup: Callable[[Any], SceneSetup]
    units: Units = CODE  # the base units of its parameters and outputs
    script: Path | None = None  # the file of a scene given by path (set by load_scene)

    def defaults(self):
        return self.parameters()

    def build(self, params) -> SceneSetup:
        """``setup(params)``, with its failures as one-line ConfigErrors: a scene that needs more
        memory than there is, and any error raised inside a user's scene script (with the
        script's file and line; ``--debug`` shows the traceback)."""
        try:
            return self.setup(params)
        except ConfigError:
            raise
        except MemoryError as err:
            raise ConfigError(f"{self.name}: the particles of these parameters do not fit in "
                              f"memory ({err})") from err
        except Exception as err:
            if self.script is None:
                raise  # a bug in a built-in scene: the traceback is the report
            raise ConfigError(f"scene script {_where(err, self.script)}: in setup(): "
                              f"{type(err).__name__}: {err}") from err


@dataclass(frozen=True)
class GasNumerics:
    """Numerical parameters shared by every gas-dynamics scene."""

    smoothing: SmoothingKind = param(SmoothingKind.CUBIC_SPLINE, "smoothing function: "
                                     + ", ".join(k.value for k in SmoothingKind))
    eta: float | None = param(None, "h = eta (m/rho)^(1/d); auto: 1.2 cubic, 1.3 Wendland C2, "
                              "1.0 quintic", gt=0.5, le=3.0)
    alpha: float = param(1.0, "Monaghan viscosity alpha", ge=0.0)
    beta: float = param(2.0, "Monaghan viscosity beta", ge=0.0)
    balsara: bool = param(False, "Balsara (1995) shear switch on the viscosity")
    reconstruct: bool = param(False, "viscosity on velocities reconstructed linearly to the pair "
                              "midpoint (slope-limited): none in smooth compression")
    conduction: float = param(0.0, "artificial conductivity alpha_u (Price 2008), signal speed "
                              "|v_ij . r_ij|", ge=0.0, le=2.0)
    cfl: float = param(0.3, "Courant factor on h / v_sig (stable below ~0.5)", gt=0.0, le=10.0)
    force_factor: float = param(0.25, "factor of the acceleration criterion sqrt(h/|a|)", gt=0.0,
                                le=1.0)
    h_tolerance: float = param(1e-5, "relative tolerance of the smoothing-length iteration",
                               gt=0.0, lt=0.1)
    h_max_iterations: int = param(30, "passes allowed to the smoothing-length iteration", ge=1)

    def resolved_eta(self) -> float:
        return DEFAULT_ETA[self.smoothing] if self.eta is None else self.eta

    def gas_physics(self, dim: int, gamma: float) -> GasPhysics:
        return GasPhysics(dim=dim, gamma=gamma, smoothing=self.smoothing, eta=self.resolved_eta(),
                          alpha=self.alpha, beta=self.beta, balsara=self.balsara, cfl=self.cfl,
                          force_factor=self.force_factor, h_tolerance=self.h_tolerance,
                          h_max_iterations=self.h_max_iterations, reconstruct=self.reconstruct,
                          conduction=self.conduction)


@dataclass(frozen=True)
class WaterNumerics:
    """Numerical parameters shared by the free-surface (weakly compressible) scenes."""

    smoothing: SmoothingKind = param(SmoothingKind.WENDLAND_C2, "smoothing function: "
                                     + ", ".join(k.value for k in SmoothingKind))
    eta: float = param(1.5, "fixed h = eta dx", gt=0.5, le=3.0)
    alpha: float = param(0.02, "Monaghan viscosity alpha (no beta)", ge=0.0, le=1.0)
    delta: float = param(0.1, "delta-SPH density diffusion coefficient", ge=0.0, le=1.0)
    c0_factor: float = param(10.0, "c0 = c0_factor sqrt(2 g H), H the water height", gt=1.0)
    cfl: float = param(0.25, "Courant factor on h / (c0 + max |v|) (stable below ~0.4)", gt=0.0,
                       le=10.0)
    force_factor: float = param(0.25, "factor of the acceleration criterion sqrt(h/|a|)", gt=0.0,
                                le=1.0)
    rho0: float = param(1000.0, "reference density", "kg/m^d", gt=0.0)
    g: float = param(9.81, "gravity", "m/s^2", gt=0.0)

    def water_physics(self, dim: int, height: float) -> WeaklyCompressiblePhysics:
        gravity = [0.0, 0.0, 0.0]
        gravity[dim - 1] = -self.g
        return WeaklyCompressiblePhysics(
            dim=dim, smoothing=self.smoothing, rho0=self.rho0,
            c0=self.c0_factor * math.sqrt(2.0 * self.g * height), gravity=tuple(gravity),
            alpha=self.alpha, delta=self.delta, cfl=self.cfl, force_factor=self.force_factor)

    def wall_layers(self) -> int:
        """Enough wall layers to fill the kernel support of a fluid particle at the wall."""
        from .kernels.smoothing import SUPPORT

        return math.ceil(SUPPORT[self.smoothing] * self.eta - 1e-9)

    def hydrostatic_column(self, physics: WeaklyCompressiblePhysics, z: np.ndarray,
                           surface: float) -> np.ndarray:
        """Density of water at rest at heights z below a free surface (inverse Tait)."""
        b = physics.c0**2 * physics.rho0 / 7.0
        return physics.rho0 * (1.0 + physics.rho0 * self.g * (surface - z) / b) ** (1.0 / 7.0)


def water_initial(numerics: WaterNumerics, physics: WeaklyCompressiblePhysics, fluid: np.ndarray,
                  walls: np.ndarray, dx: float, surface: float) -> InitialConditions:
    """Fluid at hydrostatic density below ``surface`` followed by wall particles, at rest."""
    dim = physics.dim
    x = np.concatenate([fluid, walls])
    n, n_fluid = len(x), len(fluid)
    kind = np.zeros(n, dtype=np.int32)
    kind[n_fluid:] = 1
    rho = np.full(n, physics.rho0)
    rho[:n_fluid] = numerics.hydrostatic_column(physics, fluid[:, dim - 1], surface)
    return InitialConditions(x=x, v=np.zeros((n, 3)), u=np.zeros(n),
                             m=np.full(n, physics.rho0 * dx**dim), h=np.full(n, numerics.eta * dx),
                             kind=kind, rho=rho)


def script_main(path: str) -> int:
    """``python scenes/<name>.py [run options]``: the same as ``warpsph run <path> ...``."""
    from .cli import main

    return main(["run", path, *sys.argv[1:]])


def _where(err: Exception, path: Path) -> str:
    """file:line of the error inside the scene script (or the script itself)."""
    if isinstance(err, SyntaxError) and err.lineno:
        return f"{err.filename}:{err.lineno}"
    script = str(path.resolve())
    frames = [f for f in traceback.extract_tb(err.__traceback__) if f.filename == script]
    return f"{path}:{frames[-1].lineno}" if frames else str(path)


def load_scene(name: str) -> Scene:
    """A built-in scene by name, or the ``SCENE`` of a Python file given by path."""
    if name in BUILTIN:
        module = importlib.import_module(BUILTIN[name])
    else:
        path = Path(name)
        if path.suffix != ".py" or not path.is_file():
            raise ConfigError(f"unknown scene {name!r}; built-in scenes: {', '.join(BUILTIN)}")
        spec = importlib.util.spec_from_file_location(f"warpsph_user_scene_{path.stem}", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # dataclasses resolve annotations through it
        try:
            spec.loader.exec_module(module)
        except Exception as err:  # a broken scene script: say where, in one line
            raise ConfigError(f"scene script {_where(err, path)}: {type(err).__name__}: {err}") from err
    scene = getattr(module, "SCENE", None)
    if not isinstance(scene, Scene):
        raise ConfigError(f"{name}: the module defines no SCENE = Scene(...)")
    return scene if name in BUILTIN else dataclasses.replace(scene, script=Path(name))
