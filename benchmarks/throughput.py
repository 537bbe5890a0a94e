"""Throughput of the density and force kernels against the plain C loops of
``shared/bench/sph_ref.c`` on the same problem, time per step against N, memory per particle.

The problem is the C yardstick's: 3-D jittered lattice (jitter 0.2 sqrt(3) dx), cubic spline,
h = 1.15 dx (about 51 neighbours), Monaghan viscosity. Our density kernel adapts h (eta = 1.15,
one Newton pass here); the force kernel is the gas kernel with grad-h terms and energy equation.
Rates are pair interactions (r < support) per second on one thread; every figure is the best of
``--repeat`` launches (the C code reports its best of 5 the same way).

    python benchmarks/throughput.py [--sizes 28,46,74,100] [--repeat 5] [--out benchmarks/RESULTS.md]
"""


import argparse
import os
import platform
import re
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import warp as wp

from warpsph.config import Precision, SmoothingKind
from warpsph.scheme import GasPhysics, build_scheme
from warpsph.state import InitialConditions, Model, State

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


def measure(n1: int, precision: Precision, repeat: int, steps: int) -> dict:
    x = jittered_lattice(n1)
    n = len(x)
    dx = 1.0 / n1
    rng = np.random.default_rng(2)
    v = 0.01 * (rng.random((n, 3)) - 0.5)
    ic = InitialConditions(x=x, v=v, u=np.ones(n), m=np.full(n, 1.0 / n), h=np.full(n, 1.15 * dx))
    physics = GasPhysics(dim=3, gamma=1.4, smoothing=SmoothingKind.CUBIC_SPLINE, eta=1.15, alpha=1.0,
                         beta=2.0, balsara=False, cfl=0.3, force_factor=0.25, h_tolerance=1e-2,
                         h_max_iterations=30)
    model = Model(3, n, precision, "cpu")
    state = State.from_initial(model, ic)
    scheme = build_scheme(physics, model)
    grid, density, eos, forces = scheme.derivatives
    for stage in scheme.derivatives:  # compile and converge h once
        stage(state)
    build_s = best_of(lambda: grid(state), repeat)
    density_s = best_of(lambda: density(state), repeat)
    passes = float(state.h_iterations.numpy().mean())
    eos(state)
    force_s = best_of(lambda: forces(state), repeat)
    # pair counts: i with j inside i's support (density), pairs inside max support (force)
    counts = count_pairs(state, model, grid)
    # whole steps: drift, grid, density, EOS, forces, kick, drift, dt, finite-check and diagnostics
    integrator = scheme.integrator
    dt, _ = integrator.control(state)

    def one_step():
        integrator.step(state, dt, lambda: [s(state) for s in scheme.derivatives])
        integrator.control(state)
        for a in (state.x, state.v, state.u):
            np.isfinite(a.numpy().sum())

    step_s = best_of(one_step, steps)
    nbytes = sum(getattr(state, f).capacity for f in state.__dataclass_fields__)
    return {"n": n, "build_ms": 1e3 * build_s, "density_ms": 1e3 * density_s, "passes": passes,
            "density_rate": counts[0] * passes / density_s / 1e6, "force_ms": 1e3 * force_s,
            "force_rate": counts[1] / force_s / 1e6, "neighbours": counts[0] / n,
            "step_ms": 1e3 * step_s, "step_us_per_particle": 1e6 * step_s / n,
            "bytes_per_particle": nbytes / n}


_count_kernels = {}


def count_pairs(state: State, model: Model, grid) -> tuple[int, int]:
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
    wp.launch(_count_kernels[T], dim=model.n, inputs=[grid.grid.id, state.x, state.h, state.h_reach],
              outputs=[own, pair])
    return int(own.numpy().sum()), int(pair.numpy().sum())


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, Warp {wp.config.version}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="28,46,74,100", help="particles per side (N = n^3)")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--out", type=Path, default=HERE / "RESULTS.md")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    wp.init()
    sizes = [int(s) for s in args.sizes.split(",")]
    lines = [
        "# Benchmarks", "",
        f"Machine: {machine()}. One CPU thread (Warp runs a CPU launch on one thread).",
        f"Command: `python benchmarks/throughput.py --sizes {args.sizes} --repeat {args.repeat}`"
        f" ({time.strftime('%Y-%m-%d')}).", "",
        "Problem of `shared/bench/sph_ref.c`: 3-D jittered lattice, cubic spline, h = 1.15 dx, "
        "Monaghan viscosity. Rates in millions of pair interactions per second (best of "
        f"{args.repeat}); ratio = warpsph / C on the same N in the same run. The step is a full DKD "
        "step of the gas scheme (drift, grid build, density, EOS, forces, kick, drift) plus the time "
        "step, the finite check and no output.", "",
        "| N | precision | neighbours | grid ms | density ms | density Mpairs/s | / C | force ms | "
        "force Mpairs/s | / C | step ms | step us/particle | step / (density + force) | bytes/particle |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    c_rows = []
    for n1 in sizes:
        c = run_c(n1)
        c_rows.append((n1, c))
        for precision in (Precision.FLOAT32, Precision.FLOAT64):
            r = measure(n1, precision, args.repeat, args.steps)
            ratio_d = f"{r['density_rate'] / c['density_rate']:.2f}" if c else "-"
            ratio_f = f"{r['force_rate'] / c['force_rate']:.2f}" if c else "-"
            row = (f"| {r['n']} | {precision.value} | {r['neighbours']:.1f} | {r['build_ms']:.1f} | "
                   f"{r['density_ms']:.1f} | {r['density_rate']:.1f} | {ratio_d} | {r['force_ms']:.1f} | "
                   f"{r['force_rate']:.1f} | {ratio_f} | {r['step_ms']:.1f} | "
                   f"{r['step_us_per_particle']:.2f} | "
                   f"{r['step_ms'] / (r['density_ms'] + r['force_ms']):.2f} | {r['bytes_per_particle']:.0f} |")
            lines.append(row)
            print(row, flush=True)
    lines += ["", "C yardstick (float32, the same run):", "",
              "| N | neighbours | density ms | density Mpairs/s | force ms | force Mpairs/s |",
              "|---|---|---|---|---|---|"]
    for n1, c in c_rows:
        if c:
            lines.append(f"| {n1 ** 3} | {c['neighbours']:.1f} | {c['density_ms']:.1f} | "
                         f"{c['density_rate']:.1f} | {c['force_ms']:.1f} | {c['force_rate']:.1f} |")
    lines += ["", "CUDA: no GPU was lent to the session that produced these figures; the kernels are "
              "the same on CUDA (`--device cuda:0`) but have not been measured there.", ""]
    args.out.write_text("\n".join(lines))
    print(f"-> {args.out}")


if __name__ == "__main__":
    main()
