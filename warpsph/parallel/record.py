"""The step report over several ranks: each rank reduces its own particles (ghosts weigh 0 in
the sums, and count in the extrema as the exact copies they are); the records are combined
over the ranks in one allreduce of a small float64 array (its first part summed, the rest
maximised: the minima negated, the Newton flag, the full list's miss flag (so every rank
rebuilds its list when any rank's pass reached past a row, as one rank would), each point probe
from the rank whose box holds its point), and the time step is decided again from the combined
totals on every rank, so every rank takes the same dt, the same output landing and the same
decisions from the same summary."""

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


def combine_record(ranks: Ranks, record: np.ndarray, point_owners: tuple[int, ...]):
    """(totals, Newton flag, list miss flag, point probe values) of every rank's ``record`` (a
    one-element structured array of the step report's dtype)."""
    totals = record["totals"]
    criteria = totals["criteria"][0]
    points = np.zeros(len(point_owners))
    for k, owner in enumerate(point_owners):
        if owner == ranks.rank:
            points[k] = record["points"][0][k]
    sums, maxima, minima = (_pack(totals, names) for names in (SUMS, MAXIMA, MINIMA))
    n_sums, n_max, n_min = len(sums), len(maxima), len(minima)
    summed = np.concatenate([sums, points])
    maxed = np.concatenate([maxima, criteria[2:], -minima, -criteria[:2],
                            [float(record["newton_failed"][0]),
                             float(record["list_missed"][0])]])
    both = ranks.allreduce_sum_max(np.concatenate([summed, maxed]), len(summed))
    summed, maxed = both[:len(summed)], both[len(summed):]
    out = totals.copy()
    _unpack(out, SUMS, summed[:n_sums])
    _unpack(out, MAXIMA, maxed[:n_max])
    _unpack(out, MINIMA, -maxed[n_max + 1:n_max + 1 + n_min])
    out["criteria"][0] = np.concatenate([-maxed[n_max + 1 + n_min:n_max + 3 + n_min],
                                         maxed[n_max:n_max + 1]])
    return out, bool(maxed[-2]), bool(maxed[-1]), [float(v) for v in summed[n_sums:]]
