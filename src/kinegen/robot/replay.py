"""One transport replayed by the robot: profile -> path timing -> IK trajectory -> measured speed."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from kinegen.errors import KinegenError
from kinegen.robot.ik import GlassIK, site_poses
from kinegen.robot.path import shelf_clearance, transport_path, time_profile
from kinegen.robot.scene import Scene


@dataclass
class Replay:
    t: np.ndarray              # (n,) s at the control rate
    qpos: np.ndarray           # (n, nq) full robot configuration
    joints: list[str]          # moved joints
    positions: np.ndarray      # (n, len(joints)) their angles (rad)
    target: np.ndarray         # (n, 3) where the glass should be
    glass: np.ndarray          # (n, 3) where it is (forward kinematics)
    target_speed: np.ndarray   # (n,) k * profile (m/s)
    speed: np.ndarray          # (n,) re-measured from the simulated motion (m/s)
    k: float                   # speed scale robot / human
    start: str
    goal: str
    summary: dict = field(default_factory=dict)


def relative_rmse(measured: np.ndarray, target: np.ndarray) -> float:
    """||measured - target|| / ||target||: the replay's speed error, 0 is perfect."""
    return float(np.linalg.norm(measured - target) / max(np.linalg.norm(target), 1e-12))


def measured_speed(positions: np.ndarray, rate: float) -> np.ndarray:
    return np.linalg.norm(np.gradient(positions, 1.0 / rate, axis=0), axis=1)


def replay(scene: Scene, cfg, profile: np.ndarray, fs: float, start: str, goal: str,
           ik: GlassIK | None = None) -> Replay:
    """Carry the glass from `start` to `goal` with the profile's speed; `cfg` is the `robot` config."""
    for field_name, name in (("start", start), ("goal", goal)):
        if name not in scene.places:
            raise KinegenError(f"field 'robot.replay.{field_name}': unknown place {name!r} "
                               f"(places: {', '.join(scene.places)})")
    if start == goal:
        raise KinegenError("fields 'robot.replay.start' and 'robot.replay.goal' name the same place")
    began = time.perf_counter()
    rate = float(cfg.control_rate)
    path = transport_path(scene.places[start], scene.places[goal], cfg.path, float(cfg.setup.glass.radius))
    timing = time_profile(profile, fs, path.length, rate)
    targets = path.at(timing.s)
    ik = ik or GlassIK(scene, cfg.ik)
    ik.reset()
    traj = [ik.reach(targets[0])]
    for target in targets[1:]:
        traj.append(ik.track(target, 1.0 / rate))
    qpos = np.array(traj)
    glass, rot = site_poses(scene, qpos)
    up = rot[:, :, 2]
    speed = measured_speed(glass, rate)
    positions = qpos[:, scene.qpos_indices]
    qdot = np.abs(np.gradient(positions, 1.0 / rate, axis=0))
    vmax = np.array([scene.velocity_limits[j] for j in scene.joints])
    err = np.linalg.norm(glass - targets, axis=1)
    summary = {
        "start": start, "goal": goal, "duration_s": float(timing.t[-1]), "steps": len(timing.t),
        "path_length_m": path.length, "speed_scale_k": timing.k, "reach_scale": scene.reach_scale,
        "speed_rel_rmse": relative_rmse(speed, timing.speed),
        "tracking_error_rms_mm": float(1000 * np.sqrt(np.mean(err ** 2))),
        "tracking_error_max_mm": float(1000 * err.max()),
        "position_limit_hits": ik.limit_hits(qpos),
        "velocity_limit_steps": int(np.sum((qdot >= 0.99 * vmax).any(axis=1))),
        "peak_joint_velocity_fraction": float((qdot / vmax).max()),
        "glass_tilt_max_deg": float(np.degrees(np.arccos(np.clip(up[:, 2], -1, 1))).max()),
        "shelf_clearance_m": shelf_clearance(path, scene.places, float(cfg.setup.glass.height)),
        "wall_s": time.perf_counter() - began,
    }
    return Replay(timing.t, qpos, list(scene.joints), positions, targets, glass, timing.speed, speed, timing.k,
                  start, goal, summary)
