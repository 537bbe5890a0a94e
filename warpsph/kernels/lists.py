"""Building a half Verlet list (CSR): each particle's slab, the order in which the passes
visit the rows, the particles binned into cells, and one fill pass into rows reserved from the
counts of the last build (each count plus a quarter plus 4, a full list's an eighth plus 4; an
exclusive scan gives the rows' starts): the fill writes each row's candidates, sorted by index
(so the order of a pair sum does not depend on when the list was built, and a restart repeats
it bit for bit), and its count. A row whose candidates outgrew its room sets a flag; the
build then reserves again from the counts just taken and fills once more (launches that do
nothing while the flag is clear, so the host never waits for it), so a half list is always
whole (a full list's passes scan the cells for such a row instead: :func:`fill_full`). A
list's first build (at a run's start, a restart, a redistribution over ranks, after the
host's sort) counts first, with a fill into no room; the device's sort of the particles
carries the counts along (a half row's count does not depend on the indices, see below; a
full row's packed entries do, a little: an escape takes 3, so after a sort a row may outgrow
its room, and the passes scan its cells until the next build reserves from its count). In the
main job none of the 656 builds filled twice (while each sort made the next build count, 12 of
the 253 others did; with an eighth plus 2 of room, 178).

The fill scans cells of its own (:func:`cells_struct`: the moving and the fixed particles
binned apart into a dense box of cells as wide as the list radius, each cell's particles with
their positions and (slab, id) ranks side by side in memory), not the hash grid's query: a
moving row scans its own column of cells and the next for moving partners (those later in
slab order) and the three columns about it for fixed ones, a fixed row the three columns of
moving cells. In the main job a build took 3.3 ms against 4.4 over the hash grid (the same
state, 1 thread), and the memory order, sorted by cells of the same edge, hands each row its
candidates nearly in index order.

The rows of fixed particles (the walls, at ``i >= n_moving``) hold only moving candidates: no
pass sums a pair of two fixed particles (the walls' pass, Adami et al. 2012 eq. 27, sums the
fluid), and in 3-D, where most particles are walls, their rows were most of the list. The rows
of moving particles hold every fixed candidate and half of the moving ones: a pair of moving
particles is on the row of the one earlier in (slab, id) order
(:func:`warpsph.kernels.loop.follows`; ids, fixed at creation, rather than indices, which a sort
changes: a count pass after each sort cost 1 s of the main job's 21), and a pass adds the
partner's share of the pair to the partner (Newton's third law for the forces; the continuity
and diffusion terms are symmetric too), so each pair is computed once.

Slabs make that scatter safe on several threads and the same on any number of them: a slab is
a band as wide as the list radius along x, at the build, so a row's partners lie in its own
slab or the next. A pass visits the slabs of even number in one launch and those of odd number
in the next (their colours), each slab's rows in index order by one thread: two slabs of one
launch never write to the same particle, and every particle receives its shares in one order,
fixed by the positions at the build, the ids and the indices alone (the same on 1 or N
threads, on 1 or K ranks, in a restart). The rows are sorted by (colour, slab, index): each
launch runs over all of them, and the rows of the other colour, a contiguous half, return at
once. (Pairs by id alone would need three colours, slabs 0, 1, 2 modulo 3, as a row's partners
would lie in the slabs on both sides: a third of the rows a launch, which in the main job was
too few to split over 2 threads, 3.13-3.18 ms a step against 2.68-2.90 with two.)"""

import functools
from types import SimpleNamespace

import warp as wp

from .common import vector_type
from .loop import ESCAPE, PACKED_LIMIT, Neighbours, non_negative


@functools.cache
def cells_struct(T):
    """The struct of a range of particles binned into a dense box of cells as wide as the list
    radius (x slowest), as CSR: the particles of cell c are ``index[start[c]:start[c + 1]]``,
    in increasing index, with their positions ``x`` and their (slab, id) order ``rank`` beside
    them (so a build reads contiguous memory). A particle outside the box is binned into the
    nearest cell, so a query that clamps its cells the same way still finds every particle
    within reach."""
    V = vector_type(T)

    @wp.struct
    class Cells:
        width: T  # the cells' edge: the list radius, or a whole multiple of it in a huge box
        first: wp.vec3i  # floor(x / width) of the box's first cell
        dims: wp.vec3i
        start: wp.array(dtype=wp.int32)  # dims product + 1
        key: wp.array(dtype=wp.int32)  # the cells of the binned particles (2 n: the sort's room)
        index: wp.array(dtype=wp.int32)  # the binned particles, by cell
        x: wp.array(dtype=V)  # their positions
        rank: wp.array(dtype=wp.int64)  # slab 2^31 + id

    return Cells


@functools.cache
def list_kernels(T):
    V = vector_type(T)
    Cells = cells_struct(T)
    # the sort keys' constants, made here (in a kernel, 1 << 31 is an int32 literal)
    colour_base, bias, base = wp.int64(1 << 29), wp.int64(1 << 28), wp.int64(1 << 31)
    lowest = wp.int64(-(1 << 62))  # below every rank (|slab| < 2^31)

    @wp.func
    def cell_of(cells: Cells, x: V) -> wp.vec3i:
        """The (clamped) cell of x."""
        c = wp.vec3i(0, 0, 0)
        for k in range(3):
            c[k] = wp.clamp(int(wp.floor(x[k] / cells.width)) - cells.first[k], 0,
                            cells.dims[k] - 1)
        return c

    @wp.func
    def linear(cells: Cells, x: int, y: int, z: int) -> int:
        """A cell's number, x slowest (as the memory order of a list's scheme counts them)."""
        return (x * cells.dims[1] + y) * cells.dims[2] + z

    @wp.func
    def rank_of(x: V, width: T, id: int) -> wp.int64:
        """A moving particle's place in (slab, id) order (ids < 2^31): j follows i on a half
        list where rank_j > rank_i (:func:`warpsph.kernels.loop.follows`)."""
        return wp.int64(wp.int32(wp.floor(x[0] / width))) * base + wp.int64(id)

    @wp.kernel(enable_backward=False)
    def bin_cells(offset: int, x: wp.array(dtype=V), first_particle: int, cells: Cells):
        """Each particle's cell, the sort's key (its index the value)."""
        i = wp.tid() + offset
        c = cell_of(cells, x[i])
        cells.key[i - first_particle] = linear(cells, c[0], c[1], c[2])
        cells.index[i - first_particle] = i

    @wp.kernel(enable_backward=False)
    def cell_starts(offset: int, cells: Cells, count: int, x: wp.array(dtype=V),
                    id: wp.array(dtype=wp.int32), width: T):
        """For the k-th binned particle (by cell): its position and rank, and the start of
        every cell from the one after the previous particle's to its own (the last one: to the
        end), each start written once."""
        k = wp.tid() + offset
        i = cells.index[k]
        cells.x[k] = x[i]
        cells.rank[k] = rank_of(x[i], width, id[i])
        key = cells.key[k]
        previous = int(-1)
        if k > 0:
            previous = cells.key[k - 1]
        for c in range(previous + 1, key + 1):
            cells.start[c] = k
        if k == count - 1:
            for c in range(key + 1, cells.start.shape[0]):
                cells.start[c] = count

    @wp.kernel(enable_backward=False)
    def slabs(offset: int, x: wp.array(dtype=V), width: T, slab: wp.array(dtype=wp.int32),
              keys: wp.array(dtype=wp.int64), rows: wp.array(dtype=wp.int32),
              flags: wp.array(dtype=wp.int32)):
        """Each particle's slab (the band floor(x / width) along x) and, for the moving ones,
        the key (colour, slab, index) that sorts the rows into the order the passes visit them:
        colour 2^29 + slab + 2^28 (non-negative for |slab| < 2^28), then the index, in base
        2^31. Clears the fill's overflow flag."""
        i = wp.tid() + offset
        if i == 0:
            flags[0] = 0
        s = wp.int32(wp.floor(x[i][0] / width))
        slab[i] = s
        if i < keys.shape[0] // 2:
            keys[i] = ((wp.int64(colour(s)) * colour_base + wp.int64(s) + bias) * base
                       + wp.int64(i))
            rows[i] = i

    @wp.kernel(enable_backward=False)
    def reserve(offset: int, counts: wp.array(dtype=wp.int32), room: wp.array(dtype=wp.int32),
                flags: wp.array(dtype=wp.int32), again: int, shift: int):
        """Each row's room: its last count plus count / 2^shift plus 4 (``again``: only if a
        row outgrew its room, else the rooms stay)."""
        i = wp.tid() + offset
        if again != 0 and flags[0] == 0:
            return
        room[i] = counts[i] + (counts[i] >> shift) + 4

    @wp.func
    def places(nb: Neighbours, i: int, capacity: int) -> int:
        """The places reserved for row i (none where they lie beyond ``capacity``)."""
        if nb.start[i + 1] <= capacity:
            return nb.start[i + 1] - nb.start[i]
        return 0

    def scanner(packed: bool):
        """:func:`scan` writing particle indices (a half list's rows, sorted after) or, with
        ``packed``, a full row's int16 differences (:func:`warpsph.kernels.loop.packed_row`)."""

        @wp.func(name="scan_packed" if packed else "scan")
        def scan(nb: Neighbours, cells: Cells, xi: V, rank_i: wp.int64, radius2: T,
                 lower: wp.vec3i, upper: wp.vec3i, first: int, reserved: int, c: int,
                 i: int) -> int:
            """Row i's candidates among the binned particles in the cells [lower, upper] (each
            column of z cells one contiguous run of them; with one z cell, 2-D, each column of
            y cells) within the radius and ranked above ``rank_i`` (later in (slab, id) order;
            ``lowest``: all; a packed row, a full one, takes all whatever ``rank_i``), written
            from ``first + c``; the count so far (of entries: a packed candidate takes 1, or 3
            where it lies too far from the one before). Without
            a branch: each candidate is written at the row's next free place, inside or not,
            and counts if inside, so ``reserved`` places hold ``reserved - 1`` (the last is
            the scratch; none: counts only); the test that the branch took fails a quarter of
            the time, mispredicted: half a build's time in 3-D. The loops written out here: a
            call per run copied both structs (~1.5 kB) 25 times a row in 3-D."""
            rows = 1  # the y cells of one run
            if cells.dims[2] == 1:
                rows = upper[1] - lower[1] + 1
            last = reserved - 1
            ranked = rank_i != lowest
            previous = i  # (packed: the candidate before, the first's is i)
            cx = lower[0]
            while cx <= upper[0]:
                cy = lower[1]
                while cy <= upper[1]:
                    k = cells.start[linear(cells, cx, cy, lower[2])]
                    end = cells.start[linear(cells, cx, cy + rows - 1, upper[2]) + 1]
                    while k < end:  # (the tests of ranked and reserved: the same each time)
                        m = non_negative(k)
                        k += 1
                        dx = xi - cells.x[m]
                        inside = int(wp.dot(dx, dx) < radius2)
                        if wp.static(packed):
                            j = cells.index[m]
                            d = j - previous
                            far = int(wp.abs(d) > PACKED_LIMIT)
                            if reserved > 0:
                                nb.packed[non_negative(first + wp.min(c, last))] = wp.int16(d)
                                if far != 0:  # ESCAPE and j (7 in 10^5 at 10^6 particles)
                                    nb.packed[non_negative(first + wp.min(c, last))] = \
                                        wp.int16(ESCAPE)
                                    nb.packed[non_negative(first + wp.min(c + 1, last))] = \
                                        wp.int16(j >> 15)
                                    nb.packed[non_negative(first + wp.min(c + 2, last))] = \
                                        wp.int16(j & 0x7FFF)
                            c += inside * (1 + 2 * far)
                            previous += inside * d
                        else:
                            if ranked:  # (no load of the ranks for a row that takes all: 1.7x)
                                inside *= int(cells.rank[m] > rank_i)
                            if reserved > 0:
                                nb.index[non_negative(first + wp.min(c, last))] = cells.index[m]
                            c += inside
                    cy += rows
                cx += 1
            return c

        return scan

    scan, scan_packed = scanner(False), scanner(True)

    @wp.kernel(enable_backward=False)
    def fill(offset: int, nb: Neighbours, moving: Cells, fixed: Cells, x: wp.array(dtype=V),
             radius: T, capacity: int, flags: wp.array(dtype=wp.int32), again: int):
        """Row i's candidates into its room (none where it lies beyond ``capacity``), sorted, and
        their count; ``flags[0]`` = 1 where a row's candidates outgrew its room (``again``: the
        second fill, only if one did). A moving row's moving partners follow it in slab order,
        so lie in its cell's column of cells or the next (a cell's edge is a whole number of
        slabs); its fixed ones, and a fixed row's moving ones, in the three columns about it."""
        i = wp.tid() + offset
        if again != 0 and flags[0] == 0:
            return
        first = nb.start[i]
        reserved = places(nb, i, capacity)  # (the last one the scan's scratch)
        xi = x[i]
        radius2 = radius * radius
        ci = cell_of(moving, xi)
        lower = wp.vec3i(ci[0] - 1, wp.max(ci[1] - 1, 0), wp.max(ci[2] - 1, 0))
        upper = wp.vec3i(wp.min(ci[0] + 1, moving.dims[0] - 1),
                         wp.min(ci[1] + 1, moving.dims[1] - 1),
                         wp.min(ci[2] + 1, moving.dims[2] - 1))
        around = wp.vec3i(wp.max(lower[0], 0), lower[1], lower[2])
        c = int(0)
        if i < nb.n_moving:
            c = scan(nb, moving, xi, rank_of(xi, radius, nb.id[i]), radius2,
                     wp.vec3i(ci[0], lower[1], lower[2]), upper, first, reserved, c, i)
            c = scan(nb, fixed, xi, lowest, radius2, around, upper, first, reserved, c, i)
        else:
            c = scan(nb, moving, xi, lowest, radius2, around, upper, first, reserved, c, i)
        nb.count[i] = c
        if c >= reserved and reserved > 0 and again == 0:  # more than reserved - 1
            flags[0] = 1
        # insertion sort: a few dozen, nearly sorted
        for a in range(first + 1, first + wp.min(c, reserved - 1)):
            value = nb.index[a]
            b = a - 1
            while b >= first and nb.index[b] > value:
                nb.index[b + 1] = nb.index[b]
                b -= 1
            nb.index[b + 1] = value

    @wp.kernel(enable_backward=False)
    def fill_full(offset: int, nb: Neighbours, cells: Cells, x: wp.array(dtype=V),
                  h: wp.array(dtype=T), h_reach: wp.array(dtype=T), h_build: wp.array(dtype=T),
                  keep: int, growth: T, capacity: int):
        """Row i of a full list (warpsph.kernels.loop, ``"full"``): every particle within
        reach_i + skin of x_i (i too), reach_i = ``growth`` H_i, H_i = max(h_i, h_reach_i) (the
        largest h whose support holds i), written to ``h_build`` (``keep``: read from it, a
        restart's), scanned from the cells about x_i in their order, packed
        (warpsph.kernels.loop.packed_row: 2 B a candidate, half an index's) into its room (none
        where it lies beyond ``capacity``); its count of entries and its reach. A row whose
        candidates outgrew its room (count >= room) is not filled again, unlike a half list's:
        the passes scan the cells for it instead, with the same sums (in the expanding free cube
        of benchmarks/throughput.py some row outgrew its room at 26 of 27 builds, and the second
        fill of every row doubled the build), and the next build reserves from its count."""
        i = wp.tid() + offset
        first = nb.start[i]
        reserved = places(nb, i, capacity)  # (the last one the scan's scratch)
        xi = x[i]
        if keep == 0:
            h_build[i] = wp.max(h[i], h_reach[i])
        reach = growth * h_build[i]
        radius = reach + T(nb.skin)
        corner = V(radius, radius, radius)
        c = scan_packed(nb, cells, xi, lowest, radius * radius, cell_of(cells, xi - corner),
                        cell_of(cells, xi + corner), first, reserved, 0, i)
        nb.count[i] = c
        nb.reach[i] = wp.float32(reach)

    return SimpleNamespace(slabs=slabs, reserve=reserve, fill=fill, fill_full=fill_full,
                           bins=(bin_cells, cell_starts))


@wp.func
def colour(slab: int) -> int:
    """A slab's colour: 0 for an even number, 1 for an odd one (negative ones too)."""
    return slab & 1


@wp.func
def slab_start(nb: Neighbours, t: int) -> bool:
    """Whether position t of ``nb.rows`` begins a slab: its row is the first of its slab in the
    visiting order."""
    return t == 0 or nb.slab[nb.rows[t - 1]] != nb.slab[nb.rows[t]]
