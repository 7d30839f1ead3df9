"""Functional PCA per class: the textbook model for small sets of smooth curves, a baseline to beat.

Each real profile is put on a normalised phase grid (GRID points) and divided by its peak; a PCA of
those shapes keeps the fewest components that explain `variance` of their variance (at most
`max_components`), so a sample cannot carry roughness the people's shapes do not vary by. Each
trial becomes [its scores, log duration, log peak], standardised; a Gaussian mixture over those
vectors is chosen by held-out log-likelihood on a random `holdout` share of the class's trials
among: 1, 2, 4, ... components (full covariances, scikit-learn) and **one component per person**
(each person's mean, the pooled within-person covariance, weights by trials: persons as mixture
structure, so the people's own clusters are kept). The person model is kept beside the chosen
mixture whatever was chosen, so a sample can be asked as one training person (their component)
or as a new person (a person mean drawn from a Gaussian over the training people's means, random
effects, then the pooled within-person spread); by default it is the chosen mixture, the training
people's population. A sample is drawn from the mixture, its shape
rebuilt through the components, rendered at its own length by a cubic spline through the grid
points (C2: no kink at a grid point, unlike the linear upsampling that gives promp away), scaled
to its peak.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.stats import multivariate_normal

from kinegen.config_checks import require
from kinegen.data.preprocessing import to_phase_grid
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError, located
from kinegen.generators.base import Condition, FitContext, Generator, load_scheme, save_scheme
from kinegen.scheme import Scheme

GRID = 64
PHASE = (np.arange(GRID) + 0.5) / GRID
PERSONS = "persons"
STATE = ("variance", "max_components", "max_mixture", "holdout", "ridge", "fs", "chosen", "scores_held_out",
         "pca_mean", "components", "z_mean", "z_std", "mixture", "persons")  # what save writes and load reads


@dataclass
class Mixture:
    """Weights, means and covariances of a Gaussian mixture over standardised trial vectors."""

    weights: np.ndarray
    means: np.ndarray
    covs: np.ndarray

    def log_likelihood(self, x: np.ndarray) -> float:
        dens = sum(w * multivariate_normal(m, c, allow_singular=True).pdf(x)
                   for w, m, c in zip(self.weights, self.means, self.covs))
        return float(np.mean(np.log(np.maximum(dens, 1e-300))))

    def draw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        which = rng.choice(len(self.weights), n, p=self.weights / self.weights.sum())
        out = np.empty((n, self.means.shape[1]))
        for k in np.unique(which):
            idx = np.flatnonzero(which == k)
            out[idx] = rng.multivariate_normal(self.means[k], self.covs[k], len(idx))
        return out

    def to_dict(self) -> dict:
        return {"weights": self.weights.tolist(), "means": self.means.tolist(), "covs": self.covs.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "Mixture":
        return cls(np.asarray(d["weights"], float), np.asarray(d["means"], float), np.asarray(d["covs"], float))


def within_person(x: np.ndarray, persons: np.ndarray) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The persons (sorted), each one's mean, and every trial's offset from its person's mean."""
    names = sorted(set(persons))
    means = np.array([x[persons == p].mean(0) for p in names])
    return names, means, x - means[[names.index(p) for p in persons]]


def person_mixture(x: np.ndarray, persons: np.ndarray, ridge: float) -> Mixture:
    """One component per person: their mean, and their own covariance shrunk towards the pooled
    within-person one (as much weight as dims + 2 trials: a person with few trials gets mostly the
    pooled spread), ridge added; weights by trials."""
    names, means, within = within_person(x, persons)
    pooled = np.cov(within, rowvar=False)
    prior = x.shape[1] + 2
    covs = []
    for p in names:
        own = within[persons == p]
        scatter = own.T @ own
        covs.append((scatter + prior * pooled) / (len(own) + prior) + ridge * np.eye(x.shape[1]))
    weights = np.array([np.sum(persons == p) for p in names], float)
    return Mixture(weights / weights.sum(), means, np.array(covs))


def gaussian_mixture(x: np.ndarray, k: int, ridge: float, seed: int) -> Mixture:
    from sklearn.mixture import GaussianMixture

    gm = GaussianMixture(k, covariance_type="full", reg_covar=ridge, random_state=seed, n_init=2).fit(x)
    return Mixture(gm.weights_, gm.means_, gm.covariances_)


@dataclass
class FPCA(Generator):
    scope = "class"
    conditions = "class"
    takes_person = True

    variance: float = 0.9999  # of the peak-normalised shapes' variance the components keep
    max_components: int = 16
    max_mixture: int = 8  # most Gaussian components tried (1, 2, 4, ... up to this)
    holdout: float = 0.2  # share of the class's trials that choose the mixture by their likelihood
    ridge: float = 1e-3  # added to every covariance (standardised units)
    fs: float = 0.0
    chosen: str = ""
    scores_held_out: dict = field(default_factory=dict)
    pca_mean: list = field(default_factory=list)
    components: list = field(default_factory=list)
    z_mean: list = field(default_factory=list)
    z_std: list = field(default_factory=list)
    mixture: dict = field(default_factory=dict)
    persons: dict = field(default_factory=dict)  # names, their mixture, and the distribution of person means

    def __post_init__(self) -> None:
        require(0 < self.variance <= 1, "generator.model.variance", self.variance, "a share in (0, 1]")
        require(isinstance(self.max_components, int) and self.max_components >= 1, "generator.model.max_components",
                self.max_components, "an integer >= 1")
        require(isinstance(self.max_mixture, int) and self.max_mixture >= 1, "generator.model.max_mixture",
                self.max_mixture, "an integer >= 1")
        require(0 < self.holdout < 1, "generator.model.holdout", self.holdout, "a share in (0, 1)")
        require(self.ridge > 0, "generator.model.ridge", self.ridge, "a number > 0")

    def fit(self, real: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "FPCA":
        self._fitted_on(real, scheme)
        if len(real) < 8:
            raise KinegenError(f"fpca: {len(real)} profiles are too few to choose a mixture on held-out trials "
                               "(need 8)")
        self.fs = float(real.fs)
        peaks = np.array([max(float(np.max(p)), 1e-9) for p in real.profiles])
        shapes = np.array([to_phase_grid(p, GRID) for p in real.profiles]) / peaks[:, None]
        mean = shapes.mean(0)
        _, sv, vt = np.linalg.svd(shapes - mean, full_matrices=False)
        share = np.cumsum(sv ** 2) / max(np.sum(sv ** 2), 1e-12)
        k = int(min(np.searchsorted(share, self.variance) + 1, self.max_components, len(real) - 2))
        comps = vt[:k]
        durations = np.array([len(p) / real.fs for p in real.profiles])
        z = np.column_stack([(shapes - mean) @ comps.T, np.log(durations), np.log(peaks)])
        self.z_mean, self.z_std = z.mean(0).tolist(), (z.std(0) + 1e-9).tolist()
        x = (z - self.z_mean) / self.z_std
        persons = real.meta["subject"].astype(str) if "subject" in real.meta else np.full(len(real), "")
        self.persons, each = self._person_model(x, persons)
        self.chosen, mixture = self._choose(x, persons, seed, each)
        self.pca_mean, self.components, self.mixture = mean.tolist(), comps.tolist(), mixture.to_dict()
        return self

    def _person_model(self, x: np.ndarray, persons: np.ndarray) -> tuple[dict, Mixture | None]:
        """The person model kept for sample.person (and its mixture, the `persons` candidate fitted on
        every trial); ({}, None) without two named persons."""
        names = sorted(set(persons))
        if len(names) < 2 or "" in names:
            return {}, None
        each = person_mixture(x, persons, self.ridge)
        _, means, within = within_person(x, persons)
        ridge = self.ridge * np.eye(x.shape[1])
        model = {"names": names, "mixture": each.to_dict(), "mean": means.mean(0).tolist(),
                 "between": (np.cov(means, rowvar=False) + ridge).tolist(),
                 "within": (np.cov(within, rowvar=False) + ridge).tolist()}
        return model, each

    def _draw(self, n: int, person: str | None, rng: np.random.Generator) -> np.ndarray:
        """Standardised trial vectors: the population (chosen mixture), one training person, or a new one."""
        if person is None:
            return Mixture.from_dict(self.mixture).draw(n, rng)
        if not self.persons:
            raise located("this fpca model was fitted without two or more named people: it cannot sample a person",
                          field="sample.person")
        if person == "new":
            centre = rng.multivariate_normal(self.persons["mean"], self.persons["between"])
            return rng.multivariate_normal(centre, self.persons["within"], n)
        names = self.persons["names"]
        if person not in names:
            raise located(f"no training person {person!r} in this class (persons: {', '.join(names)}; or new, "
                          "population)", field="sample.person")
        each = Mixture.from_dict(self.persons["mixture"])
        k = names.index(person)
        return rng.multivariate_normal(each.means[k], each.covs[k], n)

    def _candidates(self, n_people: int, rows: int) -> list[str]:
        ks, k = [], 1
        while k <= self.max_mixture and k < rows // 4:
            ks.append(str(k))
            k *= 2
        return ks + ([PERSONS] if n_people >= 2 else [])

    def _build(self, which: str, x: np.ndarray, persons: np.ndarray, seed: int) -> Mixture:
        return person_mixture(x, persons, self.ridge) if which == PERSONS else gaussian_mixture(x, int(which),
                                                                                                self.ridge, seed)

    def _choose(self, x: np.ndarray, persons: np.ndarray, seed: int, each: Mixture | None) -> tuple[str, Mixture]:
        """The candidate with the highest mean log-likelihood of a random share of the trials, refitted on
        all (`each`: the persons candidate on all trials, already fitted for the person model)."""
        rng = np.random.default_rng(seed)
        held = np.zeros(len(x), bool)
        held[rng.choice(len(x), max(2, int(round(self.holdout * len(x)))), replace=False)] = True
        keep = ~held
        candidates = self._candidates(len(set(persons[keep])), int(keep.sum()))
        if PERSONS in candidates and not set(persons[held]) <= set(persons[keep]):
            held &= np.isin(persons, list(set(persons[keep])))  # a held trial of an unseen person cannot be scored
        self.scores_held_out = {c: self._build(c, x[keep], persons[keep], seed).log_likelihood(x[held])
                                for c in candidates}
        best = max(self.scores_held_out, key=lambda c: (self.scores_held_out[c], c == PERSONS))
        return best, each if best == PERSONS and each is not None else self._build(best, x, persons, seed)

    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        self.check_condition(condition)
        z = self._draw(int(n), condition.person, rng) * np.asarray(self.z_std) + np.asarray(self.z_mean)
        comps = np.asarray(self.components)
        k = len(comps)
        shapes = np.clip(np.asarray(self.pca_mean) + z[:, :k] @ comps, 0, None)
        out = []
        for shape, log_d, log_peak in zip(shapes, z[:, k], z[:, k + 1]):
            length = max(2, int(round(np.exp(log_d) * self.fs)))
            speed = np.clip(CubicSpline(PHASE, shape)((np.arange(length) + 0.5) / length), 0, None)
            out.append(speed * np.exp(log_peak) / max(float(speed.max()), 1e-12))
        return out

    def state(self) -> dict:
        return {k: getattr(self, k) for k in STATE}

    def save(self, folder: Path) -> None:
        (Path(folder) / "model.json").write_text(json.dumps({**self.state(), **save_scheme(self)}, indent=1))

    @classmethod
    def load(cls, folder: Path) -> "FPCA":
        stored = json.loads((Path(folder) / "model.json").read_text())
        gen = cls(**{k: stored[k] for k in STATE})
        load_scheme(gen, stored)
        return gen
