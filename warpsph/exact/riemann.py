"""Exact solution of the Riemann problem of the 1-D Euler equations for an ideal gas.

Toro, *Riemann Solvers and Numerical Methods for Fluid Dynamics* (3rd ed., 2009), ch. 4:
the star pressure from Newton iteration on f(p) = f_L(p) + f_R(p) + (u_R - u_L) = 0
(eqs. 4.5-4.8, 4.44), then the self-similar solution sampled at x/t (sec. 4.5, fig. 4.14).
Vacuum generation (2 (a_L + a_R)/(gamma - 1) <= u_R - u_L) is rejected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GasState:
    rho: float
    u: float
    p: float


@dataclass(frozen=True)
class StarRegion:
    p: float
    u: float
    rho_left: float
    rho_right: float


class RiemannSolution:
    """The exact solution for states ``left | right`` meeting at ``x0`` at t = 0."""

    def __init__(self, left: GasState, right: GasState, gamma: float, x0: float = 0.0):
        for s in (left, right):
            if s.rho <= 0 or s.p <= 0:
                raise ValueError("densities and pressures must be positive")
        self.left, self.right, self.gamma, self.x0 = left, right, gamma, x0
        self.a_left = np.sqrt(gamma * left.p / left.rho)
        self.a_right = np.sqrt(gamma * right.p / right.rho)
        if 2.0 * (self.a_left + self.a_right) / (gamma - 1.0) <= right.u - left.u:
            raise ValueError("the states generate a vacuum")
        self.star = self._solve_star()

    def _f(self, p: float, s: GasState, a: float) -> tuple[float, float]:
        """Toro eqs. 4.6-4.7 and their derivative 4.37."""
        g = self.gamma
        if p > s.p:  # shock
            A = 2.0 / ((g + 1.0) * s.rho)
            B = (g - 1.0) / (g + 1.0) * s.p
            q = np.sqrt(A / (p + B))
            return (p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (p + B))
        ratio = p / s.p  # rarefaction
        return (2.0 * a / (g - 1.0) * (ratio ** ((g - 1.0) / (2.0 * g)) - 1.0),
                ratio ** (-(g + 1.0) / (2.0 * g)) / (s.rho * a))

    def _solve_star(self) -> StarRegion:
        L, R, g = self.left, self.right, self.gamma
        du = R.u - L.u
        # two-rarefaction guess (Toro eq. 4.46), always positive
        z = (g - 1.0) / (2.0 * g)
        p = ((self.a_left + self.a_right - 0.5 * (g - 1.0) * du)
             / (self.a_left / L.p ** z + self.a_right / R.p ** z)) ** (1.0 / z)
        for _ in range(100):
            fl, dfl = self._f(p, L, self.a_left)
            fr, dfr = self._f(p, R, self.a_right)
            p_new = max(p - (fl + fr + du) / (dfl + dfr), 1e-14 * p)
            if abs(p_new - p) <= 1e-14 * 0.5 * (p_new + p):
                p = p_new
                break
            p = p_new
        else:  # pragma: no cover - Newton on this convex function converges
            raise RuntimeError("star pressure iteration did not converge")
        fl, _ = self._f(p, L, self.a_left)
        fr, _ = self._f(p, R, self.a_right)
        u = 0.5 * (L.u + R.u) + 0.5 * (fr - fl)
        return StarRegion(p, u, self._star_density(p, L), self._star_density(p, R))

    def _star_density(self, p: float, s: GasState) -> float:
        g = self.gamma
        if p > s.p:  # Toro eq. 4.50 / 4.57
            r = (g - 1.0) / (g + 1.0)
            return s.rho * (p / s.p + r) / (r * p / s.p + 1.0)
        return s.rho * (p / s.p) ** (1.0 / g)  # eq. 4.53 / 4.60

    def wave_speeds(self) -> dict[str, float]:
        """Speeds of the left wave (head, tail), contact and right wave (tail, head)."""
        L, R, g, st = self.left, self.right, self.gamma, self.star
        out = {"contact": st.u}
        if st.p > L.p:
            s = L.u - self.a_left * np.sqrt((g + 1) / (2 * g) * st.p / L.p + (g - 1) / (2 * g))
            out.update(left_head=s, left_tail=s)
        else:
            a_star = self.a_left * (st.p / L.p) ** ((g - 1) / (2 * g))
            out.update(left_head=L.u - self.a_left, left_tail=st.u - a_star)
        if st.p > R.p:
            s = R.u + self.a_right * np.sqrt((g + 1) / (2 * g) * st.p / R.p + (g - 1) / (2 * g))
            out.update(right_head=s, right_tail=s)
        else:
            a_star = self.a_right * (st.p / R.p) ** ((g - 1) / (2 * g))
            out.update(right_head=R.u + self.a_right, right_tail=st.u + a_star)
        return out

    def sample(self, x: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Density, velocity and pressure at positions ``x`` at time ``t`` > 0."""
        if t <= 0:
            raise ValueError("t must be positive")
        xi = (np.asarray(x, dtype=float) - self.x0) / t
        g = self.gamma
        rho, u, p = (np.empty_like(xi) for _ in range(3))
        waves = self.wave_speeds()
        st = self.star
        for side, s, a, sign in (("left", self.left, self.a_left, 1.0),
                                 ("right", self.right, self.a_right, -1.0)):
            # sign = +1 for the left wave: mirror the right one into the same formulas
            region = xi < st.u if side == "left" else xi >= st.u
            head, tail = waves[f"{side}_head"], waves[f"{side}_tail"]
            outer = region & ((xi < head) if side == "left" else (xi > head))
            star_part = region & ((xi >= tail) if side == "left" else (xi <= tail))
            fan = region & ~outer & ~star_part
            rho[outer], u[outer], p[outer] = s.rho, s.u, s.p
            rho[star_part] = st.rho_left if side == "left" else st.rho_right
            u[star_part], p[star_part] = st.u, st.p
            if np.any(fan):  # rarefaction fan, Toro eqs. 4.56 / 4.63
                c = 2.0 / (g + 1.0) + sign * (g - 1.0) / ((g + 1.0) * a) * (s.u - xi[fan])
                rho[fan] = s.rho * c ** (2.0 / (g - 1.0))
                u[fan] = 2.0 / (g + 1.0) * (sign * a + 0.5 * (g - 1.0) * s.u + xi[fan])
                p[fan] = s.p * c ** (2.0 * g / (g - 1.0))
        return rho, u, p
