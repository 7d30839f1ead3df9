"""Headline fidelity metrics of one synthetic set against the held-out real set, each with its floor.

The floor is the same metric between two real sets of different people: the real training part
against the held-out part (under `evaluation.holdout=none`, two subject halves of the real set).
A generator cannot be expected to beat it; a metric far above it is a real gap.
"""

from __future__ import annotations

import numpy as np

from kinegen.evaluation.features import ALL_FEATURES, distances, feature_arrays
from kinegen.evaluation.two_sample import length_auc, memorisation_ratio, nn_dtw_accuracy, shape_auc

# (key, label, ideal): the leaderboard's columns, in order
HEADLINE = (("auc_shape", "two-sample AUC, shape + duration", 0.5),
            ("auc_length", "two-sample AUC, length only", 0.5),
            ("nn_dtw", "1-NN DTW two-sample accuracy", 0.5),
            ("MD.ks", "KS duration", 0.0),
            ("duration_std_ratio", "duration std ratio", 1.0),
            ("AD/MD.ks", "KS AD/MD", 0.0),
            ("PA.ks", "KS PA", 0.0),
            ("distance.ks", "KS distance", 0.0),
            ("LDLJ.ks", "KS smoothness (LDLJ)", 0.0),
            ("memorisation", "memorisation ratio (≥ 1: no copying)", None))


def set_metrics(candidate: list[np.ndarray], test: list[np.ndarray], train: list[np.ndarray] | None, fs: float,
                cfg, seed: int) -> dict[str, float]:
    """Every headline metric of `candidate` against `test`; `train` is what the generator fitted.

    train None: memorisation is 1 by definition (the floor: new people against the training people).
    The feature distances (KS, Wasserstein, std ratio) compare equal-size subsamples, as the floor's
    do, so a larger synthetic set does not buy a smaller KS.
    """
    rng = np.random.default_rng(seed)
    n = min(len(candidate), len(test))
    matched = [[s[i] for i in np.sort(rng.choice(len(s), n, replace=False))] for s in (candidate, test)]
    fa, fb = feature_arrays(matched[0], fs, ALL_FEATURES), feature_arrays(matched[1], fs, ALL_FEATURES)
    out: dict[str, float] = {}
    for f in ALL_FEATURES:
        for k, v in distances(fa[f], fb[f]).items():
            out[f"{f}.{k}"] = v
    out["duration_std_ratio"] = float(np.std(fa["MD"], ddof=1) / max(np.std(fb["MD"], ddof=1), 1e-12))
    out["auc_shape"] = shape_auc(candidate, test, fs, seed, int(cfg.grid))
    out["auc_length"] = length_auc(candidate, test, seed)
    out["nn_dtw"] = nn_dtw_accuracy(candidate, test, seed, int(cfg.dtw_max))
    out["memorisation"] = memorisation_ratio(candidate, train, test) if train is not None else 1.0
    return out


def subject_halves(profiles: list[np.ndarray], subjects: np.ndarray, seed: int) -> tuple[list, list]:
    names = sorted(set(subjects.astype(str)))
    first = set(np.random.default_rng(seed).permutation(names)[: len(names) // 2])
    mask = np.array([s in first for s in subjects.astype(str)])
    return [p for p, m in zip(profiles, mask) if m], [p for p, m in zip(profiles, mask) if not m]


def _pick(sets: dict[str, list[np.ndarray]], name: str) -> list[np.ndarray]:
    return sets[name] if name != "pooled" else [p for c in sets for p in sets[c]]


def fidelity(synthetic: dict[str, list[np.ndarray]], train: dict[str, list[np.ndarray]],
             test: dict[str, list[np.ndarray]], fs: float, cfg, seed: int = 0, held_out: bool = True,
             subjects: dict[str, np.ndarray] | None = None) -> dict[str, dict[str, float]]:
    """Per class and pooled: every headline metric of the synthetic set against the test set.

    held_out False (train and test are the same trials): memorisation compares against one subject
    half of them, with the other half's distances to it as the reference (a trial's nearest
    neighbour in its own set is itself).
    """
    out = {}
    for name in [*synthetic, "pooled"]:
        out[name] = set_metrics(_pick(synthetic, name), _pick(test, name), _pick(train, name) if held_out else None,
                                fs, cfg, seed)
        if not held_out:
            subj = subjects[name] if name != "pooled" else np.concatenate([subjects[c] for c in synthetic])
            a, b = subject_halves(_pick(test, name), subj, seed)
            out[name]["memorisation"] = memorisation_ratio(_pick(synthetic, name), a, b)
    return out


def fidelity_floor(train: dict[str, list[np.ndarray]], test: dict[str, list[np.ndarray]], fs: float, cfg,
                   seed: int = 0, held_out: bool = True,
                   subjects: dict[str, np.ndarray] | None = None) -> dict[str, dict[str, float]]:
    """The same metrics between two real sets of different people (what a perfect generator scores).

    held_out False (the paper's protocol: train and test are the same trials): two subject halves.
    Memorisation is 1 by definition (new people against the training people).
    """
    out = {}
    for name in [*train, "pooled"]:
        if held_out:
            a, b = _pick(train, name), _pick(test, name)
        else:
            subj = subjects[name] if name != "pooled" else np.concatenate([subjects[c] for c in train])
            a, b = subject_halves(_pick(test, name), subj, seed)
        out[name] = set_metrics(a, b, None, fs, cfg, seed)
    return out
