"""A step's launches as one CPU graph per thread, replayed on every thread at once.

A launch split over Python threads costs about 0.12 ms of hand-off here (the helper woken, the
GIL changing hands twice: benchmarks/RESULTS.md), so a step of a few milliseconds gained little
on 2 threads (the main job: 1.2x), and its many small launches were not split at all. Warp
records CPU launches into a graph (its APIC capture, ``wp.capture_begin(device="cpu")``) and
replays them natively, in one call that releases the GIL. So the step is recorded once as one
graph per thread (:meth:`warpsph.launch.Launcher.capture`): thread k's graph holds every
``workers``-th chunk, from the k-th, of each split launch (the chunks the Launcher cuts when it
runs it eagerly), with a :func:`barrier <warpsph.kernels.sync.barrier>` before and after it;
thread 0's graph also holds every launch that is not split (and whatever the step launched
outside the Launcher: the report's finish, memsets), in program order. The threads replay
their graphs at the same time: one hand-off a step (waking the helpers), native spins (then
yields) at the barriers. (A helper that lingered natively after its replay, to begin the next
without being woken, saved nothing in the main job and kept its core busy between steps.)

A split launch's chunks write disjoint particles (or per-thread buffers: thread k's chunk
gets the k-th), exactly as when the Launcher runs them eagerly, so a replay gives every
particle the same result as eager stepping, on any number of threads.
"""

from __future__ import annotations

import ctypes
import time

import warp as wp

from .kernels import sync
from .launch import crew

#: looks of a barrier at its counter before it yields its core at each (a few microseconds),
#: and before it gives up on the other threads (seconds, yielding)
SPINS = 1 << 12
SPIN_LIMIT = 1 << 26
_YIELD = sync.yield_pointer()
#: whether graphs may be replayed on several threads here: their barriers must be able to
#: yield their cores (a C library's sched_yield), or a thread spinning for one that is not
#: running would hold up the run
YIELDS = _YIELD != 0


class Recording:
    """What :meth:`warpsph.launch.Launcher.capture` collects while thread 0's graph records:
    the other threads' chunks and the barriers, in order."""

    def __init__(self, threads: int, device: str):
        self.threads, self.device = threads, device
        #: thread k's launches (kernel, dim, inputs) and barriers (their targets), k >= 1
        self.ops: list[list] = [[] for _ in range(threads)]
        self.barriers = 0
        self.counter = wp.zeros(1, dtype=wp.int32, device=device)
        self.timed_out = wp.zeros(1, dtype=wp.int32, device=device)

    def arrive(self, target: int, wait: bool) -> None:
        """Record one arrival at the barrier whose counter reaches ``target`` (``wait``: and the
        wait for it)."""
        wp.launch(sync.barrier, 1, inputs=[self.counter, target, int(wait), SPINS, SPIN_LIMIT,
                                           _YIELD, self.timed_out], device=self.device)

    def barrier(self) -> None:
        self.barriers += 1
        target = self.threads * self.barriers
        self.arrive(target, wait=True)
        for ops in self.ops[1:]:
            ops.append(target)

    def launch(self, kernel, ranges: list[tuple[int, int]], workers: int, inputs_of) -> None:
        """``kernel`` over the chunks ``ranges``, chunk c on thread c mod ``workers``
        (``inputs_of(k)``: thread k's arguments after the offset); dealt out in turn, not cut
        in ``workers`` halves, so that a launch whose work lies in one part of its range (the
        slabs of one colour: warpsph.kernels.lists) still shares it. A launch on one thread has
        no barriers."""
        if workers > 1:
            self.barrier()
        for c, (offset, size) in enumerate(ranges):
            k = c % workers
            inputs = [offset, *inputs_of(k)]
            if k == 0:
                wp.launch(kernel, dim=size, inputs=inputs, device=self.device)
            else:
                self.ops[k].append((kernel, size, inputs))
        if workers > 1:
            self.barrier()

    def finish(self) -> None:
        """The last barrier: thread 0 waits for every thread, the others only arrive (none is
        left spinning when the counter is zeroed for the next replay). One thread needs none."""
        if self.threads == 1:
            return
        self.barriers += 1
        self.arrive(self.threads * self.barriers, wait=True)
        for ops in self.ops[1:]:
            ops.append(-self.threads * self.barriers)


class ThreadGraphs:
    """The graphs of one recorded block, one per thread: :meth:`launch` replays them."""

    def __init__(self, graph, recording: Recording):
        self.recording = recording
        device = recording.device
        self.graphs = [graph]
        for ops in recording.ops[1:]:
            wp.capture_begin(device=device)
            try:
                for op in ops:
                    if isinstance(op, int):  # a barrier; negative: the last, arrive only
                        recording.arrive(abs(op), wait=op > 0)
                    else:
                        kernel, size, inputs = op
                        wp.launch(kernel, dim=size, inputs=inputs, device=device)
            finally:
                self.graphs.append(wp.capture_end(device=device))
        #: the least time a barrier of these graphs takes to give up (a look that yields, a
        #: system call, takes more than 20 ns): a replay that ends sooner reads no flag back
        self.least_timeout = max(SPIN_LIMIT - SPINS, 0) * 2e-8

    @property
    def launches(self) -> int:
        """Launches on the other threads (for tests: whether the block was split at all)."""
        return sum(not isinstance(op, int) for ops in self.recording.ops[1:] for op in ops)

    def _replay(self, k: int) -> None:
        """Thread k's replay (a helper's: if it fails, thread 0 times out at a barrier)."""
        wp.capture_launch(self.graphs[k])

    def launch(self) -> None:
        if len(self.graphs) == 1:
            wp.capture_launch(self.graphs[0])
            return
        helpers = crew(len(self.graphs))
        helpers.wait()  # through the last replay (at once, unless it failed)
        timed_out = self.recording.timed_out
        ctypes.memset(self.recording.counter.ptr, 0, 4)  # (CPU memory; zero_() took 20 us)
        helpers.start(self._replay, len(self.graphs))  # not joined: thread 0's replay ends at
        # a barrier every helper reaches after its last launch
        start = time.perf_counter()
        try:
            wp.capture_launch(self.graphs[0])
        except KeyboardInterrupt:  # (a second Ctrl-C: the run stops) before thread 0's replay,
            # or after: either way no helper may still write the arrays when the run leaves
            timed_out.fill_(1)  # no barrier waits any more
            self._settle(helpers)
            raise
        if time.perf_counter() - start >= self.least_timeout and timed_out.numpy()[0]:
            error = self._settle(helpers)
            raise RuntimeError("a helper thread did not reach a barrier of the step's graphs"
                               + (f": {error!r}" if error else ""))

    def _settle(self, helpers) -> BaseException | None:
        """After a replay that timed out or was abandoned: wait for the helpers (their barriers
        no longer wait), clear the flag; the helpers' error, if any."""
        error = None
        try:
            helpers.wait()
        except Exception as err:  # noqa: BLE001 (given to the caller's message)
            error = err
        self.recording.timed_out.zero_()
        return error
