"""The fields of a water particle (fluid and wall); h is fixed and uniform (a parameter)."""

from ...particles import Element, Field, scalar, vector

#: what every water particle carries, whichever the pressure solver
MOTION = (
    vector("x", "position", restart=True),
    vector("v", "velocity", restart=True),
    scalar("m", "mass", restart=True),
    Field("id", Element.INT, "particle id, fixed at creation", restart=True),
    Field("kind", Element.INT, "0 fluid, 1 wall", restart=True),
)

FIELDS = (
    *MOTION,
    scalar("rho", "density, integrated by the continuity equation (fluid)", restart=True),
    scalar("pressure", "Tait pressure (fluid), extrapolated (walls)"),
    scalar("pressure_term", "P / rho^2, the pair force's share of each particle"),
    scalar("sound_speed", "sound speed"),
    vector("accel", "dv/dt of the last force evaluation", restart=True),
    scalar("drho_dt", "D rho / Dt of the last force evaluation", restart=True),
    vector("v_pred", "velocity predicted to the force evaluation"),
    scalar("rho_pred", "density predicted to the force evaluation (fluid), wall density"),
    vector("x_build", "positions at the last neighbour-list build (a Verlet list only; a restart "
           "rebuilds its list there, so that it decides its rebuilds as the run did)",
           restart=True),
    Field("owned", Element.INT, "1 where this rank owns the particle, 0 for a ghost (a copy of "
          "another rank's; allocated only on several ranks)"),
)
