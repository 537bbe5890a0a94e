"""How CPU threads that replay their graphs of one step at the same time (warpsph.thread_graphs)
meet, spinning natively (no GIL, no system call):

- :func:`barrier` between two launches that depend on each other: every thread arrives, then
  waits until all have. The barriers of a replay share one counter, zeroed before it: barrier b
  (from 1) is passed once the counter reaches b times the threads. A thread that spins
  ``limit`` times without seeing the others sets ``timed_out`` and goes on (its replay is then
  wrong, and the caller raises).
- :func:`start`, :func:`started` and :func:`linger`: thread 0's graph counts its replays in
  ``go[0]`` as it begins; helper k's graph counts its own in ``done[k]`` and, once through,
  lingers until thread 0 begins the next (or ``limit`` spins pass), so that a helper still
  running when the next step begins starts it without being woken (a wake-up and the GIL
  changing hands cost 0.05-0.1 ms here).
"""

import warp as wp

_ARRIVE = """
int* count = (int*)counter.data;
__atomic_fetch_add(count, 1, __ATOMIC_ACQ_REL);
if (!wait) return 1;
for (long long spin = 0; spin < limit; ++spin) {
    if (__atomic_load_n(count, __ATOMIC_ACQUIRE) >= target) return 1;
}
return 0;
"""

_COUNT = """
__atomic_fetch_add((int*)counter.data + k, 1, __ATOMIC_ACQ_REL);
"""

_AHEAD = """
const int* g = (const int*)go.data;
const int own = __atomic_load_n((const int*)done.data + k, __ATOMIC_ACQUIRE);
for (long long spin = 0; spin < limit; ++spin) {
    if (__atomic_load_n(g, __ATOMIC_ACQUIRE) > own) return 1;
}
return 0;
"""


@wp.func_native(_ARRIVE)
def arrive(counter: wp.array(dtype=wp.int32), target: int, wait: int, limit: wp.int64) -> int:
    """Add one to ``counter[0]`` (atomically); with ``wait``, spin until it reaches ``target``
    (0 if it did not within ``limit`` spins)."""
    ...


@wp.func_native(_COUNT)
def count(counter: wp.array(dtype=wp.int32), k: int):
    """Add one to ``counter[k]`` (atomically)."""
    ...


@wp.func_native(_AHEAD)
def ahead(go: wp.array(dtype=wp.int32), done: wp.array(dtype=wp.int32), k: int,
          limit: wp.int64) -> int:
    """Spin until ``go[0]`` exceeds ``done[k]`` (1), or ``limit`` times (0)."""
    ...


@wp.kernel(enable_backward=False)
def barrier(counter: wp.array(dtype=wp.int32), target: int, wait: int, limit: wp.int64,
            timed_out: wp.array(dtype=wp.int32)):
    """One thread's arrival at a barrier (launched over one item)."""
    if arrive(counter, target, wait, limit) == 0:
        timed_out[0] = 1


@wp.kernel(enable_backward=False)
def start(go: wp.array(dtype=wp.int32)):
    """Thread 0 begins a replay."""
    count(go, 0)


@wp.kernel(enable_backward=False)
def started(done: wp.array(dtype=wp.int32), k: int):
    """Helper k begins a replay."""
    count(done, k)


@wp.kernel(enable_backward=False)
def linger(go: wp.array(dtype=wp.int32), done: wp.array(dtype=wp.int32), k: int,
           limit: wp.int64):
    """Helper k, through its replay, waits a little for thread 0 to begin the next."""
    ahead(go, done, k, limit)


KERNELS = (barrier, start, started, linger)
