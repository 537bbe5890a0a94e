"""The gas scheme's full Verlet list against the grid (issue 16): the density and force passes
give the grid's results to round-off over a list; after the particles moved within half the
skin; for rows past their reach (h grew) or beyond the capacity, which read the grid; a row
holds every particle within its reach and skin, in the order of its cells."""

import dataclasses

import numpy as np
import pytest
import warp as wp

from warpsph.config import NeighbourMode
from warpsph.kernels.loop import ESCAPE, PACKED_LIMIT
from warpsph.step_report import StepReport

from ..device import DEVICE
from .test_density import disordered_particles, gas, physics

STAGES = ("neighbours", "density", "eos", "forces")
OUTPUTS = ("h", "rho", "omega", "div_v", "curl_v", "h_reach", "pressure", "accel", "du_dt",
           "v_signal")


def converged(dim, mode, n=300, seed=11, **changes):
    """Disordered particles with h converged once (the grid's or the list's: the passes start
    from where a run's step would), the list then built again over them; the scheme (with the
    Balsara switch, so that the density pass sums div v and curl v too) and particles."""
    x, v, m, h = disordered_particles(n, dim, seed)
    changes = {"balsara": True, **changes}
    scheme, p = gas(x, v, m, h, physics(dim, neighbours=NeighbourMode(mode), **changes))
    for name in STAGES:
        scheme.stage(name)(p)
    search = scheme.neighbours
    search.invalidate()
    if search.mode == "list":  # the rows of converged h, and room for them (a run's report
        scheme.stage("neighbours")(p)  # asks for it when the rows outgrow the capacity):
        search.invalidate()  # rooms reserved from the counts of converged h ...
        scheme.stage("neighbours")(p)
        search.reserve(int(search.struct.start.numpy()[-1]))  # ... taken at the next build
        search.invalidate()
    search.struct.missed.zero_()
    return scheme, p


def passes(scheme, p, stages=STAGES):
    for name in stages:
        scheme.stage(name)(p)
    return {name: getattr(p, name).numpy().copy() for name in OUTPUTS}


def assert_same(a, b):
    """The same sums in another order: float64 round-off."""
    for name in OUTPUTS:
        scale = np.abs(a[name]).max()
        np.testing.assert_allclose(b[name], a[name], rtol=1e-10, atol=1e-12 * scale,
                                   err_msg=name)




@pytest.mark.parametrize("dim, n", [(1, 300), (2, 300), (3, 300), (2, 40000)])
def test_a_full_list_gives_the_grids_density_and_forces(dim, n):
    """(40000 particles in random memory order: some candidates lie farther than
    PACKED_LIMIT from the one before on their row, packed as escapes.)"""
    grid = passes(*converged(dim, "grid", n=n))
    scheme, p = converged(dim, "list", n=n)
    listed = passes(scheme, p)
    search = scheme.neighbours
    assert search.full and search.builds == 4
    assert 0 < search.struct.start.numpy()[-1] <= search.struct.capacity  # every row listed
    assert search.struct.missed.numpy()[0] == 0  # no pass reached past its row
    assert_same(grid, listed)
    assert np.abs(grid["accel"]).max() > 0 and np.abs(grid["div_v"]).max() > 0
    assert (escapes(search) > 0) == (n > PACKED_LIMIT)


def escapes(search):
    """The escaped candidates of a full list's rows (warpsph.kernels.loop.packed_row)."""
    nb = search.struct
    start, count, packed = nb.start.numpy(), nb.count.numpy(), nb.packed.numpy()
    return sum(unpacked_escapes(packed[start[i]:start[i] + count[i]])[0]
               for i in range(search.n))


def unpacked_escapes(entries):
    """The escapes of a row's entries, and whether its last candidate is one."""
    k, found, escaped = 0, 0, False
    while k < len(entries):
        escaped = entries[k] == ESCAPE
        found += escaped
        k += 3 if escaped else 1
    return found, escaped


def ending_in_escapes(search):
    """The rows of a full list whose last candidate is escaped."""
    nb = search.struct
    start, count, packed = nb.start.numpy(), nb.count.numpy(), nb.packed.numpy()
    return [i for i in range(search.n)
            if unpacked_escapes(packed[start[i]:start[i] + count[i]])[1]]


@pytest.mark.parametrize("dim, n", [(2, 300), (3, 300), (2, 40000)])
def test_a_row_holds_every_particle_within_its_reach_and_skin_in_its_cells_order(dim, n):
    """Row i: every j (i too) with |x_i - x_j| < reach_i + skin, reach_i = (support + skin/2)
    max(h_i, h_reach_i), in the order of the build's cells (x slowest, then y, then z; within
    a cell by index), and nothing else; packed and unpacked (40000 particles in random order:
    with escapes, 300 rows of them checked)."""
    scheme, p = converged(dim, "list", n=n)
    scheme.stage("neighbours")(p)
    search, nb = scheme.neighbours, scheme.neighbours.struct
    x, h, h_reach = p.x.numpy(), p.h.numpy(), p.h_reach.numpy()
    H = np.maximum(h, h_reach)
    np.testing.assert_array_equal(p.h_build.numpy(), H)
    reach = (search.radius + 0.5 * search.skin_h) * H
    np.testing.assert_allclose(nb.reach.numpy(), reach, rtol=1e-7)
    # the skin's length: from the smallest h of the first build (the initial conditions')
    h0 = disordered_particles(n, dim, 11)[3]
    assert search.skin == pytest.approx(0.5 * search.skin_h * h0.min())
    cells = search.bins[0].struct
    width, first = float(cells.width), np.array(cells.first)
    cell = np.clip(np.floor(x / width).astype(int) - first, 0, np.array(cells.dims) - 1)
    key = np.ravel_multi_index(cell.T, tuple(cells.dims))
    which = np.random.default_rng(5).choice(n, 300, replace=False) if n > 300 else range(n)
    for i, row in zip(which, search.candidates(which)):
        expected = np.flatnonzero(np.linalg.norm(x - x[i], axis=1) < reach[i] + search.skin)
        expected = expected[np.lexsort((expected, key[expected]))]
        np.testing.assert_array_equal(row, expected, err_msg=f"row {i}")
    assert (escapes(search) > 0) == (n > PACKED_LIMIT)


def test_a_full_list_holds_while_the_particles_moved_less_than_half_the_skin():
    """Built, then every particle moved by 0.49 skin in a random direction: the force pass
    (h as it was: no row past its reach) and the density pass (h adapts: a row whose h grew
    past its reach reads the grid) over the old list give the grid's results at the new
    positions."""
    results, skin = {}, None
    for mode in ("list", "grid"):
        scheme, p = converged(3, mode)
        scheme.stage("neighbours")(p)  # the list of these positions
        if mode == "list":
            search = scheme.neighbours
            skin = search.skin
        step = np.random.default_rng(4).normal(size=(p.x.shape[0], 3))
        step *= 0.49 * skin / np.linalg.norm(step, axis=1, keepdims=True)
        p.x.assign(p.x.numpy() + step)
        if mode == "grid":
            scheme.stage("neighbours")(p)
        results[mode] = {"forces": passes(scheme, p, ("eos", "forces")),
                         "missed": int(scheme.neighbours.struct.missed.numpy()[0]),
                         "density": passes(scheme, p, ("density", "eos", "forces"))}
    assert search.builds == 4  # the old list served
    assert results["list"]["missed"] == 0
    assert_same(results["grid"]["forces"], results["list"]["forces"])
    assert_same(results["grid"]["density"], results["list"]["density"])
    assert not search.due(0.49 * search.skin, 0.0, 0.0)
    assert search.due(0.5 * search.skin, 0.0, 0.0)


def test_rows_past_their_reach_or_beyond_the_capacity_scan_the_cells_bit_for_bit():
    """Rows whose pass radius exceeds their reach (h grew) scan the build's cells, and say so
    (the step report makes the next step rebuild); rows beyond the capacity too, without
    saying (the report sees the rows' total). Both visit the row's candidates in the row's
    order: the same sums bit for bit, so a rank's capacity or a late rebuild changes nothing."""
    scheme, p = converged(3, "list")
    scheme.stage("neighbours")(p)
    h = p.h.numpy().copy()  # where the density iteration starts
    listed = passes(scheme, p, STAGES[1:])
    nb = scheme.neighbours.struct
    assert nb.missed.numpy()[0] == 0
    p.h.assign(h)
    reach = nb.reach.numpy()
    reach[::2] *= 0.5  # every other row reaches half as far as its passes
    nb.reach.assign(reach)
    halved = passes(scheme, p, STAGES[1:])
    assert nb.missed.numpy()[0] == 1
    for name in OUTPUTS:
        np.testing.assert_array_equal(halved[name], listed[name], err_msg=name)
    grid = passes(*converged(3, "grid"))
    assert_same(grid, listed)
    scheme, p = converged(3, "list")
    search = scheme.neighbours
    search._replace(packed=wp.zeros(500, dtype=wp.int16, device=DEVICE), capacity=500)
    search.wanted = 0  # (else the build takes the room the report asked for)
    scheme.stage("neighbours")(p)
    assert search.struct.capacity == 500
    p.h.assign(h)
    small = passes(scheme, p, STAGES[1:])
    assert (search.struct.start.numpy()[1:] > 500).mean() > 0.9  # most rows past it
    assert search.struct.missed.numpy()[0] == 0
    for name in OUTPUTS:
        np.testing.assert_array_equal(small[name], listed[name], err_msg=name)


def test_a_miss_or_a_move_past_half_the_skin_rebuilds_the_list():
    scheme, p = converged(2, "list")
    search = scheme.neighbours
    scheme.stage("neighbours")(p)
    report = scheme_summary(scheme, p)
    assert not search.rebuild_due(report)
    assert search.rebuild_due(dataclasses.replace(report, list_missed=True))
    assert search.rebuild_due(dataclasses.replace(report, displacement=0.5 * search.skin))
    search.after_step(dataclasses.replace(report, list_missed=True), False, False)
    assert search.stale


def scheme_summary(scheme, p):
    """The step report of the particles as they are."""
    report = StepReport(scheme)
    report.set_clock(0.0, 1.0)
    report.reduce(p)
    return report.read()


@pytest.mark.parametrize("dim, n", [(3, 300), (2, 40000)])
def test_a_row_uses_its_room_but_the_last_place_and_one_that_outgrew_it_scans_the_cells(dim, n):
    """Rooms of exactly count + 1 places hold every row whole (the fill writes each candidate,
    inside or not, at the next free place: a row that had exactly filled its room lost its
    last neighbour to the candidates after it); a row in a room of count places (it outgrew
    it) is not filled again: the passes scan the cells for it, with the same sums bit for bit,
    and the next build reserves from its count. (40000 particles in random order: rows with
    escapes, some ending in one.)"""
    scheme, p = converged(dim, "list", n=n)
    scheme.stage("neighbours")(p)
    h = p.h.numpy().copy()  # where the density iteration starts
    listed = passes(scheme, p, STAGES[1:])
    search, nb = scheme.neighbours, scheme.neighbours.struct
    ending = ending_in_escapes(search)
    assert (len(ending) > 0) == (n > PACKED_LIMIT)
    # the rows checked: all of 300; of 40000, those that end in an escape and 300 others
    which = (range(n) if n <= 300 else
             sorted(set(ending) | set(np.random.default_rng(6).choice(n, 300).tolist())))
    expected = search.candidates(which)
    count = nb.count.numpy().copy()
    T = scheme.model.scalar
    growth = T(search.radius + 0.5 * search.skin_h)
    for extra in (1, 0):
        rooms = count + extra
        rooms[1::2] = count[1::2] + 1  # every other row as before
        nb.start.assign(np.r_[0, np.cumsum(rooms)].astype(np.int32))
        wp.launch(search.fill_kernel, len(count), [0, nb, search.bins[0].struct, p.x, p.h,
                                                   p.h_reach, p.h_build, 1, growth,
                                                   nb.capacity], device=DEVICE)
        np.testing.assert_array_equal(nb.count.numpy(), count)  # the candidates, all counted
        rows = search.candidates(which)
        for i, row, want in zip(which, rows, expected):
            # (one that outgrew its room: what lies in it unpacks to the row's beginning)
            np.testing.assert_array_equal(row, want if extra or i % 2 else want[:len(row)])
        p.h.assign(h)
        again = passes(scheme, p, STAGES[1:])
        for name in OUTPUTS:
            np.testing.assert_array_equal(again[name], listed[name], err_msg=f"{name} {extra}")
    assert nb.missed.numpy()[0] == 0
    search.invalidate()
    scheme.stage("neighbours")(p)
    rooms = np.diff(search.struct.start.numpy())
    assert (rooms > search.struct.count.numpy()).all()  # every row whole again
