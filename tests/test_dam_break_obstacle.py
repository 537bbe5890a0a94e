"""The 3-D dam break onto a box (Kleefsman et al. 2005; issue 17) at a resolution CI affords:
the impact at P1 against the experiment, no particle through a wall or the box, every probe."""

import csv

import numpy as np

from warpsph.io.snapshot import read_snapshot

# H / 10, to T = 4.2: the impact, the run-up on the far wall and its fall (without the walls'
# repulsion 46-60 of the 3960 fluid particles were more than 0.02 m inside the walls from T = 3.4
# on, 32-40 of them past the first layer of wall particles)
COARSE = ["dx=0.055", "t_end=1.0"]
OUTPUTS = 10


def test_impact_on_the_box_against_kleefsman(scene_run):
    report, out = scene_run("dam-break-obstacle", COARSE, outputs=OUTPUTS)
    e = report["errors"]
    # the water reaches P1 (where p / (rho g H) first passes 0.5) at T = 1.79 against the
    # experiment's 1.67 (7.2 % late, measured; 1.90 at dx = 0.04): SPH's front at these
    # resolutions is slower than the experiment's, a few % of it from the artificial viscosity
    # (see the README); 10 % is the bound the issue asks of an affordable run
    assert e["impact_T_P1_rel_error"] <= 0.10
    assert 1.3 < e["impact_T_P1_experiment"] < 2.0  # the reference is read right
    # the impact is a pressure peak well above the hydrostatic level (experiment 2.0)
    assert e["peak_P1_filtered"] > 1.0 and e["peak_P1"] >= e["peak_P1_filtered"]
    rows = list(csv.DictReader(open(out / "probes.csv")))
    assert list(rows[0]) == ["t", "H1", "H2", "H3", "H4", "P1", "P3"]
    assert len(rows) == report["steps"] + 1
    H4 = np.array([float(r["H4"]) for r in rows])  # in the reservoir: the column drains
    assert 0.5 < H4[0] < 0.6 and H4[-1] < 0.8 * H4[0]


def test_no_particle_through_a_wall_or_the_box(scene_run):
    report, out = scene_run("dam-break-obstacle", COARSE, outputs=OUTPUTS)
    assert report["status"] == "completed"  # the guard checked every step: the tank, the box
    half = 0.5 * 0.055  # the first wall layer's centres: a fluid particle beyond them is through
    snapshots = sorted((out / "snapshots").glob("snapshot_*.h5"))
    assert len(snapshots) == OUTPUTS + 1
    for path in snapshots:
        _, groups = read_snapshot(path)
        x = groups["PartType0"]["Coordinates"]
        assert (x[:, 0] > -half).all() and (x[:, 0] < 3.22 + half).all()
        assert (x[:, 1] > -half).all() and (x[:, 1] < 1.0 + half).all() and (x[:, 2] > -half).all()
        box = (x[:, 0] > 2.42 + 0.055) & (x[:, 0] < 2.581 - 0.055) & (np.abs(x[:, 1] - 0.5) < 0.2) & (
            x[:, 2] < 0.161 - 0.055)
        assert not box.any()
