"""The 3-D dam break onto a box at finer resolutions than the test suite affords, against
Kleefsman et al. (2005): impact time and peak at P1, quasi-steady levels of P1 and P3, and the
fluid particles that went through a wall (past the first layer of wall particles) or into the box.

    python validation/dam_break_obstacle.py [--out runs/validation] [--dx 0.055,0.04,0.0275]
                                            [--t-end 1.5] [--threads N]

Prints a Markdown table (the README's figures come from it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import warp as wp

import numpy as np

from warpsph.config import RunOptions, apply_overrides
from warpsph.io.snapshot import read_snapshot
from warpsph.runner import run_scene
from warpsph.scene import load_scene


def through_walls(snapshot: Path, params) -> int:
    """Fluid particles past the first layer of wall particles (dx/2 behind a tank face) or more
    than dx inside the box, in one snapshot."""
    x = read_snapshot(snapshot)[1]["PartType0"]["Coordinates"]
    half, dx = 0.5 * params.dx, params.dx
    L, W = params.tank_length, params.tank_width
    tank = ((x[:, 0] < -half) | (x[:, 0] > L + half) | (x[:, 1] < -half) | (x[:, 1] > W + half)
            | (x[:, 2] < -half))
    box = ((x[:, 0] > params.box_front + dx) & (x[:, 0] < params.box_front + params.box_length - dx)
           & (np.abs(x[:, 1] - 0.5 * W) < 0.5 * params.box_width - dx)
           & (x[:, 2] < params.box_height - dx))
    return int((tank | box).sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/validation"))
    parser.add_argument("--dx", default="0.055,0.04,0.0275")
    parser.add_argument("--t-end", type=float, default=1.5)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--set", dest="sets", action="append", default=[])
    args = parser.parse_args()
    wp.config.quiet = True  # no module-load lines in the table
    scene = load_scene("dam-break-obstacle")
    print("| dx | particles (fluid) | steps | stepping s | impact T at P1 (experiment) | peak P1 "
          "as recorded / filtered (experiment) | P1 mean, 3 <= T <= 5 | P3 mean | fluid through "
          "a wall, most in one snapshot |")
    print("|---|---|---|---|---|---|---|---|---|")
    for dx in args.dx.split(","):
        sets = [f"dx={dx}", f"t_end={args.t_end}", *args.sets]
        out = args.out / f"dam-break-obstacle-dx{dx}"
        params = apply_overrides(scene.defaults(), sets)
        result = run_scene(scene, params,
                           RunOptions(quiet=True, outputs=15, threads=args.threads), out,
                           overwrite=True)
        r, e = result.report, result.report["errors"]
        if not result.ok:  # a failed run has no errors: say how it ended
            print(f"| {dx} | {r['n_particles']} | {r['steps']} | - | {r['status']} | | | | |",
                  flush=True)
            continue
        snapshots = sorted((out / "snapshots").glob("snapshot_*.h5"))
        with h5py.File(snapshots[-1]) as snapshot:
            fluid = int(snapshot["Header"].attrs["NumPart_Total"][0])
        through = max(through_walls(path, params) for path in snapshots)

        def mean(name):
            key = f"mean_{name}_T3_5"
            return (f"{e[key]:.3f} ({e[key + '_experiment']:.3f})" if key in e else "-")

        print(f"| {dx} | {r['n_particles']} ({fluid}) | {r['steps']} | {r['stepping_time_s']:.0f} | "
              f"{e['impact_T_P1']:.3f} ({e['impact_T_P1_experiment']:.3f}), "
              f"{e['impact_T_P1_rel_error']:.1%} | {e['peak_P1']:.2f} / {e['peak_P1_filtered']:.2f} "
              f"({e['peak_P1_experiment']:.2f}) | {mean('P1')} | {mean('P3')} | {through} |",
              flush=True)


if __name__ == "__main__":
    main()
