"""Differential inverse kinematics of the glass with mink, inside joint position and velocity limits.

Only the configured joints (right arm, torso) move: every other DoF is frozen exactly by an
equality constraint. The glass's position is the task; keeping it upright and staying near the
rest pose are soft wishes with small costs.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from kinegen.errors import KinegenError
from kinegen.robot.scene import Scene


class GlassIK:
    def __init__(self, scene: Scene, cfg) -> None:
        self.scene, self.cfg = scene, cfg
        m = scene.model
        self.configuration = mink.Configuration(m)
        self.configuration.update(scene.home)
        self.position = mink.FrameTask("glass", "site", position_cost=cfg.position_cost, orientation_cost=0.0)
        self.upright = mink.AxisAlignTask("glass", "site", axis=(0.0, 0.0, 1.0), cost=cfg.orientation_cost)
        self.upright.set_target(np.array([0.0, 0.0, 1.0]))
        cost = np.full(m.nv, float(cfg.posture_cost))
        for j in scene.joints:
            if j.startswith("torso"):
                cost[m.jnt_dofadr[m.joint(j).id]] = float(cfg.torso_posture_cost)
        self.posture = mink.PostureTask(m, cost=cost)
        self.posture.set_target(scene.home)
        frozen = sorted(set(range(m.nv)) - set(scene.dof_indices.tolist()))
        self.constraints = [mink.DofFreezingTask(m, dof_indices=frozen)] if frozen else []
        self.limits = [mink.ConfigurationLimit(m), mink.VelocityLimit(m, scene.velocity_limits)]
        self.tasks = [self.position, self.upright, self.posture]

    @property
    def q(self) -> np.ndarray:
        return self.configuration.q.copy()

    def reset(self, q: np.ndarray | None = None) -> None:
        self.configuration.update(self.scene.home if q is None else q)

    def glass_position(self) -> np.ndarray:
        return self.configuration.get_transform_frame_to_world("glass", "site").translation()

    def _solve(self, target: np.ndarray, dt: float) -> None:
        self.position.set_target(mink.SE3.from_translation(np.asarray(target, float)))
        v = mink.solve_ik(self.configuration, self.tasks, dt, self.cfg.solver, damping=self.cfg.damping,
                          limits=self.limits, constraints=self.constraints)
        self.configuration.integrate_inplace(v, dt)

    def track(self, target: np.ndarray, dt: float) -> np.ndarray:
        """One control step towards a moving target; each substep stays within the velocity limits."""
        n = int(self.cfg.substeps)
        for _ in range(n):
            self._solve(target, dt / n)
        return self.q

    def reach(self, target: np.ndarray, dt: float = 0.01) -> np.ndarray:
        """Converge on a static target or refuse it, saying how close the arm gets."""
        target = np.asarray(target, float)
        for _ in range(int(self.cfg.max_iterations)):
            self._solve(target, dt)
            if np.linalg.norm(self.glass_position() - target) < self.cfg.tolerance * 0.5:
                return self.q
        err = float(np.linalg.norm(self.glass_position() - target))
        if err >= self.cfg.tolerance:
            shoulder = np.asarray(self.scene.info["shoulder"])
            raise KinegenError(
                f"IK target {np.round(target, 3).tolist()} m is unreachable for the glass: the closest pose is "
                f"{1000 * err:.1f} mm away (tolerance {1000 * self.cfg.tolerance:.1f} mm; "
                f"{np.linalg.norm(target - shoulder):.3f} m from the shoulder). Bring the places closer "
                f"(fields 'robot.setup.reach_scale', 'robot.setup.lateral_scale') or let the torso help "
                f"(field 'robot.use_torso').")
        return self.q

    def limit_hits(self, trajectory: np.ndarray) -> dict[str, int]:
        """Control steps at which each moved joint sits within `limit_margin` of a position limit."""
        m, out = self.scene.model, {}
        for j, qi in zip(self.scene.joints, self.scene.qpos_indices):
            lo, hi = m.jnt_range[m.joint(j).id]
            hits = int(np.sum((trajectory[:, qi] <= lo + self.cfg.limit_margin) |
                              (trajectory[:, qi] >= hi - self.cfg.limit_margin)))
            if hits:
                out[j] = hits
        return out


def site_poses(scene: Scene, trajectory: np.ndarray, site: str = "glass") -> tuple[np.ndarray, np.ndarray]:
    """World positions (n, 3) and rotation matrices (n, 3, 3) of a site along a qpos trajectory."""
    m = scene.model
    d = mujoco.MjData(m)
    sid = m.site(site).id
    pos, rot = np.empty((len(trajectory), 3)), np.empty((len(trajectory), 3, 3))
    for i, q in enumerate(trajectory):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        pos[i], rot[i] = d.site_xpos[sid], d.site_xmat[sid].reshape(3, 3)
    return pos, rot

