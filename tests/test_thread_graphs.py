"""A block of launches recorded as one CPU graph per thread (warpsph.thread_graphs): the replay
on 2 threads gives what running the launches eagerly gives, bit for bit, splits the launches,
and fails loudly when a thread does not come to a barrier."""

import numpy as np
import pytest
import warp as wp

from warpsph import thread_graphs
from warpsph.launch import Launcher, PerWorker

from .device import DEVICE

pytestmark = pytest.mark.skipif(DEVICE != "cpu", reason="graphs per CPU thread")

N = 6000


@wp.kernel(enable_backward=False)
def smooth(offset: int, x: wp.array(dtype=wp.float32), y: wp.array(dtype=wp.float32),
           seen: wp.array(dtype=wp.float32)):
    """y_i from x's neighbours (a gather: reads what the launch before wrote everywhere); each
    thread's largest y in its own buffer."""
    i = wp.tid() + offset
    n = x.shape[0]
    v = 0.25 * x[(i + n - 1) % n] + 0.5 * x[i] + 0.25 * x[(i + 1) % n]
    y[i] = wp.sin(v) * 1.5 + v
    seen[i] = wp.max(seen[i], y[i])


@wp.kernel(enable_backward=False)
def shift(offset: int, y: wp.array(dtype=wp.float32), x: wp.array(dtype=wp.float32)):
    """x_i from y at another particle (so a replay that ran a launch before the last had ended
    would read stale values)."""
    i = wp.tid() + offset
    x[i] = y[(i * 7 + 13) % y.shape[0]] * 0.9


def block(launch, x, y, buffers):
    for _ in range(5):
        launch(smooth, N, [x, y, PerWorker(buffers)])  # a pair-loop chunk: split
        launch(shift, N, [y, x], split=False)  # thread 0 alone


def arrays(seed=1):
    rng = np.random.default_rng(seed)
    x = wp.array(rng.random(N, dtype=np.float32), device=DEVICE)
    return x, wp.zeros(N, dtype=wp.float32, device=DEVICE), [
        wp.zeros(N, dtype=wp.float32, device=DEVICE) for _ in range(2)]


def test_a_replay_on_two_threads_gives_what_eager_launches_give():
    eager = Launcher(DEVICE, threads=1)
    x1, y1, b1 = arrays()
    for _ in range(3):
        block(eager, x1, y1, [b1[0], b1[0]])  # one thread: one buffer for both parts

    launcher = Launcher(DEVICE, threads=2)
    x2, y2, b2 = arrays()
    before = x2.numpy().copy()
    graphs = launcher.capture(lambda: block(launcher, x2, y2, b2))
    assert np.array_equal(x2.numpy(), before)  # recorded, not run
    assert len(graphs.graphs) == 2 and graphs.launches > 0  # split
    for _ in range(3):
        graphs.launch()
    assert np.array_equal(x1.numpy(), x2.numpy())
    assert np.array_equal(y1.numpy(), y2.numpy())
    # each thread's buffer holds the running maximum over its own chunks only, so the two
    # together give the one-thread buffer
    assert np.count_nonzero(b2[1].numpy()) > 0
    assert np.array_equal(np.maximum(b2[0].numpy(), b2[1].numpy()), b1[0].numpy())


def test_a_thread_that_never_arrives_makes_the_replay_fail(monkeypatch):
    # a few looks, then yields; once one barrier gave up, the others do not wait
    monkeypatch.setattr(thread_graphs, "SPINS", 16)
    monkeypatch.setattr(thread_graphs, "SPIN_LIMIT", 1000)
    launcher = Launcher(DEVICE, threads=2)
    x, y, buffers = arrays()
    graphs = launcher.capture(lambda: block(launcher, x, y, buffers))

    class Absent:  # helpers that never replay theirs (and say so once asked to)
        started = False

        def start(self, work, workers):
            self.started = True

        def wait(self):
            if self.started:
                raise RuntimeError("helper gone")

    monkeypatch.setattr(thread_graphs, "crew", lambda threads: Absent())
    with pytest.raises(RuntimeError, match="did not reach a barrier.*helper gone"):
        graphs.launch()
    assert graphs.recording.timed_out.numpy()[0] == 0  # cleared: the next replay may pass
