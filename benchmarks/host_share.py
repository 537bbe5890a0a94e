"""The host's share of a step: wall time of the time loop that is not spent inside Warp's
kernels (launches, hash-grid builds, radix sorts), per step.

    python benchmarks/host_share.py SCENE --t-end A,B [--set NAME=VALUE ...] [--threads N]
                                    [--repeat K]

Runs the scene through the command line (``warpsph run``) to t_end A and to t_end B, with
Warp's launches (direct, and recorded ones replayed), ``HashGrid.build``, ``radix_sort_pairs``
and ``array_scan`` timed; the differences between the
two runs (stepping time, time inside Warp, steps) leave out the set-up, the first force
evaluation and the outputs, so what remains per step is the step itself: the time inside Warp
and the rest (the host's share: Python, NumPy, copies). It only wraps functions warpsph calls,
so it measures any version of warpsph with the same command line (this is how the figures
before the device step were taken, on the same machine in the same session). The median of
``--repeat`` pairs is printed.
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
    parser.add_argument("--threads", type=int, default=1,
                        help="on more than 1 the launches of the threads overlap, and the time "
                             "inside Warp is their sum: the share is meaningful on 1")
    parser.add_argument("--repeat", type=int, default=3, help="runs; the median is printed")
    parser.add_argument("--outputs", type=int, default=1)
    parser.add_argument("--t-end", required=True, help="A,B: the two end times")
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
    if hasattr(wp, "Launch"):  # a recorded launch replayed (warpsph.launch)
        wp.Launch.launch = timed(wp.Launch.launch)
    wp.HashGrid.build = timed(wp.HashGrid.build)
    wp.utils.radix_sort_pairs = timed(wp.utils.radix_sort_pairs)
    wp.utils.array_scan = timed(wp.utils.array_scan)

    from warpsph.cli import main as cli

    def run(t_end: str) -> tuple[int, float, float]:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            spent["warp"] = 0.0
            command = ["run", args.scene, "--out", str(out), "--threads", str(args.threads),
                       "--outputs", str(args.outputs), "--quiet", "--set", f"t_end={t_end}"]
            for item in args.sets:
                command += ["--set", item]
            with open(Path(tmp) / "stdout", "w") as sink:
                stdout, sys.stdout = sys.stdout, sink
                try:
                    code = cli(command)
                finally:
                    sys.stdout = stdout
            if code:
                sys.exit(code)
            report = json.loads((out / "report.json").read_text())
            return report["steps"], report["stepping_time_s"], spent["warp"]

    short, long = args.t_end.split(",")
    rows = []
    for _ in range(args.repeat):
        (s1, wall1, warp1), (s2, wall2, warp2) = run(short), run(long)
        steps = s2 - s1
        rows.append(((wall2 - wall1) / steps, (warp2 - warp1) / steps, steps))
    rows.sort()
    per_step, warp_per_step, steps = rows[len(rows) // 2]
    host = per_step - warp_per_step
    print(json.dumps({"scene": args.scene, "sets": args.sets, "threads": args.threads,
                      "steps": steps, "ms_per_step": round(1e3 * per_step, 3),
                      "warp_ms_per_step": round(1e3 * warp_per_step, 3),
                      "host_ms_per_step": round(1e3 * host, 3),
                      "host_share": round(host / per_step, 4)}))


if __name__ == "__main__":
    main()
