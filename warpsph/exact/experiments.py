"""Experimental reference data shipped with warpsph (``warpsph/exact/data``)."""

from __future__ import annotations

import functools
from importlib import resources

import numpy as np


def _table(name: str) -> np.ndarray:
    """The numbers of ``data/<name>`` (comment lines and the header row skipped)."""
    text = resources.files("warpsph.exact").joinpath(f"data/{name}").read_text()
    rows = [line for line in text.splitlines() if line and not line.startswith("#")]
    return np.array([[float(v) for v in row.split(",")] for row in rows[1:]])


@functools.cache
def martin_moyce_front() -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce (1952), Phil. Trans. R. Soc. A 244:312, doi 10.1098/rsta.1952.0006:
    surge front Z = x/a against T = t sqrt(2 g / a) of a collapsing column with n^2 = 2."""
    data = _table("martin_moyce_1952_front_n2_2.csv")
    return data[:, 0], data[:, 1]


@functools.cache
def kleefsman_pressure(probe: str) -> tuple[np.ndarray, np.ndarray]:
    """Kleefsman et al. (2005), J. Comput. Phys. 206:363 (SPHERIC benchmark test 2): the
    pressure at probe P1 or P3 on the box's front face, p / (rho g H) against T = t sqrt(g/H)
    (H = 0.55 m), digitised."""
    data = _table(f"kleefsman_2005_{probe.lower()}.csv")
    return data[:, 0], data[:, 1]
