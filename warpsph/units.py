"""The units a scene's numbers are in, and the unit of every output field.

A scene states its base units (length, mass, time) once: the water scenes are in SI (m, kg, s),
the gas scenes in code units (no symbol; the problems are scale-free). Every output field's unit
follows from the base units and the dimension (density is mass / length^d: a 2-D density is a
mass per area). The factors to CGS are what GADGET-style readers (yt) expect in a snapshot's
``/Units`` group (``UnitLength_in_cm`` ...).
"""

from __future__ import annotations

from dataclasses import dataclass

#: exponents (length, mass, time) of every output field; d stands for the dimension
FIELD_DIMENSIONS = {
    "position": (1, 0, 0),
    "velocity": (1, 0, -1),
    "mass": (0, 1, 0),
    "density": ("-d", 1, 0),
    "pressure": ("2-d", 1, -2),  # force per length^(d-1): Pa in 3-D
    "internal_energy": (2, 0, -2),  # specific: energy per mass
    "sound_speed": (1, 0, -1),
    "smoothing_length": (1, 0, 0),
    "time": (0, 0, 1),
    "acceleration": (1, 0, -2),
}


def _exponent(e, dim: int) -> int:
    return {"-d": -dim, "2-d": 2 - dim}.get(e, e) if isinstance(e, str) else e


@dataclass(frozen=True)
class Units:
    """Base units: their symbols ("" for code units) and their sizes in cm, g and s."""

    length: str = ""
    mass: str = ""
    time: str = ""
    length_in_cm: float = 1.0
    mass_in_g: float = 1.0
    time_in_s: float = 1.0

    @property
    def code_units(self) -> bool:
        return not (self.length or self.mass or self.time)

    def of(self, field: str, dim: int) -> str:
        """The unit of ``field`` in ``dim`` dimensions as text, e.g. "kg m^-3"; "" in code units
        or for a dimensionless field; unknown fields raise KeyError."""
        if self.code_units:
            return ""
        length, mass, time = (_exponent(e, dim) for e in FIELD_DIMENSIONS[field])
        parts = [symbol if e == 1 else f"{symbol}^{e}"  # mass first, as one writes kg m^-3
                 for symbol, e in ((self.mass, mass), (self.length, length), (self.time, time)) if e]
        return " ".join(parts)

    def label(self, field: str, dim: int) -> str:
        """``field`` with its unit for a colour bar or an axis: "density [kg m^-2]", or
        "density (code units)"."""
        name = field.replace("_", " ")
        if self.code_units:
            return f"{name} (code units)"
        unit = self.of(field, dim)
        return f"{name} [{unit}]" if unit else name

    def cgs(self) -> dict[str, float]:
        """The GADGET / SWIFT ``/Units`` attributes."""
        return {"UnitLength_in_cm": self.length_in_cm, "UnitMass_in_g": self.mass_in_g,
                "UnitVelocity_in_cm_per_s": self.length_in_cm / self.time_in_s,
                "UnitTime_in_s": self.time_in_s, "UnitCurrent_in_cgs": 1.0,
                "UnitTemp_in_cgs": 1.0}


SI = Units(length="m", mass="kg", time="s", length_in_cm=100.0, mass_in_g=1000.0, time_in_s=1.0)
CODE = Units()
