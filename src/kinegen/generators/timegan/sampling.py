"""Generating synthetic velocity profiles in physical units from a trained TimeGAN.

Lengths: `copy` reuses the real lengths (the reference), `empirical` draws them from a smoothed
(Gaussian kernel, Silverman bandwidth) distribution of the class's real lengths. Only a model
trained with masked losses can use them; a reference (unmasked) model always generates the padded
length. Each profile is then restored to its own length the paper's way: values under
`threshold` (0.005 m/s) are dropped.
"""

from __future__ import annotations

import numpy as np
import torch

from kinegen.data.preprocessing import MinMaxScaler, restore_length
from kinegen.errors import located
from kinegen.generators.timegan.module import TimeGAN


def sample_lengths(real_lengths: np.ndarray, n: int, how: str, rng: np.random.Generator,
                   max_length: int, min_length: int = 2) -> np.ndarray:
    real_lengths = np.asarray(real_lengths)
    if how == "copy":
        return np.resize(real_lengths, n)
    if how == "empirical":
        bandwidth = 1.06 * real_lengths.std() * len(real_lengths) ** (-1 / 5)
        draws = rng.choice(real_lengths, size=n) + rng.normal(0, bandwidth, size=n)
        return np.clip(np.round(draws), min_length, max_length).astype(np.int64)
    raise located(f"must be 'copy' or 'empirical', got {how!r}", field="generation.lengths")


def generate_profiles(model: TimeGAN, scaler: MinMaxScaler, lengths: np.ndarray, padded_length: int,
                      threshold: float = 0.005, batch_size: int = 512) -> list[np.ndarray]:
    """Synthetic profiles in m/s, each cut to its length (masked models) and restored."""
    masked = bool(model.hparams.masked_losses)
    steps = torch.as_tensor(lengths if masked else np.full(len(lengths), padded_length))
    out: list[np.ndarray] = []
    for start in range(0, len(steps), batch_size):
        chunk = steps[start:start + batch_size]
        scaled = model.generate(chunk, padded_length).squeeze(-1).cpu().double().numpy()
        for row, length in zip(scaled, chunk.tolist()):
            out.append(restore_length(scaler.inverse(row[:length]), threshold))
    return out
