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

Persons (optional, `fit(..., persons=)`): a random intercept on the standardised scale, z = u_j + e,
u_j ~ N(0, tau^2) (tau^2 by the method of moments: the variance of the person means less their
sampling variance), each person's u_j its shrunk mean (the best linear unbiased predictor), e drawn
from the within-person residuals. A sample as a training person uses their u_j, as a new person a
u drawn from N(0, tau^2); without persons the pooled residuals as before.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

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
    person_effects: list = field(default_factory=list)  # u_j of each fitted person (in the fit's person order)
    person_sd: float = 0.0  # tau: the spread of person effects on the standardised scale
    within: list = field(default_factory=list)  # the residuals less their person's effect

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

    def _fit_persons(self, z: np.ndarray, persons: np.ndarray) -> None:
        ids = np.arange(int(persons.max()) + 1)
        counts = np.array([np.sum(persons == j) for j in ids], float)
        means = np.array([z[persons == j].mean() if counts[j] else 0.0 for j in ids])
        within_var = float(np.sum((z - means[persons]) ** 2) / max(len(z) - len(ids), 1))
        seen = counts > 0
        tau2 = max(float(np.var(means[seen], ddof=1)) - float(np.mean(within_var / counts[seen])), 0.0) \
            if seen.sum() > 1 else 0.0
        shrink = np.where(seen, tau2 / (tau2 + within_var / np.maximum(counts, 1)), 0.0) if tau2 > 0 else np.zeros(len(ids))
        self.person_effects = (shrink * means).tolist()
        self.person_sd = float(np.sqrt(tau2))
        self.within = (z - np.asarray(self.person_effects)[persons]).tolist()

    def _design(self, props: np.ndarray) -> np.ndarray:
        props = _rows(props)
        centre = np.asarray(self.centre) if self.centre else np.zeros(props.shape[1])
        return design(props - centre)

    def mean(self, props: np.ndarray) -> np.ndarray:
        return self._design(props) @ np.asarray(self.mu)

    def sigma(self, props: np.ndarray) -> np.ndarray:
        return np.exp(self._design(props) @ np.asarray(self.log_sigma))

    def sample(self, props: np.ndarray, rng: np.random.Generator, persons: np.ndarray | None = None) -> np.ndarray:
        """Durations in seconds, one per row of props; `persons`: each row's fitted person index, -1 for
        a new person (None, or a model fitted without persons: the pooled residuals)."""
        props = _rows(props)
        with_persons = persons is not None and len(self.person_effects) > 0
        r = np.asarray(self.within if with_persons else self.residuals)
        z = rng.choice(r, len(props)) + rng.normal(0, self.bandwidth, len(props))
        if self.smoothing == "shrunk":
            centre, var = r.mean(), max(r.var(), 1e-12)
            z = centre + (z - centre) / np.sqrt(1 + self.bandwidth ** 2 / var)
        if with_persons:
            persons = np.asarray(persons, int)
            new = rng.normal(0, self.person_sd, len(props))
            z = z + np.where(persons >= 0, np.asarray(self.person_effects)[np.maximum(persons, 0)], new)
        return np.exp(self.mean(props) + self.sigma(props) * z)
