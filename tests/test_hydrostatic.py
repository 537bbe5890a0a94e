"""Still water in a tank: hydrostatic pressure kept, no motion, free surface in place."""


def test_hydrostatic_tank(scene_run):
    report, _ = scene_run("hydrostatic", outputs=10)
    e = report["errors"]
    # pressure within 2 % of rho0 g (depth - z) deeper than 2h (measured 1.8 % at the floor,
    # 0.9 % on average: the SPH gradient of a linear field on this lattice is 0.3 % off and
    # the wall layers add the rest)
    assert e["pressure_rel_error_max"] <= 0.02
    # at rest: max |v| below 1e-2 sqrt(g depth) at the end and over the second half
    assert e["v_max_over_sqrt_g_depth"] < 1e-2
    assert e["v_max_late_over_sqrt_g_depth"] < 1e-2
    # the free surface within half a particle spacing of its height
    assert abs(e["surface_error_over_dx"]) < 0.5
    assert report["conservation"]["mass_rel_change"] == 0.0
