"""Several ranks (issue 18): ``mpiexec -n K warpsph run`` ends bit for bit where one rank does.

The tolerance is zero, and that is the design, not luck: every rank keeps the one-rank memory
order restricted to its particles (each particle carries its key in that order), so a neighbour
loop visits an owned particle's neighbours in the order one rank visits them and adds them in
the same order; every per-particle kernel runs on a ghost with its owner's inputs; dt, the
sorts and the list rebuilds are decided from the same reduced report on every rank. Only the
float64 sums of the diagnostics (mass, momentum, energies) are added in another order: they
agree to round-off (rtol 1e-12 on energies of order 1).
"""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from warpsph.cli import main

from .test_restart import assert_same_snapshots, default_sigint

MPIEXEC = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or shutil.which("mpiexec")

CASES = {
    "shock-tube": ["--set", "n_left=100", "--precision", "float64"],
    "sedov": ["--set", "dim=3", "--set", "n=12", "--set", "t_end=0.004"],
    "dam-break": ["--set", "dx=0.04", "--set", "t_end=0.06"],
    # 3-D water with a box and pressure probes at points (each from the rank that holds it)
    "dam-break-obstacle": ["--set", "dx=0.08", "--set", "t_end=0.12"],
    # the gas's kernel-averaged density: a pass over the ghosts' final h
    "sedov kernel_average": ["--set", "dim=3", "--set", "n=12", "--set", "t_end=0.004",
                             "--set", "formulation=kernel_average"],
}


def scene_of(case: str) -> str:
    """The scene a case runs (its name's first word)."""
    return case.split()[0]


OUTPUTS = 2


def ranks_run(k: int, args: list[str], timeout: int = 600) -> subprocess.CompletedProcess:
    """``mpiexec -n k warpsph run ...`` (each rank one thread: k ranks on k cores or fewer)."""
    assert MPIEXEC, "mpiexec not found: pip install -e '.[test]' installs mpich"
    return subprocess.run([MPIEXEC, "-n", str(k), sys.executable, "-m", "warpsph", "run", *args],
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "WARPSPH_DEVICE": os.environ.get("WARPSPH_DEVICE", "cpu")})


@pytest.fixture(scope="module")
def one_rank(tmp_path_factory):
    """The one-rank runs of CASES, once per module."""
    runs = {}

    def run(scene):
        if scene not in runs:
            out = tmp_path_factory.mktemp(f"{scene.replace(' ', '-')}-1")
            assert main(["run", scene_of(scene), *CASES[scene], "--outputs", str(OUTPUTS),
                         "--silent", "--out", str(out)]) == 0
            runs[scene] = out
        return runs[scene]

    return run


def diagnostics(run: Path) -> list[dict]:
    with open(run / "diagnostics.csv") as f:
        return list(csv.DictReader(f))


def assert_same_run(one: Path, many: Path, k: int) -> None:
    for index in range(OUTPUTS + 1):
        assert_same_snapshots(one, many, f"snapshot_{index:05d}.h5")
    r1 = json.loads((one / "report.json").read_text())
    rk = json.loads((many / "report.json").read_text())
    assert rk["steps"] == r1["steps"] and rk["dt_limiters"] == r1["dt_limiters"]
    assert rk["errors"] == r1["errors"]
    assert rk["ranks"] == k and sum(rk["rank_particles"]) == r1["n_particles"]
    d1, dk = diagnostics(one), diagnostics(many)
    assert len(d1) == len(dk)
    for a, b in zip(d1, dk):
        for key in a:
            try:
                expected = float(a[key])
            except ValueError:  # the dt limiter's name
                assert b[key] == a[key]
                continue
            np.testing.assert_allclose(float(b[key]), expected, rtol=1e-12, atol=1e-14,
                                       err_msg=key)
    if (one / "probes.csv").exists():  # maxima over the particles: no order to differ in
        assert (many / "probes.csv").read_text() == (one / "probes.csv").read_text()


@pytest.mark.parametrize("scene,k", [("shock-tube", 2), ("sedov", 3), ("dam-break", 2),
                                     ("dam-break", 3), ("dam-break-obstacle", 2),
                                     ("sedov kernel_average", 3)])
def test_ranks_end_where_one_rank_does(one_rank, tmp_path, scene, k):
    """2 ranks, and 3 for uneven splits (boxes cut at 1/3, then the rest in halves): of the 3-D
    blast, and of the dam break, whose walls go with the boxes that hold them."""
    out = tmp_path / "ranks"
    done = ranks_run(k, [scene_of(scene), *CASES[scene], "--outputs", str(OUTPUTS), "--silent",
                         "--out", str(out)])
    assert done.returncode == 0, done.stderr
    assert done.stdout == "" and done.stderr == ""
    assert_same_run(one_rank(scene), out, k)
    report = json.loads((out / "report.json").read_text())
    assert all(n > 0 for n in report["rank_particles"]) and report["redistributions"] >= 1


def test_restart_on_two_ranks_from_a_one_rank_snapshot(one_rank, tmp_path):
    one = one_rank("dam-break")
    out = tmp_path / "resumed"
    done = ranks_run(2, ["dam-break", *CASES["dam-break"], "--outputs", str(OUTPUTS),
                         "--silent", "--out", str(out), "--restart",
                         str(one / "snapshots" / "snapshot_00001.h5")])
    assert done.returncode == 0, done.stderr
    assert_same_snapshots(one, out, f"snapshot_{OUTPUTS:05d}.h5")
    assert json.loads((out / "report.json").read_text())["steps"] == json.loads(
        (one / "report.json").read_text())["steps"]


def test_restart_on_one_rank_from_a_three_rank_snapshot(one_rank, tmp_path):
    """The snapshot of several ranks is one rank's: memory order and all."""
    many, out = tmp_path / "ranks", tmp_path / "resumed"
    args = ["shock-tube", *CASES["shock-tube"], "--outputs", str(OUTPUTS), "--silent"]
    assert ranks_run(3, [*args, "--out", str(many)]).returncode == 0
    for index in range(OUTPUTS + 1):
        assert_same_snapshots(one_rank("shock-tube"), many, f"snapshot_{index:05d}.h5")
    assert main(["run", *args, "--out", str(out), "--restart",
                 str(many / "snapshots" / "snapshot_00001.h5")]) == 0
    assert_same_snapshots(one_rank("shock-tube"), out, f"snapshot_{OUTPUTS:05d}.h5")


def test_bad_input_is_one_line_from_rank_0(tmp_path):
    done = ranks_run(2, ["shock-tube", "--set", "n_left=-4", "--out", str(tmp_path / "x")])
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("warpsph: error: ")
    assert not (tmp_path / "x").exists()


def test_study_refuses_several_ranks(tmp_path):
    done = subprocess.run([MPIEXEC, "-n", "2", sys.executable, "-m", "warpsph", "study",
                           "shock-tube", "--vary", "n_left=50,100", "--out", str(tmp_path / "s")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "runs on one rank" in done.stderr and not (tmp_path / "s").exists()


def test_the_incompressible_solver_refuses_several_ranks(tmp_path):
    done = ranks_run(2, ["dam-break", "--set", "solver=dfsph", "--out", str(tmp_path / "d")])
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "solver=dfsph runs on one rank" in done.stderr and not (tmp_path / "d").exists()


def test_failure_stops_every_rank_with_one_message(tmp_path):
    """A smoothing-length iteration allowed 2 passes fails at the box edges (as on one rank,
    tests/test_guards.py): one line naming the ranks of the particles, exit code 1."""
    out = tmp_path / "run"
    done = ranks_run(2, ["sedov", "--set", "dim=2", "--set", "n=16", "--set",
                         "h_max_iterations=2", "--set", "t_end=0.01", "--quiet", "--out",
                         str(out)])
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1, done.stderr
    assert done.stderr.startswith("warpsph: error: failed: smoothing-length iteration did not "
                                  "converge in 2 passes for 64 particle(s), ids [0, 1, 2")
    assert "on ranks 0, 1" in done.stderr
    assert json.loads((out / "report.json").read_text())["steps"] == 0


def test_ctrl_c_on_mpiexec_writes_one_snapshot_to_restart_from(tmp_path):
    """Ctrl-C on mpiexec reaches every rank; they stop after the same step (the request is
    reduced over the ranks each step), rank 0 writes the one interrupted snapshot, and one rank
    restarts from it to end where an uninterrupted run ends."""
    full, cut, resumed = tmp_path / "full", tmp_path / "cut", tmp_path / "resumed"
    common = ["dam-break", "--set", "dx=0.04", "--set", "t_end=0.3", "--outputs", "4",
              "--quiet", "--threads", "1"]
    assert main(["run", *common, "--out", str(full)]) == 0
    proc = subprocess.Popen([MPIEXEC, "-n", "2", sys.executable, "-m", "warpsph", "run", *common,
                             "--out", str(cut)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=default_sigint)
    deadline = time.time() + 300
    while not (cut / "snapshots" / "snapshot_00001.h5").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 1 and err.count("warpsph: error: interrupted at step") == 1, err
    (interrupted,) = (cut / "snapshots").glob("interrupted_step_*.h5")
    assert main(["run", *common, "--out", str(resumed), "--restart", str(interrupted)]) == 0
    assert_same_snapshots(full, resumed, "snapshot_00004.h5")


BISECTION = """
import json, numpy as np
from warpsph.parallel.comm import world
from warpsph.parallel.decomposition import bisect
ranks = world()
rng = np.random.default_rng(ranks.rank)
x = rng.random((1000 + 700 * ranks.rank, 3)) * [4.0, 1.0, 2.0]  # uneven shares, a long box
boxes = bisect(ranks, x, 3)
owner = boxes.owner(x)
counts = ranks.allreduce(np.bincount(owner, minlength=ranks.size).astype(float), "sum")
probe = np.random.default_rng(99).normal(size=(20000, 3)) * 5.0  # anywhere in space
inside = sum(boxes.inside(probe, r).astype(int) for r in range(ranks.size))
if ranks.root:
    print(json.dumps({"counts": counts.tolist(), "tiles": bool(np.all(inside == 1)),
                      "first_cut_axis": int(np.flatnonzero(np.isfinite(boxes.upper[0]))[0])}))
"""


def test_bisection_splits_by_count_and_tiles_space():
    """3 ranks holding 1000, 1700 and 2400 random points of a 4 x 1 x 2 box: the first cut
    (along x, the longest side) leaves 1/3 of the 5100 to rank 0, the second halves the rest;
    every point of space lies in exactly one box. Random coordinates have no ties, so each count
    is its share to within one point."""
    assert MPIEXEC
    done = subprocess.run([MPIEXEC, "-n", "3", sys.executable, "-c", BISECTION],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["tiles"] and result["first_cut_axis"] == 0
    counts = result["counts"]
    assert sum(counts) == 5100
    assert abs(counts[0] - 1700) <= 1 and abs(counts[1] - 1700) <= 1


INJECTION = """
import sys, numpy as np
from warpsph.config import Precision, RunOptions, apply_overrides
from warpsph.runner import run_scene
from warpsph.scene import load_scene
from warpsph.schemes.gas.scheme import GasScheme
scene = load_scene("shock-tube")
params = apply_overrides(scene.defaults(), ["n_left=50", "t_end=0.05"])
calls = []
step_once = GasScheme.step
def step(self, particles):
    step_once(self, particles)
    calls.append(1)
    if len(calls) == 12:  # u of particle 7 made NaN on the rank that owns it
        mine = (particles.id.numpy() == 7) & (particles.owned.numpy() == 1)
        u = particles.u.numpy()
        u[mine] = np.nan
        particles.u.assign(u)
GasScheme.step = step
options = RunOptions(device="cpu", precision=Precision.FLOAT64, outputs=5, quiet=True)
result = run_scene(scene, params, options, sys.argv[1])
import os
with open(sys.argv[2] + "." + os.environ["PMI_RANK"], "w") as f:  # each rank's own file
    f.write(result.status)
"""


def test_a_fault_on_one_rank_stops_every_rank_naming_it(tmp_path):
    """The fault is on the rank that owns particle 7 (the left end of the tube: rank 0); every
    rank stops after the same step with the same message, naming the particle and the rank."""
    out = tmp_path / "run"
    status = tmp_path / "status"
    done = subprocess.run([MPIEXEC, "-n", "2", sys.executable, "-c", INJECTION, str(out),
                           str(status)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = [Path(f"{status}.{rank}").read_text() for rank in range(2)]
    assert lines[0] == lines[1]  # both ranks, the same status
    assert "non-finite u at step 12" in lines[0] and "ids [7] on rank 0" in lines[0]
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == lines[0] and report["failed_at_step"] == 12
