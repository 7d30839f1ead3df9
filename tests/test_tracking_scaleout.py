"""MLflow under scale-out: lock retries, a real tracking server, and the submitit launcher."""

import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient

from kinegen.tracking.mlflow_tracker import RetryingClient
from tests.conftest import run_cli, write_manifest_dataset

SMALL = ["profile=smoke", "data=manifest", "data.min_trials=2", "trainer.accelerator=cpu",
         "evaluation.holdout=none"]  # 3 subjects: too few to hold any out


class FlakyClient:
    def __init__(self, failures: int, message: str = "(sqlite3.OperationalError) database is locked") -> None:
        self.failures, self.calls, self.message = failures, 0, message

    def create_run(self, *args, **kwargs):
        self.calls += 1
        if self.calls <= self.failures:
            raise RuntimeError(self.message)
        return "run"


def test_lock_errors_are_retried_and_others_are_not():
    flaky = FlakyClient(failures=3)
    assert RetryingClient(flaky, delay_s=0.001).create_run() == "run" and flaky.calls == 4
    with pytest.raises(RuntimeError, match="locked"):
        RetryingClient(FlakyClient(failures=10), attempts=3, delay_s=0.001).create_run()
    other = FlakyClient(failures=1, message="no such experiment")
    with pytest.raises(RuntimeError, match="no such experiment"):
        RetryingClient(other, delay_s=0.001).create_run()
    assert other.calls == 1


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def mlflow_server(tmp_path):
    """A local `mlflow server` with a database backend, started and stopped by the test."""
    port = _free_port()
    mlflow = Path(sys.executable).parent / "mlflow"
    proc = subprocess.Popen([str(mlflow), "server", "--host", "127.0.0.1", "--port", str(port),
                             "--backend-store-uri", f"sqlite:///{tmp_path}/server.db",
                             "--artifacts-destination", str(tmp_path / "server-artifacts"), "--workers", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=tmp_path,
                            start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):
            try:
                if urllib.request.urlopen(f"{url}/health", timeout=1).status == 200:
                    break
            except OSError:
                time.sleep(0.5)
        else:
            pytest.fail(f"mlflow server did not start: {proc.stderr.read1().decode()[-2000:]}")
        yield url
    finally:
        os.killpg(proc.pid, 15)
        proc.wait(timeout=30)


@pytest.mark.slow  # end to end: make test-all
def test_a_sweep_logs_to_a_tracking_server(tmp_path, mlflow_server):
    manifest = write_manifest_dataset(tmp_path / "rec")
    res = run_cli("-m", "class=W1-NC,W2-C", *SMALL, f"data.manifest={manifest}",
                  f"logger.tracking_uri={mlflow_server}", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                  "threads=1", root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    client = MlflowClient(tracking_uri=mlflow_server)
    runs = client.search_runs([client.get_experiment_by_name("kinegen").experiment_id])
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    assert len(runs) == 3 and len(children) == 2 and all(r.info.status == "FINISHED" for r in runs)
    assert any(client.list_artifacts(children[0].info.run_id))  # artifacts go through the server
    assert not (tmp_path / "mlflow.db").exists()  # nothing fell back to the local store


@pytest.mark.slow  # end to end: make test-all
def test_submitit_local_sweep_gives_the_same_structure(tmp_path):
    manifest = write_manifest_dataset(tmp_path / "rec")
    res = run_cli("-m", "class=W1-NC,W2-C", *SMALL, f"data.manifest={manifest}", "hydra/launcher=submitit_local",
                  "hydra.launcher.timeout_min=10", "hydra.launcher.cpus_per_task=1", "threads=1", root=tmp_path,
                  timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    client = MlflowClient(tracking_uri=f"sqlite:///{tmp_path}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("kinegen").experiment_id])
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    assert len(parents) == 1 and sorted(r.info.run_name for r in children) == ["timegan-W1-NC-seed0", "timegan-W2-C-seed0"]
    assert all(r.info.status == "FINISHED" for r in runs)
    for name in ("W1-NC", "W2-C"):
        assert (tmp_path / "outputs" / "train" / "smoke" / "timegan" / name / "seed0" / "synthetic.npz").is_file()


def test_the_retrying_client_survives_pickling():
    import pickle

    copy = pickle.loads(pickle.dumps(RetryingClient(FlakyClient(failures=0), delay_s=0.001)))
    assert copy.create_run() == "run"


def test_the_ui_address_opens_the_kinegen_runs_in_model_training_mode(tmp_path):
    from kinegen.tracking.mlflow_tracker import MlflowTracker
    from kinegen.tracking.ui import runs_url

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    with MlflowTracker(uri).run("timegan-W1-NC-seed0"):
        pass
    exp = MlflowClient(tracking_uri=uri).get_experiment_by_name("kinegen")
    assert exp.tags["mlflow.experimentKind"] == "custom_model_development"
    assert runs_url(uri, "127.0.0.1", 5000) == (f"http://127.0.0.1:5000/#/experiments/{exp.experiment_id}/runs"
                                                "?workflowType=machine_learning")
