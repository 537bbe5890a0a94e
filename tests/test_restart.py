"""--restart SNAPSHOT: a resumed run ends bit for bit where the uninterrupted one does, from a
regular output and from the snapshot a Ctrl-C writes (issue 14)."""

import json
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from warpsph.cli import main
from warpsph.io.snapshot import read_snapshot

CASES = [
    ("shock-tube", ["--set", "n_left=100", "--precision", "float64"]),
    ("dam-break", ["--set", "dx=0.04", "--set", "t_end=0.06"]),
    ("sedov", ["--set", "dim=2", "--set", "n=24", "--set", "t_end=0.01"]),
    # adaptive h that changes a lot between outputs, sorted by cell in 2-D, two threads
    ("noh", ["--set", "n=40", "--set", "t_end=0.15", "--precision", "float64", "--threads", "2"]),
    # point probes read the neighbour grid before the first step (a restart segfaulted there)
    ("dam-break-obstacle", ["--set", "dx=0.08", "--set", "t_end=0.12"]),
    # the incompressible solver: its stiffnesses warm-start the next step
    ("dam-break", ["--set", "dx=0.04", "--set", "t_end=0.1", "--set", "solver=dfsph"]),
    ("dam-break-obstacle", ["--set", "dx=0.08", "--set", "t_end=0.12", "--set",
                            "solver=dfsph"]),
]


def assert_same_snapshots(full, resumed, name):
    h_full, g_full = read_snapshot(full / "snapshots" / name)
    h_res, g_res = read_snapshot(resumed / "snapshots" / name)
    assert h_full["Step"] == h_res["Step"] and h_full["Time"] == h_res["Time"]
    for group in g_full:
        for dataset in g_full[group]:
            if dataset != "attrs":
                np.testing.assert_array_equal(g_res[group][dataset], g_full[group][dataset],
                                              err_msg=f"{name} {group}/{dataset}")


def assert_same_ends(full, resumed, outputs):
    assert_same_snapshots(full, resumed, f"snapshot_{outputs:05d}.h5")
    r_full = json.loads((full / "report.json").read_text())
    r_res = json.loads((resumed / "report.json").read_text())
    assert r_res["errors"] == r_full["errors"] and r_res["steps"] == r_full["steps"]
    assert r_res["dt_limiters"] == r_full["dt_limiters"]


@pytest.mark.parametrize("scene,args", CASES)
def test_restart_is_bit_identical(tmp_path, scene, args):
    full, resumed = tmp_path / "full", tmp_path / "resumed"
    common = ["run", scene, *args, "--outputs", "4", "--silent"]
    assert main([*common, "--out", str(full)]) == 0
    assert main([*common, "--out", str(resumed), "--restart",
                 str(full / "snapshots" / "snapshot_00002.h5")]) == 0
    assert_same_ends(full, resumed, 4)


def default_sigint():  # a job started in the background of a script inherits SIGINT ignored
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("scene,args", [
    ("shock-tube", ["--set", "n_left=800", "--precision", "float64"]),  # the gas scheme
    # water, walls; long enough (about 0.4 s of stepping between outputs here) that the
    # interrupt lands between outputs 1 and 2 (to t_end = 0.3 a run had ended before it)
    ("dam-break", ["--set", "dx=0.04", "--set", "t_end=0.9"]),
])
def test_restart_from_a_ctrl_c_is_bit_identical_and_writes_every_output(tmp_path, scene, args):
    """Ctrl-C finishes the step and writes interrupted_step_N.h5 (not an output number); the
    restart from it writes every regular output still due and ends bit for bit where the run
    that was never interrupted ends."""
    full, cut, resumed = tmp_path / "full", tmp_path / "cut", tmp_path / "resumed"
    common = [scene, *args, "--outputs", "4", "--quiet", "--threads", "1"]
    assert main(["run", *common, "--out", str(full)]) == 0
    proc = subprocess.Popen([sys.executable, "-m", "warpsph", "run", *common, "--out", str(cut)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)
    deadline = time.time() + 300
    while not (cut / "snapshots" / "snapshot_00001.h5").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.1)  # into the steps between outputs 1 and 2
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 1 and "interrupted at step" in err, err
    report = json.loads((cut / "report.json").read_text())
    (interrupted,) = (cut / "snapshots").glob("interrupted_step_*.h5")
    header, groups = read_snapshot(interrupted)
    assert header["Step"] == report["steps"] and header["Time"] == report["t_final"]
    assert f"interrupted_step_{report['steps']:07d}.h5" == interrupted.name
    written = sorted(p.name for p in (cut / "snapshots").glob("snapshot_*.h5"))
    next_output = int(groups["Restart"]["attrs"]["NextOutput"])
    assert written == [f"snapshot_{k:05d}.h5" for k in range(next_output)]
    assert next_output < 4  # the interrupt came before the end
    assert main(["run", *common, "--out", str(resumed), "--restart", str(interrupted)]) == 0
    assert sorted(p.name for p in (resumed / "snapshots").glob("*.h5")) == [
        f"snapshot_{k:05d}.h5" for k in range(next_output, 5)]
    for k in range(next_output, 5):
        assert_same_snapshots(full, resumed, f"snapshot_{k:05d}.h5")
    assert_same_ends(full, resumed, 4)


def test_bad_restart_snapshots_are_clear_errors(tmp_path, capsys):
    run = tmp_path / "tube"
    assert main(["run", "shock-tube", "--set", "n_left=50", "--outputs", "2", "--silent",
                 "--out", str(run)]) == 0
    good = run / "snapshots" / "snapshot_00001.h5"
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    cases = [
        (["shock-tube", "--set", "n_left=50", "--restart", str(truncated)], "cannot read the snapshot"),
        (["shock-tube", "--set", "n_left=60", "--restart", str(good)], "particles, the scene has"),
        (["sedov", "--restart", str(good)], "a snapshot of 'shock-tube', not 'sedov'"),
        (["shock-tube", "--set", "n_left=50", "--precision", "float64", "--restart", str(good)],
         "written in float32, this run is float64"),
        (["shock-tube", "--set", "n_left=50", "--set", "reconstruct=true", "--restart", str(good),
          "--outputs", "2"], "written with reconstruct=False (now True); restart with the"),
        (["shock-tube", "--set", "n_left=50", "--restart", str(good), "--outputs", "2",
          "--set", "cfl=0.2"], "written with cfl=0.3 (now 0.2)"),
        (["shock-tube", "--set", "n_left=50", "--restart", str(good)],
         "written with outputs=2 (now 20)"),
    ]
    for args, message in cases:
        out = tmp_path / "never"
        assert main(["run", *args, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
        assert not out.exists()
    shutil.rmtree(run)
