"""Two-sample tests: can synthetic profiles be told from real ones, and are they copies?

Each test takes two sets of profiles (speed, own lengths) and returns one number; the evaluation
runs it on (synthetic, real) and, as the floor a perfect generator would reach, on two real sets
(kinegen.evaluation.battery draws them). Larger sets are subsampled to the smaller one so 0.5
means indistinguishable whatever the sizes. `groups` (a subject per row, "" for a synthetic one)
keeps each person's trials in one cross-validation fold, so a classifier cannot win by
recognising a person it saw in training.
- classifier AUC on time-normalised shape + duration, peak, time to peak (gradient boosting,
  cross-validated, leaf size set by the number of rows); the same on duration alone (how much
  the length gives away);
- classifier AUC on features at the native rate (`native_features`): what a 32-point grid
  cannot see, jerk and kinks above all;
- a raw-sequence classifier (MiniRocket features from aeon, ridge read-out) on the zero-padded
  profiles;
- 1-NN two-sample accuracy with DTW (leave-one-out on the union, optionally inside a warping
  window; 0.5 ideal, 1 separable);
- precision and coverage (k-nearest-neighbour balls, as prdc) in the shape features: does the other
  set reach every real trial's neighbourhood (coverage), and stay inside the real ones (precision);
- energy distance (Szekely & Rizzo 2004) between the two sets' standardised DCT and native-rate
  features: no classifier, no folds, so trial level in every way; 0 for sets alike;
- memorisation ratio: median distance of each synthetic profile to its nearest training trial
  over the same for the held-out trials; below 1 the generator sits closer to its training data
  than new people do (copying).
"""

from __future__ import annotations

import numpy as np
from dtaidistance import dtw
from scipy.fft import dct
from scipy.spatial.distance import cdist
from threadpoolctl import threadpool_limits
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.metrics import roc_auc_score
from sklearn.model_selection import StratifiedGroupKFold, StratifiedKFold, cross_val_predict

from kinegen.data.preprocessing import pad_to_longest, to_phase_grid
from kinegen.kinematics import log_dimensionless_jerk

SPECTRUM = 8  # low-order spectrum: magnitudes of the first harmonics of the distance-normalised profile


def shape_features(profiles: list[np.ndarray], fs: float, grid: int = 32) -> np.ndarray:
    """Each profile resampled to `grid` points over its own duration, then duration, peak, time to peak."""
    rows = []
    for p in profiles:
        shape = to_phase_grid(p, grid)
        rows.append(np.concatenate([shape, [len(p) / fs, p.max(), (np.argmax(p) + 0.5) / len(p)]]))
    return np.array(rows)


def native_features(profiles: list[np.ndarray], fs: float) -> np.ndarray:
    """Features of each profile at its own sampling rate, scaled by its peak.

    LDLJ; mean and largest |first difference| (acceleration) and |second difference| (jerk); how
    peaked the jerk is (largest over mean: a kink is one large second difference among small
    ones); the rate of acceleration sign changes (sub-movements); the first SPECTRUM harmonics.
    """
    rows = []
    for p in profiles:
        v = np.asarray(p, float)
        peak = max(v.max(), 1e-12)
        acc, jerk = np.abs(np.diff(v)) * fs / peak, np.abs(np.diff(v, 2)) * fs ** 2 / peak
        if len(jerk) == 0:
            acc, jerk = np.zeros(1), np.zeros(1)
        spectrum = np.abs(np.fft.rfft(v / max(v.sum(), 1e-12), 2 * SPECTRUM))[:SPECTRUM]
        ldlj = log_dimensionless_jerk(v, fs)
        rows.append(np.r_[ldlj if np.isfinite(ldlj) else 0.0, acc.mean(), acc.max(), jerk.mean(), jerk.max(),
                          jerk.max() / max(jerk.mean(), 1e-12), np.mean(np.diff(np.sign(np.diff(v))) != 0)
                          if len(v) > 2 else 0.0, spectrum])
    return np.array(rows)


def dct_features(profiles: list[np.ndarray], fs: float, grid: int = 32, coefficients: int = 10) -> np.ndarray:
    """Log duration, log peak and the first DCT coefficients of the peak-normalised shape: a smooth
    summary none of the classifier tests uses (the energy test's and the independent forests')."""
    return np.array([np.r_[np.log(len(p) / fs), np.log(max(p.max(), 1e-12)),
                           dct(to_phase_grid(p, grid) / max(p.max(), 1e-12), norm="ortho")[:coefficients]]
                     for p in profiles])


def energy_statistic(d: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Energy distance between rows a and rows b of a distance matrix d:
    2 E|X - Y| - E|X - X'| - E|Y - Y'| (0 for sets alike; V-statistic)."""
    return float(2 * d[np.ix_(a, b)].mean() - d[np.ix_(a, a)].mean() - d[np.ix_(b, b)].mean())


def energy_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Energy distance of two sets of feature rows, each column in the pooled rows' SDs (so no
    feature weighs by its units; the same scaling on both sides, whichever is real)."""
    rows = np.vstack([a, b])
    rows = (rows - rows.mean(0)) / (rows.std(0) + 1e-9)
    n = len(a)
    return energy_statistic(cdist(rows, rows), np.arange(n), n + np.arange(len(b)))


def min_leaf(rows: int) -> int:
    """Gradient boosting's leaf size for this many training rows: its default of 20 cannot split
    2 x 25 rows at all (every fold predicts a constant, AUC 0.5 whatever the sets)."""
    return int(np.clip(rows // 25, 2, 20))


def folds_of(y: np.ndarray, groups: np.ndarray | None, folds: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Stratified folds that keep each subject's rows in one fold (rows with group "" are each their
    own group). As many folds as the side with the fewest subjects allows, so a floor of two real
    sets and a generator against the same people are cross-validated alike; a side of one subject
    cannot be grouped (trial folds for everyone)."""
    per_class = min(int(np.sum(y == 0)), int(np.sum(y == 1)))
    named = [] if groups is None else [len(set(groups[(y == c) & (groups != "")])) for c in (0, 1)]
    named = [n for n in named if n > 0]
    if named and min(named) >= 2:
        k = max(2, min(folds, min(named), per_class))
        g = np.where(groups == "", np.array([f"#{i}" for i in range(len(y))]), groups)
        return list(StratifiedGroupKFold(k, shuffle=True, random_state=seed).split(y, y, g))
    return list(StratifiedKFold(max(2, min(folds, per_class)), shuffle=True, random_state=seed).split(y, y))


def cv_auc(model, x: np.ndarray, y: np.ndarray, splits, method: str = "predict_proba") -> float:
    """ROC AUC of `model` within each held-out fold, averaged weighted by fold size, on one OpenMP
    thread (see classifier_auc). Per fold, not pooled: pooling ranks scores of different fold models
    against each other, and a model that learnt only its training fold's class ratio (the opposite
    of its test fold's when folds are grouped) then scores below 0.5 on sets that do not differ
    (measured: 0.41 for two random halves of one set with the ridge read-out)."""
    from sklearn.base import clone

    aucs, weights = [], []
    with threadpool_limits(1, user_api="openmp"):
        for train, test in splits:
            if len(set(y[test])) < 2 or len(set(y[train])) < 2:
                continue
            fitted = clone(model).fit(x[train], y[train])
            score = getattr(fitted, method)(x[test])
            aucs.append(roc_auc_score(y[test], score[:, 1] if score.ndim == 2 else score))
            weights.append(len(test))
    if not aucs:
        raise ValueError("no fold holds both sets: too few rows or subjects for a cross-validated two-sample test")
    return float(np.average(aucs, weights=weights))


def grouped_auc(a: np.ndarray, b: np.ndarray, groups_a: np.ndarray | None = None, groups_b: np.ndarray | None = None,
                seed: int = 0, folds: int = 5, rounds: int = 100) -> float:
    """Cross-validated AUC of gradient boosting (leaf size by `min_leaf`) telling rows of `a` from `b`,
    as they are (the caller matches sizes), folds grouped by subject."""
    x, y = np.vstack([a, b]), np.r_[np.zeros(len(a)), np.ones(len(b))]
    groups = _groups(groups_a, groups_b, len(a), len(b))
    splits = folds_of(y, groups, folds, seed)
    rows = min(len(tr) for tr, _ in splits)
    model = HistGradientBoostingClassifier(max_iter=rounds, max_depth=3, learning_rate=0.1, min_samples_leaf=min_leaf(rows),
                                           random_state=seed)
    return cv_auc(model, x, y, splits)


def random_forest(trees: int, seed: int):
    """The second tests' classifier (not the battery's gradient boosting): a random forest of
    `trees` trees, leaves of at least 3 rows, one thread."""
    from sklearn.ensemble import RandomForestClassifier

    return RandomForestClassifier(int(trees), min_samples_leaf=3, random_state=seed, n_jobs=1)


def forest_auc(a: np.ndarray, b: np.ndarray, groups_a: np.ndarray | None = None, groups_b: np.ndarray | None = None,
               seed: int = 0, folds: int = 5, trees: int = 100) -> float:
    """Cross-validated AUC of a random forest telling rows of `a` from `b`, folds grouped by subject
    as `grouped_auc`'s are: another learner on the battery's folds, to try to break its verdicts."""
    x, y = np.vstack([a, b]), np.r_[np.zeros(len(a)), np.ones(len(b))]
    return cv_auc(random_forest(trees, seed), x, y, folds_of(y, _groups(groups_a, groups_b, len(a), len(b)), folds, seed))


def _groups(groups_a, groups_b, na: int, nb: int) -> np.ndarray | None:
    """One subject per row of the union ("" where a side gives none); None where neither side does."""
    if groups_a is None and groups_b is None:
        return None
    side = lambda g, n: np.asarray(g, str) if g is not None else np.full(n, "")
    return np.r_[side(groups_a, na), side(groups_b, nb)]


def sequence_auc(a: list[np.ndarray], b: list[np.ndarray], groups_a=None, groups_b=None, seed: int = 0,
                 folds: int = 5, kernels: int = 2000) -> float:
    """Cross-validated AUC of MiniRocket features (aeon; fit label-free on the union) with a ridge
    read-out, on the zero-padded raw profiles (padding keeps the duration in the sequence)."""
    from aeon.transformations.collection.convolution_based import MiniRocket
    from sklearn.linear_model import RidgeClassifierCV
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    x, _ = pad_to_longest(list(a) + list(b), max(9, max(len(p) for p in list(a) + list(b))))
    features = MiniRocket(n_kernels=kernels, random_state=seed).fit_transform(x[:, None, :])
    y = np.r_[np.zeros(len(a)), np.ones(len(b))]
    splits = folds_of(y, _groups(groups_a, groups_b, len(a), len(b)), folds, seed)
    model = make_pipeline(StandardScaler(), RidgeClassifierCV(alphas=np.logspace(-1, 5, 7)))
    return cv_auc(model, features, y, splits, method="decision_function")


def dtw_accuracy(a: list[np.ndarray], b: list[np.ndarray], groups_a=None, groups_b=None, window: float | None = 0.1) -> float:
    """Leave-one-out 1-NN accuracy under DTW on the union of two (size-matched) sets.

    window: the Sakoe-Chiba band as a fraction of the longest profile (None: unconstrained).
    A real profile's neighbours exclude its own subject's trials, as the grouped folds do.
    """
    series = [np.asarray(p, np.double) for p in list(a) + list(b)]
    y = np.r_[np.zeros(len(a)), np.ones(len(b))]
    kw = {} if window is None else {"window": max(2, int(round(window * max(len(s) for s in series))))}
    d = np.array(dtw.distance_matrix_fast(series, compact=False, **kw))
    np.fill_diagonal(d, np.inf)
    groups = _groups(groups_a, groups_b, len(a), len(b))
    if groups is not None:
        same = (groups[:, None] == groups[None, :]) & (groups[:, None] != "")
        d[same] = np.inf
    return float(np.mean(y[d.argmin(1)] == y))


def manifold_scores(candidate: np.ndarray, real: np.ndarray, k: int = 5) -> dict[str, float]:
    """Precision and coverage (Naeem et al. 2020) of `real` by `candidate`, in features standardised
    by the real side: precision, the share of candidates inside some real trial's ball (the distance
    to its k-th real neighbour); coverage, the share of real trials whose ball holds a candidate. A
    generator that collapses to the mean person keeps its precision and loses coverage. The same
    balls as `prdc` (MIT; tests/test_battery.py checks both agree), on one thread: prdc's own
    distances ask joblib for 8 jobs, half of a draw's time on 150 rows a side."""
    from sklearn.metrics import pairwise_distances

    mu, sd = real.mean(0), real.std(0) + 1e-9
    r, c = (real - mu) / sd, (candidate - mu) / sd
    k = int(max(1, min(k, len(r) - 1)))  # on a tiny side, its farthest other trial
    radius = np.sort(pairwise_distances(r, metric="euclidean"), axis=1)[:, k]  # column 0 is each trial itself
    d = pairwise_distances(r, c, metric="euclidean")
    return {"precision": float((d < radius[:, None]).any(0).mean()), "coverage": float((d.min(1) < radius).mean())}


def _balanced(a: np.ndarray, b: np.ndarray, rng: np.random.Generator, cap: int | None = None):
    n = min(len(a), len(b), cap or len(a))
    return a[rng.choice(len(a), n, replace=False)], b[rng.choice(len(b), n, replace=False)]


def classifier_auc(a: np.ndarray, b: np.ndarray, seed: int = 0, folds: int = 5) -> float:
    """Cross-validated ROC AUC of a gradient-boosting classifier telling rows of `a` from rows of `b`."""
    rng = np.random.default_rng(seed)
    a, b = _balanced(np.asarray(a, float), np.asarray(b, float), rng)
    x, y = np.vstack([a, b]), np.r_[np.zeros(len(a)), np.ones(len(b))]
    folds = max(2, min(folds, len(a)))
    model = HistGradientBoostingClassifier(max_iter=100, max_depth=3, learning_rate=0.1, random_state=seed)
    # One OpenMP thread: on these few hundred rows threads only wait on each other, and beside
    # torch's own OpenMP runtime (whose threads spin after each parallel region) two threads made
    # each fit ~15x slower (5 s instead of 0.3 s per test, measured under pytest). Same AUC.
    with threadpool_limits(1, user_api="openmp"):
        prob = cross_val_predict(model, x.reshape(len(x), -1), y, method="predict_proba",
                                 cv=StratifiedKFold(folds, shuffle=True, random_state=seed))[:, 1]
    return float(roc_auc_score(y, prob))


def shape_auc(a: list[np.ndarray], b: list[np.ndarray], fs: float, seed: int = 0, grid: int = 32) -> float:
    return classifier_auc(shape_features(a, fs, grid), shape_features(b, fs, grid), seed)


def length_auc(a: list[np.ndarray], b: list[np.ndarray], seed: int = 0) -> float:
    return classifier_auc(np.array([[len(p)] for p in a]), np.array([[len(p)] for p in b]), seed)


def nn_dtw_accuracy(a: list[np.ndarray], b: list[np.ndarray], seed: int = 0, cap: int = 150) -> float:
    """Leave-one-out 1-NN accuracy under unconstrained DTW on a balanced union of the two sets."""
    ia, ib = _balanced(np.arange(len(a)), np.arange(len(b)), np.random.default_rng(seed), cap)
    return dtw_accuracy([a[i] for i in ia], [b[i] for i in ib], window=None)


def nearest_distances(queries: list[np.ndarray], reference: list[np.ndarray]) -> np.ndarray:
    """Euclidean distance (m/s, zero padded to a common length) of each query to its nearest reference."""
    x, _ = pad_to_longest(list(queries) + list(reference))
    q, r = x[: len(queries)], x[len(queries):]
    d2 = (q ** 2).sum(1)[:, None] + (r ** 2).sum(1)[None, :] - 2 * q @ r.T
    return np.sqrt(np.clip(d2, 0, None).min(1))


def memorisation_ratio(synthetic: list[np.ndarray], train: list[np.ndarray], held_out: list[np.ndarray]) -> float:
    """median NN distance synthetic -> training over median NN distance held-out -> training."""
    return float(np.median(nearest_distances(synthetic, train)) / max(np.median(nearest_distances(held_out, train)),
                                                                       1e-12))
