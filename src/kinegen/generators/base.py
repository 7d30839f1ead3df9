"""What a per-class generator does: fit on one class's real profiles, sample profiles in m/s, save.

TimeGAN (kinegen.models) trains through Lightning in the train stage; the generators here fit in
closed form and follow this interface, so the train stage, the evaluation and the robot treat
their outputs the same way.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from kinegen.data.profiles import ProfileSet


class Generator(Protocol):
    def fit(self, real: ProfileSet) -> "Generator":
        """Fit on the real profiles of one class (m/s, own lengths, at real.fs)."""

    def sample(self, n: int, rng: np.random.Generator) -> list[np.ndarray]:
        """n new profiles in m/s at the fitted rate, each with its own length."""

    def state(self) -> dict:
        """Plain numbers and lists: enough to rebuild the fitted generator."""
