"""The dam break onto a box (SPHERIC test 2, Kleefsman et al. 2005) at dx 0.055, 0.04, 0.0275 and
0.02 m to t = 6 s against the experiment's raw 1 kHz series of the face sensors P1-P4: a
convergence study.

    python validation/dam_break_obstacle.py [--out runs/validation] [--dx 0.055,0.04,0.0275,0.02]
                                            [--t-end 6] [--threads N] [--set NAME=VALUE ...]
                                            [--table docs/validation-obstacle.md]
                                            [--figure docs/validation-obstacle.png]

Each run's figures are those of the scene's reference (warpsph.exact.impact, the same code for
the experiment): arrival, first-impact peak (5 ms average), means over 0.6-1.6 and 1.6-4.0 s,
impulse over 0-6 s and the noise (rms about a 50 ms average over 0.6-1.6 s). The step report
counts the fluid inside the tank's walls and the box every step; a run with one stops (the
guard), so a completed run had none. Prints Markdown tables (and writes them with --table); the
figure shows every sensor's raw series at every dx against the experiment's. A run already
complete in ``--out`` with the same parameters is read, not run again.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np
import warp as wp

from warpsph.config import RunOptions, apply_overrides, to_jsonable
from warpsph.exact.experiments import KLEEFSMAN_SENSORS, kleefsman_raw
from warpsph.runner import run_scene
from warpsph.scene import load_scene

FIGURES = [("arrival_s", "arrival (s)", "{:.4f}"), ("peak_Pa", "peak, 5 ms (Pa)", "{:.0f}"),
           ("mean_0.6_1.6_Pa", "mean 0.6-1.6 s (Pa)", "{:.0f}"),
           ("mean_1.6_4_Pa", "mean 1.6-4.0 s (Pa)", "{:.0f}"),
           ("impulse_0_6_Pa_s", "impulse 0-6 s (Pa s)", "{:.0f}"), ("noise_Pa", "noise (Pa)", "{:.0f}")]


def run(scene, sets: list[str], out: Path, threads: int | None) -> dict:
    """The run's report (a finished one in ``out`` with these parameters is reused)."""
    params = apply_overrides(scene.defaults(), sets)
    report_path, config_path = out / "report.json", out / "config.json"
    if report_path.exists() and config_path.exists():
        report = json.loads(report_path.read_text())
        config = json.loads(config_path.read_text())
        if report["status"] == "completed" and config["parameters"] == to_jsonable(params):
            return report
    return run_scene(scene, params, RunOptions(quiet=True, outputs=20, threads=threads), out,
                     overwrite=True).report


def series(out: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    rows = list(csv.DictReader(open(out / "probes.csv")))
    t = np.array([float(r["t"]) for r in rows])
    return t, {s: np.nan_to_num(np.array([float(r[s]) for r in rows])) for s in KLEEFSMAN_SENSORS}


def tables(results: list[tuple[str, dict]]) -> list[str]:
    """One table of the runs, one per sensor of the figures against the experiment."""
    lines = ["| dx (m) | particles (fluid) | steps | stepping s | status |", "|---|---|---|---|---|"]
    for dx, r in results:
        lines.append(f"| {dx} | {r['n_particles']} ({r['n_fluid']}) | {r['steps']} | "
                     f"{r['stepping_time_s']:.0f} | {r['status']} |")
    for sensor in KLEEFSMAN_SENSORS:
        # the experiment's figures, from a run that completed (a failed one has no errors)
        e0 = next((r["errors"] for _, r in results if r["errors"]), None)
        lines += ["", f"{sensor} (z = {KLEEFSMAN_SENSORS[sensor]} m):", "",
                  "| dx (m) | " + " | ".join(name for _, name, _ in FIGURES) + " |",
                  "|---|" + "---|" * len(FIGURES)]
        if e0 is not None:
            lines.append("| experiment | " + " | ".join(fmt.format(e0[f"{sensor}_{k}_experiment"])
                                                      for k, _, fmt in FIGURES) + " |")
        for dx, r in results:
            e = r["errors"]
            cells = []
            for key, _, fmt in FIGURES:
                value = e.get(f"{sensor}_{key}", float("nan"))
                rel = e.get(f"{sensor}_{key}_rel_error")
                cells.append(fmt.format(value) + (f" ({rel:+.1%})" if rel is not None else ""))
            lines.append(f"| {dx} | " + " | ".join(cells) + " |")
    return lines


def figure(results: list[tuple[str, Path]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(KLEEFSMAN_SENSORS), 1, figsize=(11, 12), sharex=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(results)))
    for ax, sensor in zip(axes, KLEEFSMAN_SENSORS):
        t_ref, p_ref = kleefsman_raw(sensor)
        ax.plot(t_ref, p_ref, color="tab:red", lw=0.8, label="Kleefsman et al. (2005), raw")
        for (dx, out), colour in zip(results, colours):
            t, p = series(out)
            ax.plot(t, p[sensor], color=colour, lw=0.6, label=f"warpsph dx {dx} m, as recorded")
        ax.set_ylabel(f"{sensor}, z = {KLEEFSMAN_SENSORS[sensor]} m: p (Pa)")
        ax.set_ylim(-3000, 14000)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[-1].set_xlim(0.0, 6.0)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/validation"))
    parser.add_argument("--dx", default="0.055,0.04,0.0275,0.02")
    parser.add_argument("--t-end", type=float, default=6.0)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--set", dest="sets", action="append", default=[])
    parser.add_argument("--table", type=Path, help="write the tables to this Markdown file")
    parser.add_argument("--figure", type=Path, help="write the sensors' figure to this PNG")
    args = parser.parse_args()
    wp.config.quiet = True
    scene = load_scene("dam-break-obstacle")
    reports, outs = [], []
    for dx in args.dx.split(","):
        out = args.out / f"dam-break-obstacle-dx{dx}"
        report = run(scene, [f"dx={dx}", f"t_end={args.t_end}", *args.sets], out, args.threads)
        report["n_fluid"] = fluid_count(out)
        reports.append((dx, report))
        outs.append((dx, out))
        print("\n".join(tables(reports)), "\n", flush=True)
    if args.table:
        args.table.write_text("\n".join(tables(reports)) + "\n")
    if args.figure:
        figure(outs, args.figure)


def fluid_count(out: Path) -> int:
    import h5py

    first = sorted((out / "snapshots").glob("snapshot_*.h5"))[0]
    with h5py.File(first) as snapshot:
        return int(snapshot["Header"].attrs["NumPart_Total"][0])


if __name__ == "__main__":
    main()
