"""HDF5 snapshots in the GADGET / SWIFT layout (also usable as restart files).

``/Header`` attributes Time, Step, Dimension, NumPart_Total, Scene; fluid particles under
``/PartType0`` and boundary particles under ``/Boundary``, each with Coordinates (N, 3),
Velocities (N, 3), Masses, Density, Pressure, InternalEnergy, SmoothingLength, SoundSpeed,
ParticleIDs. ``/Restart`` holds, for all particles in storage order, what the leapfrog carries
from one step to the next (the last force evaluation's accelerations and rates, signal
velocities) and, as attributes, the output counter and the per-step probe series, so that a
run resumed from a snapshot continues bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from . import atomic_path

DATASETS = {  # HDF5 name -> State field
    "Coordinates": "x", "Velocities": "v", "Masses": "m", "Density": "rho",
    "Pressure": "pressure", "InternalEnergy": "u", "SmoothingLength": "h",
    "SoundSpeed": "sound_speed", "ParticleIDs": "id",
}
GROUPS = {0: "PartType0", 1: "Boundary"}
RESTART = {  # HDF5 name -> State field
    "Acceleration": "accel", "InternalEnergyRate": "du_dt", "DensityRate": "drho_dt",
    "SignalVelocity": "v_signal",
}


def write_snapshot(path: Path, host: dict[str, np.ndarray], *, time: float, step: int,
                   dim: int, scene: str, restart: dict | None = None) -> None:
    kind = host["kind"]
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            header = f.create_group("Header")
            header.attrs["Time"] = time
            header.attrs["Step"] = step
            header.attrs["Dimension"] = dim
            header.attrs["Scene"] = scene
            counts = [int(np.count_nonzero(kind == k)) for k in GROUPS]
            header.attrs["NumPart_Total"] = np.array(counts, dtype=np.int64)
            for k, group_name in GROUPS.items():
                select = kind == k
                if k != 0 and not select.any():
                    continue
                group = f.create_group(group_name)
                for name, key in DATASETS.items():
                    group.create_dataset(name, data=host[key][select])
            if restart is not None:
                group = f.create_group("Restart")
                for name, key in RESTART.items():
                    group.create_dataset(name, data=host[key])
                for key, value in restart.items():  # arrays as datasets (attributes <= 64 KiB)
                    if isinstance(value, np.ndarray):
                        group.create_dataset(key, data=value)
                    else:
                        group.attrs[key] = value


def read_snapshot(path: Path) -> tuple[dict, dict[str, dict[str, np.ndarray]]]:
    """(header attributes, {group: {dataset: array}}); the Restart group's attributes are
    under groups["Restart"]["attrs"]."""
    with h5py.File(path, "r") as f:
        header = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f["Header"].attrs.items()}
        groups = {g: {name: f[g][name][()] for name in f[g]} for g in f if g != "Header"}
        if "Restart" in f:
            groups["Restart"]["attrs"] = dict(f["Restart"].attrs)
    return header, groups
