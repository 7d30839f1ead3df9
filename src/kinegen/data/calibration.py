"""Calibration figures of a processed dataset, compared with the paper's real-data numbers.

Separability uses a small proxy classifier (RBF SVM on MD, AD/MD and PA, 5-fold CV) so the
data stage can check itself in seconds; the evaluation's BiLSTM measures the same tasks.
"""

from __future__ import annotations

import numpy as np
from sklearn.model_selection import StratifiedKFold, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from kinegen.data.profiles import ProfileSet
from kinegen.kinematics import features
from kinegen.paper import real_validation
from kinegen.scheme import scheme_of


def feature_table(dataset: ProfileSet) -> np.ndarray:
    return np.array([[f["MD"], f["AD/MD"], f["PA"]] for f in (features(p, dataset.fs) for p in dataset.profiles)])


def proxy_accuracies(dataset: ProfileSet, seed: int = 0, folds: int = 5) -> dict[str, float | str]:
    """Per property task of the scheme, the proxy's CV accuracy (%), or why it was not computed."""
    x = feature_table(dataset)
    scheme = scheme_of(dataset)
    out: dict[str, float | str] = {}
    for task in scheme.property_tasks():
        labels = scheme.task_labels(task, dataset.meta, dataset.meta["class_name"])
        mask = labels >= 0
        y = labels[mask]
        smallest = int(np.bincount(y, minlength=task.n_labels).min())
        if smallest < folds:
            out[task.name] = f"not computed: {smallest} trials of one label, fewer than {folds} folds"
            continue
        clf = make_pipeline(StandardScaler(), SVC())
        cv = StratifiedKFold(folds, shuffle=True, random_state=seed)
        out[task.name] = float(100 * cross_val_score(clf, x[mask], y, cv=cv).mean())
    return out


def calibration_figures(dataset: ProfileSet) -> dict:
    per_class = {}
    x = feature_table(dataset)
    for name in scheme_of(dataset).classes:
        m = dataset.meta["class_name"] == name
        if not m.any():
            continue
        md = dataset.meta["duration"][m]
        per_class[name] = {"n": int(m.sum()), "MD_mean": float(md.mean()), "MD_std": float(md.std()),
                           "outliers": int(dataset.meta["outlier"][m].sum()),
                           "padded_length": int(dataset.lengths[m].max()),
                           "AD/MD_mean": float(x[m, 1].mean()), "PA_mean": float(x[m, 2].mean())}
    return {"classes": per_class, "outlier_fraction": float(dataset.meta["outlier"].mean()),
            "proxy_accuracy": proxy_accuracies(dataset),
            "paper_validation": real_validation([t.name for t in scheme_of(dataset).tasks])}
