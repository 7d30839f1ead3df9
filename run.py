#!/usr/bin/env python
"""kinegen entry point: `python run.py [stage=train] [class=W2-C] [profile=quick]`, or `-m` sweeps."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
os.environ.setdefault("KINEGEN_ROOT", str(ROOT))

import hydra  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from kinegen.cli_checks import precheck  # noqa: E402
from kinegen.stages.dispatch import run_stage  # noqa: E402


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig):
    return run_stage(cfg)


if __name__ == "__main__":
    precheck(sys.argv[1:], ROOT / "conf", Path(os.environ["KINEGEN_ROOT"]))
    main()
