"""Particle order in memory: sorted by grid cell, the same way on every run.

A gather kernel reads the neighbours of particle i; when consecutive particles sit in the same
cell their neighbours overlap and stay in cache. Particles mix as a flow evolves (a dam break
folds its front over), so the runner sorts every particle array by cell at the start, at every
output and every ``every`` steps (with a Verlet list, at its first rebuild that far apart): 2-3x
faster neighbour loops once a flow has mixed.

The order is canonical: the key is the cell of the position (a fixed edge for the whole run:
kernel support times the median initial h, times the list's reach (radius + skin) / radius
where the scheme has a Verlet list; cells counted from the origin, as the hash grid's are) with
ties broken by particle id, so it depends on positions and ids only, not on the order the
particles arrived in. The cells are counted x fastest, or, for a scheme with a half Verlet
list, x slowest: its passes visit the rows in bands along x (slabs), which then lie together in
memory, and its build, which scans its cells in the same order with the same edge, meets each
row's candidates nearly in index order, which its insertion sort then costs little (at 86018
particles, the same state sorted both ways: the fluid pass 27.4-27.8 against 28.3-29.0 ms, the
build 32.6-33.8 against 34.0-34.6). Fluid and wall particles are sorted within their own
ranges (fluid stays first).

The sort runs on the device: a key per particle, (range, cell, id) packed into an int64, then
``wp.utils.radix_sort_pairs`` and one gather per field; it gives exactly the order of
:func:`cell_order` (the host's version, kept as the reference and for grids of more than 2^31
cells).
"""


import functools
import math

import numpy as np
import warp as wp

from .kernels.common import vector_type
from .launch import STREAMING_CHUNK


def cell_order(x: np.ndarray, ids: np.ndarray, cell: float,
               ranges: list[tuple[int, int]], x_slowest: bool = False) -> np.ndarray:
    """The permutation that sorts each [start, stop) of ``ranges`` by (cell of edge ``cell``,
    id), the cells counted x fastest (``x_slowest``: x slowest, z fastest)."""
    cells = np.floor(np.asarray(x, dtype=np.float64) / cell).astype(np.int64)
    index = cells - cells.min(axis=0)  # the hash grid's cells, from the box's first one
    dims = index.max(axis=0) + 1
    if x_slowest:
        key = (index[:, 0] * dims[1] + index[:, 1]) * dims[2] + index[:, 2]
    else:
        key = (index[:, 2] * dims[1] + index[:, 1]) * dims[0] + index[:, 0]
    order = np.empty(len(x), dtype=np.int64)
    for start, stop in ranges:
        order[start:stop] = start + np.lexsort((ids[start:stop], key[start:stop]))
    return order


@functools.cache
def key_kernel(T):
    V = vector_type(T)

    @wp.kernel(enable_backward=False)
    def cell_keys(offset: int, x: wp.array(dtype=V), ids: wp.array(dtype=wp.int32), n_moving: int,
                  first: wp.vec3d, dims: wp.vec3d, cell: wp.float64, shift: wp.int64,
                  x_slowest: int, keys: wp.array(dtype=wp.int64),
                  index: wp.array(dtype=wp.int32)):
        """key = ((wall, cell) , id) in base 2^31 = ``shift``: the (range, cell, id) order;
        cells of edge ``cell`` from the origin, counted from the box's ``first``, x fastest
        (``x_slowest``: z fastest)."""
        i = wp.tid() + offset
        c = wp.vec3d(x[i]) / cell
        ix = wp.int64(wp.floor(c[0]) - first[0])
        iy = wp.int64(wp.floor(c[1]) - first[1])
        iz = wp.int64(wp.floor(c[2]) - first[2])
        key = (iz * wp.int64(dims[1]) + iy) * wp.int64(dims[0]) + ix
        if x_slowest != 0:
            key = (ix * wp.int64(dims[1]) + iy) * wp.int64(dims[2]) + iz
        if i >= n_moving:
            key = key + shift  # walls after the fluid
        keys[i] = key * shift + wp.int64(ids[i])
        index[i] = i

    return cell_keys


@functools.cache
def gather_kernel(dtype):
    @wp.kernel(enable_backward=False)
    def gather(offset: int, source: wp.array(dtype=dtype), index: wp.array(dtype=wp.int32),
               target: wp.array(dtype=dtype)):
        k = wp.tid() + offset
        target[k] = source[index[k]]

    return gather


@functools.cache
def scatter_kernel(dtype, largest: bool = False):
    """target[index[k]] = source[k] (``largest``: the larger of the two)."""
    @wp.kernel(enable_backward=False)
    def scatter(offset: int, source: wp.array(dtype=dtype), index: wp.array(dtype=wp.int32),
                target: wp.array(dtype=dtype)):
        k = wp.tid() + offset
        if wp.static(largest):
            target[index[k]] = wp.max(target[index[k]], source[k])
        else:
            target[index[k]] = source[k]

    return scatter


class MemoryOrder:
    """Sorts a scheme's particles by cell (edge ``cell``) every ``every`` steps (0: never), on
    the device."""

    def __init__(self, scheme, cell: float, every: int):
        self.scheme, self.cell, self.every = scheme, cell, every
        #: a half Verlet list's passes visit its rows slab by slab (bands along x): its cells
        #: counted x slowest, so that a slab's rows lie together in memory
        self.x_slowest = scheme.neighbours.mode == "list"
        self.host_sorted = False  # the last sort was the host's (no device keys)
        model = scheme.model
        self.model = model
        n, n_moving = model.n, model.n_moving
        self.ranges = [(0, n_moving), (n_moving, n)]
        if every:
            dev = model.device
            self.keys = wp.empty(2 * n, dtype=wp.int64, device=dev)
            self.index = wp.empty(2 * n, dtype=wp.int32, device=dev)
            types = {f.element: f.element.warp_type(model.scalar) for f in scheme.fields}
            self.scratch = {e: wp.empty(n, dtype=t, device=dev) for e, t in types.items()}
            self.kernels = [key_kernel(model.scalar)] + [gather_kernel(t) for t in types.values()]
        else:
            self.kernels = []

    def due(self, step: int, last: int, rebuilding: bool | None) -> bool:
        """Whether to sort after ``step`` (the last sort after step ``last``): ``every`` steps
        apart; with a Verlet list (``rebuilding`` not None), at the first of its rebuilds that
        far apart, as a sort invalidates the list (a rebuild forced every ``every`` steps cost
        more than the order gained: 609 of the main job's 991 builds)."""
        if not self.every or step - last < self.every:
            return False
        return True if rebuilding is None else rebuilding

    def sort(self, p, lower, upper) -> None:
        """Sort by cell of the particles in the box [lower, upper] (every particle's, from the
        step report)."""
        if not self.every:
            return
        first = np.floor(np.asarray(lower, dtype=np.float64) / self.cell)
        dims = np.floor(np.asarray(upper, dtype=np.float64) / self.cell) - first + 1
        model = self.model
        if math.prod(dims) >= 2**31 or model.n >= 2**31:
            order = cell_order(p.x.numpy(), p.id.numpy(), self.cell, self.ranges,
                               self.x_slowest)
            self.scheme.permute(p, order)
            self.host_sorted = True
            return
        self.host_sorted = False
        model.launch(key_kernel(model.scalar), model.n,
                     [p.x, p.id, model.n_moving, wp.vec3d(*first), wp.vec3d(*dims), self.cell,
                      2**31, int(self.x_slowest), self.keys, self.index], split=False)
        wp.utils.radix_sort_pairs(self.keys, self.index, model.n)
        for f in self.scheme.fields:
            array = getattr(p, f.name)
            if array.shape[0] == model.n:
                scratch = self.scratch[f.element]
                model.launch(gather_kernel(f.element.warp_type(model.scalar)), model.n,
                             [array, self.index, scratch], min_chunk=STREAMING_CHUNK,
                             site=f.name)
                wp.copy(array, scratch)

    @property
    def device_order(self) -> wp.array | None:
        """The last sort's permutation on the device (new particle k was old ``index[k]``; its
        first n entries), None after the host's sort."""
        return None if self.host_sorted or not self.every else self.index

    def last_order(self) -> tuple[np.ndarray, np.ndarray]:
        """(permutation, keys) of the last sort: new particle k was old ``order[k]``, and the
        increasing keys of the new order (what several ranks order their particles by)."""
        n = self.model.n
        if self.host_sorted:
            raise NotImplementedError("several ranks need the device sort (fewer than 2^31 "
                                      "cells of the memory order)")
        return self.index.numpy()[:n].astype(np.int64), self.keys.numpy()[:n].copy()
