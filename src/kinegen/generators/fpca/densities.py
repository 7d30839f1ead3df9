"""Densities over standardised trial vectors [FPCA scores, log duration, log peak], one contract.

Every density draws as the training people's population (`person=None`: persons in proportion to
their trials), as one training person (their id) or as a new person ("new"), and says what it chose.
- `mixture` (the first design): a Gaussian mixture chosen by held-out log-likelihood on a random
  `holdout` share among 1, 2, 4, ... components and one component per person. Within a person it is
  Gaussian; real trials are not (their rough minority), which the native-rate and shape tests find.
- `local`: a smoothed bootstrap with local covariances, a kernel density whose kernel follows the
  data: a sample is a training trial plus `h` times Gaussian noise shaped like the spread of that
  trial's `neighbours` nearest trials of the same person (a rank-k covariance, so the noise stays in
  the directions the person's nearby trials vary along), shrunk towards their mean so the spread is
  kept, in the coarse columns only (the fine detail is the source trial's own). `auto` chooses
  neighbours and h on an inner split of the training trials (`LocalDensity.choose`); never on
  held-out people.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, fields
from typing import Callable, ClassVar

import numpy as np
from scipy.spatial.distance import cdist
from scipy.stats import multivariate_normal

from kinegen.data.preprocessing import pad_to_longest
from kinegen.generators.persons import NEW, checked_person, named_persons, person_halves

PERSONS = "persons"
Render = Callable[[np.ndarray], list[np.ndarray]]  # standardised vectors -> the profiles they stand for


def within_person(x: np.ndarray, persons: np.ndarray) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The persons (sorted), each one's mean, and every trial's offset from its person's mean."""
    names = sorted(set(persons))
    means = np.array([x[persons == p].mean(0) for p in names])
    return names, means, x - means[[names.index(p) for p in persons]]


class Density(ABC):
    """What the FPCA generator asks of a density over its standardised trial vectors."""

    name: ClassVar[str]
    SETTINGS: ClassVar[tuple[str, ...]]  # the generator.model settings it is built from

    @abstractmethod
    def fit(self, x: np.ndarray, persons: np.ndarray, seed: int, detail: np.ndarray | None = None,
            render: Render | None = None) -> "Density":
        """Fit on (n, d) vectors with each trial's person ("" for none). `detail`: a mask of the columns
        that carry the shape's fine detail (a density may keep them from a source trial). `render`:
        the profiles of vectors, where a density judges its samples' novelty among profiles (as the
        battery's copying check does) rather than among vectors."""

    @abstractmethod
    def draw(self, n: int, person: str | None, rng: np.random.Generator) -> np.ndarray:
        """(n, d) vectors: the population (None), one training person (their id) or a new person ("new")."""

    def state(self) -> dict:
        """JSON-ready: every field of the (dataclass) density, what `from_state` reads back."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_state(cls, state: dict) -> "Density":
        return cls(**state)

    @classmethod
    def from_settings(cls, settings: dict) -> "Density":
        """An unfitted density from the generator's settings (those named in its SETTINGS)."""
        return cls(**{k: settings[k] for k in cls.SETTINGS})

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
    SETTINGS: ClassVar[tuple[str, ...]] = ("max_mixture", "holdout", "ridge")
    max_mixture: int = 8
    holdout: float = 0.2
    ridge: float = 1e-3
    picked: str = ""
    scores_held_out: dict = field(default_factory=dict)
    mixture: dict = field(default_factory=dict)
    persons: dict = field(default_factory=dict)  # names, their mixture, and the distribution of person means

    def fit(self, x: np.ndarray, persons: np.ndarray, seed: int, detail: np.ndarray | None = None,
            render: Render | None = None) -> "MixtureDensity":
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
        if checked_person(person, self.persons.get("names", []) if self.persons else [], "fpca") is None:
            return Mixture.from_dict(self.mixture).draw(n, rng)
        if person == NEW:
            centre = rng.multivariate_normal(self.persons["mean"], self.persons["between"])
            return rng.multivariate_normal(centre, self.persons["within"], n)
        each = Mixture.from_dict(self.persons["mixture"])
        k = self.persons["names"].index(person)
        return rng.multivariate_normal(each.means[k], each.covs[k], n)


# ---------------------------------------------------------------------------- the local smoothed bootstrap

SMOOTHING_GRID = (0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0)  # candidates of `smoothing: auto`
NEIGHBOURS_GRID = (5, 10, 20, 40, 80)  # default candidates of `neighbours: auto` (the fitted model's k)


def least_reaching(ratios: dict, target: float) -> float:
    """The least smoothing whose ratio reaches `target`, linear between the grid points around it;
    the largest where none does."""
    hs, rs = np.array([float(h) for h in ratios]), np.array(list(ratios.values()))
    above = np.flatnonzero(rs >= target)
    if not len(above):
        return float(hs[-1])
    j = int(above[0])
    if j == 0:
        return float(hs[0])
    return float(hs[j - 1] + (target - rs[j - 1]) / (rs[j] - rs[j - 1]) * (hs[j] - hs[j - 1]))


def inner_precision(samples: np.ndarray, fitted: np.ndarray, k: int = 5) -> float:
    """Share of samples inside at least one fitted trial's k-nearest-neighbour ball."""
    radius = np.sort(cdist(fitted, fitted), axis=1)[:, min(k, len(fitted) - 1)]
    return float(np.mean((cdist(samples, fitted) <= radius[None, :]).any(1)))


def neighbourhoods(x: np.ndarray, persons: np.ndarray, k: int) -> list[np.ndarray]:
    """Each trial's index, then those of its k nearest trials of the same person (all of that person's
    where they have fewer; of everyone where the person has fewer than three trials, or none is named)."""
    d2 = cdist(x, x, "sqeuclidean")
    named = persons != ""
    for p in set(persons[named].tolist()):
        own = persons == p
        if own.sum() >= 3:
            d2[np.ix_(own, ~own)] = np.inf
    np.fill_diagonal(d2, -1.0)  # each trial first
    order = np.argsort(d2, axis=1, kind="stable")[:, : k + 1]
    return [row[np.isfinite(d2[i, row])] for i, row in enumerate(order)]


def local_spread(x: np.ndarray, hoods: list[np.ndarray], ridge: float) -> tuple[np.ndarray, np.ndarray]:
    """(n, d, d) Cholesky factors of each neighbourhood's covariance (ridge added) and (n, d) its mean."""
    d = x.shape[1]
    factors, centres = np.empty((len(x), d, d)), np.empty((len(x), d))
    for i, idx in enumerate(hoods):
        nb = x[idx]
        c = np.cov(nb, rowvar=False) if len(idx) > 1 else np.zeros((d, d))
        factors[i], centres[i] = np.linalg.cholesky(np.atleast_2d(c) + ridge * np.eye(d)), nb.mean(0)
    return factors, centres


def nearest_median(rows: np.ndarray, fitted: np.ndarray) -> float:
    """Median distance of rows to their nearest fitted row. Rows of any widths: the narrower side is
    zero-padded (profiles padded with zeros keep their distances)."""
    width = max(rows.shape[1], fitted.shape[1])
    rows, fitted = (np.pad(a, ((0, 0), (0, width - a.shape[1]))) for a in (rows, fitted))
    return float(np.median(cdist(rows, fitted).min(1)))


def novelty_ratio(samples: np.ndarray, fitted: np.ndarray, new: np.ndarray, ref: float | None = None) -> float:
    """Median distance of samples to their nearest fitted trial over the same for new trials of the
    same people (`ref`, where already known): 1 for samples as new as new trials, 0 for copies."""
    ref = nearest_median(new, fitted) if ref is None else ref
    return float(nearest_median(samples, fitted) / max(ref, 1e-12))


def rows_of(render: Render | None) -> Callable[[np.ndarray], np.ndarray]:
    """Where novelty is measured: the vectors themselves, or their zero-padded profiles (m/s, the
    battery's copying check's space, kinegen.evaluation.two_sample.nearest_distances)."""
    if render is None:
        return lambda v: v
    return lambda v: pad_to_longest(render(v))[0]


@dataclass
class LocalDensity(Density):
    name: ClassVar[str] = "local"
    SETTINGS: ClassVar[tuple[str, ...]] = ("neighbours", "smoothing", "shrunk", "novelty", "ridge", "match_radius",
                                           "neighbour_choices", "detail_mix", "sources")
    neighbours: int | str = "auto"
    smoothing: float | str = "auto"
    shrunk: bool = True  # the noise shrunk towards the neighbourhood's mean, so the spread is kept
    novelty: float = 1.0  # auto: the least smoothing whose novelty ratio on the inner split reaches this
    ridge: float = 1e-3
    match_radius: bool = True  # auto: the inner model's neighbourhoods as wide as the fitted model's (k scaled by its share of the trials)
    neighbour_choices: list = field(default_factory=lambda: list(NEIGHBOURS_GRID))  # the k tried by `neighbours: auto`
    detail_mix: float = 0.0  # the share of a sample's fine detail (in variance) from a neighbour of its source (`blend_detail`)
    sources: str = "bootstrap"  # how a set's source trials are drawn (`source_draws`): bootstrap | spread
    k: int = 0  # the neighbours used
    h: float = 0.0  # the smoothing used
    ratios: dict = field(default_factory=dict)  # auto: neighbours -> smoothing -> novelty ratio on the inner split
    precision: dict = field(default_factory=dict)  # auto neighbours: neighbours -> inner precision at its smoothing
    x: list = field(default_factory=list)
    persons: list = field(default_factory=list)
    coarse: list = field(default_factory=list)  # the columns smoothed (the others: the source trial's own)

    def __post_init__(self) -> None:
        self._cache: tuple | None = None
        self._between: tuple | None = None

    def _person_means(self) -> tuple[np.ndarray, np.ndarray]:
        """The training people's means and their covariance (ridge added): a new person's random effect."""
        if self._between is None:
            x, persons = self._prepared()[:2]
            _, means, _ = within_person(x, persons)
            self._between = (means, np.cov(means, rowvar=False) + self.ridge * np.eye(x.shape[1]))
        return self._between

    def _prepared(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
        """Vectors, persons, each neighbourhood's covariance factor over the coarse columns (the only
        ones with noise: a full (n, d, d) factor would be mostly zeros, 0.7 GB for handovers' whole
        basis), its mean, the coarse mask and the neighbourhoods (each trial's index first)."""
        if self._cache is None:
            x, persons = np.asarray(self.x, float), np.asarray(self.persons, str)
            coarse = np.asarray(self.coarse, bool) if self.coarse else np.ones(x.shape[1], bool)
            hoods = neighbourhoods(x[:, coarse], persons, int(self.k))
            factors, means = local_spread(x[:, coarse], hoods, self.ridge)
            centres = x.copy()
            centres[:, coarse] = means
            self._cache = (x, persons, factors, centres, coarse, hoods)
        return self._cache

    def fit(self, x: np.ndarray, persons: np.ndarray, seed: int, detail: np.ndarray | None = None,
            render: Render | None = None) -> "LocalDensity":
        self.coarse = (np.ones(x.shape[1], bool) if detail is None else ~np.asarray(detail, bool)).tolist()
        ks = tuple(int(k) for k in self.neighbour_choices) if self.neighbours == "auto" else (int(self.neighbours),)
        if self.smoothing == "auto" or len(ks) > 1:
            self.k, self.h, self.ratios, self.precision = self.choose(x, persons, seed, ks, render)
        else:
            self.k, self.h, self.ratios, self.precision = ks[0], float(self.smoothing), {}, {}
        self.x, self.persons, self._cache, self._between = x.tolist(), [str(p) for p in persons], None, None
        return self

    def chosen(self) -> str:
        line = f"local k={self.k} h={self.h:.2f}"
        reached = [max(r.values()) for r in self.ratios.values()]
        if reached and max(reached) < self.novelty:
            line += f" (novelty {self.novelty:g} not reached: at most {max(reached):.2f})"
        return line

    def choose(self, x: np.ndarray, persons: np.ndarray, seed: int, ks,
               render: Render | None = None) -> tuple[int, float, dict, dict]:
        """Neighbours and smoothing on an inner split of the training trials (`person_halves`), never
        on held-out people. Per neighbours k: the least smoothing on SMOOTHING_GRID (interpolated
        between its points; or the one given) at which the samples are as new as the other half is,
        their median distance to the nearest fitted trial over the other half's reaching `novelty`
        (a stricter rule than a copying check against halves of a set the model saw, where half of
        its sources lie in the other half). Of the k that reach it, the most precise: the largest
        share of samples inside some fitted trial's 5-nearest-neighbour ball (prdc's precision);
        where none reaches it, the k that comes nearest, at its largest smoothing.
        `match_radius`: the inner model, fitted on about half of the trials, takes k times its share
        of them, meant to span with its neighbourhoods what the fitted model's k do on all of them.
        With the same k the fitted model's samples came out nearer their sources than new trials
        (the battery's copying check on handovers); the scaled k takes more noise, which fixes that
        there, but on a toy of Gaussian people it over-shoots the novelty (docs/evaluation.md round 8).
        `render`: distances among the vectors' profiles rather than among the vectors (`rows_of`)."""
        fit = person_halves(persons, np.random.default_rng(seed))
        rows = rows_of(render)
        fitted, new = rows(x[fit]), rows(x[~fit])
        ref = nearest_median(new, fitted)  # the same for every (k, h)
        hs = SMOOTHING_GRID if self.smoothing == "auto" else (float(self.smoothing),)
        ratios, prec, at = {}, {}, {}
        share = fit.sum() / len(x) if self.match_radius else 1.0
        for k in ks:
            inner = LocalDensity(max(1, int(round(k * share))), 0.0, self.shrunk, ridge=self.ridge,
                                 detail_mix=self.detail_mix, sources=self.sources).fit(
                x[fit], persons[fit], seed, ~np.asarray(self.coarse))
            ratios[str(k)] = {}
            for h in hs:
                inner.h = h
                draws = inner.draw(int((~fit).sum()), None, np.random.default_rng([seed, k, int(1000 * h)]))
                ratios[str(k)][str(h)] = novelty_ratio(rows(draws), fitted, new, ref)
            at[k] = least_reaching(ratios[str(k)], self.novelty)
            inner.h = at[k]
            prec[str(k)] = inner_precision(inner.draw(int((~fit).sum()), None, np.random.default_rng([seed, k])), x[fit])
        reached = [k for k in ks if max(ratios[str(k)].values()) >= self.novelty]
        best = (max(reached, key=lambda k: (prec[str(k)], -k)) if reached
                else max(ks, key=lambda k: max(ratios[str(k)].values())))
        return int(best), float(at[best]), ratios, prec

    def _sources(self, n: int, person: str | None, persons: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """n source trials: of everyone (None), or of one training person (already checked)."""
        pool = np.arange(len(persons)) if person is None else np.flatnonzero(persons == person)
        return source_draws(pool, n, self.sources, rng)

    def draw(self, n: int, person: str | None, rng: np.random.Generator) -> np.ndarray:
        """A source trial (of the population, or of the person asked) plus h times its local noise. A
        new person: one training person's trials as the template of the within-person structure, moved
        to a person mean drawn from a Gaussian over the training people's means (random effects)."""
        x, persons, factors, centres, coarse, hoods = self._prepared()
        names = named_persons(persons) if person is not None else []  # the population needs no names
        shift = np.zeros(x.shape[1])
        if checked_person(person, names, "fpca") == NEW:
            means, between = self._person_means()
            template = str(rng.choice(names))
            shift = rng.multivariate_normal(means.mean(0), between) - means[names.index(template)]
            person = template
        src = self._sources(int(n), person, persons, rng)
        z = rng.standard_normal((len(src), x.shape[1]))  # one draw per column, as before: the same samples
        noise = np.zeros_like(z)
        noise[:, coarse] = np.einsum("nij,nj->ni", factors[src], z[:, coarse])
        base = x[src]
        if self.detail_mix > 0 and not coarse.all():
            base = base.copy()
            base[:, ~coarse] = blend_detail(x[:, ~coarse], src, hoods, self.detail_mix, rng)
        if not self.shrunk:
            return base + self.h * noise + shift
        centre = centres[src]
        centre[:, ~coarse] = base[:, ~coarse]
        return centre + (base - centre + self.h * noise) / np.sqrt(1 + self.h ** 2) + shift


SOURCE_DRAWS = ("bootstrap", "spread")  # generator.model.sources


def source_draws(pool: np.ndarray, n: int, how: str, rng: np.random.Generator) -> np.ndarray:
    """n source trials of `pool`. bootstrap (the first design): drawn with replacement, so a set of
    as many samples as trials holds about 37 % repeats, near-twins of one another that no set of
    real trials has (a random-fold classifier learns a twin in one fold and finds the other: exact
    copies of the other people read 0.61 against their own trials' 0.49 on the surrogate's W2-C
    shape test, docs/evaluation.md round 15). spread: every trial once, in random order, before any
    twice (random permutations, concatenated), as a set of new trials of the same people would be."""
    if how == "bootstrap":
        return rng.choice(pool, n)
    reps = -(-n // max(len(pool), 1))
    return np.concatenate([rng.permutation(pool) for _ in range(reps)])[:n]


def blend_detail(detail: np.ndarray, src: np.ndarray, hoods: list[np.ndarray], mix: float,
                 rng: np.random.Generator) -> np.ndarray:
    """Each source's fine-detail columns blended with those of one trial drawn from its neighbourhood
    (same person, near in the coarse shape): sqrt(1 - mix) of the source's and sqrt(mix) of the
    partner's, rescaled to the source's own norm. A sample's detail then is no trial's (its source's
    own detail left it a near-copy at native rate: the surrogate's samples read below the floor in 3 of
    3 seeds), yet exactly as rough as its source (noise would make it rougher, an average smoother).
    A trial alone in its neighbourhood keeps its own."""
    u = rng.random(len(src))
    partner = np.array([hoods[i][1 + int(r * (len(hoods[i]) - 1))] if len(hoods[i]) > 1 else i
                        for i, r in zip(src, u)])
    own, other = detail[src], detail[partner]
    mixed = np.sqrt(1 - mix) * own + np.sqrt(mix) * other
    norm = np.linalg.norm(mixed, axis=1, keepdims=True)
    return mixed * np.linalg.norm(own, axis=1, keepdims=True) / np.maximum(norm, 1e-12)


DENSITIES: dict[str, type[Density]] = {d.name: d for d in (MixtureDensity, LocalDensity)}
