"""The step report over several ranks: each rank reduces its own particles (ghosts weigh 0 in
the sums, and count in the extrema as the exact copies they are); the totals are combined over
the ranks field by field (three allreduces of float64: the sums, the minima, the maxima) and
the time step is decided again from them on every rank, so every rank takes the same dt, the
same output landing and the same decisions from the same summary."""

from __future__ import annotations

import numpy as np

from .comm import Ranks

SUMS = ("mass", "momentum", "momentum_abs", "kinetic", "internal", "potential", "h_sum", "inside")
MINIMA = ("rho_min", "h_min", "u_min", "lower", "all_lower", "finite")
MAXIMA = ("rho_max", "h_max", "upper", "all_upper", "displacement", "speed", "probes")


def _pack(totals: np.ndarray, names) -> np.ndarray:
    return np.concatenate([np.ravel(totals[name]).astype(np.float64) for name in names])


def _unpack(totals: np.ndarray, names, flat: np.ndarray) -> None:
    k = 0
    for name in names:
        size = int(np.prod(totals[name].shape[1:], dtype=int))
        totals[name] = flat[k:k + size].reshape(totals[name].shape).astype(totals[name].dtype)
        k += size


def combine_totals(ranks: Ranks, totals: np.ndarray) -> np.ndarray:
    """The ranks' Totals (a one-element structured array of the record's dtype) combined."""
    out = totals.copy()
    criteria = totals["criteria"][0]
    minima = np.concatenate([_pack(totals, MINIMA), criteria[:2]])
    maxima = np.concatenate([_pack(totals, MAXIMA), criteria[2:]])
    _unpack(out, SUMS, ranks.allreduce(_pack(totals, SUMS), "sum"))
    minima = ranks.allreduce(minima, "min")
    maxima = ranks.allreduce(maxima, "max")
    _unpack(out, MINIMA, minima[:-2])
    _unpack(out, MAXIMA, maxima[:-1])
    out["criteria"][0] = np.concatenate([minima[-2:], maxima[-1:]])
    return out
