"""1-D Riemann problem (default: Sod 1978) with equal- or two-mass particles vs the exact solution.

The tube [x_min, x_max] is extended on both sides by buffers of the end states, long enough that
the rarefaction from each free end cannot reach [x_min, x_max] before t_end; errors are measured
on [x_min, x_max] only. The ends are free (no boundary particles), so momentum is conserved.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from warpsph.cli import script_main
from warpsph.config import ConfigError, param
from warpsph.exact.riemann import GasState, RiemannSolution
from warpsph.geometry import Domain, escape_distance
from warpsph.kernels.smoothing import SUPPORT, lattice_density_factor
from warpsph.particles import InitialConditions
from warpsph.scene import Scene, SceneSetup
from warpsph.schemes.gas import GasNumerics


@dataclass(frozen=True)
class ShockTubeParams(GasNumerics):
    rho_l: float = param(1.0, "left density", "mass/length", gt=0.0)
    p_l: float = param(1.0, "left pressure", "energy/length", gt=0.0)
    v_l: float = param(0.0, "left velocity", "length/time")
    rho_r: float = param(0.125, "right density", "mass/length", gt=0.0)
    p_r: float = param(0.1, "right pressure", "energy/length", gt=0.0)
    v_r: float = param(0.0, "right velocity", "length/time")
    gamma: float = param(1.4, "adiabatic index", gt=1.0)
    x0: float = param(0.0, "initial position of the discontinuity", "length")
    x_min: float = param(-0.5, "left end of the measured tube", "length")
    x_max: float = param(0.5, "right end of the measured tube", "length")
    t_end: float = param(0.2, "end time", "time", gt=0.0)
    n_left: int = param(400, "particles in the left state on [x_min, x0]", ge=2)
    n_right: int | None = param(None, "particles in the right state on [x0, x_max]; auto: "
                                "equal masses (n_left rho_r / rho_l scaled by the lengths)", ge=2)


@dataclass(frozen=True)
class ShockTubeReference:
    """L1 errors (dx-weighted mean over [x_min, x_max]) and the star-region plateau."""

    solution: RiemannSolution
    x_min: float
    x_max: float
    support: float

    def errors(self, host: dict[str, np.ndarray], t: float, probes=()) -> dict:
        x = host["x"][:, 0].astype(np.float64)
        order = np.argsort(x)
        x = x[order]
        rho = host["rho"][order].astype(np.float64)
        vel = host["v"][order, 0].astype(np.float64)
        p = host["pressure"][order].astype(np.float64)
        h = host["h"][order].astype(np.float64)
        # dx_i = (x_{i+1} - x_{i-1}) / 2, so sum dx_i |e_i| approximates the integral of |e|
        dx = np.gradient(x)
        inside = (x >= self.x_min) & (x <= self.x_max)
        exact = self.solution.sample(x, t)
        length = self.x_max - self.x_min
        out = {"norm": "L1 = sum_i |q_i - q_exact(x_i)| dx_i / (x_max - x_min), "
                       "dx_i = (x_{i+1} - x_{i-1})/2, particles in [x_min, x_max]; shock position "
                       "where rho crosses (rho*_R + rho_R)/2, error relative to the distance "
                       "travelled"}
        for name, q, q_ex in (("density", rho, exact[0]), ("velocity", vel, exact[1]),
                              ("pressure", p, exact[2])):
            out[f"l1_{name}"] = float(np.sum(np.abs(q - q_ex)[inside] * dx[inside]) / length)
        # Star plateau: between the left wave's tail and the right wave, two kernel supports
        # away from each (SPH spreads a wave over about one support); medians are insensitive
        # to the pressure blip at the contact.
        waves = self.solution.wave_speeds()
        star = self.solution.star
        x0 = self.solution.x0
        margin = 2.0 * self.support * h
        plateau = (x > x0 + waves["left_tail"] * t + margin) & (
            x < x0 + waves["right_tail"] * t - margin) & inside
        right = self.solution.right
        if star.p > right.p:  # right-moving shock: where rho crosses (rho*_R + rho_R) / 2
            level = 0.5 * (star.rho_right + right.rho)
            above = np.flatnonzero((rho > level) & (x < self.x_max))
            if above.size and above[-1] + 1 < len(x):
                k = above[-1]
                x_shock = x[k] + (rho[k] - level) / (rho[k] - rho[k + 1]) * (x[k + 1] - x[k])
                exact = x0 + waves["right_head"] * t
                out.update(shock_position=float(x_shock), shock_position_exact=float(exact),
                           shock_position_rel_error=abs(x_shock - exact) / abs(exact - x0))
        if plateau.sum() >= 3:
            p_med, v_med = float(np.median(p[plateau])), float(np.median(vel[plateau]))
            out.update(plateau_particles=int(plateau.sum()), p_star=p_med, p_star_exact=star.p,
                       p_star_rel_error=abs(p_med - star.p) / abs(star.p), u_star=v_med,
                       u_star_exact=star.u,
                       u_star_rel_error=abs(v_med - star.u) / max(abs(star.u), 1e-300))
        return out


    def plot(self, plt, host: dict[str, np.ndarray], t: float, probes=()):
        """Density, velocity, pressure and internal energy against x, with the exact solution."""
        x = host["x"][:, 0]
        inside = (x >= self.x_min) & (x <= self.x_max)
        xs = np.linspace(self.x_min, self.x_max, 2001)
        rho, u, p = self.solution.sample(xs, t)
        exact = {"density": rho, "velocity": u, "pressure": p,
                 "internal energy": p / ((self.solution.gamma - 1.0) * rho)}
        sph = {"density": host["rho"], "velocity": host["v"][:, 0], "pressure": host["pressure"],
               "internal energy": host["u"]}
        fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
        for ax, name in zip(axes.ravel(), exact):
            ax.plot(xs, exact[name], "k-", lw=1, label="exact")
            ax.plot(x[inside], sph[name][inside], ".", ms=2.5, color="tab:blue", label="SPH")
            ax.set_ylabel(name)
        axes[0, 0].legend()
        for ax in axes[1]:
            ax.set_xlabel("x")
        return fig


def setup(p: ShockTubeParams) -> SceneSetup:
    if not p.x_min < p.x0 < p.x_max:
        raise ConfigError(f"need x_min < x0 < x_max, got {p.x_min}, {p.x0}, {p.x_max}")
    try:
        solution = RiemannSolution(GasState(p.rho_l, p.v_l, p.p_l), GasState(p.rho_r, p.v_r, p.p_r),
                                   p.gamma, p.x0)
    except ValueError as err:
        raise ConfigError(f"shock tube: {err}") from None
    eta = p.resolved_eta()
    support = SUPPORT[p.smoothing]
    # Two uniform lattices whose SPH density (not m/dx) is rho_l and rho_r: equal masses, or
    # n_right particles on the right (for density contrasts that equal masses cannot resolve).
    lattice = lattice_density_factor(p.smoothing, eta)
    dx_l = (p.x0 - p.x_min) / p.n_left
    mass_l = p.rho_l * dx_l / lattice
    if p.n_right is None:
        mass_r, dx_r = mass_l, lattice * mass_l / p.rho_r
    else:
        dx_r = (p.x_max - p.x0) / p.n_right
        mass_r = p.rho_r * dx_r / lattice
    # Buffers: a disturbance from a free end travels inwards at most at c + |v| (vacuum
    # rarefaction head); 20 % and four kernel supports of margin.
    buffers = []
    for rho, pr, v, dx in ((p.rho_l, p.p_l, p.v_l, dx_l), (p.rho_r, p.p_r, p.v_r, dx_r)):
        c = np.sqrt(p.gamma * pr / rho)
        buffers.append(1.2 * (c + abs(v)) * p.t_end + 4.0 * support * eta * dx)
    n_l = int(np.ceil((p.x0 - p.x_min + buffers[0]) / dx_l))
    n_r = int(np.ceil((p.x_max - p.x0 + buffers[1]) / dx_r))
    if n_r < 2 or (p.x_max - p.x0) / dx_r < 2:
        raise ConfigError("too few particles in the right state: raise n_left or the right density")
    xl = p.x0 - (np.arange(n_l) + 0.5) * dx_l
    xr = p.x0 + (np.arange(n_r) + 0.5) * dx_r
    x = np.concatenate([xl[::-1], xr])
    left = x < p.x0
    n = len(x)
    pos = np.zeros((n, 3))
    pos[:, 0] = x
    vel = np.zeros((n, 3))
    vel[:, 0] = np.where(left, p.v_l, p.v_r)
    rho = np.where(left, p.rho_l, p.rho_r)
    u = np.where(left, p.p_l, p.p_r) / ((p.gamma - 1.0) * rho)
    mass = np.where(left, mass_l, mass_r)
    h = eta * mass / rho
    ic = InitialConditions(x=pos, v=vel, u=u, m=mass, h=h)
    ref = ShockTubeReference(solution, p.x_min, p.x_max, support)
    # how far a free end can expand into vacuum, with 20 % of margin
    reach = 1.2 * max(escape_distance(p.gamma, p.p_l, p.rho_l, p.v_l, p.t_end),
                      escape_distance(p.gamma, p.p_r, p.rho_r, p.v_r, p.t_end))
    domain = Domain.around([x[0]], [x[-1]], reach + 4.0 * support * float(h.max()), 1)
    return SceneSetup(ic, p.gas_physics(dim=1, gamma=p.gamma), p.t_end, ref, domain=domain)


SCENE = Scene(
    name="shock-tube",
    summary="1-D Riemann problem (Sod by default) against the exact solution",
    parameters=ShockTubeParams,
    setup=setup,
)

if __name__ == "__main__":
    sys.exit(script_main(__file__))
