"""Building a Verlet list (CSR) over the hash grid: a count pass, an exclusive scan, a fill
pass that also sorts each particle's candidates by index (so the order of a pair sum does not
depend on when the list was built, and a restart repeats it bit for bit).

The rows of fixed particles (the walls, at ``i >= n_moving``) hold only moving candidates: no
pass sums a pair of two fixed particles (the walls' pass, Adami et al. 2012 eq. 27, sums the
fluid), and in 3-D, where most particles are walls, their rows were most of the list."""

import functools

import warp as wp

from .common import vector_type


@functools.cache
def list_kernels(T):
    V = vector_type(T)

    @wp.func
    def listed(i: int, j: int, n_moving: int, xi: V, xj: V, radius2: T) -> bool:
        dx = xi - xj
        return (i < n_moving or j < n_moving) and wp.dot(dx, dx) < radius2

    @wp.kernel(enable_backward=False)
    def count(offset: int, grid: wp.uint64, x: wp.array(dtype=V), n_moving: int, radius: T,
              counts: wp.array(dtype=wp.int32)):
        i = wp.tid() + offset
        xi = x[i]
        radius2 = radius * radius
        c = int(0)
        for j in wp.hash_grid_query(grid, xi, radius):
            if listed(i, j, n_moving, xi, x[j], radius2):
                c += 1
        counts[i] = c

    @wp.kernel(enable_backward=False)
    def fill(offset: int, grid: wp.uint64, x: wp.array(dtype=V), n_moving: int, radius: T,
             start: wp.array(dtype=wp.int32), capacity: int, index: wp.array(dtype=wp.int32)):
        i = wp.tid() + offset
        first = start[i]
        stop = start[i + 1]
        if stop <= capacity:
            xi = x[i]
            radius2 = radius * radius
            k = first
            for j in wp.hash_grid_query(grid, xi, radius):
                if listed(i, j, n_moving, xi, x[j], radius2):
                    index[k] = j
                    k += 1
            for a in range(first + 1, stop):  # insertion sort: a few dozen, nearly sorted
                value = index[a]
                b = a - 1
                while b >= first and index[b] > value:
                    index[b + 1] = index[b]
                    b -= 1
                index[b + 1] = value

    return count, fill
