"""Building a half Verlet list (CSR) over the hash grid: each particle's slab, a count pass, an
exclusive scan, a fill pass that also sorts each particle's candidates by index (so the order
of a pair sum does not depend on when the list was built, and a restart repeats it bit for
bit), and the order in which the passes visit the rows.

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
in the next, each slab's rows in index order by one thread: two slabs of one launch never write
to the same particle, and every particle receives its shares in one order, fixed by the
positions at the build alone (the same on 1 or N threads, on 1 or K ranks, in a restart). The
rows are sorted by (parity, slab, index), so that each launch covers the rows of its parity
alone and its chunks of rows cost alike."""

import functools

import warp as wp

from .common import vector_type
from .loop import Neighbours, follows


@functools.cache
def list_kernels(T):
    V = vector_type(T)
    # made here: in a kernel, int32 literals
    odd, bias, base = wp.int64(1 << 30), wp.int64(1 << 29), wp.int64(1 << 31)

    @wp.func
    def listed(nb: Neighbours, i: int, j: int, xi: V, xj: V, radius2: T) -> bool:
        dx = xi - xj
        return follows(nb, i, j) and wp.dot(dx, dx) < radius2

    @wp.kernel(enable_backward=False)
    def slabs(offset: int, x: wp.array(dtype=V), width: T, slab: wp.array(dtype=wp.int32),
              keys: wp.array(dtype=wp.int64), rows: wp.array(dtype=wp.int32)):
        """Each particle's slab (the band floor(x / width) along x) and, for the moving ones,
        the key (parity, slab, index) that sorts the rows into the order the passes visit them:
        parity 2^30 + slab + 2^29 (non-negative for |slab| < 2^29), then the index, in base
        2^31."""
        i = wp.tid() + offset
        s = wp.int32(wp.floor(x[i][0] / width))
        slab[i] = s
        if i < keys.shape[0] // 2:
            keys[i] = (wp.int64(s & 1) * odd + wp.int64(s) + bias) * base + wp.int64(i)
            rows[i] = i

    @wp.kernel(enable_backward=False)
    def even_rows(offset: int, nb: Neighbours, count: int, out: wp.array(dtype=wp.int32)):
        """How many of the ``count`` sorted rows lie in even slabs (they come first)."""
        lo = int(0)
        hi = count
        while lo < hi:
            mid = (lo + hi) // 2
            if (nb.slab[nb.rows[mid]] & 1) == 0:
                lo = mid + 1
            else:
                hi = mid
        out[0] = lo

    @wp.kernel(enable_backward=False)
    def count(offset: int, grid: wp.uint64, nb: Neighbours, x: wp.array(dtype=V), radius: T,
              counts: wp.array(dtype=wp.int32)):
        i = wp.tid() + offset
        xi = x[i]
        radius2 = radius * radius
        c = int(0)
        for j in wp.hash_grid_query(grid, xi, radius):
            if listed(nb, i, j, xi, x[j], radius2):
                c += 1
        counts[i] = c

    @wp.kernel(enable_backward=False)
    def fill(offset: int, grid: wp.uint64, nb: Neighbours, x: wp.array(dtype=V), radius: T,
             start: wp.array(dtype=wp.int32), capacity: int, index: wp.array(dtype=wp.int32)):
        i = wp.tid() + offset
        first = start[i]
        stop = start[i + 1]
        if stop <= capacity:
            xi = x[i]
            radius2 = radius * radius
            k = first
            for j in wp.hash_grid_query(grid, xi, radius):
                if listed(nb, i, j, xi, x[j], radius2):
                    index[k] = j
                    k += 1
            for a in range(first + 1, stop):  # insertion sort: a few dozen, nearly sorted
                value = index[a]
                b = a - 1
                while b >= first and index[b] > value:
                    index[b + 1] = index[b]
                    b -= 1
                index[b + 1] = value

    return slabs, even_rows, count, fill


@wp.func
def slab_start(nb: Neighbours, t: int) -> bool:
    """Whether position t of ``nb.rows`` begins a slab: its row is the first of its slab in the
    visiting order."""
    return t == 0 or nb.slab[nb.rows[t - 1]] != nb.slab[nb.rows[t]]
