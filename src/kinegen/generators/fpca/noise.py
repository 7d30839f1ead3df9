"""Measurement noise at the native rate, fitted on the training residuals and drawn anew.

Why: a sample's fine detail copied from its source trial left it a near-copy at native rate, and
every way of scattering that detail on the phase grid (cosine signs, sign windows, flat signs with a
drawn amplitude) was told apart from new people on the surrogate (docs/evaluation.md rounds 16-19).
The grid's fine components mix two things: shape (below about 2 Hz on the surrogate) and the
capture's noise (a plateau from about 2 Hz to the 6 Hz low-pass), and a grid frequency is a
different frequency in Hz for every duration. Here the noise is a process in Hz: the part of each
training trial's residual (its profile minus the render of its coarse components) above `from_hz`,
modelled as sigma(t) g(t), with sigma(t)^2 = a + b v(t)^2 (noise that grows with speed: time-stamp
jitter moves a marker by v dt) and g(t) a stationary Gaussian process with the pooled spectrum of
h / sigma. A sample keeps everything of its rendered profile below `from_hz` and takes a fresh
realisation above it, shaped by its own speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.fft import dct, idct

BIN_HZ = 0.5  # width of the frequency bins the pooled spectrum is kept in


def frequencies(length: int, fs: float) -> np.ndarray:
    """The frequency (Hz) of each orthonormal DCT-II coefficient of a signal of `length` samples."""
    return np.arange(length) * fs / (2 * length)


def high_band(signal: np.ndarray, fs: float, from_hz: float) -> np.ndarray:
    """The part of `signal` at and above `from_hz` (its DCT coefficients below it zeroed)."""
    c = dct(np.asarray(signal, float), norm="ortho")
    c[frequencies(len(c), fs) < from_hz] = 0.0
    return idct(c, norm="ortho")


@dataclass
class NativeNoise:
    """The fitted noise model of one class (JSON-ready through `state`)."""

    from_hz: float
    fs: float
    level: tuple[float, float]  # (a, b): sigma(t)^2 = a + b v(t)^2, in (m/s)^2 and 1
    power: list[float]  # the standardised noise's mean squared DCT coefficient per BIN_HZ bin from 0 Hz

    @classmethod
    def fit(cls, profiles: list[np.ndarray], smooth: list[np.ndarray], fs: float, from_hz: float) -> "NativeNoise":
        """`smooth`: each profile's coarse render (the same length); the noise is the residual's high band."""
        highs = [high_band(p - s, fs, from_hz) for p, s in zip(profiles, smooth)]
        kept = [p - h for p, h in zip(profiles, highs)]
        h2, v2 = np.concatenate([h ** 2 for h in highs]), np.concatenate([k ** 2 for k in kept])
        design = np.column_stack([np.ones_like(v2), v2])
        a, b = np.linalg.lstsq(design, h2, rcond=None)[0]
        if a <= 0 or b < 0:  # a fit outside the model's range: constant noise at the mean level
            a, b = float(h2.mean()), 0.0
        bins = int(np.ceil(fs / 2 / BIN_HZ)) + 1
        total, count = np.zeros(bins), np.zeros(bins)
        for h, k in zip(highs, kept):
            f = frequencies(len(h), fs)
            band = f >= from_hz
            which = (f[band] / BIN_HZ).astype(int)
            np.add.at(total, which, (dct(h / np.sqrt(a + b * k ** 2), norm="ortho") ** 2)[band])
            np.add.at(count, which, 1)
        power = np.where(count > 0, total / np.maximum(count, 1), 0.0)
        return cls(float(from_hz), float(fs), (float(a), float(b)), power.tolist())

    def redrawn(self, profile: np.ndarray, smooth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """`profile` with its residual's band above `from_hz` (against `smooth`, its coarse render)
        replaced by a fresh draw of the fitted noise, shaped by the profile's own speed; speeds >= 0."""
        kept = profile - high_band(profile - smooth, self.fs, self.from_hz)
        f = frequencies(len(profile), self.fs)
        power = np.asarray(self.power)[np.minimum((f / BIN_HZ).astype(int), len(self.power) - 1)]
        c = rng.standard_normal(len(profile)) * np.sqrt(power) * (f >= self.from_hz)
        a, b = self.level
        return np.maximum(kept + np.sqrt(a + b * kept ** 2) * idct(c, norm="ortho"), 0.0)

    def state(self) -> dict:
        return {"from_hz": self.from_hz, "fs": self.fs, "level": list(self.level), "power": list(self.power)}

    @classmethod
    def from_state(cls, state: dict) -> "NativeNoise":
        return cls(float(state["from_hz"]), float(state["fs"]), tuple(state["level"]), list(state["power"]))
