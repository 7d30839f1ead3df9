"""Time to replay one transport on the simulated iCub, per class-typical duration, and to render it.

python benchmarks/replay_speed.py [--repeats 5]
Minimum-jerk profiles with the surrogate's mean class durations (MD); path A-lower-left -> scale.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from common import machine, median_ms, table  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from kinegen.robot import render  # noqa: E402
from kinegen.robot.ik import GlassIK  # noqa: E402
from kinegen.robot.replay import replay  # noqa: E402
from kinegen.robot.scene import build_scene  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf" / "robot" / "icub.yaml"
DURATIONS = {"W1-NC": 1.44, "W2-NC": 1.61, "W1-C": 2.62, "W2-C": 3.04}  # paper's mean MD (s)


def min_jerk(duration: float, fs: float = 22.0) -> np.ndarray:
    t = np.arange(0.0, duration, 1 / fs) / duration
    v = 30 * t ** 2 * (1 - t) ** 2 * 0.5 / 1.875
    return v[v >= 0.05 * v.max()]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--tiny", action="store_true", help="one class, a 2 fps render: that the script runs")
    parser.add_argument("--no-shadows", action="store_true", help="render without shadows and reflections "
                        "(the smoke profile's; about half the time per frame in software OpenGL)")
    args = parser.parse_args()
    cfg = OmegaConf.load(CONF)
    durations = dict(list(DURATIONS.items())[:1]) if args.tiny else DURATIONS
    if args.tiny:
        cfg.render.fps = 2
    if args.no_shadows:
        cfg.render.shadows = cfg.render.reflections = False
    OmegaConf.update(cfg, "render.control_rate", cfg.control_rate)
    started = time.perf_counter()
    scene = build_scene(cfg, filled=True)
    build_ms = 1000 * (time.perf_counter() - started)
    ik = GlassIK(scene, cfg.ik)
    rows = []
    for name, duration in durations.items():
        profile = min_jerk(duration)
        rp = replay(scene, cfg, profile, 22.0, "A-lower-left", "scale", ik=ik)
        ms = median_ms(lambda: replay(scene, cfg, profile, 22.0, "A-lower-left", "scale", ik=ik), args.repeats, 1)
        t = time.perf_counter()
        frames = render.frames(scene, rp.qpos, cfg.render)
        render_s = time.perf_counter() - t
        rows.append((name, duration, len(rp.t), ms, ms / len(rp.t), 100 * rp.summary["speed_rel_rmse"],
                     len(frames), render_s))
    print(f"{machine()}; scene build {build_ms:.0f} ms; render {cfg.render.width}x{cfg.render.height} "
          f"at {cfg.render.fps} fps{'' if cfg.render.shadows else ', no shadows or reflections'}")
    print(table(rows, ("class", "MD s", "steps", "replay ms", "ms/step", "speed err %", "frames", "render s")))


if __name__ == "__main__":
    main()
