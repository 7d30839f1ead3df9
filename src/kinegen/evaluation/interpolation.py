"""Property interpolation: what a generator conditioned on properties does between the levels.

For every property of the scheme, its value moves in `steps` even steps from its lowest level to
its highest (ordered levels through the numbers between them where the levels are numbers, a
continuous property over its levels found in the data), once for each level combination of the
other properties. Per step: the mean duration and the mean profile on a normalised time grid.
Two parts of a model answer separately, and are labelled so:
- `monotone`: whether the mean duration moves monotonically (as heavier glasses are carried more
  slowly). For the flow this is its duration model's (generators/shapes/durations.py: a
  location-scale model of log duration given the properties), not the flow network's;
- `shape_distance` / `shape_steady`: how far each step's mean shape (normalised to its own peak)
  lies from the first step's, and whether that distance grows steadily: the flow network's own
  interpolation, between shapes it only saw at the levels.
"""

from __future__ import annotations

import itertools

import numpy as np

from kinegen.data.preprocessing import to_phase_grid
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition
from kinegen.kinematics import movement_duration
from kinegen.scheme import Property, Scheme


def _path(prop: Property, steps: int) -> list | None:
    """Values from the lowest level to the highest; None where the levels are not numbers."""
    levels = prop.levels or ()
    try:
        lo, hi = float(levels[0].value), float(levels[-1].value)
    except (TypeError, ValueError, IndexError):
        return None
    return [float(v) for v in np.linspace(lo, hi, steps)] if len(levels) > 1 else None


def interpolate(model, scheme: Scheme, fs: float, steps: int = 6, n: int = 300, seed: int = 0,
                grid: int = 64) -> list[dict]:
    """One result per property that has a path between its levels."""
    out = []
    for prop in scheme.properties:
        values = _path(prop, steps)
        if values is None:
            continue
        others = [p for p in scheme.properties if p is not prop]
        curves = {}
        for combo in itertools.product(*[p.levels for p in others]):
            key = ", ".join(lv.word for lv in combo) or "all"
            durations, profiles = [], []
            for v in values:
                cond = Condition.of_values(scheme, {prop.name: v, **{p.name: lv.value for p, lv in zip(others, combo)}})
                samples = model.sample(n, cond, np.random.default_rng(seed))
                if not samples:
                    raise KinegenError(f"interpolation: no profile sampled at {prop.name} = {v:g}")
                durations.append(float(np.mean([movement_duration(p, fs) for p in samples])))
                profiles.append(np.mean([to_phase_grid(p, grid) for p in samples], axis=0).tolist())
            step = np.diff(durations)
            shapes = [np.asarray(p) / max(np.max(p), 1e-12) for p in profiles]
            distance = [float(np.sqrt(np.mean((s - shapes[0]) ** 2))) for s in shapes]
            curves[key] = {"mean_duration_s": durations, "mean_profile": profiles,
                           "monotone": bool(np.all(step >= -0.01 * np.abs(durations[0])) or
                                            np.all(step <= 0.01 * np.abs(durations[0]))),
                           "shape_distance": distance,
                           "shape_steady": bool(np.all(np.diff(distance) >= -0.1 * max(distance[-1], 1e-12)))}
        out.append({"property": prop.name, "values": values, "unit": prop.unit,
                    "labels": [prop.levels[0].label, prop.levels[-1].label], "curves": curves})
    return out
