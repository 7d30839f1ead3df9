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
          "legibility": "kinegen.stages.replay:legibility_stage", "sample": "kinegen.stages.sample:sample_stage",
          "benchmark": "kinegen.stages.benchmark:benchmark_stage",
          "ablation": "kinegen.stages.ablation:ablation_stage",
          "generalise": "kinegen.stages.generalise:generalise_stage",
          "crossfit": "kinegen.stages.crossfit:crossfit_stage",
          "independent": "kinegen.stages.independent:independent_stage"}


def check_inputs(cfg: DictConfig) -> None:
    """Build (or reuse) the processed dataset; `class=` against its scheme; for training, the classes' parts."""
    from kinegen.data.prepare import class_profiles
    from kinegen.data.split import load_parts

    from kinegen.config_checks import check_config
    from kinegen.scheme import Scheme

    check_config(cfg)
    ensure_writable(cfg.paths.outputs)
    wanted = cfg.get("class")
    scheme = Scheme.from_config(cfg.scheme)
    if scheme.is_bound:  # a scheme that names its levels: `class=` is checked before any data is built
        scheme.chosen(wanted)
    parts = load_parts(cfg.data, cfg.evaluation)
    names = parts.scheme.chosen(wanted)  # levels from the data: checked now
    if (cfg.stage in ("evaluate", "benchmark") and parts.holdout.enabled and parts.scheme.tasks
            and cfg.evaluation.classifier.folds_by == "subject"):
        from kinegen.config_checks import check_subject_folds

        # known now, not after a minute of battery
        check_subject_folds(len(set(parts.training.meta["subject"].astype(str))), int(cfg.evaluation.classifier.folds))
    if cfg.stage == "crossfit":
        if not parts.holdout.enabled:
            raise KinegenError("field 'evaluation.holdout': cross-fitting over people needs a held-out split "
                               "(evaluation.holdout=subject)")
        parts.people_folds(int(cfg.evaluation.people_folds))  # a folds count the people cannot make: before any work
    if cfg.stage == "train":
        for name in names:
            class_profiles(parts.training, name, cfg.data.outliers, cfg.data.min_trials)
    if cfg.stage in ("train", "sample", "crossfit"):  # the generator's own settings, checked by its constructor
        from kinegen.generators.base import build_generator

        build_generator(cfg.generator.model)


def describe(cfg: DictConfig) -> str:
    """What a stage run was, in the words of its overrides."""
    which = cfg.get("class") or "every class"
    parts = {"train": f"{cfg.generator.name} {which} seed {cfg.seed}",
             "replay": f"{which} seed {cfg.seed}", "sample": f"{cfg.generator.name} seed {cfg.seed}",
             "legibility": f"{cfg.generator.name} seed {cfg.seed}", "evaluate": f"seed {cfg.seed}",
             "prepare": f"data {cfg.data.name}", "benchmark": f"data {cfg.data.name} seed {cfg.seed}",
             "ablation": f"data {cfg.data.name} seed {cfg.seed}",
             "generalise": f"{cfg.generator.name} data {cfg.data.name} seed {cfg.seed}",
             "crossfit": f"{cfg.generator.name} data {cfg.data.name} seed {cfg.seed}"}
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
        if in_multirun():  # the others go on; the sweep ends with a summary of the failed jobs
            from hydra.core.hydra_config import HydraConfig

            from kinegen.tracking.sweep import record_failure

            hc = HydraConfig.get()
            record_failure(hc.sweep.dir, int(hc.job.num), list(hc.overrides.task), str(exc))
            return None
        sys.exit(2)
    log.info("%s done in %.1f s", describe(cfg), time.perf_counter() - started)
    return result
