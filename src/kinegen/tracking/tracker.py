"""The tracker interface the stages use, and a tracker that records nothing (`logger=none`)."""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import numpy as np

from lightning.pytorch.loggers import Logger


class NullRun:
    """A run that drops everything: the stages never need to ask whether tracking is on."""

    run_id: str | None = None

    def log_params(self, params: dict) -> None: ...
    def log_metrics(self, metrics: dict, step: int | None = None) -> None: ...
    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None: ...
    def set_tags(self, tags: dict) -> None: ...

    def lightning_logger(self) -> Logger | bool:
        return False


class NullTracker:
    @contextmanager
    def run(self, name: str, tags: dict | None = None, parent_run_id: str | None = None) -> Iterator[NullRun]:
        yield NullRun()

    def start_parent(self, name: str, tags: dict | None = None) -> str | None:
        return None

    def end_parent(self, run_id: str, failed: bool = False) -> None: ...

    def mark_killed(self, run_id: str | None) -> None: ...


def flatten(config: dict, prefix: str = "") -> dict[str, str]:
    """Nested config -> {"a.b.c": "value"} for MLflow params."""
    out: dict[str, str] = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        else:
            out[name] = str(value)
    return out


def numeric_metrics(node, prefix: str = "") -> dict[str, float]:
    """Scalar leaves of the metrics for MLflow: [mean, std] pairs as .mean/.std, matrices by index."""
    out: dict[str, float] = {}
    safe = lambda k: str(k).replace("/", "_").replace(",", "").replace(" ", "_")
    if isinstance(node, dict):
        for k, v in node.items():
            out.update(numeric_metrics(v, f"{prefix}{safe(k)}."))
    elif isinstance(node, (list, tuple)):
        if len(node) == 2 and all(isinstance(v, (int, float)) for v in node):
            out.update({f"{prefix}mean": float(node[0]), f"{prefix}std": float(node[1])})
        elif len(node) <= 16:
            for i, v in enumerate(node):
                out.update(numeric_metrics(v, f"{prefix}{i}."))
    elif isinstance(node, (int, float, np.integer, np.floating)) and np.isfinite(node):
        out[prefix.rstrip(".")[:250]] = float(node)
    return out
