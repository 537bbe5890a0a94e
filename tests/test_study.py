"""`warpsph study`: the table, CSV, JSON and plot of a small convergence study."""

import csv
import json

import numpy as np
import pytest

from warpsph.cli import main


def test_tiny_sod_study(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["study", "shock-tube", "--vary", "n_left=50,100", "--set", "t_end=0.1",
                 "--precision", "float64", "--out", str(out), "--repeat", "2"]) == 0
    printed = capsys.readouterr().out
    assert "order" in printed and "l1_density" in printed
    rows = list(csv.DictReader(open(out / "study.csv")))
    assert [r["n_left"] for r in rows] == ["50", "100"]
    for col in ("n_particles", "steps", "stepping_time_s", "setup_time_s", "l1_density",
                "l1_velocity", "l1_pressure"):
        assert col in rows[0]
    summary = json.loads((out / "study.json").read_text())
    assert summary["varied"] == "n_left" and len(summary["rows"]) == 2
    # the study's numbers are the runs' own reports (one code path computes errors)
    for row, value in zip(summary["rows"], ("50", "100")):
        report = json.loads((out / "runs" / f"n_left={value}" / "repeat-0" / "report.json").read_text())
        assert row["errors"]["l1_density"] == report["errors"]["l1_density"]
        assert row["steps"] == report["steps"]
    l1 = [r["errors"]["l1_density"] for r in summary["rows"]]
    two_point = np.log(l1[1] / l1[0]) / np.log(summary["rows"][1]["spacing"] / summary["rows"][0]["spacing"])
    assert summary["fitted_orders"]["l1_density"] == pytest.approx(two_point, rel=1e-9)
    assert (out / "study.png").stat().st_size > 10000


def test_study_input_errors(tmp_path, capsys):
    for args, message in ((["--vary", "n_left=50"], "at least two values"),
                          (["--vary", "n_left=50,abc"], "expected a finite int"),
                          (["--vary", "nope=1,2"], "unknown parameter 'nope'")):
        assert main(["study", "shock-tube", "--out", str(tmp_path / "s"), *args]) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "s").exists()
