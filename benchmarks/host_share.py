"""The host's share of a step: wall time of the time loop that is not spent inside Warp's
kernels (launches, hash-grid builds, radix sorts), per step.

    python benchmarks/host_share.py SCENE [--set NAME=VALUE ...] [--threads N] [--repeat K]

Runs the scene through the command line (``warpsph run``), with Warp's launch, ``HashGrid.build``
and ``radix_sort_pairs`` timed from the first step to the end (outputs included, like a run);
prints the steps, the stepping time per step, the time inside Warp per step and the rest (the
host's share: Python, NumPy, copies, output files). It only wraps functions warpsph calls, so it
measures any version of warpsph with the same command line (this is how the figures before
the device step were taken, on the same machine in the same session).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("--set", dest="sets", action="append", default=[])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3, help="runs; the median is printed")
    parser.add_argument("--outputs", type=int, default=1)
    args = parser.parse_args()

    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    spent = {"warp": 0.0}

    def timed(fn):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                spent["warp"] += time.perf_counter() - t0
        return wrapper

    wp.launch = timed(wp.launch)
    wp.HashGrid.build = timed(wp.HashGrid.build)
    wp.utils.radix_sort_pairs = timed(wp.utils.radix_sort_pairs)

    from warpsph.cli import main as cli

    rows = []
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            spent["warp"] = 0.0
            command = ["run", args.scene, "--out", str(out), "--threads", str(args.threads),
                       "--outputs", str(args.outputs), "--quiet"]
            for item in args.sets:
                command += ["--set", item]
            code = cli(command)
            if code:
                sys.exit(code)
            report = json.loads((out / "report.json").read_text())
            compile_and_setup = report["setup_time_s"]
            # Warp's time before the loop (compilation aside, the start's launches) is small
            # against many steps; the stepping time is the loop's wall time
            steps, stepping = report["steps"], report["stepping_time_s"]
            rows.append((steps, stepping / steps, spent["warp"] / steps, compile_and_setup))
    rows.sort(key=lambda r: r[1])
    steps, per_step, warp_per_step, _ = rows[len(rows) // 2]
    host = per_step - warp_per_step
    print(json.dumps({"scene": args.scene, "sets": args.sets, "threads": args.threads,
                      "steps": steps, "ms_per_step": 1e3 * per_step,
                      "warp_ms_per_step": 1e3 * warp_per_step, "host_ms_per_step": 1e3 * host,
                      "host_share": host / per_step}))


if __name__ == "__main__":
    main()
