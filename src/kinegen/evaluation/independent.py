"""A second, independent test of "within the floor against the training people", to try to break
the battery's verdict: random forests (not the battery's gradient boosting) with random 5-fold
cross-validation on two feature sets, and a strict copying ratio in profile space.

    python run.py stage=independent data=handovers profile=quick   (kinegen.stages.independent)

Reads the trained synthetic sets of `outputs/.../train/<profile>/<generator>/<class>/seed<k>/`
and the dataset's training part. The strict copying ratio refits `fpca` (its default settings) on
half of every person's trials and compares its samples' median distance to the nearest fitted trial with the other half's: the
battery's copying check compares with halves of a set the model saw, where half of a sample's
sources lie in the other half, which hides near-copies.
"""

from __future__ import annotations

import numpy as np
from scipy.fft import dct

from kinegen.data.preprocessing import to_phase_grid
from kinegen.evaluation.two_sample import nearest_distances, shape_features


def dct_features(profiles: list[np.ndarray], fs: float, grid: int = 32, coefficients: int = 10) -> np.ndarray:
    """Log duration, log peak and the first DCT coefficients of the peak-normalised shape: a feature
    set the battery does not use."""
    return np.array([np.r_[np.log(len(p) / fs), np.log(max(p.max(), 1e-12)),
                           dct(to_phase_grid(p, grid) / max(p.max(), 1e-12), norm="ortho")[:coefficients]]
                     for p in profiles])


def forest_auc(a: np.ndarray, b: np.ndarray, seed: int) -> float:
    """Random-forest ROC AUC telling rows of a from b, random stratified 5-fold CV (trial level)."""
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import StratifiedKFold, cross_val_predict

    x, y = np.vstack([a, b]), np.r_[np.zeros(len(a)), np.ones(len(b))]
    forest = RandomForestClassifier(300, min_samples_leaf=3, random_state=seed, n_jobs=1)
    folds = StratifiedKFold(5, shuffle=True, random_state=seed)
    return float(roc_auc_score(y, cross_val_predict(forest, x, y, cv=folds, method="predict_proba")[:, 1]))


def spread(values) -> dict:
    v = np.asarray(values, float)
    return {"mean": round(float(v.mean()), 3), "min": round(float(v.min()), 3), "max": round(float(v.max()), 3)}


def forests(train: list[np.ndarray], synthetic: dict[str, list[np.ndarray]], fs: float, draws: int = 5,
            cap: int = 150, seed: int = 0) -> dict:
    """Per feature set: the floor (two random halves of the training trials) and each generator's
    AUC against the training trials, matched sizes (min(half the trials, cap)), `draws` draws."""
    n = min(len(train) // 2, cap)
    rng = np.random.default_rng(seed)
    out = {}
    for name, feats in (("shape", lambda ps: shape_features(ps, fs)), ("dct", lambda ps: dct_features(ps, fs))):
        real = feats(train)
        floor = []
        for d in range(draws):
            order = rng.permutation(len(real))
            floor.append(forest_auc(real[order[:n]], real[order[n:2 * n]], seed + d))
        out[name] = {"n": n, "floor": spread(floor)}
        for g, profiles in synthetic.items():
            fake = feats(profiles)
            out[name][g] = spread([forest_auc(fake[rng.choice(len(fake), min(n, len(fake)), replace=False)],
                                              real[rng.choice(len(real), n, replace=False)], seed + d)
                                   for d in range(draws)])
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
