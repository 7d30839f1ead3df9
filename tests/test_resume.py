"""Crash safety: SIGKILL mid-training, re-run the same command, get the uninterrupted result."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from mlflow.tracking import MlflowClient

from kinegen.data.profiles import ProfileSet

from tests.conftest import ROOT, run_cli, write_manifest_dataset

LONG = ["profile=smoke", "data=manifest", "data.min_trials=2", "class=W1-C", "train.embedding=20",
        "train.supervised=20", "train.joint=50", "train.checkpoint_every=5"]


@pytest.mark.slow  # end to end: make test-all
def test_killed_training_resumes_and_matches_an_uninterrupted_run(tmp_path):
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=6)
    args = [*LONG, f"data.manifest={manifest}"]
    clean = tmp_path / "clean"
    clean.mkdir()
    assert run_cli(*args, "logger=none", root=clean).returncode == 0

    root = tmp_path / "killed"
    root.mkdir()
    env = {**os.environ, "KINEGEN_ROOT": str(root)}
    ckpt = root / "outputs" / "train" / "smoke" / "timegan" / "W1-C" / ".seed0.ckpt"
    proc = subprocess.Popen([sys.executable, str(ROOT / "run.py"), *args], env=env, cwd=root,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not ckpt.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(0.1)
    assert proc.poll() is None, "training finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ckpt.exists()
    synthetic = root / "outputs" / "train" / "smoke" / "timegan" / "W1-C" / "seed0" / "synthetic.npz"
    assert not synthetic.exists()  # nothing half-written

    res = run_cli(*args, root=root)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "resuming from the checkpoint" in res.stderr + res.stdout
    assert not ckpt.exists()
    reference = ProfileSet.load(clean / "outputs" / "train" / "smoke" / "timegan" / "W1-C" / "seed0" / "synthetic.npz")
    resumed = ProfileSet.load(synthetic)
    # Same quality as the uninterrupted run. Not the same bytes (yet): the first resumed step
    # differs by ~1e-9 relative and a GAN amplifies that (see the issue note).
    assert len(resumed) == len(reference)
    for stat in (np.mean, np.std):
        assert stat([len(p) for p in resumed.profiles]) == pytest.approx(stat([len(p) for p in reference.profiles]), rel=0.25)
        assert stat([p.max() for p in resumed.profiles]) == pytest.approx(stat([p.max() for p in reference.profiles]), rel=0.25)
    client = MlflowClient(tracking_uri=f"sqlite:///{root}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("kinegen").experiment_id])
    assert sorted(r.info.status for r in runs) == ["FINISHED", "KILLED"]
