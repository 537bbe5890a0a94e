"""The progress display: a bar that fits the terminal, log lines otherwise, an estimate of the
time left only once the rate is measured."""

import io

from warpsph import progress as progress_module
from warpsph.progress import Progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal_and_lines_otherwise():
    tty, log, quiet = Terminal(), io.StringIO(), io.StringIO()
    for stream, is_quiet in ((tty, False), (log, False), (quiet, True)):
        progress = Progress(is_quiet, t_end=1.0, stream=stream, every_s=0.0, width=120)
        progress(10, 0.5, 0.01, "cfl")
        progress(20, 1.0, 0.01, "output", force=True)
    assert tty.getvalue().startswith("\r[###############...............] t = 0.5 / 1")
    assert "steps/s" in tty.getvalue() and tty.getvalue().endswith("\n")
    assert log.getvalue().count("\n") == 2 and "\r" not in log.getvalue()
    assert quiet.getvalue() == ""


def test_every_redraw_fits_the_terminal_width():
    for width in (40, 60, 80, 100, 200):
        tty = Terminal()
        progress = Progress(False, t_end=0.68, stream=tty, every_s=0.0, width=width)
        for step in range(1, 2000, 97):
            progress(step, 0.68 * step / 2000, 1.234567e-4, "viscous")
        for redraw in tty.getvalue().split("\r")[1:]:
            assert len(redraw.replace("\033[K", "")) <= width - 1, (width, redraw)
        assert "t = " in tty.getvalue()  # the most important part always stays


def test_time_left_only_once_the_rate_is_measured(monkeypatch):
    clock = iter([100.0, 100.1, 100.2, 100.2 + progress_module.ESTIMATE_AFTER_S])
    monkeypatch.setattr(progress_module.time, "perf_counter", lambda: next(clock))
    log = io.StringIO()
    progress = Progress(False, t_end=1.0, stream=log, every_s=0.0)
    progress(1, 1e-6, 1e-6, "cfl")  # the first step: no rate to extrapolate from
    progress(2, 0.1, 0.05, "cfl")
    progress(3, 0.25, 0.05, "cfl")
    first, second, third = log.getvalue().splitlines()
    assert "estimating time left" in first and "estimating time left" in second
    # 0.25 of simulated time in 3.2 s: 0.75 more take 9.6 s
    assert "~10 s left" in third


def test_a_restarted_run_estimates_from_its_own_start(monkeypatch):
    clock = iter([0.0, progress_module.ESTIMATE_AFTER_S + 1.0])
    monkeypatch.setattr(progress_module.time, "perf_counter", lambda: next(clock))
    log = io.StringIO()
    progress = Progress(False, t_end=1.0, t_start=0.5, stream=log, every_s=0.0)
    progress(501, 0.6, 0.1, "cfl")  # its first step; 0.1 in 4 s: 0.4 more take 16 s
    assert "~16 s left" in log.getvalue() and "  0.2 steps/s" in log.getvalue()  # not 501 / 4
