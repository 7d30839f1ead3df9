"""Movement duration given the object's properties: a location-scale model with empirical residuals.

log MD = mu(p) + sigma(p) * z, with mu and log sigma bilinear in the properties (p = weight and
careful, each scaled to [0, 1]: exact at the four classes, interpolated between them) and z drawn
from the pooled standardised residuals of all classes (a Gaussian-kernel smoothed empirical
distribution), so skew and hesitation outliers carry over without assuming a normal shape.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def design(props: np.ndarray) -> np.ndarray:
    """[1, w, c, w c] for rows of (w, c)."""
    props = np.atleast_2d(props)
    return np.column_stack([np.ones(len(props)), props[:, 0], props[:, 1], props[:, 0] * props[:, 1]])


@dataclass
class DurationModel:
    mu: list = field(default_factory=list)
    log_sigma: list = field(default_factory=list)
    residuals: list = field(default_factory=list)
    bandwidth: float = 0.0

    def fit(self, log_duration: np.ndarray, props: np.ndarray) -> "DurationModel":
        groups = {tuple(p) for p in np.round(props, 6)}
        keys = sorted(groups)
        x = design(np.array(keys))
        means = np.array([log_duration[np.all(np.round(props, 6) == k, axis=1)].mean() for k in keys])
        stds = np.array([log_duration[np.all(np.round(props, 6) == k, axis=1)].std(ddof=1) for k in keys])
        self.mu = np.linalg.lstsq(x, means, rcond=None)[0].tolist()
        self.log_sigma = np.linalg.lstsq(x, np.log(stds), rcond=None)[0].tolist()
        z = (log_duration - self.mean(props)) / self.sigma(props)
        self.residuals = z.tolist()
        self.bandwidth = float(1.06 * z.std() * len(z) ** (-1 / 5))
        return self

    def mean(self, props: np.ndarray) -> np.ndarray:
        return design(props) @ np.asarray(self.mu)

    def sigma(self, props: np.ndarray) -> np.ndarray:
        return np.exp(design(props) @ np.asarray(self.log_sigma))

    def sample(self, props: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Durations in seconds, one per row of props."""
        props = np.atleast_2d(props)
        z = rng.choice(np.asarray(self.residuals), len(props)) + rng.normal(0, self.bandwidth, len(props))
        return np.exp(self.mean(props) + self.sigma(props) * z)
