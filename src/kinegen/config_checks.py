"""Every top-level option checked in one place, before any work: one located error each.

Hydra composes whatever it is given (`seed=abc` is a string); without these checks a bad value
surfaces later as a traceback deep in numpy or torch. The generators check their own settings in
their constructors (kinegen.generators.*), which the dispatcher builds before a stage starts.
"""

from __future__ import annotations

import math
from typing import Any

from omegaconf import DictConfig

from kinegen.errors import located


def _number(value: Any, field: str, *, integer: bool = False, low: float | None = None, high: float | None = None,
            low_open: bool = False, high_open: bool = False, none: bool = False) -> None:
    """A located error unless `value` is a number (an integer where asked) within the bounds."""
    if value is None and none:
        return
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and integer:
        ok = float(value).is_integer()
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value < high if high_open else value <= high
    if not ok:
        kind = "an integer" if integer else "a number"
        lo = "" if low is None else f"{'>' if low_open else '>='} {low:g}"
        hi = "" if high is None else f"{'<' if high_open else '<='} {high:g}"
        bounds = " and ".join(b for b in (lo, hi) if b)
        allowed = f"{kind}{' ' + bounds if bounds else ''}{' or null' if none else ''}"
        raise located(f"got {value!r}; allowed: {allowed}", field=field)


def require(condition: bool, field: str, value: Any, allowed: str) -> None:
    """The generators' one-line form of the same check."""
    if not condition:
        raise located(f"got {value!r}; allowed: {allowed}", field=field)


def check_config(cfg: DictConfig) -> None:
    """The options every stage reads (the stage-specific ones are checked by what reads them)."""
    _number(cfg.seed, "seed", integer=True, low=0)
    _number(cfg.get("threads"), "threads", integer=True, low=1, none=True)
    g = cfg.generation
    _number(g.n, "generation.n", integer=True, low=1, none=True)
    _number(g.threshold, "generation.threshold", low=0)
    t = cfg.train
    for key in ("embedding", "supervised", "joint", "checkpoint_every"):
        _number(t[key], f"train.{key}", integer=True, low=0)
    _number(t.batch_size, "train.batch_size", integer=True, low=1)
    d = cfg.data
    _number(d.min_trials, "data.min_trials", integer=True, low=1)
    _number(d.outlier_std, "data.outlier_std", low=0, low_open=True)
    ev = cfg.evaluation
    _number(ev.holdout_fraction, "evaluation.holdout_fraction", low=0, high=1, low_open=True, high_open=True)
    _number(ev.holdout_min_subjects, "evaluation.holdout_min_subjects", integer=True, low=1)
    _number(ev.holdout_seed, "evaluation.holdout_seed", integer=True, low=0)
    c = ev.classifier
    _number(c.folds, "evaluation.classifier.folds", integer=True, low=2)
    for key in ("units", "fc_units", "batch_size"):
        _number(c[key], f"evaluation.classifier.{key}", integer=True, low=1)
    _number(c.epochs, "evaluation.classifier.epochs", integer=True, low=1)
    _number(c.lr, "evaluation.classifier.lr", low=0, low_open=True)
    _number(ev.two_sample.folds, "evaluation.two_sample.folds", integer=True, low=2)
    _number(ev.people_folds, "evaluation.people_folds", integer=True, low=1)
    b = ev.battery
    for key in ("repeats", "floor_draws", "max_per_side", "folds", "rounds", "kernels", "nearest_k"):
        _number(b[key], f"evaluation.battery.{key}", integer=True, low=1)
    if b.get("jobs") not in (None, "auto"):
        _number(b.get("jobs"), "evaluation.battery.jobs", integer=True, low=1)
    if cfg.get("model") is not None and "lr" in cfg.model:
        _number(cfg.model.lr, "model.lr", low=0, low_open=True)
    _number(ev.two_sample.grid, "evaluation.two_sample.grid", integer=True, low=2)
    if cfg.stage == "sample":
        _number(cfg.sample.n, "sample.n", integer=True, low=1)
        _number(cfg.sample.seed, "sample.seed", integer=True, low=0)
        _number(cfg.sample.duration_s, "sample.duration_s", low=0, low_open=True, none=True)


def check_subject_folds(n_subjects: int, folds: int) -> None:
    """Subject-grouped folds need a subject per fold: refused with what to set (the evaluate and
    benchmark stages ask before any work, the classifier protocol where it splits)."""
    if n_subjects < folds:
        raise located(f"{n_subjects} subjects in the training part cannot make {folds} subject-grouped folds; set "
                      f"evaluation.classifier.folds={max(2, n_subjects)} (or evaluation.classifier.folds_by=trial)",
                      field="evaluation.classifier.folds")
