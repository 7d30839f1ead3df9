"""Hydra callback that groups a multirun's jobs under one MLflow parent run and ends the sweep
with a summary of its failed jobs.

The parent's id is written to <sweep dir>/mlflow_parent_run_id so jobs find it even when a
launcher runs them in other processes. A job that fails with a user-fixable error (its one
`error:` line) records itself under <sweep dir>/failed/ and returns, so the other jobs go on and
the sweep ends with one summary line per failed job and exit status 1 instead of a launcher
traceback. If the sweep dies before its end (another error), an atexit hook still terminates the
parent (FAILED), so no run stays RUNNING.
"""

from __future__ import annotations

import atexit
import json
import sys
from pathlib import Path

from hydra.experimental.callback import Callback
from hydra.utils import instantiate
from omegaconf import DictConfig

PARENT_FILE = "mlflow_parent_run_id"
FAILED_DIR = "failed"


def record_failure(sweep_dir: str | Path, job: int, overrides: list[str], message: str) -> None:
    """One failed job's overrides and error line, for the sweep's summary."""
    folder = Path(sweep_dir) / FAILED_DIR
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{job}.json").write_text(json.dumps({"job": job, "overrides": overrides, "error": message}))


def failures(sweep_dir: str | Path) -> list[dict]:
    folder = Path(sweep_dir) / FAILED_DIR
    return sorted((json.loads(p.read_text()) for p in folder.glob("*.json")), key=lambda f: f["job"]) \
        if folder.is_dir() else []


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
        failed = failures(config.hydra.sweep.dir)
        self._close(bool(failed))
        if failed:
            total = len(list(Path(config.hydra.sweep.dir).glob("[0-9]*"))) or "?"
            lines = [f"{len(failed)} of {total} jobs failed:"]
            lines += [f"  #{f['job']} {' '.join(f['overrides'])}: {f['error']}" for f in failed]
            print("\n".join(lines), file=sys.stderr, flush=True)
            raise SystemExit(1)

    def _close(self, failed: bool) -> None:
        if self._tracker is not None and self._run_id is not None:
            self._tracker.end_parent(self._run_id, failed)
            self._run_id = None
