"""The step stays on the device (issue 15): the step report against NumPy, its independence of
the threads, the sort by cell on the device against the host's, and a count of the copies
between host and device during the steps of a run."""

import numpy as np
import pytest
import warp as wp

from warpsph.config import NeighbourMode, Precision, RunOptions, apply_overrides
from warpsph.kernels.reduce import Report
from warpsph.ordering import MemoryOrder, cell_order
from warpsph.particles import InitialConditions, Model
from warpsph.probes import FastestSpeed, Highest
from warpsph.runner import Simulation, run_scene
from warpsph.scene import load_scene
from warpsph.step_report import StepReport

from .device import DEVICE
from .kernels import reference
from .kernels.test_density import disordered_particles, physics
from .kernels.test_water import water_state


def gas_particles(n, threads=1, seed=4):
    x, v, m, h = disordered_particles(n, 3, seed)
    rng = np.random.default_rng(seed)
    ph = physics(3, cfl=0.3, force_factor=0.25)
    scheme = ph.scheme(Model(3, n, Precision.FLOAT64, DEVICE, threads=threads))
    p = scheme.allocate(InitialConditions(x, v, m, h, u=rng.uniform(0.5, 2.0, n)))
    fields = dict(rho=rng.uniform(0.5, 2.0, n), pressure=rng.uniform(0.1, 1.0, n),
                  v_signal=rng.uniform(1.0, 3.0, n), accel=rng.normal(size=(n, 3)) * 50)
    for name, values in fields.items():
        getattr(p, name).assign(values)
    return scheme, p, dict(x=x, v=v, m=m, h=h, u=p.u.numpy().copy(), **fields)


def summarize(scheme, p, probes=(), t=0.0, t_out=1e300):
    report = StepReport(scheme, probes)
    report.set_clock(t, t_out)
    report.reduce(p)
    return report, report.read()


def test_gas_report_matches_numpy():
    scheme, p, f = gas_particles(3000)
    probes = (Highest("top", axis=2, offset=0.5), FastestSpeed("fastest"),
              Highest("low_front", axis=0, below_axis=1, below=0.0, empty=-7.0))
    _, s = summarize(scheme, p, probes)
    m, v, x = f["m"], f["v"], f["x"]
    np.testing.assert_allclose(s.mass, m.sum(), rtol=1e-14)
    np.testing.assert_allclose(s.momentum, m @ v, rtol=1e-12, atol=1e-14 * (m @ np.abs(v)).max())
    np.testing.assert_allclose(s.momentum_abs_sum, m @ np.linalg.norm(v, axis=1), rtol=1e-13)
    np.testing.assert_allclose(s.kinetic_energy, 0.5 * m @ np.sum(v * v, axis=1), rtol=1e-13)
    np.testing.assert_allclose(s.internal_energy, m @ f["u"], rtol=1e-13)
    assert s.potential_energy == 0.0
    assert (s.rho_min, s.rho_max) == (f["rho"].min(), f["rho"].max())
    assert (s.h_min, s.h_max) == (f["h"].min(), f["h"].max())
    np.testing.assert_allclose(s.h_mean, f["h"].mean(), rtol=1e-13)
    assert s.u_min == f["u"].min() and s.finite and not s.newton_failed
    np.testing.assert_array_equal(s.lower, x.min(axis=0))
    np.testing.assert_array_equal(s.all_upper, x.max(axis=0))
    assert s.probes["top"] == x[:, 2].max() + 0.5
    assert s.probes["fastest"] == np.linalg.norm(v, axis=1).max()
    assert s.probes["low_front"] == x[x[:, 1] < 0, 0].max()
    # dt: the smallest of cfl min h / v_sig and force_factor sqrt(min h / |a|), as the host had it
    a = np.linalg.norm(f["accel"], axis=1)
    candidates = {"cfl": 0.3 * np.min(f["h"] / f["v_signal"]),
                  "force": 0.25 * np.min(np.sqrt(f["h"] / a))}
    limiter = min(candidates, key=candidates.get)
    assert (s.dt_next, s.limiter_next) == (candidates[limiter], limiter)
    assert s.t_next == s.dt_next and not s.landing


def test_nothing_found_below_a_plane_reads_empty_and_nan_is_caught():
    scheme, p, f = gas_particles(500)
    _, s = summarize(scheme, p, (Highest("none", axis=0, below_axis=1, below=-10.0, empty=-7.0),))
    assert s.probes["none"] == -7.0
    pressure = f["pressure"].copy()
    pressure[123] = np.nan
    p.pressure.assign(pressure)
    assert not summarize(scheme, p)[1].finite


def test_water_report_energies_criteria_and_walls():
    model, scheme, p, ic = water_state(2, seed=9, alpha=0.3)
    n = model.n_fluid
    rng = np.random.default_rng(1)
    accel = np.zeros((model.n, 3))
    accel[:n, :2] = rng.normal(size=(n, 2)) * 30
    p.accel.assign(accel)
    _, s = summarize(scheme, p)
    view = scheme.host(p)
    internal, potential = reference.tait_energies(
        view["m"][:n].astype(float), view["rho"][:n].astype(float), view["x"][:n].astype(float),
        scheme.physics.rho0, scheme.physics.tait_b, np.array(scheme.physics.gravity))
    np.testing.assert_allclose([s.internal_energy, s.potential_energy], [internal, potential],
                               rtol=1e-11)
    np.testing.assert_array_equal(s.all_lower, ic.x.min(axis=0))  # the walls' box
    np.testing.assert_array_equal(s.lower, ic.x[:n].min(axis=0))  # the fluid's
    h, c0 = scheme.h, scheme.physics.c0
    speed = np.linalg.norm(ic.v[:n], axis=1).max()
    a = np.linalg.norm(accel[:n], axis=1)
    nu = 0.3 * h * c0 / (2 * 4)
    candidates = {"cfl": 0.25 * h / (c0 + speed), "force": 0.25 * np.min(np.sqrt(h / a)),
                  "viscous": 0.125 * h * h / nu}
    limiter = min(candidates, key=candidates.get)
    assert s.limiter_next == limiter and s.dt_next == pytest.approx(candidates[limiter], rel=1e-15)


@pytest.mark.skipif(DEVICE != "cpu", reason="launches split over CPU threads only")
def test_the_report_is_the_same_on_one_and_two_threads():
    records = []
    for threads in (1, 2):
        scheme, p, _ = gas_particles(6000, threads=threads)
        report, _ = summarize(scheme, p)
        assert scheme.model.launch.workers(report.blocks, 1024) == threads
        records.append(report.record.numpy().tobytes())
    assert records[0] == records[1]


@pytest.mark.parametrize("mode", ["grid", "list"])
def test_sort_on_the_device_is_the_hosts_canonical_order(mode):
    """Cells counted x fastest, or x slowest for a half list's scheme (its passes visit the
    rows in bands along x)."""
    model, scheme, p, ic = water_state(3, seed=11, neighbours=NeighbourMode(mode))
    rng = np.random.default_rng(2)
    order = rng.permutation(model.n_fluid)  # a scrambled memory order of the fluid
    scheme.permute(p, np.concatenate([order, np.arange(model.n_fluid, model.n)]))
    x, ids = p.x.numpy().copy(), p.id.numpy().copy()
    sorter = MemoryOrder(scheme, 0.13, every=1)
    assert sorter.x_slowest == (mode == "list")
    expected = ids[cell_order(x, ids, 0.13, [(0, model.n_fluid), (model.n_fluid, model.n)],
                              x_slowest=sorter.x_slowest)]
    sorter.sort(p, x.min(axis=0), x.max(axis=0))
    np.testing.assert_array_equal(p.id.numpy(), expected)
    by_id = np.argsort(p.id.numpy())
    np.testing.assert_array_equal(p.x.numpy()[by_id], x[np.argsort(ids)])  # fields move along


def nbytes(array) -> int:
    return array.size * wp.types.type_size_in_bytes(array.dtype)


class Transfers:
    """Counts reads of device arrays to the host (``.numpy()``) and writes from it
    (``assign``), with their sizes."""

    def __init__(self, monkeypatch):
        self.log, self.on = [], False
        numpy, assign = wp.array.numpy, wp.array.assign

        def counted_numpy(array):
            if self.on:
                self.log.append(("read", nbytes(array)))
            return numpy(array)

        def counted_assign(array, values):
            if self.on:
                self.log.append(("write", nbytes(array)))
            return assign(array, values)

        monkeypatch.setattr(wp.array, "numpy", counted_numpy)
        monkeypatch.setattr(wp.array, "assign", counted_assign)


@pytest.mark.parametrize("scene,sets", [("shock-tube", ["n_left=100", "t_end=0.05"]),
                                        ("dam-break", ["dx=0.1", "t_end=0.05"])])
def test_one_small_read_per_step_between_outputs(tmp_path, monkeypatch, scene, sets):
    """Between two outputs every step reads exactly one record of the step report back and
    writes nothing to the device (on the CPU, through a view of the record's memory made once:
    no ``.numpy()`` at all)."""
    transfers = Transfers(monkeypatch)
    steps = []
    write_output = Simulation.write_output
    record = Simulation.record
    read = StepReport.read
    decoded = []

    def counted_read(report):
        if transfers.on:
            decoded.append(1)
        return read(report)

    monkeypatch.setattr(StepReport, "read", counted_read)

    def output(sim, index):
        transfers.on = False
        write_output(sim, index)
        transfers.on = index == 1  # count from output 1 to output 2

    def counted_record(sim, summary, step, dt, limiter, output):
        record(sim, summary, step, dt, limiter, output)
        if transfers.on:
            steps.append(step)

    monkeypatch.setattr(Simulation, "write_output", output)
    monkeypatch.setattr(Simulation, "record", counted_record)
    s = load_scene(scene)
    result = run_scene(s, apply_overrides(s.defaults(), sets),
                       RunOptions(device=DEVICE, outputs=3, quiet=True), tmp_path / "run")
    assert result.ok and len(steps) >= 10
    reads = [size for kind, size in transfers.log if kind == "read"]
    writes = [size for kind, size in transfers.log if kind == "write"]
    # every step one record (its bytes); the output step also its refreshed record and one
    # clock write (one float64)
    record_bytes = wp.types.type_size_in_bytes(Report)
    assert len(decoded) == len(steps) + 1
    copies = 0 if wp.get_device(DEVICE).is_cpu else len(decoded)
    assert len(reads) == copies and set(reads) <= {record_bytes}, transfers.log[:20]
    assert record_bytes < 1024 and writes in ([], [8])
