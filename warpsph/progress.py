"""Progress of a run: a one-line bar on a terminal, plain log lines every few seconds otherwise.

Both show the simulated time, the step, dt and its limiter, steps per second and the time
left. The time left is extrapolated from the simulated time advanced per wall second, and shown
only once that rate has been measured over ``ESTIMATE_AFTER_S`` seconds (the first steps are
not representative: an estimate there read "~55830 s left"). The bar fits the terminal's width
at every redraw (parts are dropped from the end where it is narrow).
"""

from __future__ import annotations

import shutil
import sys
import time

#: wall seconds of stepping before the time left is estimated
ESTIMATE_AFTER_S = 3.0
BAR = 30  # characters of the bar where the terminal is wide enough


class Progress:
    def __init__(self, quiet: bool, t_end: float, t_start: float = 0.0, stream=None,
                 every_s: float | None = None, width: int | None = None):
        self.stream = sys.stderr if stream is None else stream
        self.quiet, self.t_end, self.t_start = quiet, t_end, t_start
        self.bar = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.every_s = every_s if every_s is not None else (0.2 if self.bar else 5.0)
        self.width = width  # None: the terminal's, read at every redraw
        self.start = self.last = time.perf_counter()
        self.first_step: int | None = None

    def status(self, step: int, t: float, dt: float, limiter: str, elapsed: float) -> list[str]:
        """The parts of the line, most important first."""
        steps = step - (self.first_step or 0)
        parts = [f"t = {t:.5g} / {self.t_end:.5g}", f"step {step}", f"dt = {dt:.3g} ({limiter})",
                 f"{steps / elapsed:.1f} steps/s" if elapsed > 0 else ""]
        advanced = t - self.t_start
        if elapsed >= ESTIMATE_AFTER_S and advanced > 0:
            parts.append(f"~{(self.t_end - t) / advanced * elapsed:.0f} s left")
        else:
            parts.append("estimating time left")
        return [p for p in parts if p]

    def __call__(self, step: int, t: float, dt: float, limiter: str, force: bool = False) -> None:
        now = time.perf_counter()
        if self.first_step is None:
            self.first_step = step - 1 if step > 0 else 0
        if self.quiet or (not force and now - self.last < self.every_s):
            return
        self.last = now
        parts = self.status(step, t, dt, limiter, now - self.start)
        if self.bar:
            self.stream.write("\r" + self.fit(parts, t) + "\033[K" + ("\n" if force else ""))
        else:
            self.stream.write("  ".join(parts) + "\n")
        self.stream.flush()

    def fit(self, parts: list[str], t: float) -> str:
        """The bar and as many parts as fit in the terminal's width less one column."""
        width = (self.width or shutil.get_terminal_size((80, 24)).columns) - 1
        fraction = min(max(t / self.t_end, 0.0), 1.0) if self.t_end > 0 else 1.0
        while parts:
            text = "  ".join(parts)
            room = width - len(text) - 3  # "[", "] "
            if room >= 10:
                length = min(BAR, room)
                done = int(length * fraction)
                return f"[{'#' * done}{'.' * (length - done)}] {text}"
            if len(parts) == 1:
                return text[:width]
            parts = parts[:-1]
        return ""
