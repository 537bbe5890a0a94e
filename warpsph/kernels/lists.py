"""Building a half Verlet list (CSR) over the hash grid: each particle's slab, the order in
which the passes visit the rows, and one fill pass into rows reserved from the counts of the
last build (each count plus a quarter plus 4; an exclusive scan gives the rows' starts): the
fill writes each row's candidates, sorted by index (so the order of a pair sum does not depend
on when the list was built, and a restart repeats it bit for bit), and its count. A row whose
candidates outgrew its room sets a flag; the build then reserves again from the counts just
taken and fills once more (launches that do nothing while the flag is clear, so the host never
waits for it), so a list is always whole. The first build (and the one after a sort, which
moves the indices) counts first, with a fill into no room. In the main job 12 of
the 253 builds that reserved from counts filled twice (with an eighth plus 2: 178).

The rows of fixed particles (the walls, at ``i >= n_moving``) hold only moving candidates: no
pass sums a pair of two fixed particles (the walls' pass, Adami et al. 2012 eq. 27, sums the
fluid), and in 3-D, where most particles are walls, their rows were most of the list. The rows
of moving particles hold every fixed candidate and half of the moving ones: a pair of moving
particles is on the row of the one earlier in (slab, index) order
(:func:`warpsph.kernels.loop.follows`), and a pass adds the partner's share of the pair to the
partner (Newton's third law for the forces; the continuity and diffusion terms are symmetric
too), so each pair is computed once.

Slabs make that scatter safe on several threads and the same on any number of them: a slab is
a band as wide as the list radius along x, at the build, so a row's partners lie in its own
slab or the next. A pass visits the slabs of even number in one launch and those of odd number
in the next (their colours), each slab's rows in index order by one thread: two slabs of one
launch never write to the same particle, and every particle receives its shares in one order,
fixed by the positions at the build and the indices alone (the same on 1 or N threads, on 1 or
K ranks, in a restart). The rows are sorted by (colour, slab, index): each launch runs over all
of them, and the rows of the other colour, a contiguous half, return at once. (Pairs by index
alone would need three colours, slabs 0, 1, 2 modulo 3, as a row's partners would lie in the slabs on
both sides: a third of the rows a launch, which in the main job was too few to split over 2
threads, 3.13-3.18 ms a step against 2.68-2.90 with two.)"""

import functools

import warp as wp

from .common import vector_type
from .loop import Neighbours, follows


@functools.cache
def list_kernels(T):
    V = vector_type(T)
    # the sort keys' constants, made here (in a kernel, 1 << 31 is an int32 literal)
    colour_base, bias, base = wp.int64(1 << 29), wp.int64(1 << 28), wp.int64(1 << 31)

    @wp.func
    def listed(nb: Neighbours, i: int, j: int, xi: V, xj: V, radius2: T) -> bool:
        dx = xi - xj
        return follows(nb, i, j) and wp.dot(dx, dx) < radius2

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
                flags: wp.array(dtype=wp.int32), again: int):
        """Each row's room: its last count plus a quarter plus 4 (``again``: only if a row
        outgrew its room, else the rooms stay)."""
        i = wp.tid() + offset
        if again != 0 and flags[0] == 0:
            return
        room[i] = counts[i] + counts[i] // 4 + 4

    @wp.kernel(enable_backward=False)
    def fill(offset: int, grid: wp.uint64, nb: Neighbours, x: wp.array(dtype=V), radius: T,
             capacity: int, flags: wp.array(dtype=wp.int32), again: int):
        """Row i's candidates into its room (none where it lies beyond ``capacity``), sorted, and
        their count; ``flags[0]`` = 1 where a row's candidates outgrew its room (``again``: the
        second fill, only if one did)."""
        i = wp.tid() + offset
        if again != 0 and flags[0] == 0:
            return
        first = nb.start[i]
        room = int(0)
        if nb.start[i + 1] <= capacity:
            room = nb.start[i + 1] - first
        xi = x[i]
        radius2 = radius * radius
        c = int(0)
        for j in wp.hash_grid_query(grid, xi, radius):
            if listed(nb, i, j, xi, x[j], radius2):
                if c < room:
                    nb.index[first + c] = j
                c += 1
        nb.count[i] = c
        if c > room and room > 0 and again == 0:
            flags[0] = 1
        for a in range(first + 1, first + wp.min(c, room)):  # insertion sort: a few dozen,
            value = nb.index[a]                                # nearly sorted
            b = a - 1
            while b >= first and nb.index[b] > value:
                nb.index[b + 1] = nb.index[b]
                b -= 1
            nb.index[b + 1] = value

    return slabs, reserve, fill


@wp.func
def colour(slab: int) -> int:
    """A slab's colour: 0 for an even number, 1 for an odd one (negative ones too)."""
    return slab & 1


@wp.func
def slab_start(nb: Neighbours, t: int) -> bool:
    """Whether position t of ``nb.rows`` begins a slab: its row is the first of its slab in the
    visiting order."""
    return t == 0 or nb.slab[nb.rows[t - 1]] != nb.slab[nb.rows[t]]
