"""The fields of a DFSPH particle (fluid and wall): the water scheme's positions, velocities and
masses, the summation density and the two solvers' stiffness factors and stiffnesses."""

from ...particles import Element, Field, scalar, vector
from ..water.particles import MOTION

FIELDS = (
    *MOTION,
    scalar("rho", "summation density (fluid); rho0 (walls)"),
    scalar("rho_pred", "the same (what the pressure probes read)"),
    scalar("pressure", "P = kappa rho^2, kappa the density solver's stiffness"),
    scalar("pressure_term", "kappa = P / rho^2: the density solver's stiffness summed over its "
           "iterations (the next step's warm start)", restart=True),
    scalar("kappa_v", "the divergence solver's stiffness summed over its iterations (the next "
           "step's warm start)", restart=True),
    scalar("alpha", "the stiffness factor 1 / ((G_f + 2 G_w) . (G_f + G_w) + sum_f |m_f grad "
           "W_if|^2), G_f and G_w the fluid's and the walls' sum_j m_j grad W_ij"),
    scalar("drho_dt", "D rho / Dt of the solvers' last iteration"),
    scalar("b", "the stiffness of the solver's iteration (P / rho^2)"),
    scalar("error", "the particle's share of the solver's error"),
    Field("neighbours", Element.INT, "neighbours within the support, itself excluded"),
    vector("wall_grad", "sum_w m_w grad W_iw over the wall neighbours"),
    Field("wall_friction", Element.MATRIX, "sum_w m_w grad W_iw x_iw^T / (rho0 (r^2 + 0.01 "
          "h^2)): the walls' viscous term, linear in v_i"),
    vector("accel", "the non-pressure acceleration (gravity, viscosity)"),
    vector("v_pred", "the velocity the density solver corrects, x += dt v_pred"),
    vector("x_build", "positions at the last neighbour-list build (a Verlet list only)",
           restart=True),
    Field("owned", Element.INT, "1 where this rank owns the particle, 0 for a ghost (a copy of "
          "another rank's; allocated only on several ranks)"),
)
