"""`dvc repro` on a fresh clone (smoke profile): builds everything, then nothing, then one generator."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

pytestmark = [pytest.mark.slow, pytest.mark.skipif(shutil.which("dvc", path=str(Path(sys.executable).parent))
                                                   is None, reason="dvc not installed")]


def _dvc(*args: str, cwd: Path) -> str:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}", "KINEGEN_ROOT": str(cwd)}
    res = subprocess.run(["dvc", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return res.stdout + res.stderr


def test_dvc_repro_builds_skips_and_rebuilds_only_what_changed(tmp_path):
    repo = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True)
    params = repo / "params.yaml"
    params.write_text(params.read_text().replace("profile: quick", "profile: smoke"))
    first = _dvc("repro", cwd=repo)
    for stage in ("prepare", "train@timegan-W1-NC-0", "train@timegan-W2-C-0", "train@minjerk-W1-C-0", "replay@W2-C", "legibility", "evaluate"):
        assert f"Running stage '{stage}'" in first
    assert (repo / "outputs" / "report" / "report.html").is_file()
    assert (repo / "outputs" / "replay" / "smoke" / "timegan" / "seed0" / "W2-C" / "replay.mp4").is_file()
    second = _dvc("repro", cwd=repo)
    assert "didn't change" in second and "Running stage" not in second
    with open(repo / "conf" / "generator" / "minjerk.yaml", "a") as fh:
        fh.write("# changed\n")
    third = _dvc("repro", cwd=repo)
    assert "Running stage 'train@minjerk-W2-C-0'" in third and "Running stage 'evaluate'" in third
    assert "Running stage 'train@timegan-W1-NC-0'" not in third and "Running stage 'prepare'" not in third
    assert "Running stage 'replay@W1-NC'" not in third and "Running stage 'legibility'" not in third
    metrics = _dvc("metrics", "show", "--json", cwd=repo)
    assert "tables" in metrics and "accuracy_classes" in metrics
