"""Where the density loop's time goes, against the C yardstick, on one thread.

Three Warp kernels over the same ``wp.HashGrid`` and particles as ``throughput.py`` (the C
problem: 3-D jittered lattice sorted by cell, h = 1.15 dx, cell = support = 2h):

- ``iterate``: the grid query alone (counts the candidates);
- ``c_arithmetic``: the C density loop's arithmetic (distance test, cubic spline sum);
- warpsph's density stage (adaptive h, dW/dh, div v, curl v, h_reach), as in throughput.py;

and the C density loop of ``shared/bench/sph_ref.c``, all in the same run (best of 5).

    python benchmarks/hashgrid_cost.py [--size 46]
"""

import argparse

import numpy as np
import warp as wp

from throughput import best_of, bench_setup, jittered_lattice, measure, run_c
from warpsph.config import Precision
from warpsph.ordering import cell_order


@wp.kernel(enable_backward=False)
def iterate(grid: wp.uint64, x: wp.array(dtype=wp.vec3), radius: float, out: wp.array(dtype=float)):
    i = wp.tid()
    count = float(0.0)
    for j in wp.hash_grid_query(grid, x[i], radius):
        count += 1.0
    out[i] = count


@wp.kernel(enable_backward=False)
def c_arithmetic(grid: wp.uint64, x: wp.array(dtype=wp.vec3), radius: float,
                 out: wp.array(dtype=float)):
    i = wp.tid()
    xi = x[i]
    total = float(0.0)
    radius2 = radius * radius
    inv_h = 2.0 / radius
    for j in wp.hash_grid_query(grid, xi, radius):
        d = xi - x[j]
        r2 = wp.dot(d, d)
        if r2 < radius2:
            q = wp.sqrt(r2) * inv_h
            a = wp.max(2.0 - q, 0.0)
            b = wp.max(1.0 - q, 0.0)
            total += 0.25 * a * a * a - b * b * b
    out[i] = total


def best_ms(kernel, n: int, args: list, repeat: int = 5) -> float:
    """Best of ``repeat`` launches after one that compiles and warms the caches."""
    wp.launch(kernel, n, args)
    return 1e3 * best_of(lambda: wp.launch(kernel, n, args), repeat)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=46, help="particles per side (N = n^3)")
    n1 = parser.parse_args().size
    wp.config.log_level = wp.LOG_WARNING
    x = jittered_lattice(n1)
    support = 2.0 * 1.15 / n1
    x = x[cell_order(x, np.arange(len(x)), support, [(0, len(x))])].astype(np.float32)
    n = len(x)
    points = wp.array(x, dtype=wp.vec3)
    dims = int(np.ceil(1.0 / support)) + 2
    grid = wp.HashGrid(dims, dims, dims)
    grid.build(points, support)
    out = wp.zeros(n, dtype=float)
    args = [grid.id, points, support, out]
    iterate_ms = best_ms(iterate, n, args)
    candidates = float(out.numpy().mean())
    arithmetic_ms = best_ms(c_arithmetic, n, args)
    ours_ms = measure(bench_setup(n1), Precision.FLOAT32, 5, 1)["density_ms"]
    c = run_c(n1)
    print(f"N = {n}, {candidates:.0f} candidates per particle, 1 thread, float32, best of 5")
    print(f"grid iteration alone        {iterate_ms:7.1f} ms")
    print(f"C arithmetic via the grid   {arithmetic_ms:7.1f} ms")
    print(f"warpsph density stage       {ours_ms:7.1f} ms")
    if c is not None:
        print(f"C density loop              {c['density_ms']:7.1f} ms")


if __name__ == "__main__":
    main()
