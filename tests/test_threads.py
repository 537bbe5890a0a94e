"""Launches split over CPU threads: every particle's result is independent of the split, so a
run on 2 threads is bit-identical to the same run on 1 (issue 7)."""

import numpy as np
import pytest

from warpsph.config import Precision, RunOptions, apply_overrides
from warpsph.io.snapshot import read_snapshot
from warpsph.launch import MIN_CHUNK, STREAMING_CHUNK, chunks
from warpsph.particles import Model
from warpsph.runner import run_scene
from warpsph.scene import load_scene

from .device import DEVICE


def test_chunks_cover_the_range_once():
    for start, stop, parts in ((0, 10, 3), (5, 6, 4), (100, 10_000, 7), (0, 8, 8)):
        ranges = chunks(start, stop, parts)
        covered = np.concatenate([np.arange(o, o + n) for o, n in ranges])
        assert np.array_equal(covered, np.arange(start, stop))
        sizes = [n for _, n in ranges]
        assert max(sizes) - min(sizes) <= 1 and len(ranges) == min(parts, stop - start)


def final_snapshot(out, scene_name, sets, **options):
    """Run a scene into ``out`` with these run options: its report and its last snapshot."""
    scene = load_scene(scene_name)
    options = RunOptions(device=DEVICE, quiet=True, **options)
    result = run_scene(scene, apply_overrides(scene.defaults(), sets), options, out)
    assert result.ok, result.status
    return result.report, read_snapshot(out / "snapshots" / f"snapshot_{options.outputs:05d}.h5")[1]


@pytest.mark.skipif(DEVICE != "cpu", reason="launches split over CPU threads only")
@pytest.mark.parametrize("scene_name,sets,precision", [
    # adaptive h (the per-thread h_reach buffers), energy equation: 2500 particles
    ("sedov", ["dim=2", "n=50", "t_end=0.02"], Precision.FLOAT32),
    # the pair's mean kernel: one more pass over the final h
    ("sedov", ["dim=2", "n=50", "t_end=0.02", "formulation=kernel_average"], Precision.FLOAT64),
    # walls, continuity with diffusion, gravity: 5000 fluid + 1518 wall particles
    ("dam-break", ["t_end=0.05"], Precision.FLOAT64),
    # the incompressible solver: iterations replayed as thread graphs, the pair table
    ("dam-break", ["t_end=0.05", "solver=dfsph"], Precision.FLOAT32),
])
def test_two_threads_are_bit_identical_to_one(tmp_path, scene_name, sets, precision):
    runs = [final_snapshot(tmp_path / f"threads-{k}", scene_name, sets, precision=precision,
                           outputs=1, threads=k) for k in (1, 2)]
    assert [report["threads"] for report, _ in runs] == [1, 2]
    (_, one), (_, two) = runs
    for group in one:
        if group.startswith("PartType"):
            n = len(one[group]["ParticleIDs"])
            assert n >= 2 * MIN_CHUNK or group != "PartType0"  # the fluid launch was split
            for name, values in one[group].items():
                assert np.array_equal(values, two[group][name]), (group, name)


@pytest.mark.skipif(DEVICE != "cpu", reason="graphs per CPU thread")
@pytest.mark.parametrize("scene_name,sets", [
    ("sedov", ["dim=2", "n=50", "t_end=0.02"]),  # a full list, per-thread h_reach buffers
    ("dam-break", ["t_end=0.05"]),  # a half list, slabs of two colours
])
def test_steps_replayed_from_graphs_are_bit_identical_to_eager_steps(tmp_path, scene_name,
                                                                      sets):
    """On the CPU a step over a Verlet list is recorded once as one graph per thread and
    replayed (warpsph.thread_graphs), and so is a step that rebuilds the list while the
    build's key stays the same; the same run stepped eagerly, every launch from Python, ends in
    the same state bit for bit."""
    from warpsph.io.outdir import prepare_output_dir
    from warpsph.runner import Simulation

    scene = load_scene(scene_name)
    params = apply_overrides(scene.defaults(), sets)
    finals, replays = [], []
    for graphs in (True, False):
        out = tmp_path / f"graphs-{graphs}"
        options = RunOptions(device=DEVICE, quiet=True, outputs=1, threads=2)
        sim = Simulation(scene, params, scene.build(params), options,
                         prepare_output_dir(out, overwrite=False))
        if graphs:
            step_graph, neighbours = sim.graph, sim.scheme.neighbours
            launch, built = step_graph.launch, neighbours.built
            replayed, rebuilt = [], []
            step_graph.launch = lambda: (replayed.append(not neighbours.stale), launch())
            neighbours.built = lambda: (rebuilt.append(1), built())
        else:
            sim.graph = None
        assert sim.run().ok
        if graphs:
            replays = replayed
        finals.append(read_snapshot(out / "snapshots" / "snapshot_00001.h5")[1])
    assert sum(replays) > len(replays) // 2  # most steps were replays
    assert len(rebuilt) > 0  # and some builds
    graphed, eager = finals
    for group in eager:
        if group.startswith("PartType"):
            for name, values in eager[group].items():
                assert np.array_equal(values, graphed[group][name]), (group, name)


@pytest.mark.parametrize("scene_name,sets", [("sedov", ["dim=2", "n=20", "t_end=0.005"]),
                                             ("dam-break", ["dx=0.1", "t_end=0.02"])])
def test_a_build_is_replayed_only_where_its_key_says_it_would_launch_the_same(
        tmp_path, scene_name, sets):
    """A recorded build replays while NeighbourSearch.build_key stays the same: the key moves
    with the bins' cells (particles that left their box), the grid's cell, the capacity and the
    struct, and there is none before a list has counted its rows."""
    from warpsph.io.outdir import prepare_output_dir
    from warpsph.runner import Simulation

    scene = load_scene(scene_name)
    params = apply_overrides(scene.defaults(), sets)
    sim = Simulation(scene, params, scene.build(params),
                     RunOptions(device=DEVICE, quiet=True, outputs=1),
                     prepare_output_dir(tmp_path / "run", overwrite=False))
    nb, p = sim.scheme.neighbours, sim.particles
    assert nb.build_key(p) is None  # not built yet
    assert sim.run().ok
    grid = nb.grid
    key = nb.build_key(p)
    assert key is not None and nb.build_key(p) == key
    lower, upper, cell, grid_id = grid.lower.copy(), grid.upper.copy(), grid.cell, grid.id
    shift = np.array([4 * cell, 0.0, 0.0])  # past the bins' margin of two cells, same grid
    grid.configure(cell, lower + shift, upper + shift)
    assert grid.id == grid_id and nb.build_key(p) != key
    grid.configure(cell, lower, upper)
    assert nb.build_key(p) == key  # a pure function of the state
    grid.configure(1.5 * cell, lower, upper)  # another cell
    assert nb.build_key(p) != key
    grid.configure(cell, lower, upper)
    assert nb.build_key(p) == key
    nb._replace(capacity=nb.struct.capacity)  # a new struct
    assert nb.build_key(p) != key


def test_a_run_builds_each_module_for_its_launches_block_size_only(tmp_path):
    """``Simulation.compile`` loads every module for the block size the run's launches use (1
    on the CPU, Warp's default there; the module's default on CUDA): a load for the module's
    default of 256 on the CPU built every module a second time, for nothing."""
    import warp as wp

    from warpsph.io.outdir import prepare_output_dir
    from warpsph.runner import Simulation

    scene = load_scene("dam-break")
    params = apply_overrides(scene.defaults(), ["dx=0.1", "t_end=0.01"])
    options = RunOptions(device=DEVICE, quiet=True, outputs=1)
    sim = Simulation(scene, params, scene.build(params), options,
                     prepare_output_dir(tmp_path / "run", overwrite=False))
    assert sim.run().ok
    device = wp.get_device(DEVICE)
    kernels = sim.scheme.kernels + sim.report.kernels + sim.order.kernels
    for module in {k.module.name: k.module for k in kernels}.values():
        # Warp keys a module's builds by (device context, block size)
        sizes = {size for context, size in module.execs if context == device.context}
        assert sizes == {1 if device.is_cpu else module.options["block_dim"]}, module.name


@pytest.mark.skipif(DEVICE != "cpu", reason="launches split over CPU threads only")
def test_one_dimensional_pair_loops_are_not_split_at_a_few_thousand_particles():
    """A 1-D particle has ~5 neighbours: handing 3000 of them to a second thread cost more than
    it saved (Sod at 2834 particles: 1.5x slower on 2 threads), while 2-D and 3-D split."""
    models = {dim: Model(dim=dim, n=3000, precision=Precision.FLOAT32, device=DEVICE, threads=2)
              for dim in (1, 2, 3)}
    assert [models[dim].launch.workers(3000) for dim in (1, 2, 3)] == [1, 2, 2]
    assert models[1].launch.workers(2 * STREAMING_CHUNK) == 2
