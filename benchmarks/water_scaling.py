"""The water step's cost per particle-step and its memory per particle against the particle
count: the 2-D dam break at several dx, each run to the same simulated time (so the flow, and
with it the list's rebuild rate, is at the same phase), with the Verlet list and with the grid.

    python benchmarks/water_scaling.py --dx 0.02,0.01,0.005 [--t-end 0.05] [--threads 1]
                                       [--repeat 1] [--out benchmarks/RESULTS.md]

Each run goes through ``water_step.run`` (``Simulation.run``, compilation outside its stepping
time, every stage timed). Prints a Markdown table; with ``--out``, writes it as a section of
that file named by the simulated time.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

import warp as wp

from sections import machine, table, write_section
from water_step import run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", required=True, help="comma-separated particle spacings")
    parser.add_argument("--t-end", type=float, default=0.05, help="simulated time of each run")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--out", type=Path, help="write the table as a section of this file")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    wp.init()
    rows = []
    for dx in (float(d) for d in args.dx.split(",")):
        best = {}
        for _ in range(args.repeat):
            for mode in ("list", "grid"):
                r = run("dam-break", [f"dx={dx}", f"neighbours={mode}", f"t_end={args.t_end}"],
                        args.threads)
                if mode not in best or r["total_ms"] < best[mode]["total_ms"]:
                    best[mode] = r
        listed, grid = best["list"], best["grid"]
        n = listed["n"]
        per = 1e3 / n  # ms per step -> us per particle-step
        rows.append([n, dx, listed["steps"], f"{listed['total_ms'] * per:.3f}",
                     f"{listed['stages']['fluid'] * per:.3f}",
                     f"{listed['stages']['neighbours'] * per:.3f}",
                     f"{grid['total_ms'] * per:.3f}",
                     f"{listed['bytes']} + {listed['list_bytes']:.0f}",
                     f"{grid['bytes']} + {grid['list_bytes']:.0f}"])
        print(rows[-1], flush=True)
    lines = table(["particles", "dx", "steps", "list: us per particle-step",
                   "of which fluid", "of which neighbours", "grid: us per particle-step",
                   "list: bytes/particle (fields + list)", "grid: bytes/particle"], rows)
    print("\n".join(lines))
    if args.out:
        command = "python benchmarks/water_scaling.py " + shlex.join(sys.argv[1:])
        write_section(args.out, f"water-scaling-{args.t_end:g}", [
            f"## The water step against the particle count, t = {args.t_end:g} s "
            "(`water_scaling.py`)", "",
            f"Machine: {machine()}. Command: `{command}` ({time.strftime('%Y-%m-%d')}). The 2-D "
            f"dam break at each dx to t = {args.t_end:g} s, {args.threads} thread(s), float32: "
            "the wall time of a step over the particles (its stages: the fluid pass and the "
            "neighbours' stage, the list's rebuilds), and the memory per particle (the fields, "
            "and the list with its build's cells; the hash grid's 24 B not counted).", "",
            *lines, ""])


if __name__ == "__main__":
    main()
