"""The step's pair table: for each fluid particle i, every neighbour j within the support
(itself excluded) and m_j grad W_ij, written by the density pass (warpsph.schemes.dfsph.kernels)
and read by the ~10 iterations of the step's two solvers, which then neither search nor
evaluate the kernel: a solver's pair term is a dot product (the density rate) or a scaled
vector (the correction) of the table's gradient.

Row i holds its entries at [i room, i room + count_i): a fixed room per row, so the density pass
fills every row in one pass without a count pass or a scan. It finds them in cells of its own,
half the support wide (:class:`warpsph.neighbours.CellBins`, binned each step; the neighbour
loop's ``"full"`` iterator scans the runs of cells about each particle, 5 a side: 56
candidates a particle in 2-D where the hash grid's query visited 81, the pass 3.1 -> 2.3 ms in
the main job), in the cells' order: the same on any number of threads and in a restart.
A row that outgrows its room sets ``overflow``; the step's density pass then runs again with
rooms a quarter larger (the one value read back of a build). The walls' rows are empty. The
table is also a list of whole rows for warpsph.kernels.loop's ``"list"`` iterator (the
viscosity's pass).
"""

import math

import numpy as np
import warp as wp

from ...kernels.common import vector_type
from ...kernels.lists import list_kernels
from ...kernels.loop import Neighbours
from ...neighbours import CellBins, bin_box

from .particles import FIELDS

GROWTH = 1.25
#: a row's first room, in neighbours of a full lattice
FIRST_ROOM = 1.5


def arrays_of(p) -> tuple:
    """The addresses of the particles' arrays (what a recording over them holds)."""
    return tuple(getattr(p, f.name).ptr for f in FIELDS)


class PairTable:
    """The rows and gradients; ``struct`` the neighbour loop's view of the rows, ``search``
    the density pass's (the bins' cells); :meth:`arguments` the kernels' view of the table
    (``Table``: warpsph.schemes.dfsph.kernels)."""

    def __init__(self, model, full_neighbours: int, support: float, Table):
        self.model, self.Table = model, Table
        dev = model.device
        self.width = model.scalar(0.5 * support)  # the bins' cells
        self.bins = CellBins(0, model.n, model.scalar, dev, list_kernels(model.scalar).bins)
        self.search = Neighbours()
        self.search.skin = 0.0
        self.W = vector_type(model.scalar, model.dim)
        self.overflow = wp.zeros(1, dtype=wp.int32, device=dev)
        self.count = wp.zeros(model.n + 1, dtype=wp.int32, device=dev)
        self.struct = Neighbours()  # (rows that are always whole: no fallback's fields)
        self.struct.count = self.count
        self.struct.skin = 0.0
        self.struct.n_moving = model.n_moving
        self._arguments: dict = {}
        self.allocate(math.ceil(FIRST_ROOM * full_neighbours) + 4)

    def bin(self, p, lower, upper) -> None:
        """Bin the particles (all of them) into the cells of the box [lower, upper]."""
        box = bin_box(self.model.dim, float(self.width), lower, upper, self.bins.box)
        self.bins.build(self.model.launch, p.x, p.id, self.width, box)
        c, nb = self.bins.struct, self.search
        if nb.cell_start is not c.start:
            nb.cell_start, nb.cell_index = c.start, c.index
            nb.cell_first, nb.cell_dims, nb.cell_width = c.first, c.dims, float(c.width)

    def allocate(self, room: int) -> None:
        n, dev = self.model.n, self.model.device
        self.room = room
        nb = self.struct
        rows = self.model.n_moving * room
        nb.start = wp.array(np.minimum(np.arange(n + 1) * room, rows).astype(np.int32),
                            dtype=wp.int32, device=dev)
        nb.index = wp.zeros(rows, dtype=wp.int32, device=dev)
        nb.capacity = rows
        self.grad = wp.zeros(rows, dtype=self.W, device=dev)
        self._arguments = {}  # over the arrays before

    def grow(self) -> None:
        self.allocate(math.ceil(GROWTH * self.room))

    def overflowed(self) -> bool:
        """Whether a row outgrew its room in the last fill (and the flag cleared)."""
        full = bool(self.overflow.numpy()[0])
        if full:
            self.overflow.zero_()
        return full

    def arguments(self, p, velocities: wp.array):
        """The table with the particles ``p`` and the velocities a pass reads, one struct kept
        while the arrays are the same (the recorded launches then find the same argument)."""
        key = (arrays_of(p), velocities.ptr)
        entry = self._arguments.get(key)
        if entry is None:
            q = self.Table()
            q.p, q.v, q.index, q.grad = p, velocities, self.struct.index, self.grad
            q.count, q.room, q.overflow = self.count, self.room, self.overflow
            entry = self._arguments[key] = (p, velocities, q)  # (the arrays kept alive)
        return entry[2]

    @property
    def bytes_per_particle(self) -> int:
        """The rows' entries (an index and m_j grad W_ij), their counts and starts, per
        particle."""
        entry = 4 + wp.types.type_size_in_bytes(self.W)
        return math.ceil(self.model.n_moving * self.room * entry / self.model.n) + 8
