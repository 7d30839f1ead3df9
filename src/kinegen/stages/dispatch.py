"""Runs the stage named by `cfg.stage`, turning user-fixable errors into one line on stderr."""

from __future__ import annotations

import logging
import sys

from omegaconf import DictConfig

from kinegen.errors import KinegenError
from kinegen.stages.common import in_multirun

log = logging.getLogger("kinegen")


def run_stage(cfg: DictConfig):
    from kinegen.stages.evaluate import evaluate
    from kinegen.stages.prepare import prepare
    from kinegen.stages.replay import legibility_stage, replay_stage
    from kinegen.stages.train import train

    stages = {"prepare": prepare, "train": train, "evaluate": evaluate, "replay": replay_stage,
              "legibility": legibility_stage}
    try:
        if cfg.stage not in stages:
            raise KinegenError(f"field 'stage': unknown stage {cfg.stage!r} (known: {', '.join(stages)})")
        return stages[cfg.stage](cfg)
    except KinegenError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        if in_multirun():
            raise  # Hydra marks this job failed and goes on with the others
        sys.exit(2)
