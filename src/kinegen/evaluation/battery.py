"""The two-sample battery: several tests, each beside a floor drawn from real people, both ways.

One number from one classifier on one draw can be fooled (a 32-point grid is blind to jerk) and
is noisy (two sets of ~46 give an AUC standard error near 0.06). So every verdict here rests on
- a battery of tests (`TESTS`, kinegen.evaluation.two_sample): shape AUC, native-rate features
  AUC, a raw-sequence classifier (MiniRocket), 1-NN DTW in a warping window, duration spread;
- run in ways (`MODES`), each with folds that follow its question:
  - `fitted`, against the training people: "did it reproduce the trials it was fitted to?"
    Trial-level: random stratified folds, so a generator that blurs the people into one population
    is told apart by the people's own structure. Floor: two random halves of the training trials.
    A copying check sits beside it, since copies would pass.
  - `new_people`, against people no generator fit saw, cross-fitted: the people are split into
    folds (`people_folds`; fold 0 is the held-out split), the generator fitted without each fold
    is compared with that fold's people, folds grouped by person, and the per-fold values are
    pooled (weighted by size), so every person can be held out once. Floor, built the same way:
    the real trials of the other folds against that fold. A generator with fewer folds (a slow one
    cross-fitted only on the held-out split) is judged on its folds, beside the floor of the same.
  - `fitted_grouped` (optional): the training people with person-grouped folds, "what holds
    across the training people"; kept to show what the trial-level way adds.
- at matched sizes: each side subsampled to the same n, the floor at the generator's n;
- as distributions: the floor's mean and a range read from its draws (`Rule`: the central 95 %
  per cell, or a family-wise prediction range; what real people score); a generator's mean over
  repeated draws with a bootstrap 95 % interval of that mean. A generator is "within the floor" on
  a test where its interval reaches into the floor's range, "told apart" where it lies wholly above;
- with a power check per way at its own size: known differences (durations stretched 10 %, added
  jerk) applied to one side of real-vs-real draws must lift at least one test above its floor's
  range, else the report says the way is too small to judge.
"""

from __future__ import annotations

import os
import zlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from kinegen.evaluation.two_sample import (dct_features, dtw_accuracy, energy_distance, forest_auc, grouped_auc,
                                           manifold_scores, native_features, nearest_distances, sequence_auc,
                                           shape_features)
from kinegen.progress import bar

MODES = ("new_people", "fitted")  # the default ways (evaluation.battery.modes)
ALL_MODES = ("new_people", "fitted", "fitted_grouped")
MODE_LABEL = {"new_people": "against new people (no fit saw them)",
              "fitted": "against the training people (trial-level folds)",
              "fitted_grouped": "against the training people (person-grouped folds)"}
SHORT_LABEL = {"new_people": "new people", "fitted": "training people", "fitted_grouped": "training people, grouped"}
FLOOR_LABEL = {"new_people": "a random half of the other people against each people fold's, pooled over the folds",
               "fitted": "two random halves of the training trials",
               "fitted_grouped": "two random halves of the training trials"}
CENTRED_FLOOR_LABEL = ("a random half of the other people against each people fold's, moved to the mean of all the other "
                       "people against it, pooled over the folds")
FRESH_FLOOR_LABEL = "the simulator's new trials of the training people against the training trials"
GROUPED = {"new_people": True, "fitted": False, "fitted_grouped": True}  # folds keep a person's trials together


@dataclass
class Sample:
    """Profiles with the subject of each ("" for a synthetic one)."""

    profiles: list[np.ndarray]
    subjects: np.ndarray

    def __post_init__(self) -> None:
        self.subjects = np.asarray(self.subjects, dtype=str)

    def __len__(self) -> int:
        return len(self.profiles)

    def take(self, idx: np.ndarray) -> "Sample":
        return Sample([self.profiles[i] for i in idx], self.subjects[idx])

    @staticmethod
    def synthetic(profiles: list[np.ndarray]) -> "Sample":
        return Sample(list(profiles), np.full(len(profiles), ""))

    def anonymous(self) -> "Sample":
        """The same trials without their subjects: trial-level folds and neighbours."""
        return Sample(self.profiles, np.full(len(self), ""))

    def of_people(self, people) -> "Sample":
        return self.take(np.flatnonzero(np.isin(self.subjects, list(people))))

    def without_people(self, people) -> "Sample":
        return self.take(np.flatnonzero(~np.isin(self.subjects, list(people))))

    def __add__(self, other: "Sample") -> "Sample":
        return Sample(self.profiles + other.profiles, np.r_[self.subjects, other.subjects])


Test = Callable[[Sample, Sample, float, object, int], float]


def _shape(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    grid = int(cfg.get("grid", 32))
    return grouped_auc(shape_features(a.profiles, fs, grid), shape_features(b.profiles, fs, grid), a.subjects,
                       b.subjects, seed, int(cfg.folds), int(cfg.get("rounds", 100)))


def _native(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    return grouped_auc(native_features(a.profiles, fs), native_features(b.profiles, fs), a.subjects, b.subjects,
                       seed, int(cfg.folds), int(cfg.get("rounds", 100)))


def _sequence(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    return sequence_auc(a.profiles, b.profiles, a.subjects, b.subjects, seed, int(cfg.folds), int(cfg.kernels))


def _dtw(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    window = cfg.get("dtw_window")
    return dtw_accuracy(a.profiles, b.profiles, a.subjects, b.subjects, None if window is None else float(window))


def _manifold(which: str) -> Test:
    def test(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
        grid = int(cfg.get("grid", 32))
        got = manifold_scores(shape_features(a.profiles, fs, grid), shape_features(b.profiles, fs, grid),
                              int(cfg.get("nearest_k", 5)))
        return 1.0 - got[which]
    return test


def _energy(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    """Energy distance of the two sets' DCT and native-rate features, standardised together: a
    test with no classifier to tune and no folds (so trial level in every way), which tells the
    flow apart on both real sets where the classifier tests read it within (docs/evaluation.md
    round 12); copies do not read low on it, so it is no test of nearer."""
    grid = int(cfg.get("grid", 32))
    feats = [np.hstack([dct_features(s.profiles, fs, grid), native_features(s.profiles, fs)]) for s in (a, b)]
    return energy_distance(*feats)


def _forest(features: Callable) -> Test:
    """A random forest (`two_sample.forest_auc`, `forest_trees` trees) on the battery's folds: the
    second test of stage=independent, another learner than the gradient boosting of the shape and
    native tests, on features of `features(profiles, fs, grid)`."""
    def test(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
        grid = int(cfg.get("grid", 32))
        return forest_auc(features(a.profiles, fs, grid), features(b.profiles, fs, grid), a.subjects, b.subjects,
                          seed, int(cfg.folds), int(cfg.get("forest_trees", 100)))
    return test


def _spread(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    """|log| of the ratio of the two sets' movement-duration standard deviations: 0 for the same
    spread; ln 1.2 = 0.18 for a set whose durations spread 20 % wider (or narrower)."""
    sd = [np.std([len(p) for p in s.profiles], ddof=1) for s in (a, b)]
    return float(abs(np.log(max(sd[0], 1e-12) / max(sd[1], 1e-12))))


# name -> (test, label); the classifier tests give 0.5 for sets that cannot be told apart and 1 for
# separable ones, the spread test 0 for the same spread, the manifold tests 1 - coverage and
# 1 - precision (larger is worse, as for the others); every one is read against its floor
TESTS: dict[str, tuple[Test, str]] = {
    "shape": (_shape, "shape AUC (32-point shape + duration, peak, time to peak)"),
    "native": (_native, "native-rate AUC (acceleration, jerk, LDLJ, kinks, low spectrum)"),
    "sequence": (_sequence, "raw-sequence AUC (MiniRocket + ridge)"),
    "dtw": (_dtw, "1-NN DTW accuracy (warping window)"),
    "energy": (_energy, "energy distance of the standardised DCT + native-rate features (0 = alike)"),
    "forest_dct": (_forest(dct_features),
                   "random-forest AUC, DCT features (log duration, log peak, 10 cosine coefficients of the shape)"),
    "forest_native": (_forest(lambda ps, fs, grid: native_features(ps, fs)),
                      "random-forest AUC, native-rate features (the native test's, another learner)"),
    "spread": (_spread, "duration spread: abs log of the ratio of the duration SDs (0 = same)"),
    "coverage": (_manifold("coverage"), "uncovered: 1 − coverage of the real trials by the other set (k-NN balls in "
                                        "the shape features; 0 = every real trial's neighbourhood reached)"),
    "precision": (_manifold("precision"), "imprecise: 1 − precision, the share of the other set outside every real "
                                          "trial's k-NN ball"),
}


STREAMS = ("generator", "shared")  # evaluation.battery.streams


def rng_for(seed: int, *names: str) -> np.random.Generator:
    """A stream of its own for each (seed, class, mode, generator): a generator's draws do not
    depend on which generators were scored before it."""
    return np.random.default_rng([int(seed), *[zlib.crc32(n.encode()) for n in names]])


def _known(names, known, what: str, field: str) -> list[str]:
    from kinegen.errors import located

    names = [str(n) for n in names]
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        raise located(f"unknown {what}(s) {unknown}; the battery has {', '.join(known)}", field=field)
    return names


def check_tests(names) -> list[str]:
    return _known(names, TESTS, "test", "evaluation.battery.tests")


def check_modes(names) -> list[str]:
    return _known(names, ALL_MODES, "way", "evaluation.battery.modes")


def stream_of(cfg, generator: str) -> str:
    """The name a generator's draws are seeded by (`evaluation.battery.streams`): its own
    (`generator`, the board's) or one for all (`shared`: every generator's sets of one size are
    subsampled at the same indices and read against the same real draws, so two generators, or
    two ablation rows, differ by what they generate and not by which draws they got; the same fit
    read 0.608 and 0.619 on one cell under two rows' streams, docs/evaluation.md round 17)."""
    from kinegen.errors import located

    how = str(cfg.get("streams", "generator"))
    if how not in STREAMS:
        raise located(f"got {how!r}; allowed: {' | '.join(STREAMS)}", field="evaluation.battery.streams")
    return generator if how == "generator" else "shared"


def run_tests(a: Sample, b: Sample, fs: float, cfg, seed: int, grouped: bool = True) -> dict[str, float]:
    """Every test of `cfg.tests` on one pair of sets (names checked once, by evaluate_battery);
    `grouped` False: trial-level folds (the subjects are dropped)."""
    if not grouped:
        a, b = a.anonymous(), b.anonymous()
    return {str(name): TESTS[str(name)][0](a, b, fs, cfg, seed) for name in cfg.tests}


def _subsample(x: Sample, n: int, rng: np.random.Generator) -> Sample:
    return x.take(np.sort(rng.choice(len(x), n, replace=False)))


def floor_interval(values: list[float]) -> dict:
    """What real people score: mean and the central 95 % of the draws."""
    v = np.asarray(values, float)
    lo, hi = Rule("draws").range(v, 1)
    return {"mean": float(v.mean()), "lo": lo, "hi": hi, "draws": v.tolist()}


def mean_interval(values: list[float], seed: int = 0, resamples: int = 2000) -> dict:
    """Mean over repeated draws with a percentile bootstrap 95 % interval of that mean."""
    v = np.asarray(values, float)
    boot = np.random.default_rng(seed).choice(v, (resamples, len(v)), replace=True).mean(1)
    return {"mean": float(v.mean()), "lo": float(np.percentile(boot, 2.5)), "hi": float(np.percentile(boot, 97.5)),
            "draws": v.tolist()}


FLOOR_RANGES = ("draws", "familywise")  # evaluation.battery.floor_range


@dataclass(frozen=True)
class Rule:
    """How a floor's range is read from its draws (`evaluation.battery.floor_range`, `alpha`).
    draws: the central 95 % of the draws, per cell. familywise: the Student-t prediction interval
    of one new real draw (from the draws' mean and SD) at level alpha / m, m the way's judgements
    (every test and class above, each classifier and copying ratio below): a new set of trials of
    the same people then fails none of them with probability about 1 - alpha, at a cost in power
    (docs/evaluation.md round 11)."""

    floor_range: str = "draws"
    alpha: float = 0.05

    @classmethod
    def of(cls, cfg) -> "Rule":
        rule = cls(str(cfg.get("floor_range", cls.floor_range)), float(cfg.get("alpha", cls.alpha)))
        _known([rule.floor_range], FLOOR_RANGES, "floor range", "evaluation.battery.floor_range")
        if not 0 < rule.alpha < 1:
            from kinegen.errors import located

            raise located(f"alpha {rule.alpha} must lie in (0, 1)", field="evaluation.battery.alpha")
        return rule

    @classmethod
    def stored(cls, result: dict) -> "Rule":
        """The rule a stored result was judged by; per cell for results stored before it was kept."""
        return cls(**result.get("rule", {"floor_range": "draws"}))

    def as_dict(self) -> dict:
        return {"floor_range": self.floor_range, "alpha": self.alpha}

    def range(self, draws: list[float], judgements: int) -> tuple[float, float]:
        """(lo, hi) of a floor with these draws in a way of `judgements` one-sided judgements."""
        v = np.asarray(draws, float)
        if self.floor_range == "draws" or len(v) < 3:
            return float(np.percentile(v, 2.5)), float(np.percentile(v, 97.5))
        from scipy.stats import t

        half = float(t.ppf(1 - self.alpha / max(judgements, 1), len(v) - 1)) * v.std(ddof=1) * np.sqrt(1 + 1 / len(v))
        return float(v.mean() - half), float(v.mean() + half)


def judgements(mode: str, tests, classes: int) -> int:
    """One-sided judgements of a way: every test above its floor; in the trial-level way also each
    classifier below it (`NEARER_TESTS`) and each class's copying ratio below its floor."""
    tests = list(tests)
    if mode != "fitted":
        return classes * len(tests)
    return classes * (len(tests) + sum(t in NEARER_TESTS for t in tests) + 1)


def _collect(draws: list[dict[str, float]], how: Callable) -> dict[str, dict]:
    return {t: how([d[t] for d in draws]) for t in draws[0]}


def _halves(real: Sample, rng: np.random.Generator) -> tuple[Sample, Sample]:
    order = rng.permutation(len(real))
    return real.take(np.sort(order[: len(real) // 2])), real.take(np.sort(order[len(real) // 2:]))


MIN_FOLD_ROWS = 2  # a people fold with fewer trials of a class a side cannot be cross-validated


@dataclass
class Fold:
    """One people fold of one class: that fold's people and everyone else (its rows a side are
    `Sizes.folds[k]`)."""

    people: tuple[str, ...]
    real: Sample
    others: Sample


def people_folds_of(train: Sample, test: Sample, people: list[list[str]] | None) -> dict[int, Fold]:
    """The folds of one class. Fold 0 is the held-out split (test against train); fold k > 0 holds
    out `people[k]` from all the real trials. A fold whose people have no trial of this class is left out."""
    out = {}
    everyone = train + test if people and len(people) > 1 else None
    for k, group in enumerate([sorted(set(test.subjects))] + [list(g) for g in (people or [])[1:]]):
        fold = (Fold(tuple(group), test, train) if k == 0
                else Fold(tuple(group), everyone.of_people(group), everyone.without_people(group)))
        if len(fold.real) >= MIN_FOLD_ROWS and len(fold.others) >= 2 * MIN_FOLD_ROWS:
            out[k] = fold
    return out


@dataclass
class Sizes:
    """Rows per side of each way (the floor uses the same): matched to the smaller side, capped.
    new_people: per people fold; its pooled size is the sum."""

    fitted: int
    folds: dict[int, int] = field(default_factory=dict)

    @property
    def new_people(self) -> int:
        return int(sum(self.folds.values()))

    @property
    def fitted_grouped(self) -> int:
        return self.fitted

    def as_dict(self) -> dict:
        return {"fitted": self.fitted, "new_people": self.new_people, "folds": {str(k): v for k, v in self.folds.items()}}


def sizes(n_synthetic: int, train: Sample, folds: dict[int, Fold], cap: int,
          fold_synthetic: dict[int, int] | None = None) -> Sizes:
    """fold_synthetic: the fewest synthetic profiles any generator has for each fold (fold 0: n_synthetic)."""
    have = {0: n_synthetic, **(fold_synthetic or {})}
    per_fold = {k: int(min(have[k], len(f.real), len(f.others) // 2, cap))  # the floor draws from half the others
                for k, f in folds.items() if k in have}
    return Sizes(fitted=int(min(n_synthetic, len(train) // 2, cap)), folds=per_fold)


def fold_plan(train: Sample, test: Sample, n_synthetic: int, cap: int,
              people: list[list[str]] | None = None) -> tuple[dict[int, Fold], Sizes]:
    """One class's people folds and sizes, for a generator (or floor) with `n_synthetic` profiles a fold."""
    folds = people_folds_of(train, test, people)
    return folds, sizes(n_synthetic, train, folds, cap, {k: n_synthetic for k in folds if k > 0})


def pooled(per_fold: dict[int, list[dict[str, float]]], weights: dict[int, int], folds) -> list[dict[str, float]]:
    """Draw by draw, the size-weighted mean over `folds` of each test's per-fold value."""
    folds = [k for k in folds if k in per_fold]
    if not folds:
        raise ValueError("no people fold has enough trials of this class on both sides to pool")
    w = np.array([weights[k] for k in folds], float)
    draws = len(per_fold[folds[0]])
    return [{t: float(np.dot(w, [per_fold[k][i][t] for k in folds]) / w.sum()) for t in per_fold[folds[0]][i]}
            for i in range(draws)]


def half_of_people(x: Sample, n: int, rng: np.random.Generator) -> Sample:
    """A random half of x's people (more where their trials number fewer than n). Drawing half of m
    people without replacement varies as much as drawing m people afresh from the population would
    (variance 2/m - 1/m = 1/m), so the floor's range includes which people happened to be the others."""
    names = rng.permutation(np.array(sorted(set(x.subjects))))
    if len(names) < 2:
        return x
    take = max(1, (len(names) + 1) // 2)
    while take < len(names) and np.isin(x.subjects, names[:take]).sum() < n:
        take += 1
    return x.of_people(names[:take])


Side = Callable[[int, Fold, int, np.random.Generator], Sample]  # (fold, its people, rows a side, rng) -> the other set


def other_people(k: int, f: Fold, n: int, rng: np.random.Generator) -> Sample:
    """The floor's side of a people fold: a random half of the other people (`half_of_people`),
    without their names, as a synthetic set has none: folds group the fold's own people alike, and
    a DTW neighbour of the same person counts on the side where a generator's near-duplicates would."""
    return half_of_people(f.others, n, rng).anonymous()


def all_other_people(k: int, f: Fold, n: int, rng: np.random.Generator) -> Sample:
    """Every one of the other people, nameless: the very people a generator of fold k was fitted on."""
    return f.others.anonymous()


NEW_PEOPLE_FLOORS = ("centred", "halves")  # evaluation.battery.new_people_floor


def new_people_floor(cfg) -> str:
    """How the new-people floor is drawn (`evaluation.battery.new_people_floor`). halves (the first
    design): a random half of the other people against the fold's, whose spread holds which people
    happened to be the others, but whose mean is lenient, since fewer people sit farther from new
    ones than the generator fitted on all of them does (round 13: every generator within read below
    it on the energy test). centred: the same draws moved, per fold and test, so that their mean is
    that of all the other people against the fold's (`centre_draws` draws): the spread kept, the
    mean where a generator that reproduces the others reads."""
    how = str(cfg.get("new_people_floor", "centred"))
    _known([how], NEW_PEOPLE_FLOORS, "new-people floor", "evaluation.battery.new_people_floor")
    return how


def centred(half: dict[int, list[dict]], whole: dict[int, list[dict]]) -> dict[int, list[dict]]:
    """Per fold and test, the half-of-people draws shifted by (mean of the all-others draws - their own mean)."""
    out = {}
    for k, draws in half.items():
        shift = {t: float(np.mean([d[t] for d in whole[k]]) - np.mean([d[t] for d in draws])) for t in draws[0]}
        out[k] = [{t: v + shift[t] for t, v in d.items()} for d in draws]
    return out


def power_side(cfg) -> Side:
    """The new-people power check's stand-in for a generator: the floor's people, changed."""
    return all_other_people if new_people_floor(cfg) == "centred" else other_people


def _fold_draws(folds: dict[int, Fold], size: Sizes, fs: float, cfg, seed: int, draws: int, names: tuple[str, ...],
                side: Side, change=None) -> dict[int, list[dict]]:
    """Per fold with rows (`size.folds`), `draws` runs of the grouped tests: `side(...)` against that
    fold's people, `change` applied to the side's profiles where given (the power check)."""
    out = {}
    for k, f in folds.items():
        n = size.folds.get(k, 0)
        if not n:
            continue
        rng = rng_for(seed, *names, f"fold{k}")
        out[k] = []
        for d in range(draws):
            a = _subsample(side(k, f, n, rng), n, rng)
            if change is not None:
                a = Sample([change(p, rng) for p in a.profiles], a.subjects)
            out[k].append(run_tests(a, _subsample(f.real, n, rng), fs, cfg, seed + d, grouped=True))
    return out


Fresh = list  # sets of new trials of the training people (one class), each drawn as one generator's set


def one_set(fresh: Fresh, rng: np.random.Generator) -> Sample:
    """One of the sets of new trials, at random: pooled sets would hold repeats of one condition on
    one side (a twin in each of two folds), which no single set of new trials has."""
    return fresh[int(rng.integers(len(fresh)))]


def real_pairs(mode: str, train: Sample, size: Sizes, rng: np.random.Generator,
               fresh: Fresh | None = None) -> tuple[Sample, Sample]:
    """One floor draw of a training-people way: two random halves of the training trials at its
    size; with `fresh` (sets of new trials of the same people, where the data can be simulated) one
    set's trials, nameless as a synthetic set, against the training trials, as a generator is scored."""
    if fresh:
        new = one_set(fresh, rng)
        n = min(getattr(size, mode), len(new), len(train))
        return _subsample(new.anonymous(), n, rng), _subsample(train, n, rng)
    a, b = _halves(train, rng)
    n = min(getattr(size, mode), len(a), len(b))
    return _subsample(a, n, rng), _subsample(b, n, rng)


def floors(train: Sample, folds: dict[int, Fold], size: Sizes, fs: float, cfg, seed: int, name: str,
           progress: bool = False, modes: tuple[str, ...] = MODES, fresh: Fresh | None = None) -> dict[str, dict]:
    """Per way and test: the floor as a distribution over `cfg.floor_draws` real-vs-real draws. The
    new-people way keeps its per-fold draws (`new_people_folds`) so that a generator judged on fewer
    folds gets the floor of the same folds; `new_people` pools every fold. fresh: new trials of the
    training people, the training-people ways' and the copying ratio's other side (`real_pairs`)."""
    out: dict[str, dict] = {}
    draws = int(cfg.floor_draws)
    for mode in modes:
        if mode == "new_people":
            per_fold = _fold_draws(folds, size, fs, cfg, seed, draws, (name, mode, "floor"), other_people)
            if new_people_floor(cfg) == "centred":
                whole = _fold_draws(folds, size, fs, cfg, seed, int(cfg.get("centre_draws", 10)),
                                    (name, mode, "centre"), all_other_people)
                per_fold = centred(per_fold, whole)
            out["new_people_folds"] = per_fold
            out[mode] = _collect(pooled(per_fold, size.folds, per_fold), floor_interval)
            continue
        rng = rng_for(seed, name, mode, "floor")
        values = []
        for k in bar(range(draws), desc=f"floor {name} {mode}", leave=False, disable=not progress):
            a, b = real_pairs(mode, train, size, rng, fresh)
            values.append(run_tests(a, b, fs, cfg, seed + k, GROUPED[mode]))
        out[mode] = _collect(values, floor_interval)
    out["copying"] = copying_floor(train, rng_for(seed, name, "copying", "floor"), draws, fresh, size.fitted)
    return out


def floor_for(floor: dict, mode: str, folds, size: Sizes) -> dict:
    """The new-people floor pooled over the folds a generator has (others: the shared floor)."""
    if mode != "new_people" or sorted(folds) == sorted(floor["new_people_folds"]):
        return floor[mode]
    return _collect(pooled(floor["new_people_folds"], size.folds, folds), floor_interval)


def copying_ratio(candidate: Sample, train: Sample, n: int, rng: np.random.Generator) -> float:
    """Median distance of candidate profiles to their nearest trial of one half of the training
    trials, over the same for the other half's trials: about 1 for new trials of the same people,
    far below 1 for copies (a copy's nearest training trial is itself). At most n profiles a side."""
    a, b = _halves(train, rng)
    n = min(n, len(b))
    ref = np.median(nearest_distances(_subsample(b, n, rng).profiles, a.profiles))
    return float(np.median(nearest_distances(_subsample(candidate, min(n, len(candidate)), rng).profiles, a.profiles))
                 / max(ref, 1e-12))


def copying_floor(train: Sample, rng: np.random.Generator, draws: int, fresh: Fresh | None = None,
                  n: int | None = None) -> dict:
    """The ratio of a third set of training trials (new trials of the same people): its floor.
    With `fresh`: the ratio of one set of those new trials against every training trial, at n a
    side, as a generator's is read."""
    values = []
    for _ in range(draws):
        if fresh:
            values.append(copying_ratio(one_set(fresh, rng), train, int(n or len(train) // 2), rng))
            continue
        a, b = _halves(train, rng)
        values.append(copying_ratio(a, b, len(a) // 2, rng))
    return floor_interval(values)


SYNTHETIC_DRAWS = ("disjoint", "overlapping")  # evaluation.battery.synthetic_draws


def synthetic_draws(cfg) -> str:
    """How a generator's repeats read its synthetic set (`evaluation.battery.synthetic_draws`).
    disjoint: each repeat its own rows of the set (chunks of one permutation), where the set holds
    `repeats` times what a repeat reads, so the interval holds the generator's sampling spread;
    overlapping (the first design): every repeat subsamples the whole set, so the repeats share one
    realisation of it and the interval only which of its rows were read (round 21: fpca's W2-NC
    duration spread read 0.26 [0.23, 0.29] against a floor of 0.16 from one set of 150 a fold,
    whose SD lay 2.3 of its own sampling SDs off; fresh sets of the same fits read 0.167, the other
    people 0.167)."""
    how = str(cfg.get("synthetic_draws", "disjoint"))
    _known([how], SYNTHETIC_DRAWS, "synthetic draws", "evaluation.battery.synthetic_draws")
    return how


def sets_read(cfg) -> int:
    """How many draws' worth of rows a synthetic set must hold (`synthetic_draws`: disjoint, one per
    repeat; overlapping, one): what the stages that draw sets for the battery multiply by."""
    return int(cfg.repeats) if synthetic_draws(cfg) == "disjoint" else 1


def own_indices(size: int, n: int, repeats: int, how: str, rng: np.random.Generator) -> list[np.ndarray] | None:
    """Each repeat's n row indices of a set of `size` rows, disjoint chunks of one permutation
    (`synthetic_draws`); None where the draws overlap (by choice, or the set holds fewer than
    repeats x n rows: then each repeat subsamples it). Also what stage=independent's forests read."""
    if how != "disjoint" or size < repeats * n:
        return None
    order = rng.permutation(size)
    return [order[d * n:(d + 1) * n] for d in range(repeats)]


def own_rows(x: Sample, n: int, repeats: int, how: str, rng: np.random.Generator) -> list[Sample] | None:
    """`own_indices` of one synthetic set, as its rows."""
    chunks = own_indices(len(x), n, repeats, how, rng)
    return None if chunks is None else [x.take(np.sort(c)) for c in chunks]


def _handed(sets: dict[int, Sample], repeats: int, how: str, used: dict[int, bool]) -> Side:
    """The new-people way's synthetic side: per people fold, its repeats' own rows (`own_rows`),
    one chunk per call; `used[k]` records whether fold k's draws were disjoint."""
    chunks: dict[int, list[Sample] | None] = {}

    def side(k: int, f: Fold, n: int, rng: np.random.Generator) -> Sample:
        if k not in chunks:
            chunks[k] = own_rows(sets[k], n, repeats, how, rng)
            used[k] = chunks[k] is not None
        return sets[k] if chunks[k] is None else chunks[k].pop(0)
    return side


def score(synthetic: dict[int, Sample], train: Sample, folds: dict[int, Fold], size: Sizes, fs: float, cfg,
          seed: int, name: str, generator: str, progress: bool = False, modes: tuple[str, ...] = MODES) -> dict[str, dict]:
    """Per way and test: a generator's mean over `cfg.repeats` draws with its bootstrap interval.
    synthetic: people fold -> its profiles (fold 0: fitted on the training part, the set every
    training-people way reads). `disjoint`: per way, whether every repeat read rows of its own
    (`synthetic_draws`)."""
    out: dict[str, dict] = {}
    repeats = int(cfg.repeats)
    stream = stream_of(cfg, generator)
    how = synthetic_draws(cfg)
    disjoint: dict[str, bool] = {}
    for mode in modes:
        if mode == "new_people":
            mine = {k: f for k, f in folds.items() if k in synthetic}
            used: dict[int, bool] = {}
            per_fold = _fold_draws(mine, size, fs, cfg, seed, repeats, (name, mode, stream),
                                   _handed(synthetic, repeats, how, used))
            out[mode] = _collect(pooled(per_fold, size.folds, per_fold), lambda v: mean_interval(v, seed))
            out["folds"] = sorted(per_fold)
            disjoint[mode] = bool(used) and all(used.values())
            continue
        rng = rng_for(seed, name, mode, stream)
        chunks = own_rows(synthetic[0], size.fitted, repeats, how, rng)
        disjoint[mode] = chunks is not None
        draws = []
        for k in bar(range(repeats), desc=f"{generator} {name} {mode}", leave=False, disable=not progress):
            a = chunks[k] if chunks else _subsample(synthetic[0], size.fitted, rng)
            draws.append(run_tests(a, _subsample(train, size.fitted, rng), fs, cfg, seed + k, GROUPED[mode]))
        out[mode] = _collect(draws, lambda v: mean_interval(v, seed))
    rng = rng_for(seed, name, "copying", stream)
    chunks = own_rows(synthetic[0], size.fitted, repeats, how, rng)
    out["copying"] = mean_interval([copying_ratio(chunks[d] if chunks else synthetic[0], train, size.fitted, rng)
                                    for d in range(repeats)], seed)
    out["disjoint"] = disjoint
    return out


# ---------------------------------------------------------------------------- power check

def stretched(profile: np.ndarray, factor: float) -> np.ndarray:
    """The same movement `factor` times longer over the same distance (speed divided by factor)."""
    n = max(2, int(round(len(profile) * factor)))
    u = (np.arange(len(profile)) + 0.5) / len(profile)
    return np.interp((np.arange(n) + 0.5) / n, u, profile) / factor


def jerky(profile: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    """White noise of `noise` x the peak added to every sample (speeds kept >= 0)."""
    return np.clip(profile + rng.normal(0, noise * profile.max(), len(profile)), 0, None)


Difference = Callable[[np.ndarray, np.random.Generator], np.ndarray]  # (profile, rng) -> the profile changed


def stretch_difference(stretch: float) -> tuple[str, Difference]:
    """Durations `stretch` longer (0.1: 10 %) over the same distance, with its label."""
    factor = 1 + float(stretch)
    return f"durations stretched {100 * float(stretch):.3g} %", lambda p, rng: stretched(p, factor)


def noise_difference(noise: float) -> tuple[str, Difference]:
    """White noise of `noise` x the peak on every sample, with its label."""
    noise = float(noise)
    return f"jerk added (noise {100 * noise:.3g} % of the peak)", lambda p, rng: jerky(p, noise, rng)


def known_differences(cfg) -> dict[str, Difference]:
    """The power check's two known differences (`evaluation.battery.power`)."""
    return dict([stretch_difference(cfg.power.stretch), noise_difference(cfg.power.jerk_noise)])


def power_check(train: Sample, folds: dict[int, Fold], size: Sizes, floor: dict[str, dict], fs: float, cfg,
                seed: int, name: str, progress: bool = False, mode: str = "new_people",
                fresh: Fresh | None = None, differences: dict[str, Difference] | None = None) -> dict:
    """Does the battery detect known differences at this way's size? Per difference and test: the
    mean over `cfg.power.draws` floor draws of `mode` with one side changed (new people: pooled over
    every fold, as the floor), and whether it is told apart by the verdict's rule (its bootstrap
    interval wholly above the floor's range). A difference no test detects: too small to judge.
    differences: label -> change (default: `known_differences(cfg)`; benchmarks/battery_power.py
    passes several sizes of each)."""
    out = {"class": name, "n": getattr(size, mode), "mode": mode, "differences": {},
           **({"folds": len(size.folds)} if mode == "new_people" else {})}
    draws_n = int(cfg.power.draws)
    for label, change in (differences or known_differences(cfg)).items():
        if mode == "new_people":
            per_fold = _fold_draws(folds, size, fs, cfg, seed, draws_n, (name, "power", label), power_side(cfg), change)
            draws = pooled(per_fold, size.folds, per_fold)
        else:
            rng = rng_for(seed, name, "power", label)
            draws = []
            for k in bar(range(draws_n), desc=f"power {label}", leave=False, disable=not progress):
                a, b = real_pairs(mode, train, size, rng, fresh)
                a = Sample([change(p, rng) for p in a.profiles], a.subjects)
                draws.append(run_tests(a, b, fs, cfg, seed + k, GROUPED[mode]))
        per_test = {t: {**mean_interval([d[t] for d in draws], seed), "floor_hi": floor[mode][t]["hi"]}
                    for t in draws[0]}
        for t, v in per_test.items():
            v["detected"] = bool(v["lo"] > v["floor_hi"])  # the verdict's rule: told apart
        out["differences"][label] = {"tests": per_test, "detected": any(v["detected"] for v in per_test.values())}
    out["enough"] = all(d["detected"] for d in out["differences"].values())
    return out


# ---------------------------------------------------------------------------- verdicts

def floor_sd(f: dict) -> float:
    """The spread of a floor's draws (its standard deviation; small floors: at least 0.01), the unit
    in which margins over floors of different tests are compared."""
    return max(float(np.std(f["draws"], ddof=1)) if len(f["draws"]) > 1 else 0.0, 0.01)


def margin(s: dict, f: dict, key: str = "mean") -> float:
    """A score's `key` (mean, lo, hi) over its floor's mean, in floor spreads: one scale for every test."""
    return (s[key] - f["mean"]) / floor_sd(f)


@dataclass
class Verdict:
    """One generator in one way: told apart by which tests (and classes), flagged as near-copies by
    which, its worst margin. Within the floor only where every interval reaches into its floor's
    range: none above it (told apart) and, against the training people, none below it (`nearer`)
    and no copying ratio below its floor (`copies`), since samples nearer the trials than new trials
    are copies, not a reproduction."""

    mode: str
    told_apart: list[str] = field(default_factory=list)  # "test (class)"
    tested: int = 0  # (test, class) cells judged
    worst: tuple[str, str] | None = None  # (test, class) farthest above its floor's mean, in floor spreads
    worst_excess: float = 0.0  # that margin: (generator mean - floor mean) / floor SD
    worst_interval: tuple[float, float] = (0.0, 0.0)  # its bootstrap interval in the same units
    nearer: list[str] = field(default_factory=list)  # "test (class)" wholly below the floor's range (`below_floor`)
    copies: list[str] = field(default_factory=list)  # classes whose copying ratio lies below its floor's range

    @property
    def flagged(self) -> bool:
        """Near-copies by a classifier or by the copying ratio (the trial-level way only)."""
        return bool(self.nearer or self.copies)

    @property
    def within(self) -> bool:
        return not self.told_apart and not self.flagged

    @property
    def state(self) -> str:
        """The verdict in a word: told apart (an interval above its floor's range), near-copies (none
        above, but flagged) or within."""
        return "told apart" if self.told_apart else "near-copies" if self.flagged else "within"

    @classmethod
    def of(cls, d: dict) -> "Verdict":
        """The verdict of a stored `as_dict` (its lists only; fields a stored verdict lacks are empty)."""
        return cls(d.get("mode", ""), told_apart=list(d.get("told_apart") or []), nearer=list(d.get("nearer") or []),
                   copies=list(d.get("copies") or []))

    def as_dict(self) -> dict:
        return {"mode": self.mode, "within": self.within, "told_apart": list(self.told_apart), "tested": self.tested,
                "worst": list(self.worst) if self.worst else None, "worst_excess": self.worst_excess,
                "worst_interval": list(self.worst_interval), "nearer": list(self.nearer), "copies": list(self.copies)}


def verdict(scores: dict[str, dict], floor: dict[str, dict], mode: str) -> Verdict:
    """scores / floor: class -> (score / floors output). Told apart where the interval lies wholly
    above the floor's range, on any class; nearer where a classifier's lies wholly below it, and
    copies where the copying ratio's does (the trial-level way). The worst cell is ranked by its
    margin in floor spreads, so an AUC and a log ratio are never compared raw."""
    out = Verdict(mode)
    for c in scores:
        for t, s in scores[c][mode].items():
            f = floor[c][mode][t]
            out.tested += 1
            if s["lo"] > f["hi"]:
                out.told_apart.append(f"{t} ({c})")
            elif below_floor(t, mode, s, f):
                out.nearer.append(f"{t} ({c})")
            excess = margin(s, f)
            if out.worst is None or excess > out.worst_excess:
                out.worst, out.worst_excess = (t, c), excess
                out.worst_interval = (margin(s, f, "lo"), margin(s, f, "hi"))
    if mode == "fitted":
        out.copies = copies(scores, floor)
    return out


def copies(scores: dict[str, dict], floor: dict[str, dict]) -> list[str]:
    """Classes whose copying ratio interval lies wholly below the floor's range (closer to the
    training trials than new trials of the same people are)."""
    return [c for c in scores if scores[c]["copying"]["hi"] < floor[c]["copying"]["lo"]]


# two-sample classifiers: real-vs-real reads 0.5, copies below it
NEARER_TESTS = ("shape", "native", "sequence", "dtw", "forest_dct", "forest_native")


def below_floor(test: str, mode: str, s: dict, f: dict) -> bool:
    """A classifier's interval wholly below its floor's range in the trial-level way: the samples
    are nearer the trials they were fitted to than one real half of those trials is to the other (a
    sample and its source, in different folds, look alike), near-copies in that test's features.
    The copying ratio, a distance between whole profiles in m/s, can miss them: a sample with its
    source's shape at another peak is far from it in m/s."""
    return mode == "fitted" and test in NEARER_TESTS and s["hi"] < f["lo"]


def best_separated(verdicts: dict[str, Verdict]) -> str | None:
    """The generator with the smallest worst margin (in floor spreads, the same scale for every
    test), only where that interval lies wholly below every other generator's (overlap: none). A
    generator flagged as near-copies is never best (its small margin is the copying's), and the
    others are not compared with it."""
    verdicts = {g: v for g, v in verdicts.items() if not v.flagged}
    if not verdicts:
        return None
    order = sorted(verdicts, key=lambda g: (verdicts[g].worst_excess, g))
    best = order[0]
    if len(order) == 1 or all(verdicts[best].worst_interval[1] < verdicts[g].worst_interval[0] for g in order[1:]):
        return best
    return None


# ---------------------------------------------------------------------------- one dataset

def battery_jobs(setting, threads) -> int:
    """Worker processes for the battery: `evaluation.battery.jobs`, or with `auto` one per core (at
    most 4) where the run is not pinned to one thread (`threads=1`: a job of a parallel sweep,
    whose siblings hold the other cores)."""
    if setting not in (None, "auto"):
        return max(1, int(setting))
    if threads is not None:
        return 1
    return max(1, min(4, os.cpu_count() or 1))


def run_jobs(work: dict, jobs: int, desc: str, progress: bool) -> dict:
    """{key: fn(*args)} for {key: (fn, args)}, in `jobs` worker processes (in order on one), with
    one progress bar over the jobs."""
    keys = list(work)
    if jobs <= 1 or len(keys) <= 1:
        return {k: work[k][0](*work[k][1]) for k in bar(keys, desc=desc, unit="job", leave=False, disable=not progress)}
    from joblib import Parallel, delayed

    with Parallel(n_jobs=min(jobs, len(keys)), return_as="generator") as parallel:
        results = parallel(delayed(work[k][0])(*work[k][1]) for k in keys)
        return dict(zip(keys, bar(results, total=len(keys), desc=desc, unit="job", leave=False, disable=not progress)))


def evaluate_battery(train: dict[str, Sample], test: dict[str, Sample], synthetic: dict[str, dict[str, list]],
                     fs: float, cfg, seed: int, progress: bool = False, held_out: bool = True,
                     crossfit: dict[str, dict[int, dict[str, list]]] | None = None,
                     people: list[list[str]] | None = None, jobs: int = 1,
                     fresh: dict[str, Fresh] | None = None) -> dict:
    """The battery of every generator on every class of one dataset, beside floors drawn once.

    train / test: class -> real Sample; synthetic: generator -> class -> profiles (fitted on the
    training part). crossfit: generator -> people fold k >= 1 -> class -> profiles of the
    generator fitted without `people[k]` (kinegen.evaluation.crossfit); without it the new-people
    way has one fold, the held-out split. Each class's sizes are matched to the smallest synthetic
    set of any generator, so one floor serves all. Returns plain data (JSON-ready): sizes, floors,
    the power check of each way (on its class with the fewest trials a side), and per generator its
    scores, the floors it is judged against, verdicts per way and copied classes.
    held_out False (evaluation.holdout=none: the test set is the training set): no new-people way.
    jobs: worker processes (kinegen.evaluation.battery.battery_jobs); the results do not depend on it.
    fresh: class -> sets of new trials of the training people (a simulated dataset's:
    `kinegen.data.fresh`); the training-people ways' floors and the copying floor then read one set
    a draw against the training trials, as a generator is read (`real_pairs`), instead of two
    halves of the training trials.
    """
    modes = tuple(m for m in check_modes(cfg.get("modes", MODES)) if held_out or m != "new_people")
    tests = check_tests(cfg.tests)
    rule = Rule.of(cfg)  # a misspelt rule fails before any test runs
    stream_of(cfg, "")  # and a misspelt stream
    draws_how = synthetic_draws(cfg)  # and a misspelt way of reading the synthetic sets
    floor_kind = new_people_floor(cfg)
    classes = list(train)
    cap = int(cfg.max_per_side)
    crossfit = crossfit or {}
    folds = {c: people_folds_of(train[c], test[c], people) for c in classes}
    size = {}
    for c in classes:
        have = {k: min(len(crossfit[g][k][c]) for g in crossfit if k in crossfit[g])
                for k in folds[c] if k > 0 and any(k in crossfit[g] for g in crossfit)}
        size[c] = sizes(min(len(s[c]) for s in synthetic.values()) if synthetic else cap, train[c], folds[c], cap, have)
    # every floor and every (generator, class) score is its own seeded job: the same numbers on one
    # worker or several (the tests run on one thread each; `jobs` workers share the cores)
    fresh = fresh or {}
    work = {("floor", c): (floors, (train[c], folds[c], size[c], fs, cfg, seed, c, False, modes, fresh.get(c)))
            for c in classes}
    for g, sets in synthetic.items():
        for c in classes:
            per_fold = {0: Sample.synthetic(sets[c]),
                        **{k: Sample.synthetic(v[c]) for k, v in crossfit.get(g, {}).items() if k in folds[c]}}
            work[("score", g, c)] = (score, (per_fold, train[c], folds[c], size[c], fs, cfg, seed, c, g, False, modes))
    done = run_jobs(work, jobs, "battery", progress)
    floor = {c: done[("floor", c)] for c in classes}
    power_work = {}
    for mode in modes:  # each way's power at its own size, on its smallest class
        smallest = min(classes, key=lambda c: (getattr(size[c], mode), c))
        power_work[mode] = (power_check, (train[smallest], folds[smallest], size[smallest], floor[smallest], fs, cfg,
                                          seed, smallest, False, mode, fresh.get(smallest)))
    power = run_jobs(power_work, jobs, "battery power check", progress)
    gens: dict[str, dict] = {}
    for g in synthetic:
        scores, mine = {}, {}
        for c in classes:
            scores[c] = done[("score", g, c)]
            mine[c] = {m: floor_for(floor[c], m, scores[c].get("folds", []), size[c]) for m in modes}
            mine[c]["copying"] = floor[c]["copying"]
        gens[g] = {"scores": scores, "floor": mine,
                   "folds": sorted({k for c in classes for k in scores[c].get("folds", [])}),
                   "overlapping": sorted({m for c in classes for m, d in scores[c].get("disjoint", {}).items() if not d})}
    shared = {c: {k: v for k, v in f.items() if k != "new_people_folds"} for c, f in floor.items()}
    return rejudged({"tests": {t: TESTS[t][1] for t in tests}, "modes": list(modes),
                     "sizes": {c: s.as_dict() for c, s in size.items()}, "floor": shared, "power": power,
                     "people_folds": ([list(g) for g in people] if people else
                                      [sorted({str(x) for c in classes for x in test[c].subjects})] if held_out else []),
                     "generators": gens, "repeats": int(cfg.repeats), "floor_draws": int(cfg.floor_draws),
                     "fitted_floor": "fresh" if fresh else "halves", "new_people_floor": floor_kind,
                     "streams": str(cfg.get("streams", "generator")), "synthetic_draws": draws_how}, rule)


def rejudged(result: dict, rule: Rule | None = None) -> dict:
    """A battery result judged by the current rule from its scores and floors (no test is rerun):
    each floor's range read from its draws by `rule` (default: the one it was judged by, else the
    per-cell central 95 % every result before the rule was stored with), each generator's verdicts
    per way, its copied classes and nearer cells, the power check's detections and each way's
    starred best. The battery ends with it, and boards built from results stored by earlier runs
    call it with the config's rule, so every dataset on them is judged alike."""
    rule = rule or Rule.stored(result)
    result["rule"] = rule.as_dict()
    modes = result.get("modes", MODES)
    ranged(result, rule)
    judged: dict[str, dict[str, Verdict]] = {}
    for g, r in result["generators"].items():
        mine = generator_floor(result, g)
        judged[g] = {m: verdict(r["scores"], mine, m) for m in modes}
        r["verdicts"] = {m: v.as_dict() for m, v in judged[g].items()}
        fitted = judged[g].get("fitted")
        r["copies"] = fitted.copies if fitted else copies(r["scores"], mine)
        r["nearer"] = fitted.nearer if fitted else []
    result["best"] = {m: best_separated({g: v[m] for g, v in judged.items()}) for m in modes}
    return result


def read_range(way_floor: dict[str, dict], rule: Rule, judgements_n: int) -> None:
    """One way's floor, test by test: its lo / hi read from its draws by `rule`, in place."""
    for f in way_floor.values():
        f["lo"], f["hi"] = rule.range(f["draws"], judgements_n)


def ranged(result: dict, rule: Rule) -> None:
    """Every floor's lo / hi (shared, each generator's, the power check's) read again from its
    draws by `rule`, in place; the judgements counted per way over the result's tests and classes."""
    tests, classes = list(result["tests"]), len(result["floor"])
    count = {m: judgements(m, tests, classes) for m in result.get("modes", MODES)}

    def redo(floor: dict) -> None:
        for c in floor.values():
            for m, per_test in c.items():
                if m == "copying":
                    per_test["lo"], per_test["hi"] = rule.range(per_test["draws"], count.get("fitted", classes))
                elif m in count:
                    read_range(per_test, rule, count[m])

    redo(result["floor"])
    for r in result["generators"].values():
        if "floor" in r:
            redo(r["floor"])
    for mode, p in (result.get("power") or {}).items():
        hi = result["floor"][p["class"]][mode]
        for d in p["differences"].values():
            for t, v in d["tests"].items():
                v["floor_hi"] = hi[t]["hi"]
                v["detected"] = bool(v["lo"] > v["floor_hi"])
            d["detected"] = any(v["detected"] for v in d["tests"].values())
        p["enough"] = all(d["detected"] for d in p["differences"].values())


def generator_floor(result: dict, g: str) -> dict:
    """The floors generator g is judged against (its own folds' new-people floor)."""
    return result["generators"][g].get("floor", result["floor"])


def samples(profiles: dict[str, list[np.ndarray]], subjects: dict[str, np.ndarray]) -> dict[str, Sample]:
    return {c: Sample(list(profiles[c]), subjects[c]) for c in profiles}


def class_samples(data, classes) -> dict[str, Sample]:
    """Each class of a labelled ProfileSet as a Sample with its trials' subjects."""
    return {c: Sample(data.of_class(c).profiles, data.of_class(c).meta["subject"].astype(str)) for c in classes}


def tracked(result: dict, generator: str) -> dict[str, float]:
    """What MLflow gets of one generator's battery: per way its verdict, worst margin over the floor
    (in floor spreads), and per test the worst class's mean."""
    r, out = result["generators"][generator], {}
    for mode, v in r["verdicts"].items():
        out[f"battery.{mode}.within"] = float(v["within"])
        out[f"battery.{mode}.worst_excess"] = float(v["worst_excess"])
        for t in result["tests"]:
            out[f"battery.{mode}.{t}"] = max(s[mode][t]["mean"] for s in r["scores"].values())
    out["battery.copying"] = min(s["copying"]["mean"] for s in r["scores"].values())
    return out
