"""Stage `prepare`: only build (or reuse) the processed dataset and print its report."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from omegaconf import DictConfig

from kinegen.data.calibration import calibration_figures
from kinegen.data.prepare import prepare_dataset, summary_markdown
from kinegen.stages.common import ensure_writable

log = logging.getLogger(__name__)


def prepare(cfg: DictConfig) -> dict:
    ensure_writable(cfg.paths.outputs)
    dataset = prepare_dataset(cfg.data)
    report = dict(dataset.info)
    folder = Path(cfg.data.processed).parent
    log.info("dataset summary (%s, per trial: %s):\n%s", folder / "summary.md", folder / "trials.csv",
             summary_markdown(dataset))
    if cfg.data.get("surrogate") is not None:  # the surrogate is calibrated to the paper's figures; real data is not
        report["calibration"] = calibration_figures(dataset)
        log.info("calibration (vs the paper): %s", json.dumps(report["calibration"]))
    return report
