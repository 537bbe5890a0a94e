"""Strong scaling over MPI ranks on one machine: the same run on 1 rank x T threads and on
K ranks x T/K threads (``mpiexec -n K warpsph run``), alternating, with each rank's halo and its
share of the stepping time spent communicating (waiting for the others included). Writes its
section of ``benchmarks/RESULTS.md``.

    python benchmarks/ranks.py [--case sedov:46:0.0006,sedov:100:0.0002] [--repeat 2]
                               [--ranks 2] [--out benchmarks/RESULTS.md]

A case is scene:n:t_end (the 3-D Sedov blast with n^3 particles, to t_end).
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from warpsph.launch import available_cores

from sections import machine, table, write_section

HERE = Path(__file__).resolve().parent


def run(scene: str, n: int, t_end: float, ranks: int, threads: int, out: Path) -> dict:
    mpiexec = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or "mpiexec"
    command = [sys.executable, "-m", "warpsph", "run", scene, "--set", "dim=3", "--set", f"n={n}",
               "--set", f"t_end={t_end}", "--outputs", "1", "--silent", "--overwrite",
               "--threads", str(threads), "--out", str(out)]
    if ranks > 1:
        command = [mpiexec, "-n", str(ranks), *command]
    subprocess.run(command, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    report = json.loads((out / "report.json").read_text())
    report["loadavg"] = os.getloadavg()[0]
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", default="sedov:46:0.0006,sedov:100:0.0002")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--out", type=Path, default=HERE / "RESULTS.md")
    args = parser.parse_args()
    cores = available_cores()
    k = args.ranks
    configs = [(1, cores), (k, max(1, cores // k)), (1, 1)]
    rows = []
    work = Path(tempfile.mkdtemp(prefix="warpsph-ranks-"))
    for case in args.case.split(","):
        scene, n, t_end = case.split(":")
        results = {c: [] for c in configs}
        for _ in range(args.repeat):  # A B C A B C
            for ranks, threads in configs:
                results[(ranks, threads)].append(run(scene, int(n), float(t_end), ranks, threads,
                                                     work / f"{scene}-{n}-{ranks}-{threads}"))
        base = statistics.median(r["seconds_per_step"] for r in results[(1, cores)])
        for (ranks, threads), reports in results.items():
            per_step = statistics.median(r["seconds_per_step"] for r in reports)
            last = reports[-1]
            comm = last.get("rank_communication_share")
            ghosts = last.get("rank_ghosts")
            owned = last.get("rank_particles")
            halo = (" / ".join(f"{g / o:.2f}" for g, o in zip(ghosts, owned)) if ghosts else "-")
            rows.append([f"{scene} 3-D, {last['n_particles']}", f"{ranks} x {threads}",
                         last["steps"], f"{1e3 * per_step:.0f}", f"{base / per_step:.2f}",
                         halo, " / ".join(f"{c:.1%}" for c in comm) if comm else "-",
                         last.get("redistributions", "-"),
                         " / ".join(f"{r['loadavg']:.1f}" for r in reports)])
    lines = ["## Strong scaling over MPI ranks (`ranks.py`)", "",
             f"Machine: {machine()}. Each configuration run {args.repeat} times, alternating; "
             "the median time per step. Ranks x threads: 1 x all cores is the single-process "
             "default; halo = ghosts / owned particles of each rank at the end; communication = "
             "each rank's share of its stepping time spent in the halo's exchanges, the "
             "report's allreduces and the redistributions' transfers (waiting for the other "
             "rank included).", ""]
    lines += table(["run", "ranks x threads", "steps", "ms / step", "speed vs 1 x all",
                    "halo (per rank)", "communication (per rank)", "redistributions",
                    "load (per repeat)"], rows)
    write_section(args.out, "ranks", lines)
    shutil.rmtree(work, ignore_errors=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
