"""Finer dam-break checks than the test suite affords: the front against Martin & Moyce at
dx = a/25, a/50 and a/100 (2-D) and at a/10, a/20 (3-D), with particle counts and run times.

    python validation/dam_break.py [--out runs/validation] [--quick]

Prints a Markdown table (the README's figures come from it). --quick skips a/100 and 3-D a/20.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from warpsph.config import RunOptions, apply_overrides
from warpsph.runner import run_scene
from warpsph.scene import load_scene

RUNS = [("2-D a/25", ["dx=0.04"]), ("2-D a/50", ["dx=0.02"]), ("2-D a/100", ["dx=0.01"]),
        ("3-D a/10", ["dim=3", "dx=0.1"]), ("3-D a/20", ["dim=3", "dx=0.05"])]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/validation"))
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    scene = load_scene("dam-break")
    print("| run | particles | steps | stepping s | Z(T_end) | front error max, as run | "
          "time shift T | front error max / rms, aligned | rho range | energy change |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, sets in RUNS:
        if args.quick and label in ("2-D a/100", "3-D a/20"):
            continue
        out = args.out / ("dam-break-" + "-".join(s.replace("=", "") for s in sets))
        result = run_scene(scene, apply_overrides(scene.defaults(), sets),
                           RunOptions(quiet=True, outputs=20), out, overwrite=True)
        r, e, c = result.report, result.report["errors"], result.report["conservation"]
        print(f"| {label} | {r['n_particles']} | {r['steps']} | {r['stepping_time_s']:.0f} | "
              f"{e['front_Z_final']:.3f} | {e['front_rel_error_max']:.1%} | {e['time_shift_T']:.3f} | "
              f"{e['front_rel_error_max_aligned']:.1%} / {e['front_rel_error_rms_aligned']:.1%} | "
              f"{c['rho_min_run']:.1f}-{c['rho_max_run']:.1f} | {c['energy_rel_change']:.2%} |",
              flush=True)


if __name__ == "__main__":
    main()
