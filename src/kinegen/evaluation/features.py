"""C. Feature preservation: kinematic features per trial, real vs synthetic, per class.

The paper's MD, AD/MD and PA, plus travelled distance and smoothness (log dimensionless jerk).
Spreads are sample std (ddof = 1).
"""

from __future__ import annotations

import numpy as np
from scipy.stats import ks_2samp, wasserstein_distance

from kinegen.kinematics import features, log_dimensionless_jerk, travelled_distance

FEATURES = ("MD", "AD/MD", "PA")
ALL_FEATURES = FEATURES + ("distance", "LDLJ")


def feature_arrays(profiles: list[np.ndarray], fs: float, names: tuple[str, ...] = FEATURES) -> dict[str, np.ndarray]:
    rows = []
    for p in profiles:
        if len(p):
            row = features(p, fs)
            if "distance" in names:
                row["distance"] = travelled_distance(p, fs)
            if "LDLJ" in names:
                row["LDLJ"] = log_dimensionless_jerk(p, fs)
            rows.append(row)
    return {f: np.array([r[f] for r in rows]) for f in names}


def _std(v: np.ndarray) -> float:
    return float(np.std(v, ddof=1)) if len(v) > 1 else 0.0


def distances(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    """KS statistic and Wasserstein distance between two samples of one feature (NaN dropped)."""
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    return {"ks": float(ks_2samp(a, b).statistic), "wasserstein": float(wasserstein_distance(a, b))}


def compare_features(real: dict[str, list[np.ndarray]], synthetic: dict[str, list[np.ndarray]], fs: float) -> dict:
    """Per class and feature: mean +- std of both sources, two-sample KS and Wasserstein distance."""
    out = {}
    for name in real:
        r, s = feature_arrays(real[name], fs), feature_arrays(synthetic[name], fs)
        out[name] = {}
        for f in FEATURES:
            ks = ks_2samp(r[f], s[f])
            out[name][f] = {"real": [float(r[f].mean()), _std(r[f])],
                            "synthetic": [float(s[f].mean()), _std(s[f])],
                            "ks_statistic": float(ks.statistic), "ks_pvalue": float(ks.pvalue),
                            "wasserstein": float(wasserstein_distance(r[f], s[f]))}
    return out
