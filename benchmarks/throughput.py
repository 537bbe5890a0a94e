"""Throughput of the neighbour kernels against the plain C loops of ``shared/bench/sph_ref.c``
on the same problem, over the hash grid and over the full Verlet list; 1 and 2 threads; the
whole step of a run; small-N overhead; memory order.

The problem is the C yardstick's: 3-D jittered lattice (jitter 0.2 sqrt(3) dx), cubic spline,
h = 1.15 dx (about 50 neighbours), Monaghan viscosity. Our density kernel adapts h (eta = 1.15,
one Newton pass here); the force kernel is the gas kernel with grad-h terms and energy equation.
Rates are pair interactions (r < support) per second; every figure is the best of ``--repeat``
launches (the C code reports its best of 5 the same way). Writes its section of
``benchmarks/RESULTS.md``.

    python benchmarks/throughput.py [--sizes 22,46,74,100] [--small 10,16,22] [--order-size 74]
                                    [--repeat 3] [--run-steps 20] [--out benchmarks/RESULTS.md]
"""


import argparse
import dataclasses
import re
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import warp as wp

from warpsph.config import NeighbourMode, Precision, RunOptions, SmoothingKind
from warpsph.launch import available_cores
from warpsph.ordering import cell_order
from warpsph.particles import InitialConditions, Model
from warpsph.runner import Simulation
from warpsph.scene import Scene, SceneSetup
from warpsph.schemes import build_scheme
from warpsph.schemes.gas import GasPhysics

from sections import machine, table, write_section

BENCH_SCENE = Scene("benchmark", "the C yardstick's particles", parameters=type(None),
                    setup=lambda params: None)

HERE = Path(__file__).resolve().parent
C_SOURCE_CANDIDATES = [HERE.parent / "shared" / "bench" / "sph_ref.c",
                       HERE.parent.parent / "shared" / "bench" / "sph_ref.c"]


def jittered_lattice(n1: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    dx = 1.0 / n1
    g = (np.arange(n1) + 0.5) * dx
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    return x + (rng.random(x.shape) - 0.5) * 0.2 * dx * np.sqrt(3.0)


def run_c(n1: int) -> dict | None:
    source = next((p for p in C_SOURCE_CANDIDATES if p.is_file()), None)
    if source is None:
        return None
    exe = Path(tempfile.gettempdir()) / "warpsph_sph_ref"
    if not exe.exists():
        subprocess.run(["gcc", "-O3", "-march=native", "-o", str(exe), str(source), "-lm"], check=True)
    out = subprocess.run([str(exe), str(n1)], capture_output=True, text=True, check=True).stdout
    m = re.search(r"mean_nb=([\d.]+) density: ([\d.]+) ms ([\d.]+) Mint/s \| force: ([\d.]+) ms ([\d.]+) Mint/s", out)
    nb, dms, drate, fms, frate = map(float, m.groups())
    return {"neighbours": nb, "density_ms": dms, "density_rate": drate, "force_ms": fms, "force_rate": frate}


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        wp.synchronize()
        times.append(time.perf_counter() - t0)
    return min(times)


MODES = (NeighbourMode.GRID, NeighbourMode.LIST)


def bench_setup(n1: int, shuffle: bool = False,
                mode: NeighbourMode = NeighbourMode.LIST) -> SceneSetup:
    """The C yardstick's particles (optionally in random memory order: a mixed flow), their
    neighbours over the grid or a list (the 3-D default)."""
    x = jittered_lattice(n1)
    n = len(x)
    dx = 1.0 / n1
    rng = np.random.default_rng(2)
    v = 0.01 * (rng.random((n, 3)) - 0.5)
    if shuffle:
        order = rng.permutation(n)
        x, v = x[order], v[order]
    ic = InitialConditions(x=x, v=v, u=np.ones(n), m=np.full(n, 1.0 / n), h=np.full(n, 1.15 * dx))
    physics = GasPhysics(dim=3, gamma=1.4, smoothing=SmoothingKind.CUBIC_SPLINE, eta=1.15,
                         alpha=1.0, beta=2.0, balsara=False, reconstruct=False, conduction=0.0,
                         cfl=0.3, force_factor=0.25, h_tolerance=1e-2, h_max_iterations=30,
                         neighbours=mode)
    return SceneSetup(ic, physics, t_end=1.0)


def measure(setup: SceneSetup, precision: Precision, repeat: int, threads: int = 1) -> dict:
    """Best-of-``repeat`` times of the neighbours' build (the grid's, or the list's), the
    density and force stages and a bare DKD step (no guard, diagnostics or output; a list
    built once serves it, as the lattice barely moves), on ``threads`` threads."""
    n = len(setup.initial.m)
    model = Model(3, n, precision, "cpu", threads=threads)
    scheme = build_scheme(setup.physics, model)
    state = scheme.allocate(setup.initial)
    grid, density, eos, forces = scheme.stages
    search = grid.search
    for _ in range(2):  # compile, converge h, and build the list over the converged h
        for stage in scheme.stages:
            stage(state)
        if search.mode == "list":
            search.reserve(int(search.struct.start.numpy()[-1]))
            search.invalidate()

    def build():
        search.invalidate()
        grid(state)

    build_s = best_of(build, repeat)
    density_s = best_of(lambda: density(state), repeat)
    passes = float(state.h_iterations.numpy().mean())
    eos(state)
    force_s = best_of(lambda: forces(state), repeat)
    counts = count_pairs(state, model, grid)
    dt = 0.1 * float(setup.initial.h[0])  # a tenth of the Courant step: the lattice stays
    scheme.leapfrog.dt.assign(np.array([dt, dt / 2, 0.0]))
    step_s = best_of(lambda: scheme.step(state), repeat)
    nbytes = scheme.bytes_per_particle() * n
    nbytes += sum(b.capacity for b in density.reach_buffers)
    nbytes += search.nbytes() if search.mode == "list" else search.grid.nbytes(n)
    entries = float(search.struct.count.numpy().sum()) / n if search.mode == "list" else 0.0
    return {"n": n, "threads": threads, "mode": search.mode, "entries": entries,
            "build_ms": 1e3 * build_s, "density_ms": 1e3 * density_s,
            "passes": passes, "density_rate": counts[0] * passes / density_s / 1e6,
            "force_ms": 1e3 * force_s, "force_rate": counts[1] / force_s / 1e6,
            "neighbours": counts[0] / n, "step_ms": 1e3 * step_s,
            "step_us_per_particle": 1e6 * step_s / n, "bytes_per_particle": nbytes / n}


def measure_run(n1: int, precision: Precision, threads: int, steps: int,
                mode: NeighbourMode) -> dict:
    """Seconds per step of a real run (Simulation.run: guard, diagnostics, sorting every 10
    steps, one output at the end) against the time its density and force stages took in the
    same steps (the free cube expands, so its neighbour loops get dearer as it runs)."""
    setup = bench_setup(n1, mode=mode)
    options = RunOptions(precision=precision, outputs=1, quiet=True, threads=threads)
    with tempfile.TemporaryDirectory() as tmp:
        probe = Simulation(BENCH_SCENE, None, setup, options, Path(tmp) / "probe")
        probe.compile()
        probe.scheme.start(probe.particles)
        probe.report.set_clock(0.0, setup.t_end)
        dt = probe.summarize().dt_next
        sim = Simulation(BENCH_SCENE, None, dataclasses.replace(setup, t_end=steps * dt * 0.999),
                         options, Path(tmp) / "run")
        sim.graph = None  # every step eager (not replayed from a graph): the timers see them
        spent = {"density": [], "forces": []}
        sim.scheme.stages = tuple(Timed(stage, spent[stage.name]) if stage.name in spent else stage
                                  for stage in sim.scheme.stages)
        report = sim.run().report
    # the first call of each is the set-up evaluation, outside the stepping time
    loops_s = sum(spent["density"][1:]) + sum(spent["forces"][1:])
    return {"n": len(setup.initial.m), "threads": threads, "steps": report["steps"],
            "builds": sim.scheme.neighbours.builds,
            "step_ms": 1e3 * report["seconds_per_step"],
            "loops_ms": 1e3 * loops_s / report["steps"]}


class Timed:
    """A stage that appends the duration of each call to ``spent``."""

    def __init__(self, stage, spent: list):
        self.stage, self.spent = stage, spent

    def __getattr__(self, name):
        return getattr(self.stage, name)

    def __call__(self, state) -> None:
        t0 = time.perf_counter()
        self.stage(state)
        self.spent.append(time.perf_counter() - t0)


_count_kernels = {}


def count_pairs(state, model: Model, grid) -> tuple[int, int]:
    T, V = model.scalar, model.vector
    if T not in _count_kernels:
        @wp.kernel(module="unique", enable_backward=False)
        def count(grid_id: wp.uint64, x: wp.array(dtype=V), h: wp.array(dtype=T),
                  reach: wp.array(dtype=T), own: wp.array(dtype=wp.int32), pair: wp.array(dtype=wp.int32)):
            i = wp.tid()
            a = int(0)
            b = int(0)
            for j in wp.hash_grid_query(grid_id, x[i], T(2.0) * reach[i]):
                r = wp.length(x[i] - x[j])
                if r < T(2.0) * h[i]:
                    a += 1
                if r > T(0.0) and r < T(2.0) * wp.max(h[i], h[j]):
                    b += 1
            own[i] = a
            pair[i] = b
        _count_kernels[T] = count
    own = wp.zeros(model.n, dtype=wp.int32)
    pair = wp.zeros(model.n, dtype=wp.int32)
    grid.search.grid.build(state.x)  # (a list mode builds no hash grid)
    wp.launch(_count_kernels[T], dim=model.n, inputs=[grid.search.grid.id, state.x, state.h, state.h_reach],
              outputs=[own, pair])
    return int(own.numpy().sum()), int(pair.numpy().sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="22,46,74,100", help="particles per side (N = n^3)")
    parser.add_argument("--small", default="10,16,22", help="sizes of the per-step overhead table")
    parser.add_argument("--order-size", type=int, default=74, help="size of the particle-order table")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--run-steps", type=int, default=20)
    parser.add_argument("--out", type=Path, default=HERE / "RESULTS.md")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    wp.init()
    sizes = [int(s) for s in args.sizes.split(",")]
    threads = [1, 2] if available_cores() >= 2 else [1]
    command = (f"python benchmarks/throughput.py --sizes {args.sizes} --small {args.small} "
               f"--order-size {args.order_size} --repeat {args.repeat} --run-steps {args.run_steps}")
    lines = ["## Gas SPH in 3-D: kernels against C, threads, memory (`throughput.py`)", "",
             f"Machine: {machine()}.", f"Command: `{command}` "
             f"({time.strftime('%Y-%m-%d')}); about 15 minutes.", "",
             "Problem of `shared/bench/sph_ref.c`: 3-D jittered lattice, cubic spline, h = 1.15 dx "
             "(about 50 neighbours), Monaghan viscosity. Our density stage adapts h (one Newton "
             "pass here) and also computes dW/dh, Omega and h_reach (not div v and curl v: "
             "the viscosity here has no Balsara switch, and nothing else reads them); our "
             "force stage has the "
             "grad-h terms (two kernel gradients per pair), the energy equation and the signal "
             "velocity. Rates: pair interactions (r < support) per second; every time is the best "
             f"of {args.repeat}; ratios are taken in the same run. The machine is shared: "
             "figures carry about +-20 %.", ""]

    print("kernels against C, per core", flush=True)
    rows, c_rows, by_key = [], [], {}
    for n1 in sizes:
        c = run_c(n1)
        if c:
            c_rows.append([n1**3, f"{c['neighbours']:.1f}", f"{c['density_ms']:.1f}",
                           f"{c['density_rate']:.1f}", f"{c['force_ms']:.1f}", f"{c['force_rate']:.1f}"])
        for precision in (Precision.FLOAT32, Precision.FLOAT64):
            for mode in MODES:
                for t in threads:
                    r = measure(bench_setup(n1, mode=mode), precision, args.repeat, threads=t)
                    by_key[(n1, precision, mode, t)] = r
                    if t == 1:
                        ratio_d = f"{r['density_rate'] / c['density_rate']:.2f}" if c else "-"
                        ratio_f = f"{r['force_rate'] / c['force_rate']:.2f}" if c else "-"
                        rows.append([r["n"], precision.value, mode.value,
                                     f"{r['neighbours']:.1f}", f"{r['density_ms']:.1f}",
                                     f"{r['density_rate']:.1f}", ratio_d, f"{r['force_ms']:.1f}",
                                     f"{r['force_rate']:.1f}", ratio_f])
                        print(rows[-1], flush=True)
    lines += ["### Neighbour kernels per core, against the C loops (1 thread)", "",
              "grid: the hash grid's query (every particle in the cells about i, ~330 candidates "
              "for ~50 neighbours); list: the full Verlet list (warpsph.kernels.loop, \"full\": "
              "each row the particles within (2 + skin/2) max(h, h_reach) + skin/2 h_min, "
              "skin 0.4).", ""]
    lines += table(["N", "precision", "search", "neighbours", "density ms",
                    "density Mpairs/s", "/ C", "force ms", "force Mpairs/s", "/ C"], rows)
    lines += ["", "C yardstick (`gcc -O3 -march=native`, float32, cell list sorted by cell, the "
              "same run):", ""]
    lines += table(["N", "neighbours", "density ms", "density Mpairs/s", "force ms",
                    "force Mpairs/s"], c_rows)

    rows = []
    for (n1, precision, mode, t), r in by_key.items():
        one = by_key[(n1, precision, mode, 1)]
        rows.append([r["n"], precision.value, mode.value, t, f"{r['build_ms']:.1f}",
                     f"{r['entries']:.1f}" if r["entries"] else "-", f"{r['density_ms']:.1f}",
                     f"{r['force_ms']:.1f}", f"{r['step_ms']:.1f}",
                     f"{one['step_ms'] / r['step_ms']:.2f}", f"{r['step_us_per_particle']:.2f}",
                     f"{r['step_ms'] / (r['density_ms'] + r['force_ms']):.2f}",
                     f"{r['bytes_per_particle']:.0f}"])
    lines += ["", "### Threads, linear cost, memory", "",
              "Step: a bare DKD step (drift, the grid's build or the list's check, density, EOS, "
              "forces, kick, drift; the lattice barely moves, so a list built once serves every "
              "step: where particles move a skin's half a step, add the build). Build: the "
              "grid's, or the list's (its cells and rows, no hash grid). Speed-up: the same step "
              "on 1 thread over this one. Bytes: the fields, the h_reach buffers and the grid's "
              "or the list's own arrays (rows with room for an eighth more plus 4, and the "
              "capacity 1.1 times the rooms). Results on 1 and 2 threads are bit-identical "
              "(tests/test_threads.py).", ""]
    lines += table(["N", "precision", "search", "threads", "build ms", "list entries",
                    "density ms", "force ms", "step ms", "speed-up", "us per particle-step",
                    "step / (density + force)", "bytes/particle"], rows)

    print("whole runs", flush=True)
    rows = []
    for mode in MODES:
        for t in threads:
            r = measure_run(46, Precision.FLOAT32, t, args.run_steps, mode)
            rows.append([r["n"], "float32", mode.value, t, r["steps"],
                         r["builds"] if mode == NeighbourMode.LIST else "-",
                         f"{r['step_ms']:.1f}", f"{r['loops_ms']:.1f}",
                         f"{r['step_ms'] / r['loops_ms']:.2f}"])
            print(rows[-1], flush=True)
    lines += ["", "### Whole step of a run", "",
              "`Simulation.run` on the same particles, every step eager (not replayed from a "
              "graph, so that the stages' timers see them): time-step control, the finite / h / "
              "domain "
              "guard, diagnostics every step, sorting by cell every 10 steps, one output (VTK + "
              "HDF5) at the end; against the time its density and force stages took in those "
              "steps (including the refresh at the output). List builds: the run's, with the "
              "one at its start (the free cube expands: h grows past the rows' reach).", ""]
    lines += table(["N", "precision", "search", "threads", "steps", "list builds",
                    "ms per step", "density + force ms per step", "ratio"], rows)

    print("small N", flush=True)
    rows = []
    for n1 in (int(s) for s in args.small.split(",")):
        for mode in MODES:
            for t in threads:
                r = measure(bench_setup(n1, mode=mode), Precision.FLOAT32, max(args.repeat, 10),
                            threads=t)
                overhead = r["step_ms"] - r["density_ms"] - r["force_ms"]
                rows.append([r["n"], mode.value, t, f"{r['step_ms']:.2f}",
                             f"{r['density_ms']:.2f}", f"{r['force_ms']:.2f}", f"{overhead:.2f}",
                             f"{r['step_us_per_particle']:.2f}"])
                print(rows[-1], flush=True)
    lines += ["", "### Small N: per-step overhead (float32)", "",
              "Overhead = bare step - density - force: the grid build (or the list's check), "
              "the EOS and the leapfrog's four streaming launches (drift, predict, kick, "
              "drift).", ""]
    lines += table(["N", "search", "threads", "step ms", "density ms", "force ms",
                    "overhead ms", "us per particle-step"], rows)

    print("particle order", flush=True)
    rows = []
    for label, shuffle in (("random (a mixed flow)", True), ("lattice order", False)):
        r = measure(bench_setup(args.order_size, shuffle), Precision.FLOAT32, args.repeat)
        rows.append([r["n"], label, f"{r['density_ms']:.1f}", f"{r['force_ms']:.1f}"])
        print(rows[-1], flush=True)
    setup = bench_setup(args.order_size, shuffle=True)
    ic = setup.initial
    order = cell_order(ic.x, np.arange(len(ic.m)), 2.0 * float(np.median(ic.h)), [(0, len(ic.m))])
    sorted_setup = dataclasses.replace(setup, initial=dataclasses.replace(ic, x=ic.x[order],
                                                                          v=ic.v[order]))
    r = measure(sorted_setup, Precision.FLOAT32, args.repeat)
    rows.append([r["n"], "sorted by cell (warpsph.ordering.cell_order)",
                 f"{r['density_ms']:.1f}", f"{r['force_ms']:.1f}"])
    print(rows[-1], flush=True)
    lines += ["", "### Particle order in memory (float32, 1 thread)", "",
              "Over the list (the 3-D default). Runs sort their particles by grid cell every "
              "10 steps and at every output.", ""]
    lines += table(["N", "memory order", "density ms", "force ms"], rows)

    lines += ["", "CUDA: no GPU was lent to the session that produced these figures; the kernels "
              "are the same on CUDA (`--device cuda:0`) but have not been measured there.", ""]
    write_section(args.out, "throughput", lines)
    print(f"-> {args.out}")


if __name__ == "__main__":
    main()
