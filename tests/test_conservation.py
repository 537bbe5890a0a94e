"""Conservation of the ideal-gas scheme: momentum to round-off, energy to the leapfrog's dt^2."""

import numpy as np


def test_energy_error_is_time_integration_error_only(scene_run):
    """The energy equation is the exact counterpart of the momentum equation (Springel &
    Hernquist 2002), so the only energy error is the leapfrog's: halving dt must divide it by
    about 4 (second order; measured 3.5 and 3.8). An inconsistent du/dt leaves an O(1) part
    that does not shrink with dt."""
    errors = []
    for cfl in (0.3, 0.15, 0.075):
        report, _ = scene_run("sedov", ["dim=2", "n=32", "t_end=0.02", f"cfl={cfl}"],
                              precision="float64", outputs=1)
        errors.append(report["conservation"]["energy_rel_change"])
        assert report["conservation"]["momentum_rel_error_max"] < 1e-14
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.6), (errors, orders)


def test_mass_is_exact_and_total_energy_is_kinetic_plus_internal(scene_run):
    _, out = scene_run("sedov", ["dim=2", "n=32", "t_end=0.02", "cfl=0.3"], precision="float64",
                       outputs=1)
    rows = np.genfromtxt(out / "diagnostics.csv", delimiter=",", names=True, dtype=None,
                         encoding=None)
    assert np.all(rows["mass"] == rows["mass"][0])
    np.testing.assert_allclose(rows["total_energy"], rows["kinetic_energy"] + rows["internal_energy"],
                               rtol=1e-14)
    assert rows["kinetic_energy"][-1] > 0.2  # the blast did convert heat into motion
