"""A barrier between CPU threads that replay their graphs of one step at the same time
(warpsph.thread_graphs): each thread's graph launches :func:`barrier` between two launches
that depend on each other, and the thread waits there until every thread has arrived,
spinning natively (no GIL, no system call) for a few microseconds, then yielding its core at
each look (``sched_yield``, called through the pointer ``yield_fn``; 0: none), so that a
machine with more busy threads than cores still runs the thread being waited for.

The barriers of a replay share one counter, zeroed before it: barrier b (from 1) is passed once
the counter reaches b times the threads. A thread that looks ``limit`` times without seeing the
others sets ``timed_out`` and goes on (its replay is then wrong, and the caller raises); once it
is set, no barrier waits (so a replay that lost a thread, or that the caller abandons, ends
at once).
"""

import ctypes

import warp as wp

# (no "int (" in a snippet: Warp's headers define a function-like macro of that name)
_ARRIVE = """
typedef int yield_t(void);
int* count = (int*)counter.data;
__atomic_fetch_add(count, 1, __ATOMIC_ACQ_REL);
if (!wait) return 1;
const int* failed = (const int*)timed_out.data;
for (long long look = 0; look < limit; ++look) {
    if (__atomic_load_n(count, __ATOMIC_ACQUIRE) >= target) return 1;
    if (look >= spins) {
        if (__atomic_load_n(failed, __ATOMIC_ACQUIRE)) return 0;  // given up already
        if (yield_fn) reinterpret_cast<yield_t*>(yield_fn)();
    }
}
return 0;
"""


@wp.func_native(_ARRIVE)
def arrive(counter: wp.array(dtype=wp.int32), target: int, wait: int, spins: wp.int64,
           limit: wp.int64, yield_fn: wp.uint64, timed_out: wp.array(dtype=wp.int32)) -> int:
    """Add one to ``counter[0]`` (atomically); with ``wait``, look until it reaches ``target``,
    yielding after ``spins`` looks (0 if it did not within ``limit`` looks, or if a barrier
    before gave up: ``timed_out``)."""
    ...


@wp.kernel(enable_backward=False)
def barrier(counter: wp.array(dtype=wp.int32), target: int, wait: int, spins: wp.int64,
            limit: wp.int64, yield_fn: wp.uint64, timed_out: wp.array(dtype=wp.int32)):
    """One thread's arrival at a barrier (launched over one item)."""
    if arrive(counter, target, wait, spins, limit, yield_fn, timed_out) == 0:
        timed_out[0] = 1


def yield_pointer() -> int:
    """The address of the C library's ``sched_yield`` (0 where there is none)."""
    try:
        return ctypes.cast(ctypes.CDLL(None).sched_yield, ctypes.c_void_p).value or 0
    except (AttributeError, OSError, TypeError):
        return 0


KERNELS = (barrier,)
