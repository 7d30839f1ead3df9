"""Loads the iCub URDF from the `icub-models` package into a MuJoCo spec, fixed for MuJoCo 4.

The URDF as shipped does not load as wanted: its meshes are `package://iCub/...` paths, MuJoCo's
URDF defaults fuse static bodies (dropping the frames we need) and discard visual geoms, and the
zero pose has the elbows outside their limits (15-106 deg). The meshes are read from the
installed package at run time and never copied into the project.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from kinegen.errors import KinegenError

COMPILER = '<mujoco><compiler discardvisual="false" fusestatic="false" strippath="false" balanceinertia="true"/></mujoco>'


def urdf_path(model: str) -> Path:
    try:
        import icub_models
    except ImportError as exc:  # pragma: no cover - dependency of the project
        raise KinegenError("the robot stages need the `icub-models` package (pip install icub-models)") from exc
    names = icub_models.get_robot_names()
    if model not in names:
        raise KinegenError(f"field 'robot.model': unknown iCub model {model!r} (icub-models has: {', '.join(sorted(names))})")
    return Path(icub_models.get_model_file(model))


@lru_cache(maxsize=4)
def urdf_text(model: str) -> str:
    """The URDF with absolute mesh paths and MuJoCo compiler settings that keep every frame."""
    path = urdf_path(model)
    share = path.parents[2]  # .../share/iCub/robots/<model>/model.urdf -> .../share/iCub
    text = path.read_text().replace("package://iCub/", f"{share}/")
    missing = [m for m in set(re.findall(r'<mesh[^>]*filename="([^"]+)"', text)) if not Path(m).is_file()]
    if missing:
        raise KinegenError(f"{path}: {len(missing)} mesh files not found, e.g. {missing[0]}")
    return re.sub(r"(<robot[^>]*>)", lambda m: m.group(1) + COMPILER, text, count=1)


def urdf_velocity_limits(model: str) -> dict[str, float]:
    """Joint velocity limits as the URDF states them (rad/s); iCub's arms say 50000, a placeholder."""
    root = ET.fromstring(urdf_text(model))
    out = {}
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if limit is not None and "velocity" in limit.attrib:
            out[joint.attrib["name"]] = float(limit.attrib["velocity"])
    return out


def load_spec(model: str) -> mujoco.MjSpec:
    return mujoco.MjSpec.from_string(urdf_text(model))


def home_pose(m: mujoco.MjModel, overrides: dict[str, float]) -> np.ndarray:
    """Zero pose clipped into every joint's range, then the configured joint angles (rad)."""
    q = np.clip(np.zeros(m.nq), m.jnt_range[:, 0], m.jnt_range[:, 1])
    for name, value in overrides.items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise KinegenError(f"field 'robot.home': no joint named {name!r} in the robot")
        lo, hi = m.jnt_range[jid]
        if not lo <= value <= hi:
            raise KinegenError(f"field 'robot.home.{name}': {value:.3f} rad is outside the joint range "
                               f"[{lo:.3f}, {hi:.3f}]")
        q[m.jnt_qposadr[jid]] = value
    return q


def lowest_point(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    """Lowest mesh vertex in world z at the current pose: where the soles really are."""
    zmin = np.inf
    for g in np.flatnonzero(m.geom_type == mujoco.mjtGeom.mjGEOM_MESH):
        mid = m.geom_dataid[g]
        verts = m.mesh_vert[m.mesh_vertadr[mid]: m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
        world = d.geom_xpos[g] + verts @ d.geom_xmat[g].reshape(3, 3).T
        zmin = min(zmin, float(world[:, 2].min()))
    return zmin
