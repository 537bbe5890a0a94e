"""HDF5 snapshots in the GADGET-2 HDF5 layout, which yt opens as ``gadget_hdf5`` (also restart
files).

``/Header``: the GADGET attributes (NumPart_ThisFile, NumPart_Total, NumPart_Total_HighWord,
MassTable, Time, Redshift, BoxSize, NumFilesPerSnapshot, Omega0, OmegaLambda, HubbleParam,
Flag_*) for a non-cosmological run (OmegaLambda = 0, HubbleParam = 1: yt then reads lengths and
times as they are), BoxSize 0 (not periodic), and warpsph's own Step, Dimension, Scene,
SmoothingKernel, BoundingBox (the particles' box grown by a support radius, for yt's ``bounding_box``).
``/PartType0`` the fluid, ``/PartType1`` the walls (where there are any), each with Coordinates
(N, 3), Velocities (N, 3), Masses, Density (the walls': WallDensity, so that yt's gas density
stays the fluid's), Pressure, InternalEnergy (gas), SoundSpeed, ParticleIDs, SmoothingLength and
KernelH. GADGET and yt read ``SmoothingLength`` as the radius
where the kernel vanishes (the support, 2h for the cubic spline); warpsph's h, the scale of
W(r, h) = sigma / h^d f(r / h), is ``KernelH`` (SmoothingLength = support * KernelH). Every
dataset has a ``Unit`` attribute; ``/Units`` holds the base units in CGS (UnitLength_in_cm ...,
as SWIFT writes them; yt's GADGET reader takes units only from its ``unit_base`` argument, see
:func:`yt_arguments`).
``/Restart``: every field the scheme carries from one step to the next, in memory order, bit
for bit, and the run's counters (see :mod:`warpsph.restart`).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..units import Units
from . import atomic_path

#: GADGET dataset -> (host-view name, unit of warpsph.units.FIELD_DIMENSIONS)
DATASETS = {
    "Coordinates": ("x", "position"), "Velocities": ("v", "velocity"), "Masses": ("m", "mass"),
    "Density": ("rho", "density"), "Pressure": ("pressure", "pressure"),
    "InternalEnergy": ("u", "internal_energy"), "SoundSpeed": ("sound_speed", "sound_speed"),
    "KernelH": ("h", "smoothing_length"), "ParticleIDs": ("id", None),
}
GROUPS = {0: "PartType0", 1: "PartType1"}  # fluid, walls
#: datasets named otherwise for the walls: yt makes ("gas", "density") an alias of the last
#: particle type with a Density (it took the walls' and its slices failed)
WALL_NAMES = {"Density": "WallDensity"}


def dataset_name(name: str, kind: int) -> str:
    return WALL_NAMES.get(name, name) if kind == 1 else name


def _counts(kind: np.ndarray) -> np.ndarray:
    counts = np.zeros(6, dtype=np.int64)
    for k in GROUPS:
        counts[k] = np.count_nonzero(kind == k)
    return counts


def write_snapshot(path: Path, view: dict[str, np.ndarray], *, time: float, step: int, dim: int,
                   scene: str, support: float, kernel: str, units: Units,
                   restart: dict | None = None) -> None:
    """``view``: host arrays in id order under the common names (see warpsph.schemes.base);
    ``restart``: datasets (arrays) and attributes of the ``/Restart`` group."""
    kind = view["kind"]
    counts = _counts(kind)
    double = view["x"].dtype == np.float64
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            header = f.create_group("Header")
            for name, value in {
                "NumPart_ThisFile": counts.astype(np.uint32),
                "NumPart_Total": counts.astype(np.uint32),
                "NumPart_Total_HighWord": (counts >> 32).astype(np.uint32),
                "MassTable": np.zeros(6), "Time": float(time), "Redshift": 0.0, "BoxSize": 0.0,
                "NumFilesPerSnapshot": np.int32(1), "Omega0": 0.0, "OmegaLambda": 0.0,
                "HubbleParam": 1.0, "Flag_Sfr": np.int32(0), "Flag_Cooling": np.int32(0),
                "Flag_StellarAge": np.int32(0), "Flag_Metals": np.int32(0),
                "Flag_Feedback": np.int32(0), "Flag_DoublePrecision": np.int32(double),
                "Step": int(step), "Dimension": int(dim), "Scene": scene,
                "SmoothingKernel": kernel, "KernelSupport": float(support),
            }.items():
                header.attrs[name] = value
            header.attrs["BoundingBox"] = bounding_box(view["x"], support * view["h"])
            unit_group = f.create_group("Units")
            for name, value in units.cgs().items():
                unit_group.attrs[name] = value
            for name in ("length", "mass", "time"):
                unit_group.attrs[name.capitalize()] = getattr(units, name) or "code units"
            for k, group_name in GROUPS.items():
                select = kind == k
                if not select.any() and k != 0:
                    continue
                group = f.create_group(group_name)
                for name, (key, unit) in DATASETS.items():
                    if key in view:
                        data = group.create_dataset(dataset_name(name, k), data=view[key][select])
                        if unit is not None:
                            data.attrs["Unit"] = units.of(unit, dim)
                data = group.create_dataset("SmoothingLength", data=view["h"][select] * np.asarray(
                    support, dtype=view["h"].dtype))
                data.attrs["Unit"] = units.of("smoothing_length", dim)
                data.attrs["Definition"] = f"kernel support radius: {support:g} KernelH"
            if restart is not None:
                group = f.create_group("Restart")
                for key, value in restart.items():  # arrays as datasets (attributes <= 64 KiB)
                    if isinstance(value, np.ndarray):
                        group.create_dataset(key, data=value)
                    else:
                        group.attrs[key] = value


def bounding_box(x: np.ndarray, support_radius: np.ndarray) -> np.ndarray:
    """(3, 2) lower and upper corners around the particles, one support radius out (also in
    the axes a 1-D or 2-D run leaves at zero: yt's volume needs a thickness)."""
    x = np.asarray(x, dtype=np.float64)
    margin = float(np.max(support_radius))
    return np.stack([x.min(axis=0) - margin, x.max(axis=0) + margin], axis=1)


def read_snapshot(path: Path) -> tuple[dict, dict[str, dict[str, np.ndarray]]]:
    """(header attributes, {group: {dataset: array}}); a group's attributes are under
    groups[name]["attrs"]."""
    with h5py.File(path, "r") as f:
        header = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f["Header"].attrs.items()}
        groups = {}
        for g in f:
            if g != "Header":
                groups[g] = {name: f[g][name][()] for name in f[g]}
                groups[g]["attrs"] = dict(f[g].attrs)
    return header, groups


def snapshot_view(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """(header, host view in id order under the common names, fluid then walls, with kind)."""
    header, groups = read_snapshot(path)
    parts = [(k, groups[g]) for k, g in GROUPS.items() if g in groups]
    view = {key: np.concatenate([g[dataset_name(name, k)] for k, g in parts])
            for name, (key, _) in DATASETS.items()
            if all(dataset_name(name, k) in g for k, g in parts)}
    view["kind"] = np.concatenate([np.full(len(g["ParticleIDs"]), k, np.int32) for k, g in parts])
    return header, view


def yt_arguments(path: Path) -> dict:
    """Arguments for ``yt.load(path, **yt_arguments(path))`` that make yt's GADGET reader use the
    snapshot's own units and domain (without them yt opens it too, in GADGET's default units and
    a periodic box fitted around the particles)."""
    with h5py.File(path, "r") as f:
        cm = float(f["Units"].attrs["UnitLength_in_cm"])
        g = float(f["Units"].attrs["UnitMass_in_g"])
        s = float(f["Units"].attrs["UnitTime_in_s"])
        box = f["Header"].attrs.get("BoundingBox")
    arguments = {"unit_base": {"length": (cm, "cm"), "mass": (g, "g"), "velocity": (cm / s, "cm/s")}}
    if box is not None:
        arguments["bounding_box"] = np.asarray(box).tolist()
    return arguments
