"""Typed run configuration: enums, parameter declarations and strict ``--set`` overrides.

A scene declares its parameters as a frozen dataclass whose fields carry a :func:`param`
description (unit, meaning, bounds). :func:`apply_overrides` turns ``NAME=VALUE`` strings into
a new instance, rejecting unknown names, wrong types and out-of-range values with a
:class:`ConfigError` whose message is one line.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import types
import typing
from dataclasses import dataclass, field
from typing import Any


class ConfigError(ValueError):
    """Bad user input (unknown parameter, wrong type, impossible value): CLI exit code 2."""


class SmoothingKind(enum.Enum):
    """The SPH smoothing function W(r, h)."""

    CUBIC_SPLINE = "cubic_spline"  # Monaghan & Lattanzio (1985) M4, support 2h
    WENDLAND_C2 = "wendland_c2"  # Wendland (1995), Dehnen & Aly (2012), support 2h
    QUINTIC_SPLINE = "quintic_spline"  # Morris et al. (1997) M6, support 3h


class Formulation(enum.Enum):
    """How the gas scheme symmetrises its pair terms (warpsph.schemes.gas)."""

    # each particle's own h in the density, grad-h factors Omega in the forces (Springel &
    # Hernquist 2002): exactly energy-conserving with adaptive h
    GRAD_H = "grad_h"
    # the kernel averaged over the pair, (W(h_i) + W(h_j)) / 2, in the density, the momentum and
    # the energy equations (Hernquist & Katz 1989; Springel et al. 2001, GADGET-1)
    KERNEL_AVERAGE = "kernel_average"


class NeighbourMode(enum.Enum):
    """How a scheme finds the neighbours of its passes (warpsph.neighbours)."""

    LIST = "list"  # a Verlet list with a skin, reused over steps
    GRID = "grid"  # the hash grid's query, rebuilt every step


class PressureSolver(enum.Enum):
    """How the water scheme gets its pressure (warpsph.schemes.water, warpsph.schemes.dfsph)."""

    WCSPH = "wcsph"  # weakly compressible: the Tait equation of state of the density
    DFSPH = "dfsph"  # incompressible: divergence-free SPH (Bender & Koschier 2015, 2017)


class Precision(enum.Enum):
    FLOAT32 = "float32"
    FLOAT64 = "float64"


@dataclass(frozen=True)
class RunOptions:
    """How a run is executed, as opposed to what is simulated (the scene parameters)."""

    device: str = "cpu"
    precision: Precision = Precision.FLOAT32
    outputs: int = 20
    quiet: bool = False
    threads: int | None = None  # CPU threads per launch; None: every core available
    reorder_every: int = 10  # sort by grid cell every K steps (a list: its next rebuild); 0: never


def param(default: Any, doc: str, unit: str = "", *, gt: float | None = None,
          ge: float | None = None, le: float | None = None, lt: float | None = None) -> Any:
    """A scene parameter: its default, meaning, unit and bounds (checked by :func:`validate`)."""
    return field(default=default, metadata=dict(doc=doc, unit=unit, gt=gt, ge=ge, le=le, lt=lt))


def _field_type(cls: type, f: dataclasses.Field) -> tuple[type, bool]:
    """The concrete type of a field and whether it may be None (``float | None``)."""
    hint = typing.get_type_hints(cls)[f.name]
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = [a for a in args if a is not type(None)]
        return inner, True
    return hint, False


def _parse(text: str, kind: type, optional: bool, name: str) -> Any:
    if optional and text.lower() in ("none", "auto"):
        return None
    is_enum = isinstance(kind, type) and issubclass(kind, enum.Enum)
    try:
        if kind is bool:
            return {"1": True, "true": True, "yes": True, "on": True,
                    "0": False, "false": False, "no": False, "off": False}[text.lower()]
        if is_enum:
            return kind(text.lower())
        value = kind(text)
        if kind is float and not math.isfinite(value):
            raise ValueError
        return value
    except (KeyError, ValueError):
        expected = ("one of " + ", ".join([m.value for m in kind] + ["auto"] * optional)
                    if is_enum else f"a finite {kind.__name__}" + " or auto" * optional)
        raise ConfigError(f"parameter {name}={text!r}: expected {expected}") from None


def validate(params: Any) -> None:
    """Check every field of a parameter dataclass against the bounds declared by :func:`param`."""
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        if value is None or isinstance(value, (bool, enum.Enum)):
            continue
        meta = f.metadata
        for key, ok, word in (("gt", lambda v, b: v > b, ">"), ("ge", lambda v, b: v >= b, ">="),
                              ("lt", lambda v, b: v < b, "<"), ("le", lambda v, b: v <= b, "<=")):
            bound = meta.get(key)
            if bound is not None and not ok(value, bound):
                raise ConfigError(f"parameter {f.name}={value}: must be {word} {bound}")


def apply_overrides(params: Any, assignments: list[str]) -> Any:
    """Return ``params`` with ``NAME=VALUE`` assignments applied, parsed and validated."""
    names = {f.name: f for f in dataclasses.fields(params)}
    changes: dict[str, Any] = {}
    for item in assignments:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ConfigError(f"--set {item!r}: expected NAME=VALUE")
        if name not in names:
            raise ConfigError(f"unknown parameter {name!r}; known: {', '.join(names)}")
        kind, optional = _field_type(type(params), names[name])
        changes[name] = _parse(text.strip(), kind, optional, name)
    result = dataclasses.replace(params, **changes)
    validate(result)
    return result


def describe(params: Any) -> list[tuple[str, str, str, str]]:
    """Rows (name, value, unit, meaning) for ``warpsph show``."""
    rows = []
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        shown = value.value if isinstance(value, enum.Enum) else ("auto" if value is None else str(value))
        rows.append((f.name, shown, f.metadata.get("unit", ""), f.metadata.get("doc", "")))
    return rows


def to_jsonable(obj: Any) -> Any:
    """Dataclasses, enums and tuples as plain JSON values."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_jsonable(v) for k, v in obj.items()}
    return obj
