"""The gas scheme: GADGET-2-style SPH for an ideal gas (see :mod:`.scheme`)."""

from .parameters import DEFAULT_ETA, GasNumerics, GasPhysics

__all__ = ["DEFAULT_ETA", "GasNumerics", "GasPhysics"]
