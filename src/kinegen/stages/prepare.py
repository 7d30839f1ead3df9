"""Stage `prepare`: only build (or reuse) the processed dataset and print its report."""

from __future__ import annotations

import json
import logging

from omegaconf import DictConfig

from kinegen.data.calibration import calibration_figures
from kinegen.data.prepare import prepare_dataset
from kinegen.stages.common import ensure_writable

log = logging.getLogger(__name__)


def prepare(cfg: DictConfig) -> dict:
    ensure_writable(cfg.paths.outputs)
    dataset = prepare_dataset(cfg.data)
    report = {**dataset.info, "calibration": calibration_figures(dataset)}
    log.info("dataset report:\n%s", json.dumps({k: v for k, v in report.items() if k != "dropped"}, indent=1))
    return report
