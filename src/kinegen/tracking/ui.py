"""`make ui`: MLflow's UI on the project's store, pointed at the kinegen runs.

MLflow 3.18's UI starts in its GenAI mode ("Send your first trace") whatever the experiment holds;
the experiment's `mlflow.experimentKind` tag (set by the tracker) is not enough. The runs view is
one URL away (`#/experiments/<id>/runs?workflowType=machine_learning`), so this prints that URL
and then serves the UI.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from mlflow.tracking import MlflowClient


def runs_url(tracking_uri: str, host: str, port: int, experiment: str = "kinegen") -> str:
    """The UI address of the experiment's runs table in MLflow's model-training mode."""
    exp = MlflowClient(tracking_uri=tracking_uri).get_experiment_by_name(experiment)
    route = f"#/experiments/{exp.experiment_id}/runs?workflowType=machine_learning" if exp else "#/experiments"
    return f"http://{host}:{port}/{route}"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.environ.get("KINEGEN_ROOT", "."), help="project root holding mlflow.db")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=5000)
    args = parser.parse_args(argv)
    store = Path(args.root).resolve() / "mlflow.db"
    if not store.is_file():
        sys.exit(f"error: {store}: no MLflow store yet; run `make run` (or any `python run.py ...`) first")
    uri = f"sqlite:///{store}"
    print(f"kinegen runs: {runs_url(uri, args.host, args.port)}", flush=True)
    os.execv(sys.executable, [sys.executable, "-m", "mlflow", "ui", "--backend-store-uri", uri, "--host", args.host,
                              "--port", str(args.port)])


if __name__ == "__main__":
    main()
