"""Experimental reference data shipped with warpsph (``warpsph/exact/data``)."""

from __future__ import annotations

import functools
from importlib import resources

import numpy as np


@functools.cache
def martin_moyce_front() -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce (1952), Phil. Trans. R. Soc. A 244:312, doi 10.1098/rsta.1952.0006:
    surge front Z = x/a against T = t sqrt(2 g / a) of a collapsing column with n^2 = 2."""
    text = resources.files("warpsph.exact").joinpath("data/martin_moyce_1952_front_n2_2.csv").read_text()
    rows = [line for line in text.splitlines() if line and not line.startswith("#")]
    data = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    return data[:, 0], data[:, 1]
