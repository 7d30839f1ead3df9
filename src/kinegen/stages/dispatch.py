"""Runs the stage named by `cfg.stage`, turning user-fixable errors into one line on stderr.

The data a stage reads is checked before the stage's modules (torch, Lightning, MLflow: seconds
to import) are loaded, so a bad file fails in about a second. Every stage ends with one log line
saying what it did and how long it took.
"""

from __future__ import annotations

import importlib
import logging
import sys
import time

from omegaconf import DictConfig

from kinegen.errors import KinegenError
from kinegen.stages.common import ensure_writable, in_multirun

log = logging.getLogger("kinegen")

STAGES = {"prepare": "kinegen.stages.prepare:prepare", "train": "kinegen.stages.train:train",
          "evaluate": "kinegen.stages.evaluate:evaluate", "replay": "kinegen.stages.replay:replay_stage",
          "legibility": "kinegen.stages.replay:legibility_stage"}


def check_inputs(cfg: DictConfig) -> None:
    """Build (or reuse) the processed dataset and, for training, the class's training part."""
    from kinegen.data.prepare import class_profiles, prepare_dataset
    from kinegen.evaluation.holdout import holdout_split

    ensure_writable(cfg.paths.outputs)
    dataset = prepare_dataset(cfg.data)
    if cfg.stage == "train":
        training_part = holdout_split(cfg.data, cfg.evaluation, dataset).training_part(dataset)
        class_profiles(training_part, cfg["class"].name, cfg.data.outliers, cfg.data.min_trials)


def describe(cfg: DictConfig) -> str:
    """What a stage run was, in the words of its overrides."""
    parts = {"train": f"{cfg.generator.name} {cfg['class'].name} seed {cfg.seed}",
             "replay": f"{cfg['class'].name} seed {cfg.seed}",
             "legibility": f"{cfg.generator.name} seed {cfg.seed}", "evaluate": f"seed {cfg.seed}",
             "prepare": f"data {cfg.data.name}"}
    return f"stage {cfg.stage} ({parts.get(cfg.stage, '')}, profile {cfg.profile_name})"


def run_stage(cfg: DictConfig):
    started = time.perf_counter()
    try:
        if cfg.stage not in STAGES:
            raise KinegenError(f"field 'stage': unknown stage {cfg.stage!r} (known: {', '.join(STAGES)})")
        check_inputs(cfg)
        module, name = STAGES[cfg.stage].split(":")
        result = getattr(importlib.import_module(module), name)(cfg)
    except KinegenError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        if in_multirun():
            raise  # Hydra marks this job failed and goes on with the others
        sys.exit(2)
    log.info("%s done in %.1f s", describe(cfg), time.perf_counter() - started)
    return result
