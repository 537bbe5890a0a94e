"""What a scene is (its parameters, initial particles, physics and reference) and how one is found.

A scene module defines ``SCENE = Scene(...)``. Built-in scenes live in ``warpsph.scenes``; any
other Python file defining ``SCENE`` can be run by path.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Protocol

import numpy as np

from .config import ConfigError, SmoothingKind, param
from .scheme import GasPhysics, WeaklyCompressiblePhysics
from .state import InitialConditions

BUILTIN = {
    "shock-tube": "warpsph.scenes.shock_tube",
    "sedov": "warpsph.scenes.sedov",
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
    #: (host arrays, n_fluid) -> {name: value}, recorded every step, written at outputs
    probes: Callable[[dict, int], dict] | None = None


@dataclass(frozen=True)
class Scene:
    name: str
    summary: str
    parameters: type  # frozen dataclass with a default for every field
    setup: Callable[[Any], SceneSetup]

    def defaults(self):
        return self.parameters()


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
    cfl: float = param(0.3, "Courant factor on h / v_sig", gt=0.0, le=1.0)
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
                          h_max_iterations=self.h_max_iterations)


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
        spec.loader.exec_module(module)
    scene = getattr(module, "SCENE", None)
    if not isinstance(scene, Scene):
        raise ConfigError(f"{name}: the module defines no SCENE = Scene(...)")
    return scene
