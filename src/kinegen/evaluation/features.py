"""C. Feature preservation: MD, AD/MD and PA per trial, real vs synthetic, per class."""

from __future__ import annotations

import numpy as np
from scipy.stats import ks_2samp, wasserstein_distance

from kinegen.kinematics import features

FEATURES = ("MD", "AD/MD", "PA")


def feature_arrays(profiles: list[np.ndarray], fs: float) -> dict[str, np.ndarray]:
    rows = [features(p, fs) for p in profiles if len(p)]
    return {f: np.array([r[f] for r in rows]) for f in FEATURES}


def compare_features(real: dict[str, list[np.ndarray]], synthetic: dict[str, list[np.ndarray]], fs: float) -> dict:
    """Per class and feature: mean +- std of both sources, two-sample KS and Wasserstein distance."""
    out = {}
    for name in real:
        r, s = feature_arrays(real[name], fs), feature_arrays(synthetic[name], fs)
        out[name] = {}
        for f in FEATURES:
            ks = ks_2samp(r[f], s[f])
            out[name][f] = {"real": [float(r[f].mean()), float(r[f].std())],
                            "synthetic": [float(s[f].mean()), float(s[f].std())],
                            "ks_statistic": float(ks.statistic), "ks_pvalue": float(ks.pvalue),
                            "wasserstein": float(wasserstein_distance(r[f], s[f]))}
    return out
