"""Noh (1987) implosion: cold gas streaming radially inward at speed v0 onto the centre.

An infinitely strong shock moves outward at r_s = t/3 (gamma = 5/3); behind it the gas is at
rest with density rho0 ((gamma+1)/(gamma-1))^d = 16 (2-D), 64 (3-D); ahead of it the
pressureless inflow has rho0 (1 + v0 t / r)^(d-1). Particles of a square lattice (spacing 1/n,
symmetric about the centre, none on it) fill the ball r < ``radius``; with p0 ~ 0 the inflow is
ballistic, so its free edge cannot reach the shocked region while r_s + v0 t < radius, and the
corners of the box around it would never reach it (a ball needs 1/1.27 (2-D), 1/1.91 (3-D) of
the box's particles).

The plain Monaghan viscosity heats the converging inflow (every pair approaches); with
``reconstruct`` (the default here) it acts on velocities reconstructed to the pair midpoints
and vanishes in the smooth inflow, which keeps the inflow cold and the shocked entropy right.

Errors: the median density of the particles in 0.3 r_s < r < 0.8 r_s (away from the
wall-heating dip at the centre and from the smeared front) against the plateau value, and the
shock radius (where the binned density last falls through the mean of the plateau and the
pre-shock density) against t/3. Measured (the README has the figures): in 2-D the front leads
t/3 by a fixed 0.5 dx once formed (first order in dx); in 3-D the lead grows with r_s / dx up to
n 100, with the post-shock entropies scattered by a factor 4.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from warpsph.cli import script_main
from warpsph.config import ConfigError, param
from warpsph.geometry import free_gas_box, lattice, radial_profile
from warpsph.particles import InitialConditions
from warpsph.scene import Scene, SceneSetup
from warpsph.schemes.gas import GasNumerics


@dataclass(frozen=True)
class NohParams(GasNumerics):
    dim: int = param(2, "dimension (2 or 3)", ge=2, le=3)
    gamma: float = param(5.0 / 3.0, "adiabatic index", gt=1.0)
    v0: float = param(1.0, "inflow speed", "length/time", gt=0.0)
    rho0: float = param(1.0, "initial density", "mass/length^d", gt=0.0)
    p0: float = param(1e-6, "initial pressure (near zero)", "energy/length^d", gt=0.0)
    n: int = param(100, "lattice spacing 1/n (n points across the ball of radius 0.5)", ge=8,
                   le=400)
    radius: float = param(0.5, "radius of the ball of inflowing gas", "length", gt=0.0, le=2.0)
    t_end: float = param(0.3, "end time", "time", gt=0.0)
    reconstruct: bool = param(True, "viscosity on velocities reconstructed linearly to the pair "
                              "midpoint (slope-limited): none in smooth compression")


@dataclass(frozen=True)
class NohReference:
    dim: int
    gamma: float
    v0: float
    rho0: float
    dx: float

    def plateau(self) -> float:
        return self.rho0 * ((self.gamma + 1.0) / (self.gamma - 1.0)) ** self.dim

    def shock_speed(self) -> float:
        return 0.5 * (self.gamma - 1.0) * self.v0  # 1/3 for gamma = 5/3

    def errors(self, host: dict[str, np.ndarray], t: float, probes=()) -> dict:
        r = np.linalg.norm(host["x"].astype(np.float64), axis=1)
        rho = host["rho"].astype(np.float64)
        r_s = self.shock_speed() * t
        inner = (r > 0.3 * r_s) & (r < 0.8 * r_s)
        median = float(np.median(rho[inner])) if inner.any() else float("nan")
        # measured front: where the binned mean density (bins of dx/2) last falls through the
        # mean of the plateau and the pre-shock density just outside the shock, interpolated
        # linearly between the centres of the outermost bin above it and the next bin
        pre = self.rho0 * (1.0 + self.v0 * t / r_s) ** (self.dim - 1)
        threshold = 0.5 * (self.plateau() + pre)
        centres, mean = radial_profile(host["x"], rho, np.arange(0.0, 2.0 * r_s, 0.5 * self.dx))
        above = np.flatnonzero(mean > threshold)
        radius = float("nan")
        if above.size and above[-1] + 1 < len(mean):
            k = above[-1]
            radius = float(centres[k] + (centres[k + 1] - centres[k])
                           * (mean[k] - threshold) / (mean[k] - mean[k + 1]))
        return {
            "plateau_density_median": median, "plateau_density_exact": self.plateau(),
            "plateau_rel_error": abs(median - self.plateau()) / self.plateau(),
            "plateau_particles": int(inner.sum()),
            "shock_radius": radius, "shock_radius_exact": r_s,
            "shock_radius_rel_error": abs(radius - r_s) / r_s,
            "definitions": "median particle density in 0.3 r_s < r < 0.8 r_s against "
                           "((gamma+1)/(gamma-1))^d rho0; shock radius: where the binned "
                           "density (bins of dx/2) last falls through the mean of plateau and "
                           "pre-shock density (linear interpolation)",
        }


    def plot(self, plt, host: dict[str, np.ndarray], t: float, probes=()):
        """Particle density against radius with the exact solution."""
        r = np.linalg.norm(host["x"].astype(np.float64), axis=1)
        r_s = self.shock_speed() * t
        rs = np.linspace(1e-3, 0.5, 2000)
        inflow = self.rho0 * (1.0 + self.v0 * t / rs) ** (self.dim - 1)
        exact = np.where(rs < r_s, self.plateau(), inflow)
        fig, ax = plt.subplots(figsize=(8, 5))
        ax.plot(r, host["rho"], ",", color="tab:blue", alpha=0.4, label="particles")
        ax.plot(rs, exact, "k-", lw=1.2, label="Noh (1987)")
        ax.axvspan(0.3 * r_s, 0.8 * r_s, color="tab:orange", alpha=0.15, label="measured plateau")
        ax.set_xlim(0, min(0.5, 3 * r_s))
        ax.set_xlabel("r")
        ax.set_ylabel("density")
        ax.legend()
        return fig


def setup(p: NohParams) -> SceneSetup:
    d = p.dim
    if p.v0 * p.t_end * (1.0 + 0.5 * (p.gamma - 1.0)) >= p.radius:
        raise ConfigError("noh: the ball's free edge reaches the shock before t_end "
                          "(need (1 + (gamma-1)/2) v0 t_end < radius)")
    dx = 1.0 / p.n
    half = dx * math.ceil(p.radius / dx)  # lattice points at (k + 1/2) dx: none at the centre
    x = lattice([-half] * d, [half] * d, dx, d)
    r = np.linalg.norm(x, axis=1)
    x, r = x[r < p.radius], r[r < p.radius]
    n = len(x)
    v = -p.v0 * x / r[:, None]
    mass = p.rho0 * dx**d
    u = np.full(n, p.p0 / ((p.gamma - 1.0) * p.rho0))
    ic = InitialConditions(x=x, v=v, u=u, m=np.full(n, mass), h=np.full(n, p.resolved_eta() * dx))
    ref = NohReference(d, p.gamma, p.v0, p.rho0, dx)
    # the flow is inward: a particle beyond the box (plus the free edges' expansion) was flung out
    domain = free_gas_box(d, p.gamma, p.p0, p.rho0, p.t_end, dx, half_width=half)
    return SceneSetup(ic, p.gas_physics(dim=d, gamma=p.gamma), p.t_end, ref, domain=domain)


SCENE = Scene(
    name="noh",
    summary="Noh implosion (2-D or 3-D): infinitely strong shock, density 16 / 64 behind it",
    parameters=NohParams,
    setup=setup,
)

if __name__ == "__main__":
    sys.exit(script_main(__file__))
