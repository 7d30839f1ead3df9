"""Two-sample tests: can synthetic profiles be told from real ones, and are they copies?

Each test takes two sets of profiles (m/s, own lengths) and returns one number; the evaluation
runs it on (synthetic, held-out real) and, as the floor a perfect generator would reach, on
(real training part, held-out real). Larger sets are subsampled to the smaller one so 0.5 means
indistinguishable whatever the sizes.
- classifier AUC on time-normalised shape + duration, peak, time to peak (gradient boosting,
  cross-validated); the same on duration alone (how much the length gives away);
- 1-NN two-sample accuracy with DTW (leave-one-out on the union; 0.5 ideal, 1 separable);
- memorisation ratio: median distance of each synthetic profile to its nearest training trial
  over the same for the held-out trials; below 1 the generator sits closer to its training data
  than new people do (copying).
"""

from __future__ import annotations

import numpy as np
from dtaidistance import dtw
from threadpoolctl import threadpool_limits
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.metrics import roc_auc_score
from sklearn.model_selection import StratifiedKFold, cross_val_predict

from kinegen.data.preprocessing import pad_to_longest, to_phase_grid


def shape_features(profiles: list[np.ndarray], fs: float, grid: int = 32) -> np.ndarray:
    """Each profile resampled to `grid` points over its own duration, then duration, peak, time to peak."""
    rows = []
    for p in profiles:
        shape = to_phase_grid(p, grid)
        rows.append(np.concatenate([shape, [len(p) / fs, p.max(), (np.argmax(p) + 0.5) / len(p)]]))
    return np.array(rows)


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
    """Leave-one-out 1-NN accuracy under DTW on a balanced union of the two sets."""
    rng = np.random.default_rng(seed)
    ia, ib = _balanced(np.arange(len(a)), np.arange(len(b)), rng, cap)
    series = [np.asarray(a[i], np.double) for i in ia] + [np.asarray(b[i], np.double) for i in ib]
    y = np.r_[np.zeros(len(ia)), np.ones(len(ib))]
    d = np.array(dtw.distance_matrix_fast(series, compact=False))
    np.fill_diagonal(d, np.inf)
    return float(np.mean(y[d.argmin(1)] == y))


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
