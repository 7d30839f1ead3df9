"""Scripts in benchmarks/ that read the project's data keep running when its APIs change."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import ROOT


@pytest.mark.slow  # writes the whole surrogate (~30 s): make test-slow
def test_gap_fill_error_runs_on_a_small_surrogate(tmp_path, compose_cfg):
    from kinegen.data.prepare import ensure_surrogate

    cfg = compose_cfg(f"paths.root={tmp_path}")
    ensure_surrogate(cfg.data)
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks/gap_fill_error.py"), "--root", str(cfg.data.root),
                          "--trials", "3"], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "3 surrogate trials without occlusions" in res.stdout and "| 0.3 | peak speed | cubic |" in res.stdout
