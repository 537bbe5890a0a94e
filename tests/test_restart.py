"""--restart SNAPSHOT: a resumed run ends bit for bit where the uninterrupted one does."""

import json
import shutil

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
]


@pytest.mark.parametrize("scene,args", CASES)
def test_restart_is_bit_identical(tmp_path, scene, args):
    full, resumed = tmp_path / "full", tmp_path / "resumed"
    common = ["run", scene, *args, "--outputs", "4", "--quiet"]
    assert main([*common, "--out", str(full)]) == 0
    assert main([*common, "--out", str(resumed), "--restart",
                 str(full / "snapshots" / "snapshot_00002.h5")]) == 0
    h_full, g_full = read_snapshot(full / "snapshots" / "snapshot_00004.h5")
    h_res, g_res = read_snapshot(resumed / "snapshots" / "snapshot_00004.h5")
    assert h_full["Step"] == h_res["Step"] and h_full["Time"] == h_res["Time"]
    for group in g_full:
        for name in g_full[group]:
            if name != "attrs":
                np.testing.assert_array_equal(g_res[group][name], g_full[group][name], err_msg=name)
    r_full = json.loads((full / "report.json").read_text())
    r_res = json.loads((resumed / "report.json").read_text())
    assert r_res["errors"] == r_full["errors"] and r_res["steps"] == r_full["steps"]
    assert r_res["dt_limiters"] == r_full["dt_limiters"]


def test_bad_restart_snapshots_are_clear_errors(tmp_path, capsys):
    run = tmp_path / "tube"
    assert main(["run", "shock-tube", "--set", "n_left=50", "--outputs", "2", "--quiet",
                 "--out", str(run)]) == 0
    good = run / "snapshots" / "snapshot_00001.h5"
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    cases = [
        (["shock-tube", "--set", "n_left=50", "--restart", str(truncated)], "cannot read the snapshot"),
        (["shock-tube", "--set", "n_left=60", "--restart", str(good)], "particles, the scene has"),
        (["sedov", "--restart", str(good)], "a snapshot of 'shock-tube', not 'sedov'"),
    ]
    for args, message in cases:
        out = tmp_path / "never"
        assert main(["run", *args, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
        assert not out.exists()
    shutil.rmtree(run)
