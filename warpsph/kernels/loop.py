"""The neighbour loop, written once: every neighbour kernel of every scheme goes through it.

A scheme's neighbour kernel is a *pair function* folded over the neighbours of particle i:

    acc = pair(particles, params, me, j, x_ij, r_ij^2, acc)

for every candidate j with r_ij < radius (``me`` holds what the kernel loaded of particle i,
``acc`` the sums; both are the kernel's own small structs). :func:`neighbour_loop` makes the
``@wp.func`` that visits the candidates, so the iterator (today the hash grid's query; a
neighbour list later) is chosen here and nowhere else.

The hash-grid query returns i itself (r = 0) and a superset of the neighbours (every particle
in the cells overlapping the query box): the distance test below keeps those inside ``radius``,
and each pair function decides what r = 0 means for its sums (the self term of a density sum;
no gradient).
"""

import functools

import warp as wp

from .common import vector_type


@functools.cache
def neighbour_loop(pair, Particles, Params, Me, Acc, T):
    """``loop(grid, particles, params, me, x_i, radius, acc) -> acc``: ``pair`` folded over the
    neighbours j of x_i with |x_i - x_j| < radius (x_ij = x_i - x_j)."""
    V = vector_type(T)

    @wp.func
    def loop(grid: wp.uint64, p: Particles, params: Params, me: Me, xi: V, radius: T,
             acc: Acc) -> Acc:
        radius2 = radius * radius
        for j in wp.hash_grid_query(grid, xi, radius):
            dx = xi - p.x[j]
            r2 = wp.dot(dx, dx)
            if r2 < radius2:  # no square root for the candidates outside the support
                acc = pair(p, params, me, j, dx, r2, acc)
        return acc

    return loop
