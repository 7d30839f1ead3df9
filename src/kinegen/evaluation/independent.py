"""A second, independent test of "within the floor against the training people", to try to break
the battery's verdict: random forests (not the battery's gradient boosting) with random 5-fold
cross-validation on two feature sets, an energy-distance permutation test (trial level; exact
for a generator whose samples are new trials of the same people, so it needs no floor of its own;
a test of told apart only: copies of the trials do not read low, tests/test_independent.py), and a strict copying ratio in profile space.

    python run.py stage=independent data=handovers profile=quick   (kinegen.stages.independent)

Reads the trained synthetic sets of `outputs/.../train/<profile>/<generator>/<class>/seed<k>/`
and the dataset's training part. The strict copying ratio refits `fpca` (its default settings) on
half of every person's trials and compares its samples' median distance to the nearest fitted trial with the other half's: the
battery's copying check compares with halves of a set the model saw, where half of a sample's
sources lie in the other half, which hides near-copies.
"""

from __future__ import annotations

import zlib

import numpy as np

from kinegen.evaluation.battery import own_indices
from kinegen.evaluation.two_sample import (dct_features, energy_statistic, native_features, nearest_distances,
                                           random_forest, shape_features)

FOREST_SPACES = ("shape", "dct")  # the forests' feature sets
ENERGY_SPACES = ("shape", "dct", "native")  # the energy test's feature sets (each column in the training trials' SDs)
FOREST_CAP = 150  # rows a side at most in a forest draw (min(half the training trials, this))


def feature_sets(fs: float, names: tuple[str, ...]) -> dict:
    """name -> profiles -> feature rows, for the names asked: the battery's shape and native-rate
    features and the DCT ones (which the battery does not use)."""
    every = {"shape": lambda ps: shape_features(ps, fs), "dct": lambda ps: dct_features(ps, fs),
             "native": lambda ps: native_features(ps, fs)}
    return {n: every[n] for n in names}


def random_fold_forest_auc(a: np.ndarray, b: np.ndarray, seed: int) -> float:
    """Random-forest ROC AUC telling rows of a from b, random stratified 5-fold CV (trial level),
    the folds' predictions pooled (round 12's design; the battery's `forest_*` tests use
    `two_sample.forest_auc`, per-fold AUCs on the battery's folds)."""
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import StratifiedKFold, cross_val_predict

    x, y = np.vstack([a, b]), np.r_[np.zeros(len(a)), np.ones(len(b))]
    forest = random_forest(300, seed)
    folds = StratifiedKFold(5, shuffle=True, random_state=seed)
    return float(roc_auc_score(y, cross_val_predict(forest, x, y, cv=folds, method="predict_proba")[:, 1]))


def spread(values) -> dict:
    v = np.asarray(values, float)
    return {"mean": round(float(v.mean()), 3), "min": round(float(v.min()), 3), "max": round(float(v.max()), 3)}


def forests(train: list[np.ndarray], synthetic: dict[str, list[np.ndarray]], fs: float, draws: int = 5,
            cap: int = FOREST_CAP, seed: int = 0) -> dict:
    """Per feature set: the floor (two random halves of the training trials) and each generator's
    AUC against the training trials, matched sizes (min(half the trials, cap)), `draws` draws; each
    draw its own rows of a generator's set where the set holds draws x n (as the battery's
    `synthetic_draws: disjoint`: the spread then holds the generator's sampling), else a subsample.
    Draw d reads the same real rows for every generator (paired: generators differ by their
    samples, not by the real rows they met)."""
    n = min(len(train) // 2, cap)
    rng = np.random.default_rng(seed)
    out = {}
    for name, feats in feature_sets(fs, FOREST_SPACES).items():
        real = feats(train)
        floor = []
        for d in range(draws):
            order = rng.permutation(len(real))
            floor.append(random_fold_forest_auc(real[order[:n]], real[order[n:2 * n]], seed + d))
        out[name] = {"n": n, "floor": spread(floor)}
        met = [rng.choice(len(real), n, replace=False) for _ in range(draws)]  # draw d's real rows, every generator's
        for g, profiles in synthetic.items():
            fake = feats(profiles)
            mine = np.random.default_rng([seed, zlib.crc32(g.encode())])  # its own rows: a stream of its name
            own = own_indices(len(fake), n, draws, "disjoint", mine)
            out[name][g] = spread([random_fold_forest_auc(
                fake[own[d] if own else mine.choice(len(fake), min(n, len(fake)), replace=False)],
                real[met[d]], seed + d) for d in range(draws)])
            out[name][g]["disjoint"] = own is not None
    return out


def energy_test(a: np.ndarray, b: np.ndarray, resamples: int = 999, seed: int = 0) -> dict:
    """The energy distance of two sets of feature rows against its permutation null (the rows'
    labels shuffled: every trial exchangeable, the trial-level question "do these samples reproduce
    these trials?"). `above`: the share of the null at or above it, the p-value (small: told apart);
    `z`: its distance above the null's mean in null SDs. Not a copying test: exact copies of 100 of
    120 trials read z -0.6 to +1.8 (duplicates shrink the null too). scipy's permutation_test."""
    from scipy.spatial.distance import cdist
    from scipy.stats import permutation_test

    rows = np.vstack([a, b])
    d = cdist(rows, rows)
    stat = lambda ia, ib: energy_statistic(d, ia.astype(int), ib.astype(int))
    res = permutation_test((np.arange(len(a)), len(a) + np.arange(len(b))), stat, permutation_type="independent",
                           n_resamples=resamples, alternative="greater", random_state=seed)
    null = np.asarray(res.null_distribution)
    return {"energy": round(float(res.statistic), 4), "above": round(float(res.pvalue), 4), "z": round(float((res.statistic - null.mean()) / max(null.std(), 1e-12)), 2),
            "n": [len(a), len(b)]}


def energy_tests(train: list[np.ndarray], synthetic: dict[str, list[np.ndarray]], fs: float, resamples: int = 999,
                 seed: int = 0, cap: int = 300) -> dict:
    """Per feature set: each generator's samples against the training trials (up to `cap` of each,
    drawn once), and two random halves of the training trials (a check of the test's calibration:
    their p-values should spread evenly over (0, 1) across classes and seeds)."""
    rng = np.random.default_rng(seed)
    real_idx = rng.permutation(len(train))[:cap]
    out = {}
    for name, feats in feature_sets(fs, ENERGY_SPACES).items():
        real = feats([train[i] for i in real_idx])
        centre, unit = real.mean(0), real.std(0) + 1e-9
        real = (real - centre) / unit
        half = len(real) // 2
        out[name] = {"halves": energy_test(real[:half], real[half:2 * half], resamples, seed)}
        for g, profiles in synthetic.items():
            pick = rng.permutation(len(profiles))[:cap]
            fake = (feats([profiles[i] for i in pick]) - centre) / unit
            out[name][g] = energy_test(fake, real, resamples, seed)
    return out


def strict_copying(train, scheme, class_name: str, splits: int = 3) -> dict:
    """fpca refitted on half of every person's trials: its samples' median nearest distance to the
    fitted half over the other half's (1: as new as new trials; below: nearer their sources). Floor:
    one half of the new trials over the other."""
    from kinegen.generators.base import Condition
    from kinegen.generators.fpca import FPCA
    from kinegen.generators.persons import person_halves

    ratios, floor = [], []
    subjects = train.meta["subject"].astype(str)
    for k in range(splits):
        rng = np.random.default_rng(k)
        fit = person_halves(subjects, rng)
        a, b = train.select(fit), train.select(~fit)
        model = FPCA().fit(a, scheme, seed=k)
        samples = model.sample(len(b), Condition.of_class(scheme, class_name), rng)
        ref = np.median(nearest_distances(b.profiles, a.profiles))
        ratios.append(np.median(nearest_distances(samples, a.profiles)) / max(ref, 1e-12))
        order = rng.permutation(len(b))
        half = len(b) // 2
        first = np.median(nearest_distances([b.profiles[i] for i in order[:half]], a.profiles))
        floor.append(first / max(np.median(nearest_distances([b.profiles[i] for i in order[half:]], a.profiles)), 1e-12))
    return {"fpca": spread(ratios), "floor": spread(floor)}
