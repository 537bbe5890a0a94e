"""The neighbour loop, written once: every neighbour kernel of every scheme goes through it.

A scheme's neighbour kernel is a *pair function* folded over the neighbours of particle i:

    acc = pair(particles, params, me, j, x_ij, r_ij^2, acc)

for every candidate j with r_ij < radius (``me`` holds what the kernel loaded of particle i,
``acc`` the sums; both are the kernel's own small structs). :func:`neighbour_loop` makes the
``@wp.func`` that visits the candidates; the iterator is chosen here and nowhere else:

- ``"grid"``: the hash grid's query, rebuilt every step (a superset of the neighbours: every
  particle in the cells overlapping the query box, i itself included);
- ``"list"``: a half Verlet list (:class:`Neighbours`, CSR: the candidates of i are
  ``index[start[i]:start[i] + count[i]]``, every j within the list radius, the pass radius plus
  a skin, when it was built, in increasing j), reused while no particle has moved more than half the
  skin. It is a *half* list for the moving particles: each pair of moving particles is on one
  of their rows only (:func:`follows`), so a pass over it computes a pair once and its pair
  function adds the partner's share to the partner (:mod:`warpsph.kernels.lists` says which
  row, and why the passes stay deterministic); a moving row lists every fixed particle within
  reach, a fixed row every moving one (no pass sums two fixed particles). A particle whose list
  did not fit the list's capacity queries the grid of the build, with the radius widened by
  the skin, and keeps the candidates its row would have held.
- ``"full"``: a full Verlet list for a pass radius that varies per particle and step (adaptive
  h): every candidate within ``reach[i] + skin`` of i, i itself included, on i's row, in the
  order of the build's cells (the particles binned at the build, warpsph.kernels.lists; x
  slowest, within a cell by index), packed (:func:`packed_row`: 2 B a candidate). A pass of
  radius up to ``reach[i]`` reads the row; a larger one (h grew past the row's reach: it sets
  ``missed``, and the step report makes the next step rebuild), or a row beyond the capacity,
  scans those cells about x_i, widened by the skin: the same candidates in the same order, so
  the sums are the same bit for bit either way (and so the same on 1 or K ranks, whose
  capacities differ); so does a row whose candidates outgrew the room its build reserved (the
  next build reserves more).
- ``"cells"``: those cells alone, a full list's build without its rows (every candidate within
  the radius plus the skin of a :class:`warpsph.neighbours.CellBins` binning, in the cells'
  order): for a pass that runs once over cells binned for it (the incompressible solver's
  density pass, which writes its own table).

Either way the distance test below keeps the candidates inside ``radius``, and each pair
function decides what r = 0 means for its sums (the self term of a density sum; no gradient).
A candidate outside is skipped with ``continue``, and the sums are assigned at the top of the
loop's body: Warp turns an assignment inside an ``if`` into a select between the old and the
new struct, which the CPU compiler kept in memory (a loop over the main job's list with an
empty pair took 0.92 ms that way, 0.35 ms this way).
"""

import functools

import warp as wp

from .common import vector_maps, vector_type


@wp.struct
class Neighbours:
    grid: wp.uint64  # the hash grid (in "list" mode over the positions at the build)
    start: wp.array(dtype=wp.int32)  # CSR offsets of the rows' room, n + 1 ("list" mode)
    count: wp.array(dtype=wp.int32)  # the entries of each row (a half row's: its candidates;
    # a full row's packed ones, more than its room where it outgrew it, and then not read)
    index: wp.array(dtype=wp.int32)  # a half list's candidates, by particle
    packed: wp.array(dtype=wp.int16)  # a full list's candidates, packed (packed_row)
    capacity: int  # entries of index (half) or packed (full) that hold rows
    skin: wp.float32  # the list radius less the pass radius, as a float32
    n_moving: int  # the moving particles come first
    slab: wp.array(dtype=wp.int32)  # each particle's slab at the build ("list" mode)
    rows: wp.array(dtype=wp.int32)  # the moving rows by (slab, index) ("list" mode)
    id: wp.array(dtype=wp.int32)  # the particles' ids ("list" mode; the particles' field)
    reach: wp.array(dtype=wp.float32)  # the largest pass radius each row serves ("full")
    missed: wp.array(dtype=wp.int32)  # set where a pass reached past a row ("full")
    # the cells of a full list's build (warpsph.kernels.lists.cells_struct): CSR of particles
    cell_start: wp.array(dtype=wp.int32)
    cell_index: wp.array(dtype=wp.int32)
    cell_first: wp.vec3i
    cell_dims: wp.vec3i
    cell_width: wp.float64  # the cells' edge, as the run's precision held it


@wp.func
def follows(nb: Neighbours, i: int, j: int) -> bool:
    """Whether j is on i's row of a half list: a fixed particle on a moving row and a moving one
    on a fixed row always; of two moving particles, the one later in (slab, id) order on the
    other's row (ids, not indices: a sort of the particles leaves every row's count as it was)."""
    if i >= nb.n_moving or j >= nb.n_moving:
        return (i < nb.n_moving) != (j < nb.n_moving)
    si = nb.slab[i]
    sj = nb.slab[j]
    return sj > si or (sj == si and nb.id[j] > nb.id[i])


#: a packed row's entry: the difference from the candidate before, within +-PACKED_LIMIT, or
#: ESCAPE and the candidate's index in two entries (its bits 15-30, then 0-14)
PACKED_LIMIT = wp.constant(32767)
ESCAPE = wp.constant(-32768)


@wp.func
def non_negative(j: int) -> int:
    """j (a particle index, never negative) in a form the CPU compiler knows is not negative:
    Warp wraps a negative array index the Python way, a test and an add on every access, which
    this lets the compiler drop (the main job's fluid pass 5 % faster)."""
    return j & 0x7FFFFFFF


@functools.cache
def neighbour_loop(pair, Particles, Params, Me, Acc, T, iterator: str = "grid", position=None,
                   length: int = 3):
    """``loop(nb, particles, params, me, i, x_i, radius, acc) -> acc``: ``pair`` folded over
    the neighbours j of x_i with |x_i - x_j| < radius (x_ij = x_i - x_j). ``position(particles,
    j)``: x_j as a vector of ``length`` components (default ``particles.x[j]``, a vec3), so a
    pass may read its neighbours from a view of its own (the water scheme's fluid pass: vec2 in
    2-D)."""
    V = vector_type(T)
    W = vector_type(T, length)
    if iterator not in ("grid", "list", "full", "cells"):
        raise ValueError(f"neighbour iterator {iterator!r}: 'grid', 'list', 'full' or 'cells'")
    if iterator in ("full", "cells") and length != 3:
        raise ValueError("a loop over the build's cells reads vec3 positions")
    listed = iterator == "list"
    full = iterator == "full"
    binned = iterator == "cells"
    if position is None:
        if length != 3:
            raise ValueError("a loop over vectors of fewer than 3 components needs a position")

        @wp.func
        def position(p: Particles, j: int) -> V:
            return p.x[j]

    point = vector_maps(T, length).widen  # x_i as the hash grid's vec3

    @wp.func
    def over(p: Particles, params: Params, me: Me, xi: W, radius2: T,
             index: wp.array(dtype=wp.int32), k: int, stop: int, acc: Acc) -> Acc:
        """``pair`` folded over the candidates ``index[k:stop]`` inside the radius."""
        while k < stop:  # (a while loop: range's test of the step's sign, 5 % here)
            j = non_negative(index[non_negative(k)])
            k += 1
            dx = xi - position(p, j)
            r2 = wp.dot(dx, dx)
            if r2 >= radius2:
                continue
            acc = pair(p, params, me, j, dx, r2, acc)
        return acc

    @wp.func
    def row(nb: Neighbours, p: Particles, params: Params, me: Me, i: int, xi: W, radius2: T,
            acc: Acc) -> Acc:
        """``pair`` folded over the candidates of i's row inside the radius."""
        first = nb.start[i]
        return over(p, params, me, xi, radius2, nb.index, first, first + nb.count[i], acc)

    @wp.func
    def packed_row(nb: Neighbours, p: Particles, params: Params, me: Me, i: int, xi: W,
                   radius2: T, acc: Acc) -> Acc:
        """``pair`` folded over the candidates of i's full row inside the radius. The row is
        packed as int16 entries: each candidate's difference from the one before (the first's
        from i), or where that exceeds PACKED_LIMIT (rare in the memory order the runner sorts
        the particles into: 7 in 10^5 candidates at 10^6 particles in 3-D), ESCAPE and the
        index in two entries; the same candidates as int32 indices in half the memory, and the
        same speed (benchmarks/RESULTS.md)."""
        k = nb.start[i]
        stop = k + nb.count[i]
        j = i
        while k < stop:
            d = int(nb.packed[non_negative(k)])
            k += 1
            if d == ESCAPE:
                d = (((int(nb.packed[non_negative(k)]) & 0xFFFF) << 15)
                     | int(nb.packed[non_negative(k + 1)])) - j
                k += 2
            j += d
            dx = xi - position(p, non_negative(j))
            r2 = wp.dot(dx, dx)
            if r2 >= radius2:
                continue
            acc = pair(p, params, me, non_negative(j), dx, r2, acc)
        return acc

    @wp.func
    def cell(nb: Neighbours, x: T, k: int) -> int:
        """The build's cell of coordinate x along axis k (clamped, as the build bins)."""
        c = int(wp.floor(x / T(nb.cell_width))) - nb.cell_first[k]
        return wp.clamp(c, 0, nb.cell_dims[k] - 1)

    @wp.func
    def cells(nb: Neighbours, p: Particles, params: Params, me: Me, xi: W, radius: T,
              acc: Acc) -> Acc:
        """``pair`` folded over the particles in the build's cells within radius + skin of
        x_i, in the cells' order (as :func:`warpsph.kernels.lists` fills a full row)."""
        radius2 = radius * radius
        reach = radius + T(nb.skin)
        lower = wp.vec3i(cell(nb, xi[0] - reach, 0), cell(nb, xi[1] - reach, 1),
                         cell(nb, xi[2] - reach, 2))
        upper = wp.vec3i(cell(nb, xi[0] + reach, 0), cell(nb, xi[1] + reach, 1),
                         cell(nb, xi[2] + reach, 2))
        rows = 1  # the y cells of one run: all of them in 2-D (one z cell)
        if nb.cell_dims[2] == 1:
            rows = upper[1] - lower[1] + 1
        cx = lower[0]
        while cx <= upper[0]:
            cy = lower[1]
            while cy <= upper[1]:
                begin = nb.cell_start[(cx * nb.cell_dims[1] + cy) * nb.cell_dims[2] + lower[2]]
                end = nb.cell_start[(cx * nb.cell_dims[1] + cy + rows - 1) * nb.cell_dims[2]
                                    + upper[2] + 1]
                acc = over(p, params, me, xi, radius2, nb.cell_index, begin, end, acc)
                cy += rows
            cx += 1
        return acc

    @wp.func
    def loop(nb: Neighbours, p: Particles, params: Params, me: Me, i: int, xi: W, radius: T,
             acc: Acc) -> Acc:
        radius2 = radius * radius
        if wp.static(listed):
            if nb.start[i + 1] <= nb.capacity:
                return row(nb, p, params, me, i, xi, radius2, acc)
        if wp.static(binned):
            return cells(nb, p, params, me, xi, radius, acc)
        if wp.static(full):
            if radius <= T(nb.reach[i]):
                # (a row beyond the capacity, or one whose candidates outgrew its room, is not
                # whole: see warpsph.kernels.lists.fill_full)
                if nb.start[i + 1] <= nb.capacity and nb.count[i] < nb.start[i + 1] - nb.start[i]:
                    return packed_row(nb, p, params, me, i, xi, radius2, acc)
            else:
                nb.missed[0] = 1  # the same value from every thread: no race
            return cells(nb, p, params, me, xi, radius, acc)
        for candidate in wp.hash_grid_query(nb.grid, point(xi), radius + T(nb.skin)):
            j = non_negative(candidate)
            if wp.static(listed):
                if not follows(nb, i, j):
                    continue
            dx = xi - position(p, j)
            r2 = wp.dot(dx, dx)
            if r2 >= radius2:  # no square root for the candidates outside the support
                continue
            acc = pair(p, params, me, j, dx, r2, acc)
        return acc

    return loop
