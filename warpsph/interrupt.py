"""Ctrl-C during a run: finish the step, then stop where a restart can continue exactly.

While a run steps, the first SIGINT only sets a flag; the runner checks it after each whole
step (its bookkeeping done) and writes a snapshot of that state. A second Ctrl-C raises
KeyboardInterrupt at once (then nothing half-done is written: the last snapshot stays the last
good one). Outside the main thread (where signal handlers cannot be installed) Ctrl-C keeps
Python's default behaviour; a process that ignores SIGINT (nohup) goes on ignoring it.
"""

from __future__ import annotations

import signal
import threading


class StopRequest:
    """A context manager: ``requested`` turns true at the first Ctrl-C."""

    def __init__(self):
        self.requested = False
        self._previous = None

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self) -> StopRequest:
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN):  # nohup: keep ignoring
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
