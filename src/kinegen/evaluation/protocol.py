"""The classification protocol: the scheme's tasks, TSTR / TRTS / TRTR with 5-fold CV, tested on held-out subjects.

The pool holds every real and synthetic sequence (own lengths, m/s); a job names, by pool index,
what one classifier trains on, validates on and is tested on. Real sequences are either in the
training part (what the generators saw) or in the held-out test part (kinegen.data.split).
- TSTR: 5-fold CV on the synthetic set gives the validation accuracy; tested on the held-out real set.
- TRTS: 5-fold CV on the real training part gives the validation accuracy; tested on the synthetic set.
- TRTR: the TRTS models tested on the held-out real set (no generator involved: the ceiling TSTR
  is measured against). Under `evaluation.holdout=none` (the paper's protocol) TSTR tests on
  every real trial, which the generators trained on, and TRTR is the TRTS models' out-of-fold accuracy.
Folds on real data keep each subject's trials together (`folds_by=subject`, StratifiedGroupKFold);
`folds_by=trial` is the paper's StratifiedKFold.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from sklearn.model_selection import StratifiedGroupKFold, StratifiedKFold

from kinegen.data.preprocessing import pad_to_longest
from kinegen.data.profiles import ProfileSet
from kinegen.config_checks import check_subject_folds
from kinegen.errors import located
from kinegen.scheme import Scheme

log = logging.getLogger(__name__)
SCHEMES = {"TSTR": ("synthetic", "real"), "TRTS": ("real", "synthetic")}
FOLDS_BY = ("subject", "trial")


@dataclass
class Pool:
    x: np.ndarray  # (N, T) zero padded, m/s
    lengths: np.ndarray
    scheme: Scheme
    class_names: np.ndarray
    levels: dict[str, np.ndarray]  # property -> level of every item (from its class)
    source: np.ndarray  # "real" | "synthetic"
    subject: np.ndarray  # subject of a real sequence, "" for synthetic ones
    real_train: np.ndarray  # bool: real, training part (what the generators and TRTS models fit on)
    real_test: np.ndarray  # bool: real, tested on (the held-out part; every real trial under holdout=none)

    @property
    def held_out(self) -> bool:
        """Whether the real test part is disjoint from the training part."""
        return not np.any(self.real_train & self.real_test)

    @property
    def class_index(self) -> np.ndarray:
        order = {c: i for i, c in enumerate(self.scheme.classes)}
        return np.array([order[str(c)] for c in self.class_names])

    def labels(self, task: str) -> np.ndarray:
        """Label of every pool item for the task (of the scheme), -1 where the item takes no part."""
        return self.scheme.task_labels(self.scheme.task(task), self.levels, self.class_names)


def build_pool(real_train: ProfileSet, real_test: ProfileSet | None, synthetic: dict[str, ProfileSet],
               scheme: Scheme) -> Pool:
    """real_test None: the paper's protocol, the training part is also what is tested on."""
    parts = [(real_train, "train")] + ([(real_test, "test")] if real_test is not None else [])
    profiles, cls, src, subj, part = [], [], [], [], []
    for ps, which in parts:
        profiles += list(ps.profiles)
        cls += list(ps.meta["class_name"])
        subj += [str(s) for s in ps.meta.get("subject", np.array([f"trial{i}" for i in range(len(ps))]))]
        src += ["real"] * len(ps)
        part += [which] * len(ps)
    for name in scheme.classes:
        profiles += synthetic[name].profiles
        cls += [name] * len(synthetic[name])
        src += ["synthetic"] * len(synthetic[name])
        subj += [""] * len(synthetic[name])
        part += ["synthetic"] * len(synthetic[name])
    x, lengths = pad_to_longest(profiles)
    of_class = {c: scheme.levels_of(c) for c in scheme.classes}
    levels = {p: np.array([of_class[str(c)][p] for c in cls]) for p in scheme.names}
    part = np.array(part)
    return Pool(x.astype(np.float32), lengths, scheme, np.array(cls).astype(str), levels, np.array(src),
                np.array(subj), part == "train", (part == "test") if real_test is not None else part == "train")


@dataclass
class Job:
    scheme: str
    task: str
    fold: int
    labels: np.ndarray  # (N,) task labels, -1 outside the task
    train: np.ndarray
    val: np.ndarray
    test: np.ndarray
    real_test: np.ndarray | None = None  # TRTS jobs with a held-out set: what TRTR is measured on


def _splitter(folds: int, seed: int, groups: np.ndarray | None, labels: np.ndarray):
    if groups is None:
        return StratifiedKFold(folds, shuffle=True, random_state=seed).split(labels, labels)
    check_subject_folds(len(set(groups)), folds)
    return StratifiedGroupKFold(folds, shuffle=True, random_state=seed).split(labels, labels, groups)


def cv_jobs(pool: Pool, task: str, scheme: str, folds: int = 5, seed: int = 0, folds_by: str = "subject") -> list[Job]:
    if folds_by not in FOLDS_BY:
        raise located(f"must be one of {', '.join(FOLDS_BY)}, got {folds_by!r}", field="evaluation.classifier.folds_by")
    labels = pool.labels(task)
    member = labels >= 0
    synthetic = member & (pool.source == "synthetic")
    real_train, real_test = member & pool.real_train, member & pool.real_test
    if scheme == "TSTR":
        candidates, test, extra, groups = np.flatnonzero(synthetic), np.flatnonzero(real_test), None, None
    elif scheme == "TRTS":
        candidates, test = np.flatnonzero(real_train), np.flatnonzero(synthetic)
        extra = np.flatnonzero(real_test) if pool.held_out else None
        groups = pool.subject[candidates] if folds_by == "subject" else None
    else:
        raise ValueError(f"unknown scheme {scheme!r}")
    return [Job(scheme, task, f, labels, candidates[tr], candidates[va], test, extra)
            for f, (tr, va) in enumerate(_splitter(folds, seed, groups, labels[candidates]))]
