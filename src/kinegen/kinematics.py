"""Kinematic features of one velocity profile (the paper's Section C): MD, AD/MD, PA.

Shared by the data calibration and the evaluation so both measure the same way.
"""

from __future__ import annotations

import numpy as np


def movement_duration(profile: np.ndarray, fs: float) -> float:
    """MD in seconds: the number of samples of the segmented profile times the sample period."""
    return len(profile) / fs


def acceleration_fraction(profile: np.ndarray) -> float:
    """AD/MD: position of the velocity peak as a fraction of the movement (0 = start, 1 = end)."""
    n = len(profile)
    if n < 2:
        return 0.0
    return float(np.argmax(profile)) / (n - 1)


def peak_amplitude(profile: np.ndarray) -> float:
    """PA: the peak of the velocity norm, in the profile's unit (m/s)."""
    return float(np.max(profile))


def features(profile: np.ndarray, fs: float) -> dict[str, float]:
    """All three features of one profile, keyed as in the paper."""
    return {"MD": movement_duration(profile, fs), "AD/MD": acceleration_fraction(profile),
            "PA": peak_amplitude(profile)}
