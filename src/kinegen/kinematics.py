"""Kinematic features of one velocity profile: the paper's MD, AD/MD, PA and two more.

Shared by the data calibration, the generators and the evaluation so all measure the same way.
Sample convention: a profile of n samples at fs spans n / fs seconds (MD), and its peak's
sample i covers [i / fs, (i + 1) / fs), so the peak sits at (argmax + 0.5) / fs (AD) and
AD/MD = (argmax + 0.5) / n: a symmetric profile gives exactly 0.5 whatever its length.
"""

from __future__ import annotations

import numpy as np


def movement_duration(profile: np.ndarray, fs: float) -> float:
    """MD in seconds: the number of samples of the segmented profile times the sample period."""
    return len(profile) / fs


def acceleration_fraction(profile: np.ndarray) -> float:
    """AD/MD: time to the velocity peak over the movement's duration (0 = start, 1 = end)."""
    n = len(profile)
    if n < 2:
        return 0.0
    return (float(np.argmax(profile)) + 0.5) / n


def peak_amplitude(profile: np.ndarray) -> float:
    """PA: the peak of the velocity norm, in the profile's unit (m/s)."""
    return float(np.max(profile))


def travelled_distance(profile: np.ndarray, fs: float) -> float:
    """Path length in metres: the speed integrated over the movement (rectangle rule)."""
    return float(np.sum(profile) / fs)


def log_dimensionless_jerk(profile: np.ndarray, fs: float) -> float:
    """Smoothness (Balasubramanian et al. 2015, speed-based LDLJ): -ln(T^3 / v_peak^2 * int jerk^2).

    Higher (less negative) is smoother; jerk is the second difference of the speed.
    """
    v = np.asarray(profile, dtype=float)
    if len(v) < 4 or v.max() <= 0:
        return float("nan")
    duration = len(v) / fs
    jerk = np.diff(v, 2) * fs ** 2
    return float(-np.log(duration ** 3 / v.max() ** 2 * np.sum(jerk ** 2) / fs))


def features(profile: np.ndarray, fs: float) -> dict[str, float]:
    """The paper's three features of one profile, keyed as in the paper."""
    return {"MD": movement_duration(profile, fs), "AD/MD": acceleration_fraction(profile),
            "PA": peak_amplitude(profile)}
