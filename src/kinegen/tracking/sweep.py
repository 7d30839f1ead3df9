"""Hydra callback that groups a multirun's jobs under one MLflow parent run.

The parent's id is written to <sweep dir>/mlflow_parent_run_id so jobs find it even when a
launcher runs them in other processes. If the sweep dies before its end, an atexit hook still
terminates the parent (FAILED: Hydra skips on_multirun_end when a job failed), so no run stays
RUNNING.
"""

from __future__ import annotations

import atexit
from pathlib import Path

from hydra.experimental.callback import Callback
from hydra.utils import instantiate
from omegaconf import DictConfig

PARENT_FILE = "mlflow_parent_run_id"


def parent_run_id(sweep_dir: str | Path) -> str | None:
    path = Path(sweep_dir) / PARENT_FILE
    return path.read_text().strip() if path.is_file() else None


class MlflowSweepCallback(Callback):
    def __init__(self) -> None:
        self._tracker = None
        self._run_id: str | None = None

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        tracker = instantiate(config.logger)
        run_id = tracker.start_parent(f"sweep-{Path(config.hydra.sweep.dir).name}",
                                      tags={"kinegen.kind": "sweep",
                                            "kinegen.overrides": " ".join(config.hydra.overrides.task)})
        if run_id is None:
            return
        self._tracker, self._run_id = tracker, run_id
        sweep_dir = Path(config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        (sweep_dir / PARENT_FILE).write_text(run_id)
        atexit.register(self._close, True)

    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        self._close(False)

    def _close(self, failed: bool) -> None:
        if self._tracker is not None and self._run_id is not None:
            self._tracker.end_parent(self._run_id, failed)
            self._run_id = None
