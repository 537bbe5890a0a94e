"""The Verlet list against the grid (issue 16): each water kernel gives the grid's result to
round-off over a list, also after the particles moved within half the skin and for particles
whose list did not fit its capacity; a list is rebuilt when it must be."""

import numpy as np
import pytest
import warp as wp

from warpsph.config import NeighbourMode, RunOptions, apply_overrides
from warpsph.neighbours import MAX_BIN_CELLS, NeighbourSearch, bin_box
from warpsph.ordering import MemoryOrder
from warpsph.runner import run_scene
from warpsph.scene import load_scene
from warpsph.schemes.water.stages import FluidPass

from ..device import DEVICE
from .test_water import water_state

STAGES = ("eos", "walls", "fluid")
OUTPUTS = ("pressure", "rho_pred", "sound_speed", "drho_dt", "accel")


def evaluate(mode, seed=3, dim=2, move=None, capacity=None, shuffle=False):
    """The water stages over the grid or a list built before the particles moved by ``move``
    (in units of the skin, in random directions); ``shuffle``: the particles shuffled first
    (ids no longer the indices)."""
    model, scheme, p, ic = water_state(dim, seed=seed, neighbours=NeighbourMode(mode))
    search = scheme.neighbours
    if shuffle:
        shuffle_particles(model, scheme, p)
    if capacity is not None:  # rebuilt smaller than it needs
        search._replace(index=wp.zeros(capacity, dtype=wp.int32, device=DEVICE),
                        capacity=capacity)
        search.invalidate()
        scheme.stage("neighbours")(p)
    if move is not None:
        rng = np.random.default_rng(seed + 1)
        step = rng.normal(size=(model.n, 3))
        step[:, dim:] = 0
        step[model.n_fluid:] = 0  # walls stay
        step *= move * search.skin / np.linalg.norm(step, axis=1, keepdims=True).clip(1e-30)
        p.x.assign(p.x.numpy() + step)
        if mode == "grid":
            scheme.stage("neighbours")(p)
    for name in STAGES:
        scheme.stage(name)(p)
    return {name: getattr(p, name).numpy().copy() for name in OUTPUTS}, scheme, model


def rows_of(nb, n):
    """The candidates of each of the first ``n`` rows of a list (its struct)."""
    start, count, index = nb.start.numpy(), nb.count.numpy(), nb.index.numpy()
    return [index[start[i]:start[i] + count[i]] for i in range(n)]


def assert_same(a, b, n_fluid):
    for name in OUTPUTS:
        x, y = a[name], b[name]
        if name in ("drho_dt", "accel"):
            x, y = x[:n_fluid], y[:n_fluid]
        scale = np.abs(x).max()
        np.testing.assert_allclose(y, x, rtol=1e-11, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_list_gives_the_grids_results(dim):
    grid, _, model = evaluate("grid", dim=dim)
    listed, scheme, _ = evaluate("list", dim=dim)
    assert scheme.neighbours.builds == 1 and scheme.neighbours.struct.capacity > 0
    start = scheme.neighbours.struct.start.numpy()
    assert start[-1] <= scheme.neighbours.struct.capacity  # every particle on its list
    assert_same(grid, listed, model.n_fluid)
    assert np.abs(grid["drho_dt"][:model.n_fluid]).max() > 0


def test_a_list_holds_while_the_particles_moved_less_than_half_the_skin():
    """Built before the particles moved by 0.49 skin: still every pair within the support."""
    grid, _, model = evaluate("grid", move=0.49)
    listed, scheme, _ = evaluate("list", move=0.49)
    assert scheme.neighbours.builds == 1  # not rebuilt: the old list served
    assert_same(grid, listed, model.n_fluid)
    search = scheme.neighbours
    assert not search.due(0.2 * search.skin, 0.0, 0.0)
    assert not search.due(0.49 * search.skin, 0.0, 0.0)  # 2 x 0.49 < 0.99 (the margin)
    assert search.due(0.5 * search.skin, 0.0, 0.0)
    assert search.due(0.4 * search.skin, 1.0, 0.2 * search.skin)  # the next drift counts


def test_particles_beyond_the_capacity_query_the_grid():
    """Rows beyond the capacity take their pairs from the grid by the rule that put the others
    on the list's rows, (slab, id): shuffled particles, or index and id would agree."""
    grid, _, model = evaluate("grid", shuffle=True)
    listed, scheme, _ = evaluate("list", capacity=200, shuffle=True)  # room for a few only
    start = scheme.neighbours.struct.start.numpy()
    assert (start[1:] > 200).sum() > model.n // 2  # most particles took the fallback
    assert_same(grid, listed, model.n_fluid)


@pytest.mark.parametrize("dim,edge", [(2, 1), (3, 1), (2, 2)])
def test_particles_outside_the_bins_box_share_its_border_cells(dim, edge):
    """The build's cells cover the particles' box at the grid's last configure; particles that
    moved out of it since fall into its border cells, and the list still holds every pair;
    so with cells two list radii wide (a box too large for MAX_BIN_CELLS of one radius)."""
    grid, _, model = evaluate("grid", dim=dim)
    _, scheme, p, _ = water_state(dim, seed=3, neighbours=NeighbourMode("list"))
    search = scheme.neighbours
    x = p.x.numpy()
    centre = x.mean(axis=0)
    width = edge * (search.radius + search.skin)
    search.grid.configure(search.grid.cell, centre, centre)  # a box of a point ...
    first = tuple(int(np.floor(centre[k] / width)) if k < dim else 0 for k in range(3))
    side = 2 // edge  # ... two list radii a side
    search.box = (first, tuple(side if k < dim else 1 for k in range(3)), edge)
    search.invalidate()
    for name in ("neighbours", *STAGES):
        scheme.stage(name)(p)
    assert tuple(search.bins[0].struct.dims) == search.box[1]
    cells = np.floor(x[:, :dim] / width) - np.array(first[:dim])
    assert ((cells < 0) | (cells >= side)).any(axis=1).mean() > 0.5  # most outside the box
    listed = {name: getattr(p, name).numpy().copy() for name in OUTPUTS}
    assert_same(grid, listed, model.n_fluid)


def test_the_bins_box_holds_the_particles_within_its_cell_budget():
    """A box kept while it holds the particles; one of a few particles gone far takes cells of
    2^k list radii, within MAX_BIN_CELLS."""
    box = bin_box(3, 0.1, (0.0, 0.0, 0.0), (1.0, 0.5, 0.5), None)
    assert box == ((-2, -2, -2), (15, 10, 10), 1)
    assert bin_box(3, 0.1, (0.1, 0.0, 0.0), (1.05, 0.5, 0.5), box) is box
    far = bin_box(3, 0.1, (0.0, 0.0, 0.0), (1.0e4, 0.5, 0.5), box)
    first, dims, edge = far
    assert edge > 1 and edge & (edge - 1) == 0 and np.prod(dims) <= MAX_BIN_CELLS
    assert first[0] * edge * 0.1 <= 0.0 and (first[0] + dims[0]) * edge * 0.1 > 1.0e4
    assert bin_box(2, 0.1, (0.0, 0.0, 0.0), (1.0, 0.5, 0.0), None)[1][2] == 1


def test_a_walls_list_holds_only_the_fluid():
    """No pass sums a wall-wall pair: the walls' rows list the fluid within reach only, and the
    fluid's rows list the walls within reach."""
    _, scheme, model = evaluate("list")
    rows = rows_of(scheme.neighbours.struct, model.n)
    assert all((row < model.n_fluid).all() for row in rows[model.n_fluid:])
    assert any(len(row) for row in rows[model.n_fluid:])  # walls next to the water see it
    assert any((row >= model.n_fluid).any() for row in rows[:model.n_fluid])


@pytest.mark.parametrize("dim", [2, 3])
def test_the_half_list_holds_each_fluid_pair_once_on_safe_rows(dim):
    """Each pair of fluid particles within the list radius is on exactly one row, that of the
    one earlier in (slab, id) order (the particles shuffled, so ids are not indices); each
    fluid-wall pair on the fluid's row; a row's fluid partners lie in its own slab or the next
    (so that a pass over the even slabs, then one over the odd ones, never has two slabs
    writing to the same particle); the visiting order holds every fluid row once, by (colour =
    slab parity, slab, index)."""
    model, scheme, p, _ = shuffled(dim)
    search = scheme.neighbours
    nb, n, nf = search.struct, model.n, model.n_fluid
    start, count = nb.start.numpy(), nb.count.numpy()
    slab = nb.slab.numpy()
    x, ids = p.x.numpy(), p.id.numpy()
    assert (ids != np.arange(n)).any()
    reach = search.radius + search.skin
    assert np.array_equal(slab, np.floor(x[:, 0] / reach).astype(np.int32))
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    listed = np.zeros((n, n), dtype=int)
    assert (count <= np.diff(start)).all()  # each row fits its room
    for i, row in enumerate(rows_of(nb, n)):
        listed[i, row] += 1
    fluid = np.arange(n) < nf
    near = (d < reach) & ~np.eye(n, dtype=bool)
    both = near & fluid[:, None] & fluid[None, :]
    first = (slab[:, None] < slab[None, :]) | ((slab[:, None] == slab[None, :])
                                               & (ids[:, None] < ids[None, :]))
    assert both.sum() > 10 * nf  # a real neighbourhood
    assert np.array_equal(listed[both], first[both].astype(int))  # once, on the first's row
    assert (listed + listed.T)[both].max() == 1
    assert np.array_equal(listed[:nf, nf:], near[:nf, nf:].astype(int))  # fluid rows: walls
    assert np.array_equal(listed[nf:, :nf], near[nf:, :nf].astype(int))  # wall rows: fluid
    assert not listed[nf:, nf:].any()
    rows_i, cols = np.nonzero(listed[:nf, :nf])
    assert set(slab[cols] - slab[rows_i]) <= {0, 1}
    order = nb.rows.numpy()[:nf]
    colour = slab[:nf] & 1
    assert np.array_equal(order, np.lexsort((np.arange(nf), slab[:nf], colour)))
    assert 0 < colour.sum() < nf  # both colours


def shuffled_order(model, seed):
    """A random order of the fluid and one of the walls (the fluid staying first)."""
    rng = np.random.default_rng(seed)
    return np.r_[rng.permutation(model.n_fluid),
                 model.n_fluid + rng.permutation(model.n - model.n_fluid)]


def shuffle_particles(model, scheme, p, seed=5):
    """Shuffle the fluid and the walls (ids no longer the indices); the list, if any, is
    rebuilt, counting afresh."""
    order = shuffled_order(model, seed)
    scheme.permute(p, order)
    scheme.neighbours.invalidate()
    scheme.neighbours.sorted(None, model.launch)
    scheme.stage("neighbours")(p)
    return order


def shuffled(dim):
    """The water state with its particles shuffled and its list built."""
    model, scheme, p, ic = water_state(dim, seed=3, neighbours=NeighbourMode("list"))
    return model, scheme, p, shuffle_particles(model, scheme, p)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_rows_count_follows_its_particle_through_a_sort(dim):
    """A pair's row is chosen by slab and id, so a sort of the particles leaves every row's
    count as it was: the counts, permuted with the particles, are those a count of the sorted
    particles takes, and the next build reserves from them without counting."""
    model, scheme, p, _ = shuffled(dim)
    search = scheme.neighbours
    counts = search.struct.count.numpy().copy()
    order = shuffled_order(model, seed=7)
    scheme.permute(p, order)
    search.sorted(wp.array(order.astype(np.int32), dtype=wp.int32, device=DEVICE), model.launch)
    assert search.counted
    np.testing.assert_array_equal(search.struct.count.numpy(), counts[order])
    passes = search.count_passes
    search.invalidate()
    scheme.stage("neighbours")(p)  # reserves from the counts carried along: no count pass
    assert search.count_passes == passes and search.flags.numpy()[0] == 0  # and one fill
    rows = rows_of(search.struct, model.n)
    search.invalidate()
    search.counted = False  # count the sorted particles afresh
    scheme.stage("neighbours")(p)
    np.testing.assert_array_equal(search.struct.count.numpy(), counts[order])
    for fresh, row in zip(rows_of(search.struct, model.n), rows):
        np.testing.assert_array_equal(fresh, row)


def test_a_run_counts_its_rows_once(tmp_path, monkeypatch):
    """In a run, the builds after the device's sorts reserve from the counts the sorts carried
    along: only the list's first build counts its rows."""
    searches, sorts = [], []
    update, sort = NeighbourSearch.update, MemoryOrder.sort

    def spied_update(self, p, launch):
        if all(s is not self for s in searches):
            searches.append(self)
        update(self, p, launch)

    def spied_sort(self, *args):
        sorts.append(1)
        sort(self, *args)

    monkeypatch.setattr(NeighbourSearch, "update", spied_update)
    monkeypatch.setattr(MemoryOrder, "sort", spied_sort)
    scene = load_scene("dam-break")
    result = run_scene(scene, apply_overrides(scene.defaults(), ["dx=0.04", "t_end=0.05"]),
                       RunOptions(device=DEVICE, quiet=True, outputs=1, reorder_every=5),
                       tmp_path / "run")
    assert result.ok
    (search,) = searches
    assert len(sorts) >= 3 and search.builds >= len(sorts)  # a build after each sort
    assert search.count_passes == 1


def test_rows_that_outgrew_their_room_are_filled_again():
    """A rebuild reserves each row's room from the last build's counts; where the fluid was
    compressed since (more candidates per row), the fill overflows, and the build fills again
    into room for the counts just taken: the list is whole, and gives the grid's results."""
    results = {}
    for mode in ("grid", "list"):
        model, scheme, p, ic = water_state(2, seed=3, neighbours=NeighbourMode(mode))
        x = p.x.numpy().copy()
        fluid = slice(0, model.n_fluid)
        centre = x[fluid].mean(axis=0)
        x[fluid] = centre + 0.8 * (x[fluid] - centre)  # 1.56x the particles per area
        p.x.assign(x)
        scheme.neighbours.invalidate()
        for name in ("neighbours", *STAGES):
            scheme.stage(name)(p)
        results[mode] = {name: getattr(p, name).numpy().copy() for name in OUTPUTS}
    search = scheme.neighbours
    assert search.builds == 2 and search.flags.numpy()[0] == 1  # the second build overflowed
    start, count = search.struct.start.numpy(), search.struct.count.numpy()
    assert (count <= np.diff(start)).all()
    assert_same(results["grid"], results["list"], model.n_fluid)


def test_the_gather_over_the_lists_grid_gives_the_grids_results():
    """What the fluid pass runs on CUDA, where a thread per slab would leave a GPU idle: the
    gather over the grid the list was built on, queried with the skin."""
    grid, _, model = evaluate("grid")
    _, scheme, p, _ = water_state(2, seed=3, neighbours=NeighbourMode("list"))
    gather = FluidPass(model, scheme.physics, scheme.stage("neighbours"), scatter=False)
    assert not gather.symmetric and scheme.stage("fluid").symmetric  # the CPU's default
    for name in ("eos", "walls"):
        scheme.stage(name)(p)
    gather(p)
    listed = {name: getattr(p, name).numpy().copy() for name in OUTPUTS}
    assert_same(grid, listed, model.n_fluid)
