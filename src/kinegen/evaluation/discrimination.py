"""B. Discriminating power: TSTR, TRTS and TRTR accuracies for every task of the scheme.

The tasks come from the property scheme (kinegen.scheme): for the study the paper's six binary
tasks and the 4-class task; a scheme with one class has none (fidelity only).

Every accuracy stands beside two references measured on the same jobs: the majority-class rate
(what a classifier that learnt nothing scores) and a logistic regression on (MD, AD/MD, PA), a
feature baseline. A BiLSTM cell within `MAJORITY_MARGIN` points of the majority rate is flagged:
it did not learn, and its number is not a result.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from kinegen.evaluation.classifier import BankBatches, BankClassifier, fit_bank
from kinegen.evaluation.protocol import SCHEMES, Job, Pool, cv_jobs
from kinegen.kinematics import features

MAJORITY_MARGIN = 2.0  # points
REAL_BANK_SEED = 100  # seed offset of the real-trained TRTS banks: the same whichever generator trains them


def balanced(train: np.ndarray, labels: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Training indices with every class oversampled (drawn with replacement) to the largest class."""
    classes = [train[labels[train] == c] for c in np.unique(labels[train])]
    top = max(len(c) for c in classes)
    return np.concatenate([np.concatenate([c, rng.choice(c, top - len(c))]) if len(c) < top else c for c in classes])


def train_steps(train: list[np.ndarray], cfg) -> int:
    """Epochs of the largest training set in the bank (all of one task: about the same size), at least min_steps."""
    batch = min(int(cfg.batch_size), min(len(t) for t in train))
    return max(int(cfg.get("min_steps", 0)), int(cfg.epochs) * math.ceil(max(len(t) for t in train) / batch))


def train_jobs(pool: Pool, jobs: list[Job], classes: int, cfg, seed: int, description: str,
               progress: bool = True, trained: tuple[BankClassifier, int] | None = None
               ) -> tuple[list[dict], tuple[BankClassifier, int]]:
    """Train one bank holding a classifier per job (or reuse `trained`, the same jobs' bank and its
    steps); accuracies and predictions per job, and the bank."""
    if trained is None:
        rng = np.random.default_rng(seed)
        train = [balanced(j.train, j.labels, rng) if cfg.get("balanced", False) else j.train for j in jobs]
        torch.manual_seed(seed)  # the bank's own initial weights: not whatever earlier banks left in the global RNG
        module = BankClassifier(len(jobs), classes, cfg.units, cfg.fc_units, cfg.lr, cfg.impl)
        labels = np.stack([j.labels for j in jobs])
        batches = BankBatches(pool.x, pool.lengths, labels, train, cfg.batch_size, cfg.epochs, seed,
                              steps=train_steps(train, cfg))
        fit_bank(module, batches, f"{description} ({batches.steps} steps)", progress)
        trained = (module, batches.steps)
    module, steps = trained
    extra = [j.real_test for j in jobs if j.real_test is not None]
    needed = np.unique(np.concatenate([np.concatenate([j.val, j.test]) for j in jobs] + extra))
    probs = module.predict_pool(pool.x[needed], pool.lengths[needed])
    where = {int(i): n for n, i in enumerate(needed)}
    results = []
    for k, job in enumerate(jobs):
        pred = lambda idx: probs[k, [where[int(i)] for i in idx]].argmax(-1)
        val_pred, test_pred = pred(job.val), pred(job.test)
        r = {"scheme": job.scheme, "task": job.task, "fold": job.fold, "steps": steps,
             "val_acc": float(100 * np.mean(val_pred == job.labels[job.val])),
             "test_acc": float(100 * np.mean(test_pred == job.labels[job.test])),
             "val_true": job.labels[job.val], "val_pred": val_pred,
             "test_true": job.labels[job.test], "test_pred": test_pred}
        if job.real_test is not None:
            rt_pred = pred(job.real_test)
            r.update(real_test_acc=float(100 * np.mean(rt_pred == job.labels[job.real_test])),
                     real_test_true=job.labels[job.real_test], real_test_pred=rt_pred)
        results.append(r)
    return results, trained


def pool_features(pool: Pool) -> np.ndarray:
    """(N, 3) MD (in samples: standardised anyway), AD/MD, PA of every pool sequence."""
    return np.array([[f["MD"], f["AD/MD"], f["PA"]] for f in (features(x[:n], 1.0) for x, n in zip(pool.x, pool.lengths))])


def reference_scores(pool: Pool, jobs: list[Job], results: list[dict], feats: np.ndarray | None = None) -> None:
    """Add the majority rate and the feature baseline's accuracy on each job's val / test sets."""
    feats = pool_features(pool) if feats is None else feats
    for job, r in zip(jobs, results):
        y = job.labels
        majority = np.bincount(y[job.train]).argmax()
        model = make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000)).fit(feats[job.train], y[job.train])
        for split, idx in (("val", job.val), ("test", job.test), ("real_test", job.real_test)):
            if idx is None:
                continue
            r[f"{split}_majority"] = float(100 * np.mean(y[idx] == majority))
            r[f"{split}_features"] = float(100 * model.score(feats[idx], y[idx]))


def confusion(true: np.ndarray, pred: np.ndarray, classes: int) -> np.ndarray:
    """Row-normalised confusion matrix (rows: true class), percent."""
    m = np.zeros((classes, classes))
    np.add.at(m, (true, pred), 1)
    return 100 * m / m.sum(axis=1, keepdims=True).clip(min=1)


def mean_std(values: list[float]) -> list[float]:
    """[mean, sample std (ddof = 1)]; std 0 for a single value."""
    values = np.asarray(values, dtype=float)
    return [float(values.mean()), float(values.std(ddof=1)) if len(values) > 1 else 0.0]


def cell(rs: list[dict], split: str) -> dict:
    """One table cell: the BiLSTM's mean ± std over folds beside the two references, and its flag."""
    acc = mean_std([r[f"{split}_acc"] for r in rs])
    majority = mean_std([r[f"{split}_majority"] for r in rs])
    feats = mean_std([r[f"{split}_features"] for r in rs])
    return {"acc": acc, "majority": majority, "features": feats,
            "at_majority": bool(acc[0] <= majority[0] + MAJORITY_MARGIN)}


def discriminating_power(pool: Pool, cfg, seed: int = 0, progress: bool = True,
                         real_banks: dict | None = None, tasks: str = "all") -> dict | None:
    """Tables I/II, TRTR and the all-classes task for one generator's synthetic sets (None: no task).

    The TRTS classifiers train on the real training part only, so they are the same for every
    generator: `real_banks` (a dict kept across generators of one evaluation) holds them once
    trained, and each later generator only tests them on its own synthetic set. `tasks="classes"`:
    the all-classes task alone (the benchmark's), no property tables.
    """
    folds_by = cfg.get("folds_by", "trial")
    results, feats = [], pool_features(pool)
    real_banks = {} if real_banks is None else real_banks
    all_classes = pool.scheme.class_task
    if all_classes is None:
        return None
    if tasks not in ("all", "classes"):
        raise ValueError(f"tasks must be 'all' or 'classes', got {tasks!r}")
    tasks = [t.name for t in pool.scheme.tasks] if tasks == "all" else [all_classes.name]
    n_labels = {t.name: t.n_labels for t in pool.scheme.tasks}
    trained_here = 0
    for t, task in enumerate(tasks):
        classes = n_labels[task]
        for scheme in SCHEMES:
            jobs = cv_jobs(pool, task, scheme, cfg.folds, seed, folds_by)
            reuse = real_banks.get(task) if scheme == "TRTS" else None
            res, bank = train_jobs(pool, jobs, classes, cfg, seed + t + (REAL_BANK_SEED if scheme == "TRTS" else 0),
                                   f"BiLSTM '{task}': {cfg.folds} folds x {scheme}", progress, reuse)
            if scheme == "TRTS":
                real_banks[task] = bank
            trained_here += len(jobs) if reuse is None else 0
            reference_scores(pool, jobs, res, feats)
            results += res
    held = pool.held_out
    table = {}
    for task in tasks:
        row = {}
        for scheme in SCHEMES:
            rs = [r for r in results if r["task"] == task and r["scheme"] == scheme]
            row[scheme] = {"val": cell(rs, "val"), "test": cell(rs, "test")}
        trts = [r for r in results if r["task"] == task and r["scheme"] == "TRTS"]
        row["TRTR"] = cell(trts, "real_test") if held else row["TRTS"]["val"]
        table[task] = row
    four = table.pop(all_classes.name)
    tstr = [r for r in results if r["task"] == all_classes.name and r["scheme"] == "TSTR"]
    trts = [r for r in results if r["task"] == all_classes.name and r["scheme"] == "TRTS"]
    trtr_key = "real_test" if held else "val"
    return {
        "tables": table,
        "held_out": held,
        "folds_by": folds_by,
        "steps": {task: next(r["steps"] for r in results if r["task"] == task) for task in tasks},
        "folds": [{k: v for k, v in r.items() if not isinstance(v, np.ndarray)} for r in results],
        "all_classes": {
            "task": all_classes.name,
            "labels": list(pool.scheme.classes),
            "TSTR": four["TSTR"]["test"], "TRTR": four["TRTR"],
            "TSTR_confusion": confusion(np.concatenate([r["test_true"] for r in tstr]),
                                        np.concatenate([r["test_pred"] for r in tstr]), all_classes.n_labels).tolist(),
            "TRTR_confusion": confusion(np.concatenate([r[f"{trtr_key}_true"] for r in trts]),
                                        np.concatenate([r[f"{trtr_key}_pred"] for r in trts]), all_classes.n_labels).tolist(),
        },
        "n_classifiers": len(results),
        "n_trained": trained_here,  # the rest are the real-trained TRTS banks of an earlier generator
    }
