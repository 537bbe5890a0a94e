"""A barrier between CPU threads that replay their graphs of one step at the same time
(warpsph.thread_graphs): each thread's graph launches this kernel between two launches that
depend on each other, and the thread waits there, spinning natively (no GIL, no system call),
until every thread has arrived.

The barriers of a replay share one counter, zeroed before it: barrier k (from 1) is passed once
the counter reaches k times the threads. A thread that spins ``limit`` times without seeing the
others sets ``timed_out`` and goes on (its replay is then wrong, and the caller raises).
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


@wp.func_native(_ARRIVE)
def arrive(counter: wp.array(dtype=wp.int32), target: int, wait: int, limit: wp.int64) -> int:
    """Add one to ``counter[0]`` (atomically); with ``wait``, spin until it reaches ``target``
    (0 if it did not within ``limit`` spins)."""
    ...


@wp.kernel(enable_backward=False)
def barrier(counter: wp.array(dtype=wp.int32), target: int, wait: int, limit: wp.int64,
            timed_out: wp.array(dtype=wp.int32)):
    """One thread's arrival at a barrier (launched over one item)."""
    if arrive(counter, target, wait, limit) == 0:
        timed_out[0] = 1
