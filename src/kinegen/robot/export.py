"""Joint trajectories for a real robot controller: CSV (time, one column per joint) and NPZ."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinegen.errors import located


def write_csv(path: Path, t: np.ndarray, joints: list[str], positions: np.ndarray) -> Path:
    """Radians, one row per control step; written via a temporary file so no half file is left."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    header = "time_s," + ",".join(f"{j}_rad" for j in joints)
    np.savetxt(tmp, np.column_stack([t, positions]), delimiter=",", header=header, comments="", fmt="%.9g")
    tmp.replace(path)
    return path


def read_csv(path: Path) -> tuple[np.ndarray, list[str], np.ndarray]:
    path = Path(path)
    with open(path) as f:
        header = f.readline().strip().split(",")
    if not header or header[0] != "time_s" or not all(h.endswith("_rad") for h in header[1:]):
        raise located("not a joint trajectory (header must be time_s,<joint>_rad,...)", path, row=1)
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != len(header):
        raise located(f"{data.shape[1]} columns, header names {len(header)}", path)
    return data[:, 0], [h[: -len("_rad")] for h in header[1:]], data[:, 1:]


def write_npz(path: Path, t: np.ndarray, joints: list[str], positions: np.ndarray, **extra: np.ndarray) -> Path:
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp.npz")
    np.savez(tmp, time=t, joint_names=np.array(joints), positions=positions, **extra)
    tmp.replace(path)
    return path
