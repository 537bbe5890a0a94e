"""Sorting the particles by grid cell (issue 7): a canonical order that changes no result
beyond round-off."""

import numpy as np

from warpsph.config import Precision
from warpsph.ordering import cell_order

from .test_threads import final_snapshot


def test_cell_order_is_canonical_and_sorted_by_cell():
    rng = np.random.default_rng(3)
    x = rng.random((500, 3))
    ids = np.arange(500)
    order = cell_order(x, ids, 0.1, [(0, 400), (400, 500)])
    assert sorted(order[:400]) == list(range(400)) and sorted(order[400:]) == list(range(400, 500))
    # the same particles arriving in another order end in the same sequence of ids
    shuffle = np.concatenate([rng.permutation(400), 400 + rng.permutation(100)])
    again = cell_order(x[shuffle], ids[shuffle], 0.1, [(0, 400), (400, 500)])
    assert np.array_equal(ids[shuffle][again], ids[order])
    # the hash grid's cells (edge 0.1, from the origin) are non-decreasing along each range,
    # x fastest, as the grid's query visits them
    cell = np.floor(x[order] / 0.1).astype(int)
    key = (cell[:, 2] * 10 + cell[:, 1]) * 10 + cell[:, 0]
    assert np.all(np.diff(key[:400]) >= 0) and np.all(np.diff(key[400:]) >= 0)
    # counted x slowest (a half Verlet list's scheme), z fastest
    order = cell_order(x, ids, 0.1, [(0, 400), (400, 500)], x_slowest=True)
    cell = np.floor(x[order] / 0.1).astype(int)
    key = (cell[:, 0] * 10 + cell[:, 1]) * 10 + cell[:, 2]
    assert np.all(np.diff(key[:400]) >= 0) and np.all(np.diff(key[400:]) >= 0)


def run(tmp_path, reorder_every):
    _, groups = final_snapshot(tmp_path / f"r{reorder_every}", "sedov", ["dim=2", "n=50", "t_end=0.02"],
                               precision=Precision.FLOAT64, outputs=2, reorder_every=reorder_every)
    return groups["PartType0"]


def test_sorting_changes_results_by_round_off_only(tmp_path):
    """Sorting changes the order of the neighbour sums only: float64 results agree to 1e-9
    (relative) after 100+ steps; snapshots are in id order either way."""
    plain, sorted_ = run(tmp_path, 0), run(tmp_path, 3)
    assert np.array_equal(plain["ParticleIDs"], sorted_["ParticleIDs"])
    assert np.array_equal(plain["ParticleIDs"], np.arange(len(plain["ParticleIDs"])))
    for name in ("Coordinates", "Velocities", "Density", "InternalEnergy"):
        a, b = plain[name], sorted_[name]
        scale = np.abs(a).max()
        assert np.abs(a - b).max() <= 1e-9 * scale, name
