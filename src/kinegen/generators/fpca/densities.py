"""Densities over standardised trial vectors [FPCA scores, log duration, log peak], one contract.

Every density draws as the training people's population (`person=None`: persons in proportion to
their trials), as one training person (their id) or as a new person ("new"), and says what it chose.
- `mixture` (the first design): a Gaussian mixture chosen by held-out log-likelihood on a random
  `holdout` share among 1, 2, 4, ... components and one component per person. Within a person it is
  Gaussian; real trials are not (their rough minority), which the native-rate and shape tests find.
- `local`: a smoothed bootstrap with local covariances, a kernel density whose kernel follows the
  data: a sample is a training trial plus `h` times Gaussian noise shaped like the spread of that
  trial's `neighbours` nearest trials of the same person (a rank-k covariance, so the noise stays in
  the directions the person's nearby trials vary along). `smoothing: auto` chooses h on an inner
  split of the training trials (see `choose_smoothing`); never on held-out people.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from scipy.spatial.distance import cdist
from scipy.stats import multivariate_normal

from kinegen.errors import located

PERSONS = "persons"


def unknown_person(person: str, names: list[str]) -> Exception:
    return located(f"no training person {person!r} in this class (persons: {', '.join(names)}; or new, population)",
                   field="sample.person")


def no_persons(what: str) -> Exception:
    return located(f"this {what} model was fitted without two or more named people: it cannot sample a person",
                   field="sample.person")


def named_persons(persons: np.ndarray) -> list[str]:
    """The sorted person names, or [] where fewer than two are named."""
    names = sorted(set(persons.tolist()))
    return [] if len(names) < 2 or "" in names else names


def within_person(x: np.ndarray, persons: np.ndarray) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The persons (sorted), each one's mean, and every trial's offset from its person's mean."""
    names = sorted(set(persons))
    means = np.array([x[persons == p].mean(0) for p in names])
    return names, means, x - means[[names.index(p) for p in persons]]


class Density(ABC):
    """What the FPCA generator asks of a density over its standardised trial vectors."""

    name: ClassVar[str]

    @abstractmethod
    def fit(self, x: np.ndarray, persons: np.ndarray, seed: int, detail: np.ndarray | None = None) -> "Density":
        """Fit on (n, d) vectors with each trial's person ("" for none). `detail`: a mask of the columns
        that carry the shape's fine detail (a density may keep them from a source trial)."""

    @abstractmethod
    def draw(self, n: int, person: str | None, rng: np.random.Generator) -> np.ndarray:
        """(n, d) vectors: the population (None), one training person (their id) or a new person ("new")."""

    @abstractmethod
    def state(self) -> dict:
        """JSON-ready: what `from_state` needs."""

    @classmethod
    @abstractmethod
    def from_state(cls, state: dict) -> "Density":
        ...

    def chosen(self) -> str:
        """One line for summaries: what the fit chose."""
        return self.name


# ---------------------------------------------------------------------------- the Gaussian mixture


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
        covs.append((own.T @ own + prior * pooled) / (len(own) + prior) + ridge * np.eye(x.shape[1]))
    weights = np.array([np.sum(persons == p) for p in names], float)
    return Mixture(weights / weights.sum(), means, np.array(covs))


def gaussian_mixture(x: np.ndarray, k: int, ridge: float, seed: int) -> Mixture:
    from sklearn.mixture import GaussianMixture

    gm = GaussianMixture(k, covariance_type="full", reg_covar=ridge, random_state=seed, n_init=2).fit(x)
    return Mixture(gm.weights_, gm.means_, gm.covariances_)


@dataclass
class MixtureDensity(Density):
    """The first design: a mixture chosen by held-out likelihood, a person model kept beside it."""

    name: ClassVar[str] = "mixture"
    max_mixture: int = 8
    holdout: float = 0.2
    ridge: float = 1e-3
    picked: str = ""
    scores_held_out: dict = field(default_factory=dict)
    mixture: dict = field(default_factory=dict)
    persons: dict = field(default_factory=dict)  # names, their mixture, and the distribution of person means

    def fit(self, x: np.ndarray, persons: np.ndarray, seed: int, detail: np.ndarray | None = None) -> "MixtureDensity":
        self.persons, each = self._person_model(x, persons)
        self.picked, mixture = self._choose(x, persons, seed, each)
        self.mixture = mixture.to_dict()
        return self

    def chosen(self) -> str:
        return f"mixture {self.picked}"

    def _person_model(self, x: np.ndarray, persons: np.ndarray) -> tuple[dict, Mixture | None]:
        names = named_persons(persons)
        if not names:
            return {}, None
        each = person_mixture(x, persons, self.ridge)
        _, means, within = within_person(x, persons)
        ridge = self.ridge * np.eye(x.shape[1])
        model = {"names": names, "mixture": each.to_dict(), "mean": means.mean(0).tolist(),
                 "between": (np.cov(means, rowvar=False) + ridge).tolist(),
                 "within": (np.cov(within, rowvar=False) + ridge).tolist()}
        return model, each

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

    def draw(self, n: int, person: str | None, rng: np.random.Generator) -> np.ndarray:
        if person is None:
            return Mixture.from_dict(self.mixture).draw(n, rng)
        if not self.persons:
            raise no_persons("fpca")
        if person == "new":
            centre = rng.multivariate_normal(self.persons["mean"], self.persons["between"])
            return rng.multivariate_normal(centre, self.persons["within"], n)
        names = self.persons["names"]
        if person not in names:
            raise unknown_person(person, names)
        each = Mixture.from_dict(self.persons["mixture"])
        k = names.index(person)
        return rng.multivariate_normal(each.means[k], each.covs[k], n)

    def state(self) -> dict:
        return {"max_mixture": self.max_mixture, "holdout": self.holdout, "ridge": self.ridge, "picked": self.picked,
                "scores_held_out": self.scores_held_out, "mixture": self.mixture, "persons": self.persons}

    @classmethod
    def from_state(cls, state: dict) -> "MixtureDensity":
        return cls(**state)


# ---------------------------------------------------------------------------- the local smoothed bootstrap

SMOOTHING_GRID = (0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0)  # candidates of `smoothing: auto`


def neighbourhoods(x: np.ndarray, persons: np.ndarray, k: int) -> np.ndarray:
    """(n, k + 1) indices: each trial, then its k nearest trials of the same person (of everyone where
    the person has fewer than three trials, or none is named); a short person repeats their last."""
    d2 = cdist(x, x, "sqeuclidean")
    named = persons != ""
    for p in set(persons[named].tolist()):
        own = persons == p
        if own.sum() >= 3:
            d2[np.ix_(own, ~own)] = np.inf
    np.fill_diagonal(d2, -1.0)  # each trial first
    order = np.argsort(d2, axis=1, kind="stable")[:, : k + 1]
    finite = np.take_along_axis(np.isfinite(d2), order, 1)
    return np.where(finite, order, order[:, :1])  # past a person's own trials: the trial itself


def local_factors(x: np.ndarray, hoods: np.ndarray, ridge: float) -> np.ndarray:
    """(n, d, d) Cholesky factors of each neighbourhood's covariance (ridge added)."""
    d = x.shape[1]
    out = np.empty((len(x), d, d))
    for i, idx in enumerate(hoods):
        nb = x[idx]
        c = np.cov(nb, rowvar=False) if len(np.unique(idx)) > 1 else np.zeros((d, d))
        out[i] = np.linalg.cholesky(np.atleast_2d(c) + ridge * np.eye(d))
    return out


def novelty_ratio(samples: np.ndarray, fitted: np.ndarray, new: np.ndarray) -> float:
    """Median distance of samples to their nearest fitted trial over the same for new trials of the
    same people: 1 for samples as new as new trials, 0 for copies."""
    ref = np.median(cdist(new, fitted).min(1))
    return float(np.median(cdist(samples, fitted).min(1)) / max(ref, 1e-12))


@dataclass
class LocalDensity(Density):
    name: ClassVar[str] = "local"
    neighbours: int = 10
    smoothing: float | str = "auto"
    shrunk: bool = True  # the noise shrunk towards the neighbourhood's mean, so the spread is kept
    novelty: float = 1.0  # auto: the least smoothing whose novelty ratio on the inner split reaches this
    ridge: float = 1e-3
    h: float = 0.0  # the smoothing used
    ratios: dict = field(default_factory=dict)  # auto: candidate -> novelty ratio on the inner split
    x: list = field(default_factory=list)
    persons: list = field(default_factory=list)
    coarse: list = field(default_factory=list)  # the columns smoothed (the others: the source trial's own)

    def __post_init__(self) -> None:
        self._cache: tuple | None = None

    def _prepared(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Vectors, persons, each neighbourhood's covariance factor and its mean."""
        if self._cache is None:
            x, persons = np.asarray(self.x, float), np.asarray(self.persons, str)
            coarse = np.asarray(self.coarse, bool) if self.coarse else np.ones(x.shape[1], bool)
            hoods = neighbourhoods(x[:, coarse], persons, self.neighbours)
            factors = np.zeros((len(x), x.shape[1], x.shape[1]))
            factors[np.ix_(np.arange(len(x)), coarse, coarse)] = local_factors(x[:, coarse], hoods, self.ridge)
            centres = np.where(coarse, x[hoods].mean(1), x)
            self._cache = (x, persons, factors, centres)
        return self._cache

    def fit(self, x: np.ndarray, persons: np.ndarray, seed: int, detail: np.ndarray | None = None) -> "LocalDensity":
        self.coarse = (np.ones(x.shape[1], bool) if detail is None else ~np.asarray(detail, bool)).tolist()
        if self.smoothing == "auto":
            self.h, self.ratios = self.choose_smoothing(x, persons, seed)
        else:
            self.h, self.ratios = float(self.smoothing), {}
        self.x, self.persons, self._cache = x.tolist(), [str(p) for p in persons], None
        return self

    def chosen(self) -> str:
        line = f"local k={self.neighbours} h={self.h:.2f}"
        if self.ratios and max(self.ratios.values()) < self.novelty:
            line += f" (novelty {self.novelty:g} not reached: at most {max(self.ratios.values()):.2f})"
        return line

    def choose_smoothing(self, x: np.ndarray, persons: np.ndarray, seed: int) -> tuple[float, dict]:
        """The least smoothing on SMOOTHING_GRID (interpolated between its points) at which samples of
        the density fitted on half of every person's trials are as new as the other half is: their
        median distance to the nearest fitted trial over the other half's reaches `novelty`. A stricter
        rule than a copying check against halves of a set the model saw (half of its sources would lie
        in the other half). On the training trials only."""
        rng = np.random.default_rng(seed)
        fit = np.zeros(len(x), bool)
        for p in set(persons.tolist()):
            own = rng.permutation(np.flatnonzero(persons == p))
            fit[own[: (len(own) + 1) // 2]] = True
        if fit.all() or (~fit).sum() < 2:
            fit[rng.choice(len(x), len(x) // 2, replace=False)] = False
        ratios = {}
        for h in SMOOTHING_GRID:
            inner = LocalDensity(self.neighbours, h, self.shrunk, ridge=self.ridge).fit(x[fit], persons[fit], seed,
                                                                           ~np.asarray(self.coarse))
            draws = inner.draw(int((~fit).sum()), None, np.random.default_rng([seed, int(1000 * h)]))
            ratios[h] = novelty_ratio(draws, x[fit], x[~fit])
        hs, rs = np.array(list(ratios)), np.array(list(ratios.values()))
        above = np.flatnonzero(rs >= self.novelty)
        if not len(above):
            return float(hs[-1]), {str(k): v for k, v in ratios.items()}
        j = int(above[0])
        if j == 0:
            h = float(hs[0])
        else:  # linear between the last candidate below the target and the first above
            h = float(hs[j - 1] + (self.novelty - rs[j - 1]) / (rs[j] - rs[j - 1]) * (hs[j] - hs[j - 1]))
        return h, {str(k): v for k, v in ratios.items()}

    def _sources(self, n: int, person: str | None, persons: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        if person is None:
            return rng.integers(len(persons), size=n)
        names = named_persons(persons)
        if not names:
            raise no_persons("fpca")
        if person not in names:
            raise unknown_person(person, names)
        return rng.choice(np.flatnonzero(persons == person), n)

    def draw(self, n: int, person: str | None, rng: np.random.Generator) -> np.ndarray:
        """A source trial (of the population, or of the person asked) plus h times its local noise. A
        new person: one training person's trials as the template of the within-person structure, moved
        to a person mean drawn from a Gaussian over the training people's means (random effects)."""
        x, persons, factors, centres = self._prepared()
        shift = np.zeros(x.shape[1])
        if person == "new":
            names = named_persons(persons)
            if not names:
                raise no_persons("fpca")
            _, means, _ = within_person(x, persons)
            between = np.cov(means, rowvar=False) + self.ridge * np.eye(x.shape[1])
            template = str(rng.choice(names))
            shift = rng.multivariate_normal(means.mean(0), between) - means[names.index(template)]
            person = template
        src = self._sources(int(n), person, persons, rng)
        noise = np.einsum("nij,nj->ni", factors[src], rng.standard_normal((len(src), x.shape[1])))
        if not self.shrunk:
            return x[src] + self.h * noise + shift
        centre = centres[src]
        return centre + (x[src] - centre + self.h * noise) / np.sqrt(1 + self.h ** 2) + shift

    def state(self) -> dict:
        return {"neighbours": self.neighbours, "smoothing": self.smoothing, "shrunk": self.shrunk, "novelty": self.novelty,
                "ridge": self.ridge, "h": self.h, "ratios": self.ratios, "x": self.x, "persons": self.persons,
                "coarse": self.coarse}

    @classmethod
    def from_state(cls, state: dict) -> "LocalDensity":
        return cls(**state)


DENSITIES: dict[str, type[Density]] = {d.name: d for d in (MixtureDensity, LocalDensity)}
