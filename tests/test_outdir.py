"""--overwrite replaces only what warpsph wrote: never a user's files, never the current, a
parent, the home or the root directory (issue 14)."""

import json
import os
from pathlib import Path

import pytest

from warpsph.cli import main
from warpsph.config import ConfigError
from warpsph.io.outdir import MARKER, prepare_output_dir

TINY_TUBE = ["--set", "n_left=20", "--set", "t_end=0.005", "--outputs", "1", "--silent"]


def fake_run(directory):
    """A directory laid out as a warpsph run (with the marker), plus a user's files in it."""
    prepare_output_dir(directory, overwrite=False)
    for name in ("config.json", "report.json", "diagnostics.csv", "frames.pvd", "comparison.png"):
        (directory / name).write_text("warpsph")
    for folder, name in (("frames", "frame_00000.vtu"), ("snapshots", "snapshot_00000.h5"),
                         ("snapshots", "interrupted_step_0000012.h5"),
                         ("render", "density_00000.png"), ("render", "density.mp4")):
        (directory / folder).mkdir(exist_ok=True)
        (directory / folder / name).write_text("warpsph")
    (directory / ".report.tmp1234.json").write_text("left by a killed run")
    users = {"notes.txt": "mine", "frames/my_annotation.txt": "mine", "render/poster.pdf": "mine",
             "analysis/plot.py": "mine"}
    for name, text in users.items():
        (directory / name).parent.mkdir(exist_ok=True)
        (directory / name).write_text(text)
    return users


def test_overwrite_removes_only_warpsph_outputs(tmp_path):
    run = tmp_path / "run"
    users = fake_run(run)
    prepare_output_dir(run, overwrite=True)
    left = sorted(str(p.relative_to(run)) for p in run.rglob("*") if p.is_file())
    assert left == sorted([MARKER, *users])
    for name, text in users.items():
        assert (run / name).read_text() == text
    assert not (run / "snapshots").exists()  # emptied folders of warpsph's go too


def test_overwrite_of_a_study_removes_its_marked_runs_only(tmp_path):
    study = tmp_path / "study"
    prepare_output_dir(study, overwrite=False)
    (study / "study.csv").write_text("warpsph")
    nested = study / "runs" / "n_left=100" / "repeat-0"
    nested.parent.mkdir(parents=True)
    fake_run(nested)
    (study / "runs" / "someone-elses").mkdir()
    (study / "runs" / "someone-elses" / "data.npy").write_text("mine")
    prepare_output_dir(study, overwrite=True)
    assert (nested / "notes.txt").read_text() == "mine" and not (nested / "report.json").exists()
    assert (study / "runs" / "someone-elses" / "data.npy").read_text() == "mine"
    assert not (study / "study.csv").exists()


@pytest.mark.parametrize("overwrite", [False, True])
def test_a_directory_warpsph_did_not_write_is_refused_untouched(tmp_path, overwrite):
    folder = tmp_path / "thesis"
    folder.mkdir()
    (folder / "chapter1.tex").write_text("mine")
    (folder / "report.json").write_text("mine, with a name warpsph also uses")
    with pytest.raises(ConfigError, match="not empty" if not overwrite else "not a warpsph output"):
        prepare_output_dir(folder, overwrite=overwrite)
    assert sorted(p.name for p in folder.iterdir()) == ["chapter1.tex", "report.json"]
    assert (folder / "report.json").read_text() == "mine, with a name warpsph also uses"


def test_current_parent_home_and_root_directories_are_refused(tmp_path, monkeypatch):
    work = tmp_path / "home" / "user" / "src" / "project"
    work.mkdir(parents=True)
    fake_run(work)  # even a directory warpsph wrote is refused as the current directory
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "home" / "user"))
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    for out, reason in ((".", "the current directory"), ("..", "a parent of the current"),
                        ("../..", "the home directory"), (str(tmp_path / "home"), "a parent"),
                        (str(tmp_path / "home" / "user"), "the home directory"),
                        ("/", "the root directory"), (str(work) + "/./", "the current")):
        with pytest.raises(ConfigError, match=reason):
            prepare_output_dir(Path(out), overwrite=True)
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before


def test_symlinks_are_followed_for_the_target_only(tmp_path, monkeypatch):
    run = tmp_path / "run"
    users = fake_run(run)
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "frame_00001.vtu").write_text("not warpsph's, though named like a frame")
    (run / "frames" / "linked").symlink_to(outside)
    (run / "config.json").unlink()
    (run / "config.json").symlink_to(outside / "frame_00001.vtu")
    link = tmp_path / "link-to-run"
    link.symlink_to(run)
    prepare_output_dir(link, overwrite=True)
    assert link.is_symlink() and (run / MARKER).is_file()
    assert (outside / "frame_00001.vtu").read_text() == "not warpsph's, though named like a frame"
    assert (run / "config.json").is_symlink() and (run / "frames" / "linked").is_symlink()
    assert all((run / name).read_text() == text for name, text in users.items())
    monkeypatch.chdir(run)
    with pytest.raises(ConfigError, match="the current directory"):
        prepare_output_dir(link, overwrite=True)


def test_cli_overwrite_keeps_a_users_file_and_refuses_dot(tmp_path, capsys, monkeypatch):
    run = tmp_path / "run"
    assert main(["run", "shock-tube", "--out", str(run), *TINY_TUBE]) == 0
    (run / "notes.txt").write_text("mine")
    first = json.loads((run / "report.json").read_text())
    assert main(["run", "shock-tube", "--out", str(run), *TINY_TUBE]) == 2
    assert "not empty" in capsys.readouterr().err
    assert main(["run", "shock-tube", "--out", str(run), "--overwrite", *TINY_TUBE]) == 0
    assert (run / "notes.txt").read_text() == "mine"
    second = json.loads((run / "report.json").read_text())
    assert second["wall_time_s"] != first["wall_time_s"]  # written anew
    monkeypatch.chdir(run)
    before = sorted(os.listdir(run))
    assert main(["run", "shock-tube", "--out", ".", "--overwrite", *TINY_TUBE]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the current directory" in err, err
    assert sorted(os.listdir(run)) == before
