"""The ranks of a run: one process, or the processes ``mpiexec -n K`` started.

A run is parallel when the MPI launcher says so (``PMI_SIZE`` of MPICH's Hydra, or Open MPI's
``OMPI_COMM_WORLD_SIZE``) and more than one rank was started; only then is ``mpi4py``
imported (the optional extra ``[mpi]``), so a single-process run never loads MPI.
"""

from __future__ import annotations

import functools
import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..config import ConfigError

SIZE_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE")
RANK_VARIABLES = ("PMI_RANK", "OMPI_COMM_WORLD_RANK")
#: the ranks on this machine, and this rank among them (MPICH's Hydra, Open MPI)
LOCAL_SIZE_VARIABLES = ("MPI_LOCALNRANKS", "OMPI_COMM_WORLD_LOCAL_SIZE")
LOCAL_RANK_VARIABLES = ("MPI_LOCALRANKID", "OMPI_COMM_WORLD_LOCAL_RANK")


def _announced(names: tuple[str, ...], default: int) -> int:
    for name in names:
        if name in os.environ:
            try:
                return int(os.environ[name])
            except ValueError:
                return default
    return default


def launched_size() -> int:
    """The rank count the MPI launcher announced (1 outside mpiexec)."""
    return max(1, _announced(SIZE_VARIABLES, 1))


def launched_rank() -> int:
    """This process's rank as the MPI launcher announced it (0 outside mpiexec), known before
    MPI is imported (who reports an error in the command line)."""
    return max(0, _announced(RANK_VARIABLES, 0))


def local_size() -> int:
    """The ranks mpiexec started on this machine (they share its cores and GPUs)."""
    return max(1, _announced(LOCAL_SIZE_VARIABLES, launched_size()))


def local_rank() -> int:
    return max(0, _announced(LOCAL_RANK_VARIABLES, 0))


@dataclass(frozen=True)
class Ranks:
    """This process's place among the run's ranks; ``comm`` is None on one rank."""

    rank: int = 0
    size: int = 1
    comm: object = None
    #: seconds spent in communication (waiting for the other ranks included), by this process
    clock: list = field(default_factory=lambda: [0.0], compare=False, repr=False)

    @property
    def seconds(self) -> float:
        return self.clock[0]

    def _timed(self, call, *args, **kwargs):
        start = time.perf_counter()
        try:
            return call(*args, **kwargs)
        finally:
            self.clock[0] += time.perf_counter() - start

    @property
    def parallel(self) -> bool:
        return self.size > 1

    @property
    def root(self) -> bool:
        return self.rank == 0

    # -- collectives (no-ops on one rank) --------------------------------------------------------
    def allreduce(self, values: np.ndarray, op: str) -> np.ndarray:
        """Element-wise "sum", "min" or "max" of a float64 array over the ranks."""
        values = np.ascontiguousarray(values, dtype=np.float64)
        if not self.parallel:
            return values
        from mpi4py import MPI

        out = np.empty_like(values)
        self._timed(self.comm.Allreduce, values, out,
                    op={"sum": MPI.SUM, "min": MPI.MIN, "max": MPI.MAX}[op])
        return out

    def allreduce_sum_max(self, values: np.ndarray, k: int) -> np.ndarray:
        """One allreduce of a float64 array: its first ``k`` elements summed over the ranks, the
        others maximised."""
        values = np.ascontiguousarray(values, dtype=np.float64)
        if not self.parallel:
            return values
        out = np.empty_like(values)
        self._timed(self.comm.Allreduce, values, out, op=_sum_then_max(k))
        return out

    def allgather(self, obj) -> list:
        return self._timed(self.comm.allgather, obj) if self.parallel else [obj]

    def gather(self, obj) -> list | None:
        """Every rank's ``obj`` on rank 0 (None elsewhere)."""
        return self._timed(self.comm.gather, obj, root=0) if self.parallel else [obj]

    def bcast(self, obj):
        return self.comm.bcast(obj, root=0) if self.parallel else obj

    def alltoall(self, objs: list) -> list:
        """``objs[r]`` goes to rank r; returns what each rank sent here."""
        return self._timed(self.comm.alltoall, objs) if self.parallel else list(objs)

    def any(self, flag: bool) -> bool:
        return bool(self.allreduce(np.array([float(flag)]), "max")[0]) if self.parallel else flag

    def exchange_tagged(self, sends: dict, receives: dict) -> None:
        """Point-to-point: ``sends[(r, tag)]`` to rank r, ``receives[(r, tag)]`` filled from rank
        r (contiguous NumPy buffers; every receive is posted before any send waits)."""
        from mpi4py import MPI

        requests = [self.comm.Irecv(buffer, source=r, tag=tag)
                    for (r, tag), buffer in receives.items()]
        requests += [self.comm.Isend(buffer, dest=r, tag=tag)
                     for (r, tag), buffer in sends.items()]
        self._timed(MPI.Request.Waitall, requests)


@functools.cache
def _sum_then_max(k: int):
    """The MPI operation of :meth:`Ranks.allreduce_sum_max` (commutative)."""
    from mpi4py import MPI

    def combine(incoming, inout, datatype):
        a = np.frombuffer(incoming, dtype=np.float64)
        b = np.frombuffer(inout, dtype=np.float64)
        b[:k] += a[:k]
        np.maximum(b[k:], a[k:], out=b[k:])

    return MPI.Op.Create(combine, commute=True)


@functools.cache
def world() -> Ranks:
    """The ranks of this process's run (one, unless started by mpiexec with more)."""
    size = launched_size()
    if size == 1:
        return Ranks()
    try:
        from mpi4py import MPI
    except ImportError:
        raise ConfigError(f"started as one of {size} MPI ranks, but mpi4py is not installed "
                          "(pip install -e '.[mpi]')") from None
    comm = MPI.COMM_WORLD
    return Ranks(comm.Get_rank(), comm.Get_size(), comm)
