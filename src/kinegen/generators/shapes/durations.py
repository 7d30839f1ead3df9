"""Movement duration given the object's properties: a location-scale model with empirical residuals.

log MD = mu(p) + sigma(p) * z, with mu and log sigma linear in every product of the properties
(all interaction terms: for two properties 1, p1, p2, p1 p2; each property on [0, 1]), so exact at
the classes of a full factorial scheme and interpolated between them (the products are of the
properties' offsets from their mean over the fitted combinations: the same function space, but a
direction the data never varies gets no effect from the least-squares minimum-norm solution, so a
level never seen is given its nearest seen level's durations, not an arbitrary extrapolation), and z drawn
from the pooled standardised residuals of all classes (a Gaussian-kernel smoothed empirical
distribution), so skew and hesitation outliers carry over without assuming a normal shape.

`smoothing`: "kde" (a residual plus kernel noise: the drawn spread is sqrt(1 + h^2 / s^2) times the
residuals', 4-7 % wider at these sizes) or "shrunk" (the shrunk smoothed bootstrap, Silverman 1986
§6.4.1: residual and noise scaled back towards the residuals' mean so the drawn variance equals theirs).

Persons (optional, `fit(..., persons=)`): a sample as a training person draws a standardised residual
of that person's own trials (the same smoothing), so each person keeps their own durations and the
population (persons in proportion to their trials) the pooled ones; a new person is a random
intercept u ~ N(0, tau^2) (tau^2 by the method of moments: the variance of the person means less
their sampling variance) plus a residual of the within-person pool (each trial's offset from its
person's mean). Without persons: the pooled residuals.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field, fields

import numpy as np


def _rows(props) -> np.ndarray:
    """(n, properties) as floats; one row for a 1-D input."""
    a = np.asarray(props, dtype=float)
    return a if a.ndim == 2 else a.reshape(1, a.size)


def design(props: np.ndarray) -> np.ndarray:
    """Every product of a subset of the properties, smallest subsets first: [1, p1, p2, p1 p2] for two."""
    props = _rows(props)
    n, k = props.shape
    cols = [np.prod(props[:, list(subset)], axis=1) if subset else np.ones(n)
            for size in range(k + 1) for subset in itertools.combinations(range(k), size)]
    return np.column_stack(cols)


SMOOTHINGS = ("kde", "shrunk")


@dataclass
class DurationModel:
    mu: list = field(default_factory=list)
    log_sigma: list = field(default_factory=list)
    residuals: list = field(default_factory=list)
    bandwidth: float = 0.0
    smoothing: str = "kde"
    centre: list = field(default_factory=list)  # the properties' mean over the fitted combinations
    residual_persons: list = field(default_factory=list)  # each residual's person index ([]: no persons)
    person_sd: float = 0.0  # tau: the spread of person intercepts on the standardised scale

    def fit(self, log_duration: np.ndarray, props: np.ndarray, persons: np.ndarray | None = None) -> "DurationModel":
        """`persons`: each trial's index into the fitted person list, for the person effect (None: none)."""
        props = _rows(props)
        keys = sorted({tuple(p) for p in np.round(props, 6)})
        members = [np.all(np.round(props, 6) == k, axis=1) for k in keys]
        key_rows = np.array(keys, dtype=float).reshape(len(keys), props.shape[1])
        self.centre = key_rows.mean(0).tolist()
        x = design(key_rows - np.asarray(self.centre))
        means = np.array([log_duration[m].mean() for m in members])
        spread = [i for i, m in enumerate(members) if m.sum() > 1]  # a group of one trial has no std
        if not spread:
            raise ValueError("duration model: no combination of property values has two trials")
        stds = np.array([log_duration[members[i]].std(ddof=1) for i in spread])
        self.mu = np.linalg.lstsq(x, means, rcond=None)[0].tolist()
        self.log_sigma = np.linalg.lstsq(x[spread], np.log(np.maximum(stds, 1e-6)), rcond=None)[0].tolist()
        z = (log_duration - self.mean(props)) / self.sigma(props)
        self.residuals = z.tolist()
        self.bandwidth = float(1.06 * z.std() * len(z) ** (-1 / 5))
        if persons is not None:
            self._fit_persons(z, np.asarray(persons, int))
        return self

    @staticmethod
    def _within(z: np.ndarray, persons: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each residual's offset from its person's mean; the persons' means and trial counts."""
        ids, index, counts = np.unique(persons, return_inverse=True, return_counts=True)
        means = np.bincount(index, weights=z) / counts
        return z - means[index], means, counts.astype(float)

    def _fit_persons(self, z: np.ndarray, persons: np.ndarray) -> None:
        offsets, means, counts = self._within(z, persons)
        within_var = float(np.sum(offsets ** 2) / max(len(z) - len(means), 1))
        tau2 = max(float(np.var(means, ddof=1)) - float(np.mean(within_var / counts)), 0.0) if len(means) > 1 else 0.0
        self.residual_persons = persons.tolist()
        self.person_sd = float(np.sqrt(tau2))

    @classmethod
    def from_state(cls, state: dict) -> "DurationModel":
        """The model `vars()` saved; keys it no longer has (derived since, e.g. `within`) are dropped."""
        return cls(**{f.name: state[f.name] for f in fields(cls) if f.name in state})

    def _design(self, props: np.ndarray) -> np.ndarray:
        props = _rows(props)
        centre = np.asarray(self.centre) if self.centre else np.zeros(props.shape[1])
        return design(props - centre)

    def mean(self, props: np.ndarray) -> np.ndarray:
        return self._design(props) @ np.asarray(self.mu)

    def sigma(self, props: np.ndarray) -> np.ndarray:
        return np.exp(self._design(props) @ np.asarray(self.log_sigma))

    def _smoothed(self, pool: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
        """n draws of the pool plus kernel noise (shrunk: scaled back so the pool's spread is kept)."""
        z = rng.choice(pool, n) + rng.normal(0, self.bandwidth, n)
        if self.smoothing == "shrunk":
            centre, var = pool.mean(), max(pool.var(), 1e-12)
            z = centre + (z - centre) / np.sqrt(1 + self.bandwidth ** 2 / var)
        return z

    def sample(self, props: np.ndarray, rng: np.random.Generator, persons: np.ndarray | None = None) -> np.ndarray:
        """Durations in seconds, one per row of props; `persons`: each row's fitted person index, -1 for
        a new person (None, or a model fitted without persons: the pooled residuals)."""
        props = _rows(props)
        if persons is None or not self.residual_persons:
            return np.exp(self.mean(props) + self.sigma(props) * self._smoothed(np.asarray(self.residuals), len(props), rng))
        persons, of, r = np.asarray(persons, int), np.asarray(self.residual_persons), np.asarray(self.residuals)
        z = np.zeros(len(props))
        for j in sorted(set(persons.tolist())):
            rows = persons == j
            if j >= 0:
                z[rows] = self._smoothed(r[of == j], int(rows.sum()), rng)
            else:
                z[rows] = rng.normal(0, self.person_sd, int(rows.sum())) + self._smoothed(
                    self._within(r, of)[0], int(rows.sum()), rng)
        return np.exp(self.mean(props) + self.sigma(props) * z)
