"""Profiles as peak-normalised shapes on a phase grid, their principal components, and back.

The grid is a setting: 64 phases (the first design) or `auto`, as many as the longest training
trial has samples, so that no trial is averaged down onto fewer phases than it has samples (the
surrogate's careful trials run to 133 samples; through 64 phases their reconstructions alone were
told apart at native rate, AUC 0.95). A shape is rendered at any length by a cubic spline through
the grid (C2: no kink at a grid point, unlike a linear upsampling).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from kinegen.data.preprocessing import to_phase_grid

MIN_GRID = 16


def grid_size(setting: int | str, lengths: np.ndarray) -> int:
    """`auto`: the longest profile's samples (at least MIN_GRID); else the number given."""
    return max(MIN_GRID, int(np.max(lengths))) if setting == "auto" else int(setting)


def phases(grid: int) -> np.ndarray:
    return (np.arange(grid) + 0.5) / grid


def on_grid(profile: np.ndarray, grid: int) -> np.ndarray:
    """A profile at `grid` sample-centred phases of its own duration, through a cubic spline of its
    samples (linear below 4 samples): with `render`'s spline back, a round trip that keeps the
    sample-to-sample smoothness the native-rate tests read (a linear resampling put kinks at the
    samples, read as jerk: a full basis's reconstructions of the surrogate's trials were told apart
    at 0.59-0.62)."""
    if len(profile) < 4:
        return to_phase_grid(profile, grid)
    return CubicSpline(phases(len(profile)), profile)(phases(grid))


def shapes_of(profiles: list[np.ndarray], grid: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, grid) shapes over their peaks, and the peaks."""
    peaks = np.array([max(float(np.max(p)), 1e-9) for p in profiles])
    return np.array([on_grid(p, grid) for p in profiles]) / peaks[:, None], peaks


@dataclass
class Basis:
    """The mean shape and the leading components that explain `variance` of the shapes' variance."""

    mean: np.ndarray
    components: np.ndarray  # (K, grid)
    variances: np.ndarray  # (K,) the shapes' variance along each component

    @classmethod
    def fit(cls, shapes: np.ndarray, variance: float, max_components: int) -> "Basis":
        mean = shapes.mean(0)
        _, sv, vt = np.linalg.svd(shapes - mean, full_matrices=False)
        share = np.cumsum(sv ** 2) / max(np.sum(sv ** 2), 1e-12)
        k = int(min(np.searchsorted(share, variance) + 1, max_components, len(shapes) - 2))
        return cls(mean, vt[:k], sv[:k] ** 2 / max(len(shapes) - 1, 1))

    def scores(self, shapes: np.ndarray) -> np.ndarray:
        return (shapes - self.mean) @ self.components.T

    def shapes(self, scores: np.ndarray) -> np.ndarray:
        return np.clip(self.mean + scores @ self.components, 0, None)


def render_many(shapes: np.ndarray, lengths, peaks) -> list[np.ndarray]:
    """Grid shapes (n, grid) each at its own number of samples through a cubic spline, scaled to its
    peak, speeds kept >= 0. The shapes share their knots, so one spline fit solves them all (a
    spline object per shape spent ~0.5 ms each on input checks: 12 of fpca's 13 s fit on handovers);
    each profile is then evaluated from its own coefficients, the end pieces extended as scipy's
    PPoly does."""
    shapes, lengths = np.atleast_2d(np.asarray(shapes, float)), np.asarray(lengths, int)
    spline = CubicSpline(phases(shapes.shape[1]), shapes, axis=1)
    c, knots = spline.c, spline.x  # c: (4, grid - 1, n), highest power first
    t = np.concatenate([(np.arange(n) + 0.5) / n for n in lengths])
    who = np.repeat(np.arange(len(shapes)), lengths)
    j = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    dx = t - knots[j]
    speed = np.clip(((c[0, j, who] * dx + c[1, j, who]) * dx + c[2, j, who]) * dx + c[3, j, who], 0, None)
    return [v * peak / max(float(v.max()), 1e-12) for v, peak in zip(np.split(speed, np.cumsum(lengths)[:-1]), peaks)]


def render(shape: np.ndarray, length: int, peak: float) -> np.ndarray:
    """One grid shape at `length` samples (`render_many`)."""
    return render_many(shape[None, :], [length], [peak])[0]
