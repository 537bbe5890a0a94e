"""Sedov-Taylor point explosion in a uniform cold gas (2-D or 3-D), against the similarity solution.

Particles sit on a Cartesian lattice filling the unit box centred on 0 (free edges: the ambient
pressure is 1e-6 of rho0, so the edges do not move measurably before t_end). The energy E goes
into the particles within one kernel support of the centre, in proportion
to W(r_i, h) of the run's smoothing function. Errors: the shock radius
(midpoint between the peak of the binned radial density and its outer half-maximum: SPH spreads
the front over about 2h and the peak alone lags R), the peak particle density (exact:
(gamma+1)/(gamma-1) rho0) and the L1 error of the binned radial density profile.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from warpsph.cli import script_main
from warpsph.config import ConfigError, param
from warpsph.exact.sedov import SedovSolution
from warpsph.geometry import free_gas_box, radial_profile
from warpsph.kernels.smoothing import host_w
from warpsph.particles import InitialConditions
from warpsph.scene import Scene, SceneSetup
from warpsph.schemes.gas import GasNumerics


@dataclass(frozen=True)
class SedovParams(GasNumerics):
    # The explosive start (all the energy in ~60 particles) dominates the leapfrog's energy
    # error, which falls as about dt^2: cfl 0.3 gives 1.9e-3 (3-D) and 1.8e-3 (2-D), 0.15
    # gives 5e-4 (2-D) of the total energy.
    cfl: float = param(0.15, "Courant factor on h / v_sig (stable below ~0.5)", gt=0.0, le=10.0)
    dim: int = param(3, "dimension (2 or 3)", ge=2, le=3)
    gamma: float = param(5.0 / 3.0, "adiabatic index", gt=1.0)
    energy: float = param(1.0, "explosion energy", "energy", gt=0.0)
    rho0: float = param(1.0, "ambient density", "mass/length^d", gt=0.0)
    p0: float | None = param(None, "ambient pressure; auto: 1e-6 rho0", "energy/length^d", gt=0.0)
    n: int = param(32, "particles per box side", ge=8, le=400)
    t_end: float = param(0.05, "end time", "time", gt=0.0)
    single_particle: bool = param(False, "all the energy in the particle nearest the centre "
                                  "(odd n puts one at the centre) instead of kernel-weighted")


@dataclass(frozen=True)
class SedovReference:
    solution: SedovSolution
    bin_width: float
    r_max: float  # bins up to here (inside the box)

    def radial_profile(self, host: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Bin centres and mean particle density per radial bin."""
        edges = np.arange(0.0, self.r_max + 0.5 * self.bin_width, self.bin_width)
        return radial_profile(host["x"], host["rho"], edges)

    def shock_radius(self, centres: np.ndarray, profile: np.ndarray) -> tuple[float, float, float]:
        """(R, r_peak, r_half): midpoint of the profile peak and its outer half-maximum."""
        rho0 = self.solution.rho0
        k = int(np.argmax(profile))
        half = rho0 + 0.5 * (profile[k] - rho0)
        outer = np.flatnonzero(profile[k:] <= half)
        if outer.size == 0:
            return float("nan"), float(centres[k]), float("nan")
        j = k + int(outer[0])
        # linear interpolation between bins j-1 (above half) and j (at or below)
        r0, r1, p0, p1 = centres[j - 1], centres[j], profile[j - 1], profile[j]
        r_half = r0 + (p0 - half) / (p0 - p1) * (r1 - r0)
        return 0.5 * (centres[k] + r_half), float(centres[k]), float(r_half)

    def errors(self, host: dict[str, np.ndarray], t: float, probes=()) -> dict:
        centres, profile = self.radial_profile(host)
        radius, r_peak, r_half = self.shock_radius(centres, profile)
        exact_radius = self.solution.shock_radius(t)
        exact_profile = self.solution.profiles(centres, t)[0]
        span = centres <= 1.25 * exact_radius
        dr = self.bin_width
        l1 = float(np.sum(np.abs(profile - exact_profile)[span]) * dr / (span.sum() * dr))
        g = self.solution.gamma
        return {
            "shock_radius": radius, "shock_radius_exact": exact_radius,
            "shock_radius_rel_error": abs(radius - exact_radius) / exact_radius,
            "profile_peak_radius": r_peak, "profile_half_max_radius": r_half,
            "peak_density": float(host["rho"].max()),
            "peak_density_exact": (g + 1.0) / (g - 1.0) * self.solution.rho0,
            "l1_radial_density": l1,
            "norm": f"L1 = mean over radial bins of width {dr:g} in [0, 1.25 R_exact] of "
                    "|<rho>_bin - rho_exact(r_bin)|",
        }


    def plot(self, plt, host: dict[str, np.ndarray], t: float, probes=()):
        """Particle and binned radial density against the similarity solution."""
        r = np.linalg.norm(host["x"].astype(np.float64), axis=1)
        centres, profile = self.radial_profile(host)
        rs = np.linspace(0.0, self.r_max, 2001)
        radius = self.shock_radius(centres, profile)[0]
        fig, ax = plt.subplots(figsize=(8, 5))
        ax.plot(r, host["rho"], ",", color="tab:blue", alpha=0.3, label="particles")
        ax.plot(centres, profile, "o-", ms=3, color="tab:orange", label="binned")
        ax.plot(rs, self.solution.profiles(rs, t)[0], "k-", lw=1.2, label="Sedov-Taylor")
        ax.axvline(radius, color="tab:red", ls="--", lw=1, label=f"measured R = {radius:.4f}")
        ax.set_xlabel("r")
        ax.set_ylabel("density")
        ax.set_xlim(0, self.r_max)
        ax.legend()
        return fig


def setup(p: SedovParams) -> SceneSetup:
    p0 = 1e-6 * p.rho0 if p.p0 is None else p.p0
    d = p.dim
    dx = 1.0 / p.n
    g = (np.arange(p.n) + 0.5) * dx - 0.5
    grids = np.meshgrid(*([g] * d), indexing="ij")
    x = np.zeros((p.n**d, 3))
    for k in range(d):
        x[:, k] = grids[k].ravel()
    n = len(x)
    mass = p.rho0 * dx**d
    eta = p.resolved_eta()
    h = eta * dx
    r = np.linalg.norm(x, axis=1)
    if p.single_particle:
        weights = (np.arange(n) == np.argmin(r)).astype(float)
    else:
        weights = host_w(p.smoothing, d, r, h)
    if not p.single_particle and np.count_nonzero(weights) < 2:
        raise ConfigError("sedov: too few particles to deposit the energy on")
    u = np.full(n, p0 / ((p.gamma - 1.0) * p.rho0))
    u += p.energy * weights / weights.sum() / mass
    ic = InitialConditions(x=x, v=np.zeros((n, 3)), u=u, m=np.full(n, mass), h=np.full(n, h))
    solution = SedovSolution(d, p.gamma, p.energy, p.rho0)
    if solution.shock_radius(p.t_end) > 0.45:
        raise ConfigError(f"sedov: the shock reaches r = {solution.shock_radius(p.t_end):.3f} by "
                          "t_end, beyond the box (0.45); lower t_end or energy")
    ref = SedovReference(solution, bin_width=0.5 * dx, r_max=0.5)
    # the shock stays inside 0.45; the box's free edges expand at most at the vacuum-front speed
    domain = free_gas_box(d, p.gamma, p0, p.rho0, p.t_end, dx)
    return SceneSetup(ic, p.gas_physics(dim=d, gamma=p.gamma), p.t_end, ref, domain=domain)


SCENE = Scene(
    name="sedov",
    summary="Sedov-Taylor blast wave (2-D or 3-D) against the similarity solution",
    parameters=SedovParams,
    setup=setup,
)

if __name__ == "__main__":
    sys.exit(script_main(__file__))
