"""Shared fixtures: small synthetic trials written to disk, composed configs, the surrogate dataset."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco: headless rendering
if os.environ.get("PYTEST_XDIST_WORKER"):  # one of several test processes (pytest -n): one core each,
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # their subprocesses too (before torch is imported)
        os.environ.setdefault(var, "1")

import numpy as np
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


def shipped_scheme(name: str):
    """A property scheme shipped in conf/scheme/ (kinegen.scheme.Scheme)."""
    import yaml

    from kinegen.scheme import Scheme

    return Scheme.from_config(yaml.safe_load((CONF / "scheme" / f"{name}.yaml").read_text()))


STUDY = shipped_scheme("garello2021")  # the study's 2 x 2: W1-NC, W2-NC, W1-C, W2-C
CLASS_NAMES = STUDY.classes


def min_jerk_positions(duration: float = 1.5, rate: float = 100.0, distance_mm: float = 500.0,
                       rest: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """A straight minimum-jerk reach along x between rests: (time s, xyz mm)."""
    t = np.arange(0, rest + duration + rest, 1 / rate)
    tau = np.clip((t - rest) / duration, 0, 1)
    x = distance_mm * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
    return t, np.column_stack([x, np.zeros_like(x), np.full_like(x, 800.0)])


def write_manifest_dataset(folder: Path, per_class: int = 3, header: bool = True) -> Path:
    """Trials of all four classes as generic CSVs plus a manifest; returns the manifest path."""
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    rng = np.random.default_rng(0)
    for weight in (1, 2):
        for careful in (0, 1):
            for k in range(per_class):
                duration = (1.4 if not careful else 2.6) * (1 + 0.1 * weight) + 0.05 * k
                t, xyz = min_jerk_positions(duration)
                xyz = xyz + rng.normal(0, 0.2, size=xyz.shape)
                name = f"w{weight}c{careful}_{k}.csv"
                table = pd.DataFrame({"time": t, "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]})
                table.to_csv(folder / name, index=False, header=header)
                rows.append({"path": name, "subject": f"S{k}", "weight": weight, "carefulness": careful})
    manifest = folder / "manifest.csv"
    pd.DataFrame(rows).to_csv(manifest, index=False)
    return manifest


@pytest.fixture
def compose_cfg(tmp_path):
    """Compose the real configs with overrides, outputs under tmp_path."""
    def _compose(*overrides: str):
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            return compose(config_name="config", overrides=[f"paths.root={tmp_path}", *overrides])
    return _compose


@pytest.fixture
def stage_error(compose_cfg, capsys):
    """Run a stage in this process (the entry point's code past Hydra's main): it must exit with
    status 2 and one `error: ` line, which is returned. Seconds faster than a subprocess."""
    from kinegen.stages.dispatch import run_stage

    def _run(*overrides: str) -> str:
        with pytest.raises(SystemExit) as exit_:
            run_stage(compose_cfg(*overrides))
        assert exit_.value.code == 2
        err = capsys.readouterr().err
        lines = [l for l in err.splitlines() if l.startswith("error: ")]
        assert len(lines) == 1 and "Traceback" not in err, err[-2000:]
        return lines[0]
    return _run


@pytest.fixture(scope="session")
def surrogate_config(tmp_path_factory):
    """The default (surrogate) data config with its project root in a session folder."""
    root = tmp_path_factory.mktemp("surrogate")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=[f"paths.root={root}"])


@pytest.fixture(scope="session")
def surrogate_dataset(surrogate_config):
    """The full embedded surrogate, written to files and read back through the real chain (~30 s);
    its recordings stay in surrogate_config.data.root for the tests that read them as files."""
    from kinegen.data.prepare import prepare_dataset

    return prepare_dataset(surrogate_config.data)


def run_cli(*args: str, root: Path, timeout: int = 300) -> subprocess.CompletedProcess:
    """Run run.py in a subprocess with its project root (outputs, mlflow.db) under `root`."""
    env = {**os.environ, "KINEGEN_ROOT": str(root), "HYDRA_FULL_ERROR": "0"}
    return subprocess.run([sys.executable, str(ROOT / "run.py"), *args], capture_output=True, text=True,
                          env=env, timeout=timeout, cwd=root)


def write_lab_export(folder: Path, per_class: int = 4) -> Path:
    """A small lab export as it comes: the study's four classes labelled in words, 120 Hz frame
    indices in some files and seconds in others, occlusions, a BOM, comma decimals, a marker swap,
    and the defects that cost trials (a one-row file, a long gap, a missing file, a duplicate row)."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(1)
    rows = []
    for weight, wname in ((1, "light"), (2, "heavy")):
        for careful, cname in ((0, "not careful"), (1, "careful")):
            for k in range(per_class):
                i = len(rows)
                t, xyz = min_jerk_positions((1.4 if not careful else 2.6) * (1 + 0.1 * weight) + 0.05 * k, rate=120.0)
                xyz = xyz + rng.normal(0, 0.2, size=xyz.shape)
                table = pd.DataFrame({"time": t, "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]})
                mid = len(table) // 2
                name = f"sub{k}/trial_{i:02d}.csv"
                (folder / name).parent.mkdir(exist_ok=True)
                if i % 3 == 0:  # a frame index instead of seconds
                    table["time"] = np.arange(len(table))
                if i % 4 == 1:  # an occlusion of 0.15 s
                    table.loc[mid:mid + 17, ["x", "y", "z"]] = np.nan
                if i == 5:
                    table.loc[mid + 40:mid + 43, "x"] += 250.0  # a marker swap of 4 frames
                if i == 6:
                    table.loc[mid:mid + 59, ["x", "y", "z"]] = np.nan  # 0.5 s lost
                if i == 7:
                    table = table.iloc[:1]
                if i == 9:
                    (folder / name).write_text(table.to_csv(index=False, sep=";", decimal=","))
                elif i == 10:
                    (folder / name).write_text("\ufeff" + table.to_csv(index=False), encoding="utf-8")
                elif i != 11:  # trial 11's file is missing
                    table.to_csv(folder / name, index=False)
                rows.append({"path": name, "subject": f"sub{k}", "weight": wname, "carefulness": cname,
                             "object": "glass"})
    rows.append(dict(rows[0]))  # the same trial listed twice
    manifest = folder / "manifest.csv"
    pd.DataFrame(rows).to_csv(manifest, index=False)
    return manifest
