"""B. Discriminating power: TSTR, TRTS and TRTR accuracies for the six tasks, 4-class confusion."""

from __future__ import annotations

import numpy as np

from kinegen.classes import CLASS_NAMES
from kinegen.evaluation.classifier import BankBatches, BankClassifier, fit_bank
from kinegen.classes import BINARY_TASKS
from kinegen.evaluation.protocol import FOUR_CLASS, SCHEMES, Job, Pool, cv_jobs

def train_jobs(pool: Pool, jobs: list[Job], classes: int, cfg, seed: int, description: str,
               progress: bool = True) -> list[dict]:
    """Train one bank holding a classifier per job; accuracies and predictions per job."""
    module = BankClassifier(len(jobs), classes, cfg.units, cfg.fc_units, cfg.lr, cfg.impl)
    labels = np.stack([j.labels for j in jobs])
    batches = BankBatches(pool.x, pool.lengths, labels, [j.train for j in jobs], cfg.batch_size, cfg.epochs, seed)
    fit_bank(module, batches, description, progress)
    needed = np.unique(np.concatenate([np.concatenate([j.val, j.test]) for j in jobs]))
    probs = module.predict_pool(pool.x[needed], pool.lengths[needed])
    where = {int(i): n for n, i in enumerate(needed)}
    results = []
    for k, job in enumerate(jobs):
        pred = lambda idx: probs[k, [where[int(i)] for i in idx]].argmax(-1)
        val_pred, test_pred = pred(job.val), pred(job.test)
        results.append({"scheme": job.scheme, "task": job.task, "fold": job.fold,
                        "val_acc": float(100 * np.mean(val_pred == job.labels[job.val])),
                        "test_acc": float(100 * np.mean(test_pred == job.labels[job.test])),
                        "val_true": job.labels[job.val], "val_pred": val_pred,
                        "test_true": job.labels[job.test], "test_pred": test_pred})
    return results


def confusion(true: np.ndarray, pred: np.ndarray, classes: int) -> np.ndarray:
    """Row-normalised confusion matrix (rows: true class), percent."""
    m = np.zeros((classes, classes))
    np.add.at(m, (true, pred), 1)
    return 100 * m / m.sum(axis=1, keepdims=True).clip(min=1)


def mean_std(values: list[float]) -> list[float]:
    """[mean, population std]: how every table in the study reports a spread."""
    return [float(np.mean(values)), float(np.std(values))]


def discriminating_power(pool: Pool, cfg, seed: int = 0, progress: bool = True) -> dict:
    binary = [j for scheme in SCHEMES for task in BINARY_TASKS for j in cv_jobs(pool, task, scheme, cfg.folds, seed)]
    results = train_jobs(pool, binary, 2, cfg, seed,
                         f"{len(binary)} BiLSTM classifiers: {len(BINARY_TASKS)} tasks x {cfg.folds} folds x TSTR/TRTS",
                         progress)
    four = [j for scheme in SCHEMES for j in cv_jobs(pool, FOUR_CLASS, scheme, cfg.folds, seed)]
    results4 = train_jobs(pool, four, 4, cfg, seed + 1,
                          f"{len(four)} BiLSTM classifiers: 4 classes x {cfg.folds} folds x TSTR/TRTS", progress)
    table = {}
    for task in BINARY_TASKS:
        row = {}
        for scheme in SCHEMES:
            rs = [r for r in results if r["task"] == task and r["scheme"] == scheme]
            row[scheme] = {"val": mean_std([r["val_acc"] for r in rs]), "test": mean_std([r["test_acc"] for r in rs])}
        row["TRTR"] = row["TRTS"]["val"]  # CV on real: the TRTS models' out-of-fold accuracy
        table[task] = row
    tstr = [r for r in results4 if r["scheme"] == "TSTR"]
    trts = [r for r in results4 if r["scheme"] == "TRTS"]
    return {
        "tables": table,
        "folds": [{k: v for k, v in r.items() if k in ("scheme", "task", "fold", "val_acc", "test_acc")}
                  for r in results + results4],
        "four_class": {
            "labels": list(CLASS_NAMES),
            "TSTR_test_acc": mean_std([r["test_acc"] for r in tstr]),
            "TRTR_acc": mean_std([r["val_acc"] for r in trts]),
            "TSTR_confusion": confusion(np.concatenate([r["test_true"] for r in tstr]),
                                        np.concatenate([r["test_pred"] for r in tstr]), 4).tolist(),
            "TRTR_confusion": confusion(np.concatenate([r["val_true"] for r in trts]),
                                        np.concatenate([r["val_pred"] for r in trts]), 4).tolist(),
        },
        "n_classifiers": len(binary) + len(four),
    }
