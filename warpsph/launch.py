"""Kernel launches split over CPU threads.

Warp runs a CPU launch as one serial loop on one thread, but releases the GIL while it runs, so
contiguous chunks of the index range can run at the same time on Python threads. That is only
safe where no two chunks write the same memory: *gather* kernels, where thread ``i`` writes the
outputs of particle ``i`` alone (the density kernel's running maximum ``h_reach`` gets one
buffer per thread, combined afterwards), and the water pass over a half list, whose launches
visit slabs that never write the same particles (:mod:`warpsph.kernels.lists`). Each
particle's result then does not depend on the chunking, so a run is bit-identical on 1 and on
2 threads.

The calling thread runs chunks itself, beside ``threads - 1`` helper threads, and polls for
theirs to end: a thread pool (every chunk handed to it, the caller blocked until they were
done) cost two wake-ups a launch. Helpers that spun for the next launch instead of sleeping
held the GIL often enough to slow the caller's own work between launches (the main job on 2
threads: 2.60 ms a step with a 2 ms spin, 2.43 without).

Every kernel launched through :class:`Launcher` takes ``offset: int`` as its first argument and
works on particle ``offset + wp.tid()``.
"""

from __future__ import annotations

import functools
import itertools
import os
import threading
import time

import warp as wp

#: Below this many particles per chunk a 2-D neighbour loop is not split (a hand-off to a
#: helper costs tens of microseconds); half that in 3-D, where a particle has about three times
#: the neighbours (the dam break onto a box, 3960 fluid rows, 2 threads: 9.2-10.2 against
#: 10.9-11.8 ms a step; in 2-D, 512 split the main job's 1518 wall rows, which then took twice
#: as long)
MIN_CHUNK = 1024
#: The same for streaming kernels (a few loads and stores per particle: the sort's gathers, the
#: step report): split at 6518 particles, the sort took 5x as long on 2 threads as on 1.
STREAMING_CHUNK = 65536
#: The smallest chunk of a streaming kernel in a step replayed as one graph per thread
#: (warpsph.thread_graphs), where a split costs two native barriers, not a hand-off
GRAPH_CHUNK = 2048


def pair_loop_chunk(dim: int) -> int:
    """The smallest chunk of a neighbour loop in ``dim`` dimensions. A 1-D particle has about 5
    neighbours (20-60 in 2-D and 3-D), so a 1-D loop is nearly a streaming kernel: splitting it
    never paid (Sod, 2834 particles: 10.1-10.3 s of stepping on 2 threads split, 6.7-6.9 s
    unsplit, 6.3-6.7 s on 1 thread; 19000 particles: 19.6-20.0 s split, 20.0 s on 1 thread)."""
    return {1: STREAMING_CHUNK, 2: MIN_CHUNK}.get(dim, MIN_CHUNK // 2)


def available_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def chunks(start: int, stop: int, parts: int) -> list[tuple[int, int]]:
    """``parts`` contiguous (offset, count) ranges covering [start, stop), sizes within one."""
    n = stop - start
    parts = max(1, min(parts, n))
    bounds = [start + (n * k) // parts for k in range(parts + 1)]
    return [(a, b - a) for a, b in zip(bounds[:-1], bounds[1:])]


def until_done(step) -> KeyboardInterrupt | None:
    """Call ``step`` (which must be safe to repeat) until it returns without a Ctrl-C; give back
    the last interrupt, for the caller to raise once its work is whole."""
    interrupt = None
    while True:
        try:
            step()
            return interrupt
        except KeyboardInterrupt as err:
            interrupt = err


class PerWorker:
    """A launch argument that differs per worker thread: ``values[k]`` goes to every chunk
    that worker k runs (scatter buffers, one per thread, combined after the launch)."""

    def __init__(self, values):
        self.values = list(values)


def worker_args(args: list, worker: int) -> list:
    """A launch's arguments as worker ``worker`` passes them (its value of each PerWorker)."""
    return [a.values[worker] if isinstance(a, PerWorker) else a for a in args]


class Crew:
    """``helpers`` threads that run parts of a launch beside the calling thread: ``run(work,
    workers)`` calls ``work(k)`` for k in [0, workers), k = 0 on the calling thread, and returns
    when every call has; ``start(work, workers)`` only wakes the helpers to call theirs (work
    that ends at a barrier the caller waits at: warpsph.thread_graphs), which the next
    ``start`` or :meth:`wait` waits for."""

    def __init__(self, helpers: int):
        self._lock = threading.Lock()
        self._woken = threading.Condition(self._lock)
        self._generation = 0  # one per launch; a helper that sees it change has work
        self._task = None
        self._pending = 0
        self._errors: list[BaseException] = []
        for k in range(1, helpers + 1):
            threading.Thread(target=self._serve, args=(k,), daemon=True,
                             name=f"warpsph-launch-{k}").start()

    def _serve(self, worker: int) -> None:
        seen = 0
        while True:
            with self._woken:
                self._woken.wait_for(lambda: self._generation != seen)
                seen = self._generation
                work, workers = self._task
            if worker >= workers:
                continue
            try:
                work(worker)
            except BaseException as err:  # handed to the caller
                self._errors.append(err)
            finally:
                with self._lock:
                    self._pending -= 1

    def _join(self) -> None:
        """Wait for the helpers, polling (each poll yields the GIL): a helper's last chunk ends
        within microseconds of the caller's, and a blocking wait would add a wake-up to every
        launch (measured: 2.60 against 2.43 ms a step of the main job on 2 threads)."""
        while self._pending:
            time.sleep(0)

    def wait(self) -> None:
        """Return once the helpers are through the work they were given (on a Ctrl-C too: no
        thread still writes the arrays when the caller leaves), raising its first error."""
        interrupt = until_done(self._join)
        if interrupt is not None:
            raise interrupt
        if self._errors:
            error, self._errors = self._errors[0], []
            raise error

    def start(self, work, workers: int) -> None:
        """Wake the helpers to call ``work(k)``, k in [1, workers), once they are through the
        work before (:meth:`wait`)."""
        self.wait()
        with self._woken:
            self._task, self._pending = (work, workers), workers - 1
            self._generation += 1
            self._woken.notify_all()

    def run(self, work, workers: int) -> None:
        self.start(work, workers)
        try:
            work(0)
        finally:
            # on a Ctrl-C (the second of a run: the step is abandoned), the helpers' chunks
            # are waited for all the same
            self.wait()


@functools.cache
def crew(threads: int) -> Crew:
    """The helper threads of launches on ``threads`` threads (``threads - 1`` of them, made
    once)."""
    return Crew(threads - 1)


_SCALARS = (wp.float16, wp.float32, wp.float64, wp.int8, wp.int16, wp.int32, wp.int64,
            wp.uint8, wp.uint16, wp.uint32, wp.uint64)


def _arg_key(a):
    """What identifies a launch argument for the recorded launches: the value of a number, the
    identity of anything else (arrays, structs: made once and kept; a struct that changes is
    replaced by a new one, see NeighbourSearch)."""
    if isinstance(a, (bool, int, float, str)):
        return ("value", type(a), a)
    if type(a) in _SCALARS:
        return ("scalar", type(a), a.value)
    if isinstance(a, PerWorker):
        return ("per worker", tuple(id(v) for v in a.values))
    return ("object", id(a))


class Launcher:
    """Launches kernels over particle ranges on ``threads`` CPU threads (one on CUDA).

    The range is cut into up to ``CHUNKS_PER_THREAD`` chunks per thread, which the threads take
    in turn as they finish (work differs between particles: the smoothing-length iteration,
    denser regions), so no thread waits for one that drew the expensive half.

    The launches of a call are recorded (``wp.launch(..., record_cmd=True)``) and replayed while
    the same kernel is called over the same range with the same arguments, as every step calls
    them: a replay costs a few microseconds where packing the arguments of a launch cost 15-25.
    """

    CHUNKS_PER_THREAD = 16

    def __init__(self, device: str, threads: int = 1, min_chunk: int = MIN_CHUNK):
        if threads < 1:
            raise ValueError(f"threads must be >= 1, not {threads}")
        self.device, self.min_chunk = device, min_chunk
        self.threads = threads if wp.get_device(device).is_cpu else 1
        #: (kernel, start, count, workers, site) -> (argument key, arguments,
        #: launches[worker][chunk])
        self._recorded: dict = {}
        self._recording = None  # a capture's (warpsph.thread_graphs.Recording)

    def capture(self, block):
        """``block()``'s launches recorded (not run) as one CPU graph per thread, with barriers
        around each split launch: a :class:`warpsph.thread_graphs.ThreadGraphs` to replay."""
        from .thread_graphs import Recording, ThreadGraphs

        recording = Recording(self.threads, self.device)
        self._recording = recording
        wp.capture_begin(device=self.device)
        try:
            block()
            recording.finish()
        finally:
            self._recording = None
            graph = wp.capture_end(device=self.device)
        return ThreadGraphs(graph, recording)

    def workers(self, count: int, per_item: int = 1, min_chunk: int = 0) -> int:
        """How many threads a launch over ``count`` items of ``per_item`` particles runs on, in
        chunks of at least ``min_chunk`` particles (or the launcher's own minimum, if larger)."""
        return max(1, min(self.threads, count * per_item // max(min_chunk, self.min_chunk)))

    def __call__(self, kernel, count: int, args: list, start: int = 0, split: bool = True,
                 per_item: int = 1, min_chunk: int = 0, site: str = "") -> None:
        """Run ``kernel`` over items [start, start + count) with ``args`` after the offset (an
        item is a particle, or a block of ``per_item`` of them), in chunks of at least
        ``min_chunk`` particles (:data:`STREAMING_CHUNK` for streaming kernels) and of the
        launcher's own minimum (:func:`pair_loop_chunk` of the dimension); ``split=False``
        for those that always cost less than handing them to a thread. ``site`` names a call
        that passes the kernel other arguments than its neighbour calls (a gather per field),
        so that each keeps its own recording."""
        if count <= 0:
            return
        if self._recording is not None:  # a capture (warpsph.thread_graphs)
            min_chunk = min(min_chunk, GRAPH_CHUNK)
        workers = self.workers(count, per_item, min_chunk) if split else 1
        if self._recording is not None:
            self._recording.launch(kernel, self.ranges(start, count, workers, per_item, min_chunk),
                                   workers, lambda k: worker_args(args, k))
            return
        launches = self.recorded(kernel, count, args, start, workers, per_item, min_chunk, site)
        taken = itertools.count()  # next() is atomic under the GIL

        def work(worker: int) -> None:
            mine = launches[worker]
            for k in iter(lambda: next(taken), None):
                if k >= len(mine):
                    return
                mine[k].launch()

        if workers == 1:
            work(0)
            return
        crew(self.threads).run(work, workers)

    def ranges(self, start: int, count: int, workers: int, per_item: int,
               min_chunk: int) -> list[tuple[int, int]]:
        """The chunks of a launch over ``workers`` threads: up to CHUNKS_PER_THREAD a thread,
        each of at least the minimum chunk."""
        parts = 1 if workers == 1 else min(workers * self.CHUNKS_PER_THREAD,
                                           count * per_item // max(min_chunk, self.min_chunk),
                                           count)
        return chunks(start, start + count, parts)

    def recorded(self, kernel, count: int, args: list, start: int, workers: int,
                 per_item: int, min_chunk: int = 0, site: str = "") -> list[list]:
        """The launches of every chunk for every worker, recorded once per argument list."""
        site = (kernel, start, count, workers, site)
        entry = self._recorded.get(site)
        if (entry is not None and len(args) == len(entry[1])
                and all(a is b for a, b in zip(args, entry[1]))):
            return entry[2]  # the very same arguments (as most launches of a step pass)
        key = tuple(_arg_key(a) for a in args)
        if entry is None or entry[0] != key:
            ranges = self.ranges(start, count, workers, per_item, min_chunk)
            launches = []
            for worker in range(workers):
                launches.append([wp.launch(kernel, dim=size,
                                           inputs=[offset, *worker_args(args, worker)],
                                           device=self.device, record_cmd=True)
                                 for offset, size in ranges])
            entry = (key, list(args), launches)  # the arguments kept alive: their ids stay theirs
        else:  # equal numbers in new objects: keep these, so that the next call finds them
            entry = (key, list(args), entry[2])
        self._recorded[site] = entry
        return entry[2]
