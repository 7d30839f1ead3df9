"""The study's classification protocol: tasks, TSTR / TRTS with 5-fold CV, and TRTR.

The pool holds every real and synthetic sequence (own lengths, m/s); a job names, by pool
index, what one classifier trains on, validates on and is tested on.
- TSTR: 5-fold CV on the synthetic set gives the validation accuracy; the test set is all real.
- TRTS: 5-fold CV on the real set gives the validation accuracy; the test set is all synthetic.
- TRTR: train and test on real, cross-validated: the out-of-fold accuracy of the TRTS models.
The test source never enters training: jobs draw train/val only from the training source.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sklearn.model_selection import StratifiedKFold

from kinegen.classes import BINARY_TASKS, CLASS_NAMES, class_properties
from kinegen.data.preprocessing import pad_to_longest
from kinegen.data.profiles import ProfileSet

FOUR_CLASS = "4 classes"
SCHEMES = {"TSTR": ("synthetic", "real"), "TRTS": ("real", "synthetic")}


@dataclass
class Pool:
    x: np.ndarray  # (N, T) zero padded, m/s
    lengths: np.ndarray
    weight: np.ndarray
    careful: np.ndarray
    class_index: np.ndarray
    source: np.ndarray  # "real" | "synthetic"

    def labels(self, task: str) -> np.ndarray:
        """Label of every pool item for the task, -1 where the item takes no part."""
        if task == FOUR_CLASS:
            return self.class_index.copy()
        subset, label = BINARY_TASKS[task]
        return np.where(subset(self.weight, self.careful).astype(bool), label(self.weight, self.careful), -1)


def build_pool(real: ProfileSet, synthetic: dict[str, ProfileSet]) -> Pool:
    profiles, cls, src = list(real.profiles), list(real.meta["class_name"]), ["real"] * len(real)
    for name in CLASS_NAMES:
        profiles += synthetic[name].profiles
        cls += [name] * len(synthetic[name])
        src += ["synthetic"] * len(synthetic[name])
    x, lengths = pad_to_longest(profiles)
    props = [class_properties(c) for c in cls]
    return Pool(x.astype(np.float32), lengths, np.array([p[0] for p in props]), np.array([p[1] for p in props]),
                np.array([CLASS_NAMES.index(c) for c in cls]), np.array(src))


@dataclass
class Job:
    scheme: str
    task: str
    fold: int
    labels: np.ndarray  # (N,) task labels, -1 outside the task
    train: np.ndarray
    val: np.ndarray
    test: np.ndarray


def cv_jobs(pool: Pool, task: str, scheme: str, folds: int = 5, seed: int = 0) -> list[Job]:
    train_source, test_source = SCHEMES[scheme]
    labels = pool.labels(task)
    member = labels >= 0
    candidates = np.flatnonzero(member & (pool.source == train_source))
    test = np.flatnonzero(member & (pool.source == test_source))
    splitter = StratifiedKFold(folds, shuffle=True, random_state=seed)
    return [Job(scheme, task, f, labels, candidates[tr], candidates[va], test)
            for f, (tr, va) in enumerate(splitter.split(candidates, labels[candidates]))]
