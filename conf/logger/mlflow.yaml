# MLflow store at the project root: plain `mlflow ui` there finds it (MLflow 3 refuses ./mlruns).
_target_: kinegen.tracking.mlflow_tracker.MlflowTracker
tracking_uri: sqlite:///${paths.root}/mlflow.db
experiment: kinegen
