"""The real entry point in subprocesses: smoke training, multirun tracking, and every bad input."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from mlflow.tracking import MlflowClient

from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from tests.conftest import run_cli, write_manifest_dataset

SMALL = ["profile=smoke", "data=manifest", "data.min_trials=2", "trainer.accelerator=cpu",
         "evaluation.holdout=none"]  # 3 subjects: too few to hold any out


@pytest.fixture
def manifest(tmp_path):
    return write_manifest_dataset(tmp_path / "rec")


def _runs(root: Path):
    client = MlflowClient(tracking_uri=f"sqlite:///{root}/mlflow.db")
    exp = client.get_experiment_by_name("kinegen")
    return client.search_runs([exp.experiment_id]) if exp else []


def _leftovers(root: Path) -> list[Path]:
    train = root / "outputs" / "train"
    return [p for p in train.rglob("*") if p.is_file()] if train.exists() else []


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_smoke_training_writes_a_synthetic_set_in_physical_units(tmp_path, manifest):
    res = run_cli(*SMALL, f"data.manifest={manifest}", "class=W2-C", "generation.n=9", root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    out = tmp_path / "outputs" / "train" / "smoke" / "timegan" / "W2-C" / "seed0"
    synthetic = ProfileSet.load(out / "synthetic.npz")
    assert len(synthetic) + synthetic.info["n_empty"] == 9
    assert all(np.all(p >= 0.005) for p in synthetic.profiles)
    assert (out / "profiles.png").stat().st_size > 10_000 and (out / "model.pt").is_file()
    (run,) = _runs(tmp_path)
    assert run.info.run_name == "timegan-W2-C-seed0" and run.info.status == "FINISHED"
    assert run.data.params["model.hidden_size"] == "28" and "embedding.e_loss_t0" in run.data.metrics
    # MLflow 3's UI shows the runs view (not its GenAI pages) for this experiment kind
    exp = MlflowClient(tracking_uri=f"sqlite:///{tmp_path}/mlflow.db").get_experiment_by_name("kinegen")
    assert exp.tags["mlflow.experimentKind"] == "custom_model_development"


@pytest.mark.slow  # end to end: make test-all
def test_multirun_groups_children_under_one_parent(tmp_path, manifest):
    res = run_cli("-m", "class=W1-NC,W2-C", *SMALL, f"data.manifest={manifest}", root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    runs = _runs(tmp_path)
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    assert len(parents) == 1 and parents[0].info.status == "FINISHED"
    assert sorted(r.info.run_name for r in children) == ["timegan-W1-NC-seed0", "timegan-W2-C-seed0"]
    assert {r.data.tags["mlflow.parentRunId"] for r in children} == {parents[0].info.run_id}
    for name in ("W1-NC", "W2-C"):
        assert (tmp_path / "outputs" / "train" / "smoke" / "timegan" / name / "seed0" / "synthetic.npz").is_file()


@pytest.mark.slow  # end to end: make test-all
def test_logger_none_runs_without_mlflow(tmp_path, manifest):
    res = run_cli(*SMALL, f"data.manifest={manifest}", "logger=none", root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert not (tmp_path / "mlflow.db").exists()


def _one_line_error(res, *needles):
    assert res.returncode == 2, (res.returncode, res.stderr[-2000:])
    lines = [l for l in res.stderr.splitlines() if l.startswith("error: ")]
    assert len(lines) == 1, res.stderr[-2000:]
    assert "Traceback" not in res.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def _corrupt(manifest: Path, file: str, edit) -> None:
    path = manifest.parent / file
    table = pd.read_csv(path, dtype=str)
    edit(table)
    table.to_csv(path, index=False)


BAD_INPUTS = {
    "missing file": (lambda m: (m.parent / "w1c1_0.csv").unlink(), ["w1c1_0.csv", "file not found"]),
    "unreadable file": (lambda m: (m.parent / "w1c1_0.csv").write_bytes(b"\xff\xfe\x00\x81" * 10),
                        ["w1c1_0.csv", "cannot read"]),
    "missing column": (lambda m: _corrupt(m, "w2c0_1.csv", lambda t: t.drop(columns=["y"], inplace=True)),
                       ["w2c0_1.csv", "'y'", "missing column"]),
    "non-numeric": (lambda m: _corrupt(m, "w2c0_1.csv", lambda t: t.__setitem__("z", "abc")),
                    ["w2c0_1.csv:2", "'z'", "non-numeric"]),
    "unknown label": (lambda m: _corrupt(m, "manifest.csv", lambda t: t.loc.__setitem__((4, "weight"), "W3")),
                      ["manifest.csv:6", "'weight'", "W3"]),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_files_give_one_line_errors(tmp_path, manifest, case, compose_cfg, stage_error):
    corrupt, needles = BAD_INPUTS[case]
    corrupt(manifest)
    line = stage_error(*SMALL, f"data.manifest={manifest}", "data.on_bad_trial=error")
    assert all(n in line for n in needles), line
    assert not _leftovers(tmp_path)
    # data.on_bad_trial=drop (the default for real data): a bad trial file is a counted drop, a bad
    # manifest row (an unknown label) stays an error
    from kinegen.data.prepare import prepare_dataset

    cfg = compose_cfg(*SMALL, f"data.manifest={manifest}")
    if case == "unknown label":
        with pytest.raises(KinegenError, match="W3"):
            prepare_dataset(cfg.data)
    else:
        info = prepare_dataset(cfg.data).info
        assert info["n_dropped"] == 1 and needles[0] in info["dropped"][0]["reason"]


def test_a_bad_file_fails_the_real_entry_point_in_one_line(tmp_path, manifest):
    (manifest.parent / "w1c1_0.csv").unlink()
    res = run_cli(*SMALL, f"data.manifest={manifest}", "data.on_bad_trial=error", root=tmp_path)
    _one_line_error(res, "w1c1_0.csv", "file not found")


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_nan_beyond_gap_limit_and_non_increasing_time(tmp_path, manifest, stage_error):
    def nan_gap(t):
        t.loc[40:80, ["x", "y", "z"]] = ""
    _corrupt(manifest, "w1c0_2.csv", nan_gap)
    line = stage_error(*SMALL, f"data.manifest={manifest}", "data.on_bad_trial=error")
    assert "w1c0_2.csv" in line and "gap-fill limit" in line
    # with on_bad_trial=drop the trial is counted and reported, the run goes on
    res = run_cli(*SMALL, "stage=prepare", f"data.manifest={manifest}", "data.on_bad_trial=drop", root=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    data = ProfileSet.load(tmp_path / "outputs" / "data" / "manifest" / "processed.npz")
    assert data.info["n_dropped"] == 1 and "w1c0_2.csv" in data.info["dropped"][0]["reason"]
    assert "dropped 1 trials" in res.stderr + res.stdout


def test_time_not_increasing(tmp_path, manifest, stage_error):
    _corrupt(manifest, "w2c1_0.csv", lambda t: t.loc.__setitem__((10, "time"), "0.0"))
    line = stage_error(*SMALL, f"data.manifest={manifest}", "data.on_bad_trial=error")
    assert "w2c1_0.csv" in line and "time not increasing" in line and "file line 12" in line


def test_too_few_trials_and_too_short_trials(tmp_path, manifest, stage_error):
    line = stage_error(*SMALL, f"data.manifest={manifest}", "data.min_trials=50")
    assert all(n in line for n in ("W1-NC", "only 3 trials", "data.min_trials")), line
    runs = _runs(tmp_path)
    assert all(r.info.status != "RUNNING" for r in runs)
    line = stage_error(*SMALL, f"data.manifest={manifest}", "data.on_bad_trial=error",
                        "data.preprocessing.min_length=500")
    assert "after segmentation" in line


def test_unknown_class_and_unwritable_outputs(tmp_path):
    res = run_cli("class=W3-X", root=tmp_path)
    _one_line_error(res, "class", "W3-X", "W1-NC")
    assert not (tmp_path / "outputs" / "data").exists()  # refused before any data is built
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "outputs").write_text("not a folder")
    res = run_cli("profile=smoke", root=tmp_path / "other")
    _one_line_error(res, "outputs", "not writable")


@pytest.mark.slow  # end to end: make test-all
def test_failure_during_training_marks_run_failed_and_leaves_no_outputs(tmp_path, manifest):
    # a step size that passes the checks before work but makes the losses blow up: it fails inside
    # the run, after MLflow has opened it, with what to change (not a model of empty samples)
    res = run_cli(*SMALL, f"data.manifest={manifest}", "model.lr=1e30", root=tmp_path)
    assert res.returncode != 0
    assert "training diverged; lower model.lr" in res.stderr and "Traceback" not in res.stderr, res.stderr[-2000:]
    (run,) = _runs(tmp_path)
    assert run.info.status == "FAILED"
    assert not _leftovers(tmp_path)


@pytest.mark.slow  # end to end: make test-all
def test_same_seed_same_config_gives_the_same_bytes(tmp_path, manifest):
    outs = []
    for name in ("a", "b"):
        root = tmp_path / name
        root.mkdir()
        res = run_cli(*SMALL, f"data.manifest={manifest}", "logger=none", "class=W1-C", root=root)
        assert res.returncode == 0, res.stderr[-2000:]
        outs.append((root / "outputs" / "train" / "smoke" / "timegan" / "W1-C" / "seed0" / "synthetic.npz").read_bytes())
    assert outs[0] == outs[1]
    res = run_cli(*SMALL, f"data.manifest={manifest}", "logger=none", "class=W1-C", "seed=1", root=tmp_path / "a")
    assert res.returncode == 0
    other = (tmp_path / "a" / "outputs" / "train" / "smoke" / "timegan" / "W1-C" / "seed1" / "synthetic.npz").read_bytes()
    assert other != outs[0]


@pytest.mark.slow  # end to end: make test-all
def test_a_failed_job_is_marked_failed_and_the_sweep_goes_on(tmp_path, manifest):
    res = run_cli("-m", "model.lr=1e30,0.001", *SMALL, f"data.manifest={manifest}", root=tmp_path)
    assert res.returncode != 0
    runs = _runs(tmp_path)
    children = {r.data.params.get("model.lr"): r.info.status for r in runs if "mlflow.parentRunId" in r.data.tags}
    assert children == {"1e+30": "FAILED", "0.001": "FINISHED"}
    (parent,) = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    assert parent.info.status == "FAILED"
    assert (tmp_path / "outputs" / "train" / "smoke" / "timegan" / "W1-NC" / "seed0" / "synthetic.npz").is_file()


@pytest.mark.slow  # end to end: make test-all
def test_a_sweep_with_a_failed_job_ends_with_a_summary_not_a_traceback(tmp_path, manifest):
    res = run_cli("-m", "class=W2-C", *SMALL, "data.min_trials=2,50", f"data.manifest={manifest}", "logger=none",
                  root=tmp_path)
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr[-3000:]
    summary = res.stderr[res.stderr.index("1 of 2 jobs failed:"):]
    assert "#1" in summary and "data.min_trials=50" in summary and "only 3 trials" in summary
    assert (tmp_path / "outputs" / "train" / "smoke" / "timegan" / "W2-C" / "seed0" / "synthetic.npz").is_file()


@pytest.mark.slow  # end to end: make test-all
def test_rerunning_a_finished_sweep_skips_its_jobs_and_keeps_the_run_tree(tmp_path, manifest):
    args = ["-m", "class=W1-NC,W2-C", *SMALL, f"data.manifest={manifest}"]
    assert run_cli(*args, root=tmp_path).returncode == 0
    out = tmp_path / "outputs" / "train" / "smoke" / "timegan" / "W2-C" / "seed0" / "synthetic.npz"
    before = out.stat().st_mtime_ns
    res = run_cli(*args, root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "already trained with this config" in res.stdout + res.stderr
    assert out.stat().st_mtime_ns == before  # nothing retrained
    runs = _runs(tmp_path)
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    skipped = [r for r in runs if r.data.tags.get("kinegen.skipped")]
    assert len(parents) == 2 and len(skipped) == 2 and all(r.info.status == "FINISHED" for r in runs)
    assert {r.data.tags["mlflow.parentRunId"] for r in skipped} == {parents[0].info.run_id} or \
        {r.data.tags["mlflow.parentRunId"] for r in skipped} == {parents[1].info.run_id}
    res = run_cli(*SMALL, f"data.manifest={manifest}", "class=W2-C", "force=true", root=tmp_path)
    assert res.returncode == 0 and out.stat().st_mtime_ns != before


@pytest.mark.parametrize("overrides, field, allowed", [
    (["seed=abc"], "seed", "an integer >= 0"),
    (["threads=0"], "threads", "an integer >= 1 or null"),
    (["generator=flow", "generator.model.grid=30"], "generator.model.grid", "a multiple of 4"),
    (["generator=flow", "generator.model.guidance=-5"], "generator.model.guidance", "a number >= 0"),
    (["generator=promp", "generator.model.n_basis=0"], "generator.model.n_basis", "an integer >= 1"),
    (["model.cell=rnn"], "model.cell", "gru | lstm"),
    (["evaluation.classifier.folds=1"], "evaluation.classifier.folds", "an integer >= 2"),
    (["stage=sample", "class=W2-C", "sample.n=0"], "sample.n", "an integer >= 1"),
])
def test_every_option_is_checked_before_work_starts(tmp_path, manifest, stage_error, overrides, field, allowed):
    line = stage_error(*SMALL, f"data.manifest={manifest}", "logger=none", *overrides)
    assert f"field '{field}'" in line and allowed in line, line
    assert not (tmp_path / "outputs" / "train").exists()  # nothing trained
