"""Profiles as the network sees them, and back.

"grid" (the flow's first design): each profile resampled to `size` sample-centred phases of its own
duration (linear interpolation), every position valid; a sample is resampled to its drawn length.
"own": each profile at its own samples, left-aligned and zero-padded to `size` (the longest training
profile, rounded up to a multiple of 4), with a mask of the valid samples that the loss honours
and the network reads as a second channel; a sample is cut at its drawn length, so nothing is
interpolated and the sample-to-sample structure (jerk, small sub-movements) is modelled, not made
by resampling.
"""

from __future__ import annotations

import math

import numpy as np

from kinegen.data.preprocessing import to_phase_grid

LENGTHS = ("grid", "own")


def padded_size(lengths: np.ndarray) -> int:
    """The smallest multiple of 4 (the U-Net halves twice) holding the longest profile."""
    return max(8, 4 * math.ceil(int(np.max(lengths)) / 4))


def encode(profiles: list[np.ndarray], mode: str, size: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, size) values and (n, size) masks (1 where a position is a real sample)."""
    if mode == "grid":
        x = np.array([to_phase_grid(p, size) for p in profiles])
        return x, np.ones_like(x)
    x, mask = np.zeros((len(profiles), size)), np.zeros((len(profiles), size))
    for i, p in enumerate(profiles):
        n = min(len(p), size)
        x[i, :n], mask[i, :n] = p[:n], 1.0
    return x, mask


def masks(lengths: np.ndarray, mode: str, size: int) -> np.ndarray:
    """The masks `encode` would give profiles of these lengths."""
    if mode == "grid":
        return np.ones((len(lengths), size))
    return (np.arange(size)[None, :] < np.minimum(lengths, size)[:, None]).astype(float)


def decode(x: np.ndarray, lengths: np.ndarray, mode: str) -> list[np.ndarray]:
    """Each row rendered at its length, speeds kept >= 0."""
    if mode == "grid":
        return [np.clip(to_phase_grid(s, int(n)), 0, None) for s, n in zip(x, lengths)]
    return [np.clip(s[: int(n)], 0, None) for s, n in zip(x, lengths)]
