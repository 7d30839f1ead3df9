"""Headless video and keyframes of a replay (MuJoCo's renderer; MUJOCO_GL=egl on machines without a display)."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np

from kinegen.robot.scene import Scene


def camera(cfg) -> mujoco.MjvCamera:
    cam = mujoco.MjvCamera()
    cam.lookat[:] = cfg.lookat
    cam.distance, cam.azimuth, cam.elevation = cfg.distance, cfg.azimuth, cfg.elevation
    return cam


def frames(scene: Scene, qpos: np.ndarray, cfg) -> list[np.ndarray]:
    """RGB frames of the trajectory at cfg.fps (the trajectory is at the control rate)."""
    m = scene.model
    d = mujoco.MjData(m)
    step = max(1, int(round(cfg.control_rate / cfg.fps)))
    cam = camera(cfg)
    out = []
    with mujoco.Renderer(m, int(cfg.height), int(cfg.width)) as renderer:
        # software OpenGL (no GPU) spends half of each frame on shadows: cfg.shadows=false halves it
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(cfg.get("shadows", True))
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = bool(cfg.get("reflections", True))
        for q in qpos[::step]:
            d.qpos[:] = q
            mujoco.mj_kinematics(m, d)
            renderer.update_scene(d, cam)
            out.append(renderer.render().copy())
    return out


def write_video(path: Path, images: list[np.ndarray], fps: float) -> Path:
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    imageio.mimwrite(tmp, images, fps=fps, codec="libx264", macro_block_size=8)
    tmp.replace(path)
    return path


def keyframe_strip(images: list[np.ndarray], n: int) -> np.ndarray:
    """n evenly spaced frames side by side, first and last included."""
    idx = np.linspace(0, len(images) - 1, n).round().astype(int)
    return np.concatenate([images[i] for i in idx], axis=1)


def write_png(path: Path, image: np.ndarray) -> Path:
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp.png")
    imageio.imwrite(tmp, image)
    tmp.replace(path)
    return path
