"""The replay scene as one compiled MuJoCo model: iCub on the floor, the set-up, a glass in the hand."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from kinegen.errors import KinegenError
from kinegen.robot import icub
from kinegen.robot.setup import Place, add_glass, add_setup, robot_places


@dataclass
class Scene:
    model: mujoco.MjModel
    home: np.ndarray                # qpos at rest (limits respected)
    joints: list[str]               # the joints the replay moves, in export order
    velocity_limits: dict[str, float]
    places: dict[str, Place]
    floor_offset: float             # measured root-link height above the floor (m)
    reach_scale: float
    filled: bool                    # the glass is full of water (robot.glass.filled_when)
    info: dict = field(default_factory=dict)

    @property
    def dof_indices(self) -> np.ndarray:
        return np.array([self.model.jnt_dofadr[self.model.joint(j).id] for j in self.joints])

    @property
    def qpos_indices(self) -> np.ndarray:
        return np.array([self.model.jnt_qposadr[self.model.joint(j).id] for j in self.joints])


def controlled_joints(cfg) -> list[str]:
    return list(cfg.arm_joints) + (list(cfg.torso_joints) if cfg.use_torso else [])


def velocity_limits(cfg, joints: list[str]) -> dict[str, float]:
    """URDF velocity limits where plausible, else the configured default (iCub's arms say 50000 rad/s)."""
    stated = icub.urdf_velocity_limits(cfg.model)
    out = {}
    for j in joints:
        v = stated.get(j)
        out[j] = float(v) if v is not None and 0 < v <= cfg.max_plausible_velocity else float(cfg.default_velocity)
    return out


def glass_filled(cfg, levels: dict) -> bool:
    """Whether the scene shows the glass full of water for a class with these property levels
    (robot.glass.filled_when: every listed property at its listed level)."""
    wanted = dict(cfg.glass.filled_when or {}) if cfg.get("glass") else {}
    return bool(wanted) and all(k in levels and levels[k] == v for k, v in wanted.items())


def build_scene(cfg, filled: bool = False) -> Scene:
    """Compile the scene from `conf/robot`; the robot's height comes from its own foot meshes."""
    home_overrides = {str(k): float(v) for k, v in cfg.home.items()}
    spec = icub.load_spec(cfg.model)
    for g in spec.geoms:
        g.contype, g.conaffinity = 0, 0
    root = spec.worldbody.first_body()
    yaw = np.radians(cfg.root_yaw_deg)
    root.pos = [0.0, 0.0, 0.0]
    root.quat = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
    hand = spec.body(cfg.hand_body)
    if hand is None:
        raise KinegenError(f"field 'robot.hand_body': no body {cfg.hand_body!r} in {cfg.model}")
    add_glass(hand, cfg.setup, filled)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.worldbody.add_light(pos=[0.8, -0.8, 2.2], dir=[-0.35, 0.35, -1], diffuse=[0.9, 0.9, 0.9])
    spec.worldbody.add_light(pos=[-0.5, 0.5, 2.0], dir=[0.3, -0.3, -1], diffuse=[0.4, 0.4, 0.4], castshadow=False)
    # at rest, the lowest foot vertex gives the floor and the shoulder anchors the set-up
    probe = spec.compile()
    d = mujoco.MjData(probe)
    home = icub.home_pose(probe, home_overrides)
    d.qpos[:] = home
    mujoco.mj_kinematics(probe, d)
    floor = -icub.lowest_point(probe, d)
    root.pos = [0.0, 0.0, floor]
    shoulder = d.body(cfg.shoulder_body).xpos + np.array([0.0, 0.0, floor])
    places = robot_places(cfg.setup, shoulder)
    add_setup(spec, cfg.setup, places, filled)
    model = spec.compile()
    joints = controlled_joints(cfg)
    for j in joints:
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) < 0:
            raise KinegenError(f"field 'robot.arm_joints': no joint named {j!r} in {cfg.model}")
    return Scene(model, home, joints, velocity_limits(cfg, joints), places, floor, float(cfg.setup.reach_scale),
                 filled, {"shoulder": shoulder.tolist(), "model": cfg.model})
