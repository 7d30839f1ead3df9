"""The leaderboard: one row per generator and the real-vs-real floor, the headline metrics as columns.

Per-class metrics enter as the worst class (the targets hold "on every class"): the largest
two-sample AUC or accuracy (below 0.5 is cross-validation noise, not a better generator), the
largest KS, the std ratio farthest from 1, the smallest memorisation ratio; the TSTR gap is
TRTR minus TSTR on the held-out set, averaged over the scheme's property tasks; the discriminative score
(post-hoc GRU, |accuracy - 0.5|) averaged over classes. Best per column: closest to its ideal.
"""

from __future__ import annotations

import math

import numpy as np

# key, label, ideal, how the classes combine ("worst" = farthest from the ideal)
COLUMNS = (("auc_shape", "AUC shape+duration", 0.5, "worst"),
           ("auc_length", "AUC length", 0.5, "worst"),
           ("nn_dtw", "1-NN DTW acc", 0.5, "worst"),
           ("MD.ks", "KS duration", 0.0, "worst"),
           ("duration_std_ratio", "duration std ratio", 1.0, "worst"),
           ("AD/MD.ks", "KS AD/MD", 0.0, "worst"),
           ("PA.ks", "KS PA", 0.0, "worst"),
           ("distance.ks", "KS distance", 0.0, "worst"),
           ("LDLJ.ks", "KS LDLJ", 0.0, "worst"),
           ("memorisation", "memorisation (min)", 1.0, "min"),
           ("tstr_gap", "TRTR − TSTR (pts)", 0.0, None),
           ("classes_tstr", "all-classes TSTR %", None, None),
           ("discriminative", "disc. score", 0.0, None))


def _off(value: float, ideal: float, key: str) -> float:
    if key == "duration_std_ratio":
        return abs(math.log(max(value, 1e-9)))
    return abs(value - ideal)


def row(per_class: dict[str, dict[str, float]], tables: dict | None, all_classes: dict | None,
        discriminative: dict | None) -> dict[str, float]:
    """One leaderboard row from per-class fidelity metrics (the 'pooled' entry is ignored here).
    `all_classes`: the all-classes task's TSTR and TRTR (kinegen.evaluation.discrimination); its
    gap stands in for the property tasks' where the scheme has none apart from it (one property)."""
    classes = [c for c in per_class if c != "pooled"]
    out = {}
    for key, _, ideal, how in COLUMNS:
        if how == "worst":
            vals = [per_class[c][key] for c in classes]
            out[key] = max(vals) if ideal == 0.5 else max(vals, key=lambda v: _off(v, ideal, key))
        elif how == "min":
            out[key] = min(per_class[c][key] for c in classes)
    if tables:
        out["tstr_gap"] = float(np.mean([t["TRTR"]["acc"][0] - t["TSTR"]["test"]["acc"][0] for t in tables.values()]))
    elif all_classes is not None:  # one property: its task is the all-classes task
        out["tstr_gap"] = float(all_classes["TRTR"]["acc"][0] - all_classes["TSTR"]["acc"][0])
    else:
        out["tstr_gap"] = float("nan")
    out["classes_tstr"] = float(all_classes["TSTR"]["acc"][0]) if all_classes is not None else float("nan")
    out["discriminative"] = float(np.mean([v[0] for v in discriminative.values()])) if discriminative else float("nan")
    return out
