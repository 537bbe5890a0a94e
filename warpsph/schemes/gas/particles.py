"""The fields of a gas particle (and nothing a gas run does not read)."""

from ...particles import Element, Field, scalar, vector

FIELDS = (
    vector("x", "position", restart=True),
    vector("v", "velocity", restart=True),
    scalar("u", "specific internal energy", restart=True),
    scalar("m", "mass", restart=True),
    scalar("h", "smoothing length (the start of the next Newton iteration)", restart=True),
    Field("id", Element.INT, "particle id, fixed at creation", restart=True),
    scalar("rho", "summation density"),
    scalar("pressure", "ideal-gas pressure"),
    scalar("sound_speed", "sound speed"),
    vector("accel", "dv/dt of the last force evaluation", restart=True),
    scalar("du_dt", "du/dt of the last force evaluation", restart=True),
    vector("v_pred", "velocity predicted to the force evaluation"),
    scalar("u_pred", "internal energy predicted to the force evaluation"),
    scalar("omega", "grad-h factor Omega_i"),
    scalar("div_v", "velocity divergence (the Balsara switch or the reconstruction only)"),
    scalar("curl_v", "|curl v| (the Balsara switch or the reconstruction only)"),
    Field("grad_v", Element.MATRIX, "velocity gradient dv^a/dx^b (reconstructed viscosity only)"),
    scalar("v_signal", "largest signal velocity over the neighbours (Courant)", restart=True),
    scalar("h_reach", "largest h_j of any j whose support holds i", restart=True),
    vector("x_build", "positions at the last neighbour-list build (a Verlet list only; a restart "
           "rebuilds its list there, so that it decides its rebuilds as the run did)",
           restart=True),
    scalar("h_build", "max(h, h_reach) at the last neighbour-list build (a Verlet list only: "
           "the reach of the particle's row)", restart=True),
    Field("h_iterations", Element.INT, "Newton passes of the last density evaluation (-1: "
          "failed)"),
    Field("owned", Element.INT, "1 where this rank owns the particle, 0 for a ghost (a copy of "
          "another rank's; allocated only on several ranks)"),
)
