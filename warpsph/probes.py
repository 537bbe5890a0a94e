"""Probes: values a scene records at every step (written to ``probes.csv`` at every output).

Extremum probes are reduced on the device with the step report (warpsph.kernels.reduce): the
largest coordinate along an axis over the fluid, optionally only below a plane, or the largest
speed. Their values reach the host in the report, with nothing else copied.
"""

from __future__ import annotations

from dataclasses import dataclass

#: a reduction that found no particle reads below this
EMPTY = -1.0e299


@dataclass(frozen=True)
class Highest:
    """The largest coordinate ``axis`` of the fluid particles (plus ``offset``: the particles'
    half spacing makes it an edge), only over those with x[below_axis] < below when
    ``below_axis`` is given; ``empty`` where no particle qualifies."""

    name: str
    axis: int
    offset: float = 0.0
    below_axis: int | None = None
    below: float = 0.0
    empty: float = 0.0

    def encode(self) -> tuple[int, int, float]:
        return self.axis, -1 if self.below_axis is None else self.below_axis, float(self.below)

    def value(self, reduced: float) -> float:
        return reduced + self.offset if reduced > EMPTY else self.empty


@dataclass(frozen=True)
class FastestSpeed:
    """The largest |v| of the fluid particles."""

    name: str

    def encode(self) -> tuple[int, int, float]:
        return -1, -1, 0.0

    def value(self, reduced: float) -> float:
        return reduced
