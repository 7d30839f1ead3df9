"""Property interpolation: what a conditional generator does between the classes.

For weights from 1 to 2 (careful and not careful), the mean duration and the mean profile on a
normalised time grid of `n` samples each; `monotone` says whether the mean duration moves
monotonically from one class's value to the other's (as heavier glasses are carried more slowly).
"""

from __future__ import annotations

import numpy as np

from kinegen.data.preprocessing import to_phase_grid
from kinegen.kinematics import movement_duration


def interpolate(model, fs: float, weights: np.ndarray, n: int = 300, seed: int = 0, grid: int = 64) -> dict:
    out = {"weights": [float(w) for w in weights]}
    for careful in (False, True):
        durations, profiles = [], []
        for w in weights:
            samples = model.sample(n, float(w), float(careful), np.random.default_rng(seed))
            durations.append(float(np.mean([movement_duration(p, fs) for p in samples])))
            profiles.append(np.mean([to_phase_grid(p, grid) for p in samples], axis=0).tolist())
        steps = np.diff(durations)
        key = "careful" if careful else "not careful"
        out[key] = {"mean_duration_s": durations, "mean_profile": profiles,
                    "monotone": bool(np.all(steps >= -0.01 * np.abs(durations[0])) or
                                     np.all(steps <= 0.01 * np.abs(durations[0])))}
    return out
