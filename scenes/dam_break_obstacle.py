"""A 3-D dam break onto a box, against the MARIN experiment (Kleefsman et al. 2005, J. Comput.
Phys. 206, 363-393; SPHERIC benchmark test 2).

A water column 1.228 m long, the tank's width and 0.55 m high stands at rest (hydrostatic
density) against the back wall of an open tank 3.22 x 1 x 1 m; a box 0.161 m long, 0.403 m wide
and 0.161 m high stands on the floor, its front face at x = 2.42 m, centred across the tank. At
t = 0 the column collapses and its front hits the box. Weakly compressible SPH (the water
scheme); the box is wall particles built like the tank's (Adami walls), its lattice of spacing dx
centred across the tank with the front face and the floor where they are given, so its length
and width are rounded to whole spacings; a fluid particle more than dx inside that box has gone
through it (the guard stops the run).

Probes, every step: the pressure at P1 (2.42, 0.5, 0.021) and P3 (2.42, 0.5, 0.101) on the box's
front face, a kernel-weighted (Shepard) average of the fluid's pressure around the point (the
fluid on one side of the face), and the water heights H1-H4 along the vertical lines x = 2.724,
2.228, 1.732, 0.582 m at the tank's centre line (the positions the experiment's report gives;
the heights are recorded, not compared: only P1 and P3 are in warpsph's reference data).

The reference (``warpsph/exact/data/kleefsman_2005_p*.csv``, digitised): p / (rho g H) against
T = t sqrt(g / H), H = 0.55 m. Errors: the impact time at P1 (where p / (rho g H) first reaches
0.5, interpolated, for the experiment and for SPH by the same code), the impact's peak at P1 as
recorded and after a moving average over dT = 0.1 (about 24 ms, a few acoustic periods of the
weakly compressible water at c0: the filter that removes its pressure noise and keeps the
impact), and the mean of P1 and P3 over the quasi-steady phase 3 <= T <= 5.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from warpsph.cli import script_main
from warpsph.config import ConfigError, param
from warpsph.exact.experiments import kleefsman_pressure
from warpsph.geometry import Box, box_walls, lattice, tank_domain, tank_walls
from warpsph.probes import PressureAt, WaterHeight
from warpsph.scene import Scene, SceneSetup
from warpsph.schemes.water import WaterNumerics, water_initial
from warpsph.units import SI

#: the experiment's probe positions (m), the tank's centre line at y = 0.5
PRESSURE_PROBES = {"P1": (2.42, 0.021), "P3": (2.42, 0.101)}
HEIGHT_PROBES = {"H1": 2.724, "H2": 2.228, "H3": 1.732, "H4": 0.582}
#: filter width of the pressure signals, in T
FILTER_T = 0.1


@dataclass(frozen=True)
class ObstacleParams(WaterNumerics):
    # free-slip walls for the artificial viscosity: its no-slip friction, nu = alpha h c0 / 10
    # (5e-3 m^2/s at dx = 0.055, 5000 times water's), delayed the front by 5 % of the impact
    # time (T 1.92 -> 1.83 at dx = 0.055, 1.95 -> 1.85 at 0.04)
    wall_viscosity: bool = param(False, "the artificial viscosity also between fluid and wall "
                                 "particles: a no-slip friction of nu = alpha h c0 / (2 (d + 2)) "
                                 "(off: free-slip walls)")
    tank_length: float = param(3.22, "tank length", "m", gt=0.0)
    tank_width: float = param(1.0, "tank width", "m", gt=0.0)
    tank_height: float = param(1.0, "tank wall height", "m", gt=0.0)
    column_length: float = param(1.228, "water column length (along the tank)", "m", gt=0.0)
    column_height: float = param(0.55, "water column height H", "m", gt=0.0)
    box_front: float = param(2.42, "x of the box's front face", "m", gt=0.0)
    box_length: float = param(0.161, "box length (along the tank)", "m", gt=0.0)
    box_width: float = param(0.403, "box width (across the tank, centred)", "m", gt=0.0)
    box_height: float = param(0.161, "box height", "m", gt=0.0)
    # H / 10, what the test suite affords (0.04 runs to t_end too: README, "Dam break onto a box")
    dx: float = param(0.055, "particle spacing", "m", gt=0.0)
    t_end: float = param(1.5, "end time (T = t sqrt(g/H) = 6.3 at the defaults)", "s", gt=0.0)


def crossing(T: np.ndarray, p: np.ndarray, level: float) -> float:
    """The first T where p reaches ``level``, interpolated between samples (NaN if never)."""
    above = np.flatnonzero(p >= level)
    if above.size == 0:
        return float("nan")
    k = int(above[0])
    if k == 0:
        return float(T[0])
    return float(T[k - 1] + (level - p[k - 1]) / (p[k] - p[k - 1]) * (T[k] - T[k - 1]))


def moving_average(T: np.ndarray, p: np.ndarray, width: float) -> np.ndarray:
    """Centred moving average over [T - width/2, T + width/2] (uneven samples: each sample
    weighted by its interval)."""
    dT = np.gradient(T)
    out = np.empty_like(p)
    lo = np.searchsorted(T, T - 0.5 * width)
    hi = np.searchsorted(T, T + 0.5 * width, side="right")
    weights = np.cumsum(np.concatenate([[0.0], dT]))
    values = np.cumsum(np.concatenate([[0.0], dT * p]))
    out = (values[hi] - values[lo]) / (weights[hi] - weights[lo])
    return out


@dataclass(frozen=True)
class KleefsmanReference:
    """P1 and P3 against Kleefsman et al. (2005) in p / (rho g H) against T = t sqrt(g / H)."""

    H: float
    g: float
    rho0: float

    def series(self, probes: list[dict], name: str) -> tuple[np.ndarray, np.ndarray]:
        t = np.array([row["t"] for row in probes])
        p = np.array([row[name] for row in probes])
        return t * math.sqrt(self.g / self.H), np.nan_to_num(p) / (self.rho0 * self.g * self.H)

    def errors(self, host: dict[str, np.ndarray], t: float, probes: list[dict]) -> dict:
        out = {}
        T_ref, p_ref = kleefsman_pressure("P1")
        T1, p1 = self.series(probes, "P1")
        impact_ref, impact = crossing(T_ref, p_ref, 0.5), crossing(T1, p1, 0.5)
        window = (T1 >= impact - 0.3) & (T1 <= impact + 0.7) if np.isfinite(impact) else T1 < 0
        filtered = moving_average(T1, p1, FILTER_T)
        out.update(impact_T_P1=impact, impact_T_P1_experiment=impact_ref,
                   impact_T_P1_rel_error=abs(impact - impact_ref) / impact_ref,
                   peak_P1=float(p1[window].max()) if window.any() else float("nan"),
                   peak_P1_filtered=float(filtered[window].max()) if window.any() else float("nan"),
                   peak_P1_experiment=float(p_ref.max()), T_final=float(T1[-1]))
        for name in ("P1", "P3"):
            T_ref, p_ref = kleefsman_pressure(name)
            T, p = self.series(probes, name)
            steady = (T >= 3.0) & (T <= 5.0)
            if steady.any():
                ref = (T_ref >= 3.0) & (T_ref <= 5.0)
                mean, mean_ref = float(p[steady].mean()), float(p_ref[ref].mean())
                out.update({f"mean_{name}_T3_5": mean, f"mean_{name}_T3_5_experiment": mean_ref,
                            f"mean_{name}_T3_5_rel_error": abs(mean - mean_ref) / mean_ref})
        out["definitions"] = (
            "p / (rho0 g H) against T = t sqrt(g/H), H = column height; impact: the first T where "
            "P1 reaches 0.5, interpolated (experiment and SPH alike); peak within [impact - 0.3, "
            f"impact + 0.7], as recorded and after a centred moving average over dT = {FILTER_T}; "
            "means over 3 <= T <= 5 (the quasi-steady phase)")
        return out

    def plot(self, plt, host: dict[str, np.ndarray], t: float, probes: list[dict]):
        """P1 and P3 against the experiment, as recorded and filtered."""
        fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        for ax, name in zip(axes, ("P1", "P3")):
            T, p = self.series(probes, name)
            T_ref, p_ref = kleefsman_pressure(name)
            ax.plot(T, p, "-", color="tab:blue", lw=0.6, alpha=0.5, label="SPH")
            ax.plot(T, moving_average(T, p, FILTER_T), "-", color="tab:blue",
                    label=f"SPH, moving average dT = {FILTER_T}")
            ax.plot(T_ref, p_ref, "o-", ms=3, color="tab:red", label="Kleefsman et al. (2005)")
            ax.set_ylabel(f"{name}: p / (rho g H)")
            ax.set_ylim(-0.3, max(2.5, float(np.nanmax(p)) * 1.05) if len(p) else 2.5)
            ax.legend(loc="upper right")
        axes[-1].set_xlabel("T = t sqrt(g / H)")
        axes[-1].set_xlim(0, max(T.max() if len(T) else 6.0, 1.0))
        return fig


def setup(p: ObstacleParams) -> SceneSetup:
    L, W, Ht = p.tank_length, p.tank_width, p.tank_height
    H = p.column_height
    box = Box((p.box_front, 0.5 * (W - p.box_width), 0.0),
              (p.box_front + p.box_length, 0.5 * (W + p.box_width), p.box_height))
    if p.column_length >= p.box_front:
        raise ConfigError("dam-break-obstacle: the column must end before the box")
    if box.upper[0] >= L or p.box_width >= W or p.box_height >= Ht or H >= Ht:
        raise ConfigError("dam-break-obstacle: the box and the column must fit in the tank")
    if min(p.column_length, H, p.box_length, p.box_height) / p.dx < 2:
        raise ConfigError(f"dam-break-obstacle: dx = {p.dx} leaves fewer than 2 particles across "
                          "the column or the box")
    if L * W * Ht / p.dx**3 > 5e7:
        raise ConfigError(f"dam-break-obstacle: dx = {p.dx} gives more than 5e7 lattice sites")
    physics = p.water_physics(3, H, p.dx)
    layers = p.wall_layers()
    fluid = lattice([0.0, 0.0, 0.0], (p.column_length, W, H), p.dx, 3)
    obstacle, solid = box_walls(box, p.dx, layers, 3, fixed=(0, 2))  # front face and floor stay
    walls = np.concatenate([tank_walls((L, W, Ht), p.dx, layers, 3), obstacle])
    ic = water_initial(physics, fluid, walls, surface=H)
    probes = tuple(PressureAt(name, (solid.lower[0], 0.5 * W, z))
                   for name, (x, z) in PRESSURE_PROBES.items())
    probes += tuple(WaterHeight(name, (x, 0.5 * W), radius=1.5 * p.dx, dim=3, offset=0.5 * p.dx)
                    for name, x in HEIGHT_PROBES.items())
    reference = KleefsmanReference(H=H, g=p.g, rho0=p.rho0)
    return SceneSetup(ic, physics, p.t_end, reference, probes=probes,
                      domain=tank_domain((L, W, Ht), layers * p.dx, 3),
                      obstacles=(solid.with_leak_depth(p.dx),))


SCENE = Scene(
    name="dam-break-obstacle",
    summary="3-D dam break onto a box, against Kleefsman et al. (2005) (SPHERIC test 2)",
    parameters=ObstacleParams,
    setup=setup,
    units=SI,
)

if __name__ == "__main__":
    sys.exit(script_main(__file__))
