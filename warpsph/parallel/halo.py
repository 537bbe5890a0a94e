"""A rank's particles and its halo.

Each rank holds the particles its box owns and, as *ghosts*, copies of every other rank's
particles within ``width`` of its box (the largest kernel support with a margin for the motion
until the next redistribution). All are stored in one memory order: the global one, restricted
(each particle carries the key of that order: its position in it at the last sort), so a
neighbour loop over a rank's particles visits a particle's neighbours in the order a single
rank visits them and sums them in the same order.

Every per-particle kernel (drift, kick, predictions, equations of state) runs on the ghosts as
on their owners, with the same inputs, so a ghost stays a bit-exact copy of its owner as long
as its owner's neighbour-pass results are copied onto it after each pass (:meth:`Halo.update`):
a ghost's own neighbourhood is cut off at the halo's edge, so the passes skip ghosts. The one
scatter (the density pass's running maximum h_reach) goes the other way: what a rank added to
its ghost of i is folded into i's value by i's owner (:meth:`Halo.reduce_max`). Particles are
redistributed (owners by the current boxes, the halo chosen again) when the halo no longer
covers the support of every owned particle (:mod:`warpsph.parallel.domain`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..ordering import gather_kernel, scatter_kernel
from .comm import Ranks
from .decomposition import Decomposition


@dataclass
class Halo:
    """Which of this rank's particles are another rank's ghosts (``send[r]``, local indices in
    the order rank r stores them) and where the ghosts from rank r are (``receive[r]``).

    :meth:`bind` puts the indices on the device: an exchange gathers each field's values into a
    small contiguous buffer on the device, and only those buffers cross to the host (on the CPU,
    views of them) and over MPI; received values are scattered into the ghosts on the device."""

    ranks: Ranks
    send: dict[int, np.ndarray]
    receive: dict[int, np.ndarray]

    def __post_init__(self):
        self.launch = None
        self._index: dict = {}
        self._buffers: dict = {}

    @property
    def ghosts(self) -> int:
        return sum(len(v) for v in self.receive.values())

    def bind(self, launch, device: str) -> None:
        """Exchange through the kernels of ``launch`` (a warpsph.launch.Launcher) on ``device``."""
        self.launch, self.device = launch, device
        self._index = {("send", r): wp.array(v.astype(np.int32), dtype=wp.int32, device=device)
                       for r, v in self.send.items()}
        self._index.update({("receive", r): wp.array(v.astype(np.int32), dtype=wp.int32,
                                                     device=device)
                            for r, v in self.receive.items()})

    def permute(self, order: np.ndarray) -> None:
        """The particles were reordered: new particle k is old particle ``order[k]``."""
        new_index = np.empty_like(order)
        new_index[order] = np.arange(len(order))
        self.send = {r: new_index[v] for r, v in self.send.items()}
        self.receive = {r: new_index[v] for r, v in self.receive.items()}
        if self.launch is not None:
            self.bind(self.launch, self.device)

    def _buffer(self, key, count: int, dtype) -> wp.array:
        buffer = self._buffers.get((key, dtype))
        if buffer is None or buffer.shape[0] != count:
            buffer = wp.empty(count, dtype=dtype, device=self.device)
            self._buffers[(key, dtype)] = buffer
        return buffer

    def _gather(self, array, side: str, r: int, tag: int) -> wp.array:
        index = self._index[(side, r)]
        buffer = self._buffer((side, r, tag), index.shape[0], array.dtype)
        self.launch(gather_kernel(array.dtype), index.shape[0], [array, index, buffer],
                    split=False, site=f"halo-{side}-{r}-{tag}")
        return buffer

    def _scatter(self, buffer, host, array, side: str, r: int, tag: int, largest: bool) -> None:
        if buffer.device.is_cuda:
            buffer.assign(host)
        index = self._index[(side, r)]
        self.launch(scatter_kernel(array.dtype, largest), index.shape[0],
                    [buffer, index, array], split=False, site=f"halo-{side}-{r}-{tag}")

    def _exchange(self, arrays: list, out: str, into: str, largest: bool) -> None:
        """Each array's values at the ``out`` indices go to the partner ranks, whose values
        land at the ``into`` indices (overwritten, or the larger kept)."""
        sends, receives, landing = {}, {}, []
        for tag, array in enumerate(arrays):
            for r in self.send if out == "send" else self.receive:
                buffer = self._gather(array, out, r, tag)
                sends[(r, tag)] = buffer.numpy()  # a view on the CPU, a small copy on CUDA
            for r in self.receive if into == "receive" else self.send:
                index = self._index[(into, r)]
                buffer = self._buffer((into, r, tag), index.shape[0], array.dtype)
                receives[(r, tag)] = host = buffer.numpy()  # on CUDA a host copy, assigned back
                landing.append((buffer, host, array, r, tag))
        self.ranks.exchange_tagged(sends, receives)
        for buffer, host, array, r, tag in landing:
            self._scatter(buffer, host, array, into, r, tag, largest)

    def reduce_max(self, array) -> None:
        """The ghosts' values of a scattered running maximum (``array``, every local particle)
        sent back to their owners, who keep the largest: what the owner of j added to its copy
        of i reaches i."""
        self._exchange([array], "receive", "send", largest=True)

    def update(self, arrays: list) -> None:
        """Copy the owners' values of the device ``arrays`` (one per field, every local particle)
        onto their ghosts."""
        self._exchange(arrays, "send", "receive", largest=False)


@dataclass
class Local:
    """A rank's particles after a redistribution: every field (memory order), whether each
    particle is owned, the order keys, and the halo."""

    fields: dict[str, np.ndarray]
    owned: np.ndarray  # bool
    fluid: np.ndarray  # bool (fluid first)
    keys: np.ndarray  # int64, increasing
    halo: Halo

    @property
    def n(self) -> int:
        return len(self.keys)

    @property
    def n_fluid(self) -> int:
        return int(np.count_nonzero(self.fluid))


def _take(fields: dict[str, np.ndarray], index) -> dict[str, np.ndarray]:
    return {name: values[index] for name, values in fields.items()}


def _concat(parts: list[dict[str, np.ndarray]], like: dict[str, np.ndarray]) -> dict:
    return {name: np.concatenate([p[name] for p in parts]) if parts else like[name][:0]
            for name in like}


def redistribute(ranks: Ranks, decomposition: Decomposition, width: float,
                 fields: dict[str, np.ndarray], keys: np.ndarray, fluid: np.ndarray) -> Local:
    """This rank's particles and halo from the particles it owns now (``fields``, ``keys`` and
    ``fluid`` of those only; any split of all particles over the ranks will do): owned ones
    migrate to the rank whose box holds them, then each rank sends copies of its own within
    ``width`` of another's box."""
    me, size = ranks.rank, ranks.size
    fields = {**fields, "_key": keys, "_fluid": fluid}
    # 1. migration: every particle to its owner
    near = decomposition.near(me, width)
    owner = decomposition.owner(fields["x"].astype(np.float64), [me, *near])
    outgoing = [_take(fields, owner == r) for r in range(size)]
    mine = _concat(ranks.alltoall(outgoing), fields)
    by_key = np.argsort(mine["_key"], kind="stable")
    mine = _take(mine, by_key)
    # 2. the halo: copies of mine within `width` of every other rank's box, in key order
    x = mine["x"].astype(np.float64)
    send = {r: np.flatnonzero(decomposition.distance(x, r) < width) for r in near}
    send = {r: index for r, index in send.items() if len(index)}
    incoming = ranks.alltoall([_take(mine, send[r]) if r in send else None
                               for r in range(size)])
    received = {r: part for r, part in enumerate(incoming) if part is not None and r != me}
    parts = [mine] + [received[r] for r in sorted(received)]
    everything = _concat(parts, mine)
    origin = np.concatenate([np.full(len(p["_key"]), -1 if k == 0 else r) for k, (r, p) in
                             enumerate([(me, mine)] + sorted(received.items()))])
    order = np.argsort(everything["_key"], kind="stable")
    everything = _take(everything, order)
    origin = origin[order]
    new_index = np.empty_like(order)
    new_index[order] = np.arange(len(order))
    n_mine = len(mine["_key"])
    send = {r: new_index[index] for r, index in send.items()}  # mine come first before sorting
    receive = {r: np.flatnonzero(origin == r) for r in received}
    keys = everything.pop("_key")
    fluid = everything.pop("_fluid").astype(bool)
    owned = origin == -1
    assert int(np.count_nonzero(owned)) == n_mine
    if np.any(np.diff(fluid.astype(np.int8)) > 0):
        raise AssertionError("the order keys put a wall particle before a fluid one")
    return Local(everything, owned, fluid, keys, Halo(ranks, send, receive))
