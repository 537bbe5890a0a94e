"""Reference solutions against published values."""

import numpy as np
import pytest

from warpsph.exact.riemann import GasState, RiemannSolution
from warpsph.exact.sedov import SedovSolution


def test_sod_star_state():
    """Sod (1978) problem, values of Toro (2009) table 4.3 / shared/reference."""
    sol = RiemannSolution(GasState(1.0, 0.0, 1.0), GasState(0.125, 0.0, 0.1), 1.4)
    assert sol.star.p == pytest.approx(0.303130, abs=1e-6)
    assert sol.star.u == pytest.approx(0.927453, abs=1e-6)
    assert sol.star.rho_left == pytest.approx(0.426319, abs=1e-6)
    assert sol.star.rho_right == pytest.approx(0.265574, abs=1e-6)
    assert sol.wave_speeds()["right_head"] == pytest.approx(1.752156, abs=1e-6)


@pytest.mark.parametrize("left,right,p_star,u_star,digit", [
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.00189, 0.0, 1e-5),  # Toro test 2, two rarefactions
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 460.894, 19.5975, 1e-3),  # Toro test 3
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 1691.64, 8.68975, 1e-2),  # test 5
])
def test_toro_star_states(left, right, p_star, u_star, digit):
    """Toro (2009) table 4.2, to one unit of the last digit printed there."""
    sol = RiemannSolution(GasState(*left), GasState(*right), 1.4)
    assert sol.star.p == pytest.approx(p_star, abs=digit)
    assert sol.star.u == pytest.approx(u_star, abs=1e-4)


def test_riemann_sample_is_continuous_through_the_rarefaction():
    sol = RiemannSolution(GasState(1.0, 0.0, 1.0), GasState(0.125, 0.0, 0.1), 1.4)
    w = sol.wave_speeds()
    x = np.linspace(w["left_head"] * 0.2 - 1e-9, w["left_tail"] * 0.2 + 1e-9, 2001)
    rho, u, p = sol.sample(x, 0.2)
    assert rho[0] == pytest.approx(1.0, abs=1e-6) and rho[-1] == pytest.approx(0.426319, abs=1e-5)
    assert np.all(np.diff(rho) < 0) and np.all(np.diff(u) > 0)
    # isentropic fan: p / rho^gamma constant
    np.testing.assert_allclose(p / rho**1.4, 1.0, rtol=1e-10)


@pytest.mark.parametrize("dim,gamma,xi0", [(3, 5 / 3, 1.15167), (3, 1.4, 1.03278),
                                           (2, 5 / 3, 1.15379), (2, 1.4, 1.00402)])
def test_sedov_xi0(dim, gamma, xi0):
    """Kamm & Timmes (2007) values quoted in shared/reference (6 significant figures)."""
    assert SedovSolution(dim, gamma).xi0 == pytest.approx(xi0, abs=1e-5)


def test_sedov_profile_conserves_the_energy_and_jumps_at_the_shock():
    sol = SedovSolution(3, 5 / 3)
    t = 0.05
    R = sol.shock_radius(t)
    assert R == pytest.approx(0.34747, abs=1e-5)
    r = np.linspace(0.0, R * (1 - 1e-9), 200001)
    rho, u, p = sol.profiles(r, t)
    assert rho[-1] == pytest.approx(4.0, rel=1e-6)
    energy = np.trapezoid(4 * np.pi * r**2 * (0.5 * rho * u**2 + p / (2 / 3)), r)
    assert energy == pytest.approx(1.0, rel=1e-4)
    outside = sol.profiles(np.array([1.01 * R]), t)
    assert outside[0][0] == 1.0 and outside[1][0] == 0.0
