"""The held-out real test set: whole subjects kept away from every generator and classifier fit.

People are the unit: one person's trials share their speed, their hesitation and their timing,
so a split by trial leaks who moved into the test set. `subject` (default) holds out about
`holdout_fraction` of the subjects (at least `holdout_min_subjects`), the same subjects in every
class, so no classifier can learn a class from who carried the glass. `none` is the paper's
protocol: the generators train on every trial and are tested on those same trials (the
generator saw the test set).

The split is written once next to the processed dataset (`holdout.json`) and read by every stage.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from kinegen.data.prepare import config_hash
from kinegen.data.profiles import ProfileSet
from kinegen.errors import located
from kinegen.files import atomic_write
from kinegen.scheme import Scheme, scheme_of

log = logging.getLogger(__name__)
MODES = ("subject", "none")


@dataclass(frozen=True)
class Holdout:
    mode: str
    held_subjects: tuple[str, ...]
    key: str  # hash of the dataset and the split settings: part of every downstream hash
    seed: int = 0  # evaluation.holdout_seed: the draw of the held-out people and of the people folds

    @property
    def enabled(self) -> bool:
        return self.mode != "none"

    def held_mask(self, dataset: ProfileSet) -> np.ndarray:
        return np.isin(dataset.meta["subject"].astype(str), list(self.held_subjects))

    def training_part(self, dataset: ProfileSet) -> ProfileSet:
        """What generators and real-trained classifiers fit on (everything under `none`)."""
        return dataset.select(~self.held_mask(dataset)) if self.enabled else dataset

    def test_part(self, dataset: ProfileSet) -> ProfileSet:
        """What every 'test on real' uses (everything under `none`: the paper's protocol)."""
        return dataset.select(self.held_mask(dataset)) if self.enabled else dataset


def choose_subjects(subjects: np.ndarray, classes: np.ndarray, fraction: float, min_subjects: int,
                    seed: int) -> list[str]:
    """A seeded draw of whole subjects, grown until every class has `min_subjects` of them held out."""
    names = sorted(set(subjects.astype(str)))
    order = [names[i] for i in np.random.default_rng(seed).permutation(len(names))]
    n = max(int(min_subjects), int(round(fraction * len(names))))
    if n >= len(names):
        raise located(f"{len(names)} subjects cannot give {n} held-out subjects and keep some for training; "
                      "use evaluation.holdout=none (the paper's protocol) on data this small",
                      field="evaluation.holdout")
    held = order[:n]
    for c in sorted(set(classes.astype(str))):
        in_class = [s for s in order if s in set(subjects[classes == c].astype(str))]
        need = min(int(min_subjects), len(in_class) - 1)
        for s in in_class:
            if sum(h in in_class for h in held) >= need:
                break
            if s not in held:
                held.append(s)
    return sorted(held)


def holdout_split(data_cfg: DictConfig, ev_cfg: DictConfig, dataset: ProfileSet) -> Holdout:
    """The split of this dataset under these settings, read from holdout.json or written to it once."""
    mode = str(ev_cfg.holdout)
    if mode not in MODES:
        raise located(f"must be one of {', '.join(MODES)}, got {mode!r}", field="evaluation.holdout")
    settings = {"mode": mode, "fraction": float(ev_cfg.holdout_fraction),
                "min_subjects": int(ev_cfg.holdout_min_subjects), "seed": int(ev_cfg.holdout_seed),
                "dataset": dataset.info.get("config_hash", "")}
    key = config_hash(settings)
    if mode == "none":
        return Holdout(mode, (), key, settings["seed"])
    if "subject" not in dataset.meta:
        raise located("the dataset has no subject column to hold out by", field="evaluation.holdout")
    path = Path(data_cfg.processed).with_name("holdout.json")
    if path.is_file():
        stored = json.loads(path.read_text())
        if stored.get("key") == key:
            return Holdout(mode, tuple(stored["held_subjects"]), key, settings["seed"])
    held = choose_subjects(dataset.meta["subject"], dataset.meta["class_name"], settings["fraction"],
                           settings["min_subjects"], settings["seed"])
    mask = np.isin(dataset.meta["subject"].astype(str), held)
    counts = {str(c): {"train": int(np.sum(~mask & (dataset.meta["class_name"] == c))),
                       "held_out": int(np.sum(mask & (dataset.meta["class_name"] == c)))}
              for c in sorted(set(dataset.meta["class_name"].astype(str)))}
    atomic_write(path, json.dumps({"key": key, "settings": settings, "held_subjects": held, "counts": counts},
                                  indent=1))
    log.info("held-out test set: subjects %s (%d of %d trials) -> %s", ", ".join(held), int(mask.sum()),
             len(mask), path)
    return Holdout(mode, tuple(held), key, settings["seed"])


@dataclass(frozen=True)
class Parts:
    """What every stage starts from: the processed dataset, its bound scheme, the held-out split,
    the part generators and real-trained classifiers fit on, and the part tested on."""

    dataset: ProfileSet
    scheme: Scheme
    holdout: Holdout
    training: ProfileSet
    test: ProfileSet

    def people_folds(self, k: int) -> list[list[str]]:
        """The people split into `k` folds for cross-fitting (evaluation.people_folds, at least 1 by
        kinegen.config_checks): fold 0 is the held-out split, the training people are spread over
        folds 1..k-1 by a draw seeded like the split (evaluation.holdout_seed), so every person is held
        out once, the held-out people stay fold 0, and the folds do not move with the project folder
        (the split's key hashes the data config, paths included)."""
        names = sorted(set(self.training.meta["subject"].astype(str)))
        if k - 1 > len(names):
            raise located(f"{len(names)} training subjects cannot make {k - 1} more people folds beside the held-out "
                          f"one; set evaluation.people_folds={len(names) + 1} or fewer", field="evaluation.people_folds")
        order = np.random.default_rng([self.holdout.seed, len(names)]).permutation(names)
        groups = np.array_split(order, k - 1) if k > 1 else []
        return [list(self.holdout.held_subjects)] + [sorted(map(str, g)) for g in groups]

    def provenance(self) -> dict:
        """What a generator trained on: recorded in its summary.json, checked by every stage that
        reads its synthetic set (a set from another dataset or split is not a test of this one)."""
        return {"data": str(self.dataset.info.get("data", "")), "data_fingerprint": self.dataset.fingerprint(),
                "holdout": self.holdout.mode, "held_subjects": list(self.holdout.held_subjects)}


def load_parts(data_cfg: DictConfig, ev_cfg: DictConfig) -> Parts:
    """The processed dataset (built if missing or stale), its scheme and its held-out split, once."""
    from kinegen.data.prepare import prepare_dataset

    dataset = prepare_dataset(data_cfg)
    holdout = holdout_split(data_cfg, ev_cfg, dataset)
    return Parts(dataset, scheme_of(dataset), holdout, holdout.training_part(dataset), holdout.test_part(dataset))
