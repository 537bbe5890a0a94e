"""The neighbour loop, written once: every neighbour kernel of every scheme goes through it.

A scheme's neighbour kernel is a *pair function* folded over the neighbours of particle i:

    acc = pair(particles, params, me, j, x_ij, r_ij^2, acc)

for every candidate j with r_ij < radius (``me`` holds what the kernel loaded of particle i,
``acc`` the sums; both are the kernel's own small structs). :func:`neighbour_loop` makes the
``@wp.func`` that visits the candidates; the iterator is chosen here and nowhere else:

- ``"grid"``: the hash grid's query, rebuilt every step (a superset of the neighbours: every
  particle in the cells overlapping the query box, i itself included);
- ``"list"``: a Verlet list (:class:`Neighbours`, CSR: the candidates of i are
  ``index[start[i]:start[i] + count[i]]``, every j within the list radius, the pass radius plus
  a skin, when it was built, in increasing j), reused while no particle has moved more than half the
  skin. It is a *half* list for the moving particles: each pair of moving particles is on one
  of their rows only (:func:`follows`), so a pass over it computes a pair once and its pair
  function adds the partner's share to the partner (:mod:`warpsph.kernels.lists` says which
  row, and why the passes stay deterministic); a moving row lists every fixed particle within
  reach, a fixed row every moving one (no pass sums two fixed particles). A particle whose list
  did not fit the list's capacity queries the grid of the build, with the radius widened by
  the skin, and keeps the candidates its row would have held.

Either way the distance test below keeps the candidates inside ``radius``, and each pair
function decides what r = 0 means for its sums (the self term of a density sum; no gradient).
"""

import functools

import warp as wp

from .common import vector_type


@wp.struct
class Neighbours:
    grid: wp.uint64  # the hash grid (in "list" mode over the positions at the build)
    start: wp.array(dtype=wp.int32)  # CSR offsets of the rows' room, n + 1 ("list" mode)
    count: wp.array(dtype=wp.int32)  # the candidates of each row, at most its room
    index: wp.array(dtype=wp.int32)  # the candidates, by particle
    capacity: int  # entries of index that hold rows
    skin: wp.float32  # the list radius less the pass radius, as a float32
    n_moving: int  # the moving particles come first
    slab: wp.array(dtype=wp.int32)  # each particle's slab at the build ("list" mode)
    rows: wp.array(dtype=wp.int32)  # the moving rows by (slab, index) ("list" mode)
    id: wp.array(dtype=wp.int32)  # the particles' ids ("list" mode; the particles' field)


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


@functools.cache
def neighbour_loop(pair, Particles, Params, Me, Acc, T, iterator: str = "grid"):
    """``loop(nb, particles, params, me, i, x_i, radius, acc) -> acc``: ``pair`` folded over
    the neighbours j of x_i with |x_i - x_j| < radius (x_ij = x_i - x_j)."""
    V = vector_type(T)
    if iterator not in ("grid", "list"):
        raise ValueError(f"neighbour iterator {iterator!r}: 'grid' or 'list'")
    listed = iterator == "list"

    @wp.func
    def loop(nb: Neighbours, p: Particles, params: Params, me: Me, i: int, xi: V, radius: T,
             acc: Acc) -> Acc:
        radius2 = radius * radius
        if wp.static(listed):
            first = nb.start[i]
            stop = first + nb.count[i]
            if nb.start[i + 1] <= nb.capacity:
                for k in range(first, stop):
                    j = nb.index[k]
                    dx = xi - p.x[j]
                    r2 = wp.dot(dx, dx)
                    if r2 < radius2:
                        acc = pair(p, params, me, j, dx, r2, acc)
                return acc
        for j in wp.hash_grid_query(nb.grid, xi, radius + T(nb.skin)):
            if wp.static(listed):
                if not follows(nb, i, j):
                    continue
            dx = xi - p.x[j]
            r2 = wp.dot(dx, dx)
            if r2 < radius2:  # no square root for the candidates outside the support
                acc = pair(p, params, me, j, dx, r2, acc)
        return acc

    return loop
