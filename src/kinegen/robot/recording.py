"""Replays into a rerun recording: meshes once, poses over time, the hand path, target vs achieved speed.

Only logging lives here (the replay computes, this writes). Several replays share one recording,
each under its own root (e.g. `real/`, `synthetic/`) shifted sideways, so they play side by side.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import rerun as rr

from kinegen.errors import KinegenError
from kinegen.robot.replay import Replay
from kinegen.robot.scene import Scene

VISUAL_GROUP = 1  # MuJoCo's URDF import puts visual geoms in group 1, collision geoms in group 0


def open_recording(path: Path | None, mode: str = "save", url: str | None = None) -> rr.RecordingStream:
    """`save` streams to an .rrd file; `spawn` starts a viewer; `connect` sends to one at `url`."""
    rec = rr.RecordingStream("kinegen_replay")
    if mode == "save":
        rec.save(str(path))
    elif mode == "spawn":
        rec.spawn()
    elif mode == "connect":
        rec.connect_grpc(url)
    else:
        raise KinegenError(f"field 'robot.rerun.mode': {mode!r} is not save, spawn or connect")
    return rec


def _rgba(rgba: np.ndarray) -> list[int]:
    return [int(round(255 * c)) for c in rgba]


def log_static_scene(rec: rr.RecordingStream, scene: Scene, root: str, offset: np.ndarray) -> dict[int, str]:
    """Meshes of the robot (in their own frames), boxes of the set-up; returns {robot geom id: entity}."""
    m = scene.model
    rec.log(root, rr.Transform3D(translation=offset), static=True)
    d = mujoco.MjData(m)
    d.qpos[:] = scene.home
    mujoco.mj_kinematics(m, d)
    robot = {}
    for g in range(m.ngeom):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH and m.geom_group[g] == VISUAL_GROUP:
            mid = m.geom_dataid[g]
            v0, nv = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
            f0, nf = m.mesh_faceadr[mid], m.mesh_facenum[mid]
            robot[g] = f"{root}/robot/{name}"
            rec.log(robot[g], rr.Mesh3D(vertex_positions=m.mesh_vert[v0:v0 + nv],
                                                       triangle_indices=m.mesh_face[f0:f0 + nf],
                                                       albedo_factor=_rgba(m.geom_rgba[g])), static=True)
        elif m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX and m.geom_bodyid[g] == 0:
            rec.log(f"{root}/setup/{name}", rr.Boxes3D(centers=[d.geom_xpos[g]], half_sizes=[m.geom_size[g]],
                                                       colors=[_rgba(m.geom_rgba[g])], fill_mode="solid"),
                    static=True)
    for name, place in scene.places.items():
        rec.log(f"{root}/setup/places/{name}", rr.Points3D([place.centre], radii=0.006, labels=[name]), static=True)
    return robot


def log_replay(rec: rr.RecordingStream, scene: Scene, rp: Replay, root: str, offset: np.ndarray,
               label: str, every: int = 4) -> None:
    """One replay: body poses every `every` control steps, the path, and the speed plots at every step."""
    m = scene.model
    geoms = log_static_scene(rec, scene, root, offset)
    glass_geom = m.geom("glass_wall").id
    rec.log(f"{root}/glass", rr.Cylinders3D(lengths=[2 * m.geom_size[glass_geom][1]], radii=[m.geom_size[glass_geom][0]],
                                            colors=[[150, 200, 255, 120]]), static=True)
    if scene.filled:
        water = m.geom("water").id
        rec.log(f"{root}/glass/water", rr.Cylinders3D(lengths=[2 * m.geom_size[water][1]], radii=[m.geom_size[water][0]],
                                                      colors=[[40, 110, 240, 200]], centers=[m.geom_pos[water]]),
                static=True)
    rec.log(f"{root}/path/target", rr.LineStrips3D([rp.target], radii=0.002, colors=[[60, 60, 60]]), static=True)
    rec.log(f"{root}/path/achieved", rr.LineStrips3D([rp.glass], radii=0.0015, colors=[[230, 90, 30]]), static=True)
    d = mujoco.MjData(m)
    for i in range(len(rp.t)):
        rec.set_time("time", duration=float(rp.t[i]))
        rec.log(f"plots/speed/{label}/target", rr.Scalars(rp.target_speed[i]))
        rec.log(f"plots/speed/{label}/achieved", rr.Scalars(rp.speed[i]))
        if i % every and i != len(rp.t) - 1:
            continue
        d.qpos[:] = rp.qpos[i]
        mujoco.mj_kinematics(m, d)
        for gid, entity in geoms.items():
            rec.log(entity, rr.Transform3D(translation=d.geom_xpos[gid],
                                                           mat3x3=d.geom_xmat[gid].reshape(3, 3)))
        rec.log(f"{root}/glass", rr.Transform3D(translation=d.geom_xpos[glass_geom],
                                                mat3x3=d.geom_xmat[glass_geom].reshape(3, 3)))
