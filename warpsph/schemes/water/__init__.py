"""The water scheme: weakly compressible SPH with a free surface (see :mod:`.scheme`)."""

from .parameters import WaterNumerics, WaterPhysics
from .scheme import water_initial

__all__ = ["WaterNumerics", "WaterPhysics", "water_initial"]
