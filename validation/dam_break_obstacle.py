"""The 3-D dam break onto a box at finer resolutions than the test suite affords, against
Kleefsman et al. (2005): impact time and peak at P1, quasi-steady levels of P1 and P3.

    python validation/dam_break_obstacle.py [--out runs/validation] [--dx 0.055,0.04,0.0275]
                                            [--t-end 1.5] [--threads N]

Prints a Markdown table (the README's figures come from it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import warp as wp

from warpsph.config import RunOptions, apply_overrides
from warpsph.runner import run_scene
from warpsph.scene import load_scene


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
          "as recorded / filtered (experiment) | P1 mean, 3 <= T <= 5 | P3 mean |")
    print("|---|---|---|---|---|---|---|---|")
    for dx in args.dx.split(","):
        sets = [f"dx={dx}", f"t_end={args.t_end}", *args.sets]
        out = args.out / f"dam-break-obstacle-dx{dx}"
        result = run_scene(scene, apply_overrides(scene.defaults(), sets),
                           RunOptions(quiet=True, outputs=15, threads=args.threads), out,
                           overwrite=True)
        r, e = result.report, result.report["errors"]
        if not result.ok:  # a failed run has no errors: say how it ended
            print(f"| {dx} | {r['n_particles']} | {r['steps']} | - | {r['status']} | | | |",
                  flush=True)
            continue
        with h5py.File(sorted((out / "snapshots").glob("snapshot_*.h5"))[-1]) as snapshot:
            fluid = int(snapshot["Header"].attrs["NumPart_Total"][0])

        def mean(name):
            key = f"mean_{name}_T3_5"
            return (f"{e[key]:.3f} ({e[key + '_experiment']:.3f})" if key in e else "-")

        print(f"| {dx} | {r['n_particles']} ({fluid}) | {r['steps']} | {r['stepping_time_s']:.0f} | "
              f"{e['impact_T_P1']:.3f} ({e['impact_T_P1_experiment']:.3f}), "
              f"{e['impact_T_P1_rel_error']:.1%} | {e['peak_P1']:.2f} / {e['peak_P1_filtered']:.2f} "
              f"({e['peak_P1_experiment']:.2f}) | {mean('P1')} | {mean('P3')} |", flush=True)


if __name__ == "__main__":
    main()
