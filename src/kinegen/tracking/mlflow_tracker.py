"""MLflow tracking through MlflowClient (no global active-run state).

Runs are created and terminated here: FINISHED on success, FAILED on any exception, so no run
is ever left RUNNING by a failed job. A multirun's jobs are children of one parent run.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from lightning.pytorch.loggers import Logger
from lightning.pytorch.utilities import rank_zero_only
from mlflow.entities import Metric, Param, RunStatus
from mlflow.tracking import MlflowClient

from kinegen.errors import KinegenError


class MlflowRun:
    def __init__(self, client: MlflowClient, run_id: str) -> None:
        self.client, self.run_id = client, run_id

    def log_params(self, params: dict) -> None:
        items = [Param(k, str(v)[:6000]) for k, v in params.items()]
        for i in range(0, len(items), 100):
            self.client.log_batch(self.run_id, params=items[i:i + 100])

    def log_metrics(self, metrics: dict, step: int | None = None) -> None:
        now = int(time.time() * 1000)
        items = [Metric(k, float(v), now, step or 0) for k, v in metrics.items()]
        for i in range(0, len(items), 500):
            self.client.log_batch(self.run_id, metrics=items[i:i + 500])

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        self.client.log_artifact(self.run_id, str(path), artifact_path)

    def set_tags(self, tags: dict) -> None:
        for k, v in tags.items():
            self.client.set_tag(self.run_id, k, str(v))

    def lightning_logger(self) -> Logger:
        return RunMetricsLogger(self)


class RunMetricsLogger(Logger):
    """Lightning logger that buffers step metrics and writes them to an existing MLflow run."""

    def __init__(self, run: MlflowRun, flush_every: int = 200) -> None:
        super().__init__()
        self._run, self._buffer, self._flush_every = run, [], flush_every

    @property
    def name(self) -> str:
        return "mlflow"

    @property
    def version(self) -> str:
        return self._run.run_id

    @rank_zero_only
    def log_hyperparams(self, params, *args, **kwargs) -> None:  # the stage logs the full config
        pass

    @rank_zero_only
    def log_metrics(self, metrics: dict, step: int | None = None) -> None:
        now = int(time.time() * 1000)
        self._buffer.extend(Metric(k.replace("/", "."), float(v), now, step or 0)
                            for k, v in metrics.items() if k != "epoch")
        if len(self._buffer) >= self._flush_every:
            self.flush()

    def flush(self) -> None:
        for i in range(0, len(self._buffer), 500):
            self._run.client.log_batch(self._run.run_id, metrics=self._buffer[i:i + 500])
        self._buffer = []

    @rank_zero_only
    def finalize(self, status: str) -> None:
        self.flush()


def _str_tags(tags: dict | None) -> dict[str, str]:
    return {str(k): str(v) for k, v in (tags or {}).items()}


class RetryingClient:
    """MlflowClient whose calls retry while a sqlite store is locked by a sibling job.

    Parallel jobs (joblib, submitit) share one sqlite file; SQLite lets one writer in at a time
    and the others get "database is locked". Waiting and retrying loses nothing.
    """

    def __init__(self, client: MlflowClient, attempts: int = 8, delay_s: float = 0.1) -> None:
        self._client, self._attempts, self._delay = client, attempts, delay_s

    def __getattr__(self, name: str):
        if name.startswith("_"):  # not set yet (e.g. while unpickling in a launcher's worker)
            raise AttributeError(name)
        attr = getattr(self._client, name)
        if not callable(attr):
            return attr

        def call(*args, **kwargs):
            for attempt in range(self._attempts):
                try:
                    return attr(*args, **kwargs)
                except Exception as exc:  # noqa: BLE001 - only lock errors are retried
                    if "locked" not in str(exc).lower() or attempt == self._attempts - 1:
                        raise
                    time.sleep(self._delay * 2 ** attempt)
        return call


# MLflow 3's UI opens an experiment on its GenAI pages ("Send your first trace") unless the
# experiment says it holds model-training runs; this tag is what its UI reads to choose.
EXPERIMENT_KIND = {"mlflow.experimentKind": "custom_model_development"}


class MlflowTracker:
    def __init__(self, tracking_uri: str, experiment: str = "kinegen") -> None:
        self.tracking_uri, self.experiment = tracking_uri, experiment
        self._client: RetryingClient | None = None

    @property
    def client(self) -> MlflowClient:
        if self._client is None:
            self._client = RetryingClient(MlflowClient(tracking_uri=self.tracking_uri))
        return self._client

    def _experiment_id(self) -> str:
        exp = self.client.get_experiment_by_name(self.experiment)
        if exp is not None:
            if exp.tags.get("mlflow.experimentKind") is None:  # a store made before the tag
                for key, value in EXPERIMENT_KIND.items():
                    self.client.set_experiment_tag(exp.experiment_id, key, value)
            return exp.experiment_id
        try:
            return self.client.create_experiment(self.experiment, tags=EXPERIMENT_KIND)
        except Exception:  # created concurrently by a sibling job
            exp = self.client.get_experiment_by_name(self.experiment)
            if exp is None:
                raise
            return exp.experiment_id

    def start_parent(self, name: str, tags: dict | None = None) -> str:
        run = self.client.create_run(self._experiment_id(), run_name=name, tags=_str_tags(tags))
        return run.info.run_id

    def end_parent(self, run_id: str, failed: bool = False) -> None:
        """FAILED if the sweep failed or any child did, else FINISHED."""
        children = self.client.search_runs([self._experiment_id()],
                                           filter_string=f"tags.mlflow.parentRunId = '{run_id}'")
        failed = failed or any(c.info.status != "FINISHED" for c in children)
        self.client.set_terminated(run_id, "FAILED" if failed else "FINISHED")

    def mark_killed(self, run_id: str | None) -> None:
        """A run whose process was killed stays RUNNING in MLflow; a resumed run closes it."""
        if run_id:
            try:
                if self.client.get_run(run_id).info.status == "RUNNING":
                    self.client.set_terminated(run_id, "KILLED")
            except Exception:  # the old run lives in another store: nothing to close here
                pass

    @contextmanager
    def run(self, name: str, tags: dict | None = None, parent_run_id: str | None = None) -> Iterator[MlflowRun]:
        tags = _str_tags(tags)  # a tracking server takes string tags only
        if parent_run_id:
            tags["mlflow.parentRunId"] = parent_run_id
        try:
            info = self.client.create_run(self._experiment_id(), run_name=name, tags=tags).info
        except Exception as exc:
            raise KinegenError(f"cannot open the MLflow store {self.tracking_uri}: {exc}") from exc
        run = MlflowRun(self.client, info.run_id)
        try:
            yield run
        except BaseException:
            self.client.set_terminated(info.run_id, RunStatus.to_string(RunStatus.FAILED))
            raise
        self.client.set_terminated(info.run_id, RunStatus.to_string(RunStatus.FINISHED))
