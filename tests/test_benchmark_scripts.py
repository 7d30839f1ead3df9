"""Every script in benchmarks/ keeps running when the project's APIs change: each runs here at a
tiny size (its figures are not checked, only that it runs to its table). A script added to
benchmarks/ without a line here fails the first test."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

# script -> (arguments for a tiny run, a piece of what it prints when it ran to the end)
TINY = {
    "battery_cost.py": (["--repeats", "1"], "ms"),
    "classifier_speed.py": (["--repeats", "1"], "ms"),
    "generation_latency.py": (["--repeats", "2"], "ms"),
    "generator_cost.py": (["--data", "reach_size", "--steps", "3", "--repeats", "1", "--only", "flow (shipped settings)",
                           "--chunks", "1000"], "sampled 1000 rows at a time"),
    "replay_speed.py": (["--repeats", "1", "--tiny"], "ms"),
    "rnn_speed.py": (["--repeats", "1", "--warmup", "0"], "ms"),
    "timegan_sines.py": (["--iterations", "2", "2", "2", "--n", "64", "--score-iterations", "5"], "discriminative"),
    "make_time.py": (["--target", "setup"], "make setup:"),
    "battery_power.py": (["--data", "reach_size", "--stretch", "0.3", "--tests", "spread", "--draws", "3"],
                         "smallest stretch detected"),
    "verdict_calibration.py": (["--data", "reach_size", "--seeds", "0", "--tests", "spread", "--draws", "2",
                                "--way", "new_people"], "within in"),
}


def test_every_benchmark_script_has_a_tiny_run():
    scripts = {p.name for p in (ROOT / "benchmarks").glob("*.py")} - {"common.py", "gap_fill_error.py"}
    assert scripts == set(TINY), f"add a tiny run of {sorted(scripts - set(TINY))} to TINY"


@pytest.mark.slow  # a subprocess per script: make test-slow
@pytest.mark.parametrize("script", sorted(TINY))
def test_benchmark_script_runs_at_a_tiny_size(script, tmp_path):
    args, printed = TINY[script]
    (tmp_path / "data").symlink_to(ROOT / "data")  # the embedded public sets; outputs stay under tmp_path
    env = {**os.environ, "KINEGEN_ROOT": str(tmp_path)}
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args], capture_output=True, text=True,
                         timeout=600, env=env, cwd=tmp_path)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-3000:]
    assert printed in res.stdout, res.stdout[-2000:]


@pytest.mark.slow  # reads the whole surrogate (written once a session, ~30 s): make test-slow
def test_gap_fill_error_runs_on_a_small_surrogate(surrogate_config, surrogate_dataset):
    # the surrogate's recordings as the session wrote them (the battery's slow tests read them too)
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks/gap_fill_error.py"), "--root", str(surrogate_config.data.root),
                          "--trials", "3"], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "3 surrogate trials without occlusions" in res.stdout and "| 0.3 | peak speed | cubic |" in res.stdout
