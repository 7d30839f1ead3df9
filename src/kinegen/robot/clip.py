"""One profile replayed by iCub and filmed: the replay, its speed figure, an MP4 and a keyframe strip.

For showing a generator's motion beside numbers (the benchmark's one clip per dataset); the
replay stage's side-by-side synthetic / real recording is kinegen.stages.replay.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from kinegen.files import atomic_write
from kinegen.plots import save_figure
from kinegen.robot import render
from kinegen.robot.figures import speed_figure
from kinegen.robot.replay import replay
from kinegen.robot.scene import build_scene, glass_filled


def replay_clip(rc, profile: np.ndarray, fs: float, levels: dict, out: Path, title: str) -> dict:
    """Replay `profile` (sampled at fs) along the configured path; files under `out`; the replay's summary."""
    out.mkdir(parents=True, exist_ok=True)
    scene = build_scene(rc, filled=glass_filled(rc, levels))
    rp = replay(scene, rc, profile, fs, rc.replay.start, rc.replay.goal)
    save_figure(speed_figure({title: rp}, ""), out / "speed.png")
    summary = dict(rp.summary)
    if rc.render.enabled:
        began = time.perf_counter()
        images = render.frames(scene, rp.qpos, rc.render)
        render.write_video(out / "replay.mp4", images, rc.render.fps)
        render.write_png(out / "keyframes.png", render.keyframe_strip(images, int(rc.render.keyframes)))
        summary["render_s"] = time.perf_counter() - began
    atomic_write(out / "summary.json", json.dumps(summary, indent=1))
    return summary
