"""The hand's path between two places and its timing from a velocity profile.

Path: straight out of the start place (backwards out of a shelf, lifting off the board; up off the
scale), a cubic Bezier tangent to both straight pieces, and straight into the goal: the glass
clears the shelf edge and the direction of motion never jumps. Timing: the
profile's own travelled distance S(t) is rescaled to the path's length L, s(t) = L S(t) / S(T):
the hand's speed along the path is the profile times k = L / S(T) (the speed scale, reported).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegen.errors import KinegenError
from kinegen.robot.setup import Place


def exit_vector(place: Place, cfg, glass_radius: float) -> np.ndarray:
    """The straight piece out of (or into) a place: clear of the shelf's front edge, or up off the scale."""
    if place.front_x is None:
        return np.array([0.0, 0.0, cfg.scale_lift])
    back = place.centre[0] - place.front_x + glass_radius + cfg.margin
    return np.array([-back, 0.0, cfg.lift])


@dataclass
class HandPath:
    points: np.ndarray   # (n, 3) dense samples from start to goal
    arc: np.ndarray      # (n,) arc length at each sample, from 0 to `length`

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    def at(self, s: np.ndarray) -> np.ndarray:
        """Positions at arc lengths s (m), linear between the dense samples."""
        s = np.clip(np.asarray(s, float), 0.0, self.length)
        return np.stack([np.interp(s, self.arc, self.points[:, i]) for i in range(3)], axis=-1)


def transport_path(start: Place, goal: Place, cfg, glass_radius: float) -> HandPath:
    n = int(cfg.samples)
    e0 = start.centre + exit_vector(start, cfg, glass_radius)
    e1 = goal.centre + exit_vector(goal, cfg, glass_radius)
    u0, u1 = e0 - start.centre, e1 - goal.centre
    h = float(cfg.handle)
    c0, c1 = e0 + h * u0 / np.linalg.norm(u0), e1 + h * u1 / np.linalg.norm(u1)
    u = np.linspace(0.0, 1.0, n)[:, None]
    curve = (1 - u) ** 3 * e0 + 3 * (1 - u) ** 2 * u * c0 + 3 * (1 - u) * u ** 2 * c1 + u ** 3 * e1
    line = lambda a, b, k: a + np.linspace(0.0, 1.0, k)[:, None] * (b - a)
    pts = np.concatenate([line(start.centre, e0, n // 10)[:-1], curve, line(e1, goal.centre, n // 10)[1:]])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return HandPath(pts, arc)


def shelf_clearance(path: HandPath, places: dict[str, Place], glass_height: float) -> float:
    """Smallest gap (m) between the glass and the boards of the shelves it passes inside; < 0: a collision.

    0 is the glass standing on its board at the start or end of the path.
    """
    worst = np.inf
    for p in places.values():
        if p.front_x is None:
            continue
        inside = (path.points[:, 0] > p.front_x) & (np.abs(path.points[:, 1] - p.centre[1]) < 0.03)
        if not inside.any():
            continue
        z = path.points[inside, 2]
        # only the board this glass stands on or below: glasses at other heights are not in the way
        near = np.abs(z - p.centre[2]) < glass_height
        if near.any():
            worst = min(worst, float((z[near] - glass_height / 2 - p.support_z).min() + 1e-9))
            if p.ceiling_z is not None:
                worst = min(worst, float(p.ceiling_z - (z[near] + glass_height / 2).max()))
    return worst


@dataclass
class Timing:
    t: np.ndarray        # control times (s), from 0 to the profile's duration
    s: np.ndarray        # arc length along the path at each time (m)
    speed: np.ndarray    # target hand speed at each time (m/s) = k * profile
    k: float             # speed scale, robot / human


def time_profile(profile: np.ndarray, fs: float, length: float, rate: float) -> Timing:
    """s(t) at the control rate from a velocity profile sampled at fs (m/s)."""
    profile = np.asarray(profile, float)
    if profile.ndim != 1 or len(profile) < 3 or not np.all(np.isfinite(profile)) or profile.min() < 0:
        raise KinegenError("a velocity profile to replay must be a finite, non-negative 1-D array of >= 3 samples")
    # the profile starts and ends at rest: the 5 % threshold cut leaves its first and last sample above 0
    v = np.concatenate([[0.0], profile, [0.0]])
    tp = np.arange(len(v)) / fs
    t = np.arange(0.0, tp[-1] + 1e-9, 1.0 / rate)
    vt = np.interp(t, tp, v)
    travelled = np.concatenate([[0.0], np.cumsum((vt[1:] + vt[:-1]) / 2 * np.diff(t))])
    if travelled[-1] <= 0:
        raise KinegenError("a velocity profile to replay must move (its integral is 0)")
    k = length / travelled[-1]
    return Timing(t, k * travelled, k * vt, float(k))
