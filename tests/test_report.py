"""The whole study on the smoke profile: four classes trained, then one report with everything."""

import json
import re

from mlflow.tracking import MlflowClient

from tests.conftest import run_cli, write_manifest_dataset

TABLES = ["Table I: TSTR", "Table II: TRTS", "Baseline: TRTR", "4-class accuracy", "Features: real vs synthetic",
          "TimeGAN scores"]
FIGURES = ["mean_profiles.png", "embeddings.png", "tsne_all.png", "confusion.png", "features.png"]


def test_smoke_study_writes_a_complete_report(tmp_path):
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=12)
    common = ["profile=smoke", "data=manifest", f"data.manifest={manifest}", "data.min_trials=2"]
    res = run_cli("-m", "class=W1-NC,W2-NC,W1-C,W2-C", *common, root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    res = run_cli("stage=replay", "class=W2-C", "robot.render.fps=5", "robot.render.width=160",
                  "robot.render.height=120", *common, root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    replay = tmp_path / "outputs" / "replay" / "W2-C"
    assert {p.name for p in replay.iterdir()} == {
        "trajectory_synthetic.csv", "trajectory_synthetic.npz", "trajectory_real.csv", "trajectory_real.npz",
        "replay.rrd", "replay.mp4", "keyframes.png", "speed.png", "summary.json"}
    summary = json.loads((replay / "summary.json").read_text())
    assert summary["synthetic"]["speed_rel_rmse"] < 0.05 and summary["real"]["speed_rel_rmse"] < 0.05
    res = run_cli("stage=legibility", "robot.legibility.per_class=3", *common, root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    legibility = json.loads((tmp_path / "outputs" / "legibility" / "legibility.json").read_text())
    assert legibility["robot"]["n"] == 12 and len(legibility["robot"]["confusion"]) == 4
    assert legibility["synthetic_profiles_through_the_data_chain"]["n"] == 12
    res = run_cli("stage=evaluate", *common, root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    report = tmp_path / "outputs" / "report"
    md, page = (report / "report.md").read_text(), (report / "report.html").read_text()
    for title in TABLES:
        assert title in md and title in page
    for fig in FIGURES:
        assert (report / fig).stat().st_size > 5_000
        assert f"]({fig})" in md
    assert "Robot replay: iCub carries the glass" in md and "Legibility: observer trained on real" in md
    assert (report / "replay_W2-C_keyframes.png").stat().st_size > 5_000
    assert len(re.findall(r"src='data:image/png;base64,", page)) == len(FIGURES) + 3  # keyframes, speed, legibility
    assert "97.40 ± 1.08" in md  # the paper's numbers stand beside ours
    metrics = json.loads((report / "metrics.json").read_text())
    assert metrics["discrimination"]["n_classifiers"] == 70
    assert set(metrics["discrimination"]["tables"]) == {
        "all, heavy/light", "all, careful/not careful", "heavy, careful/not careful",
        "light, careful/not careful", "careful, heavy/light", "not careful, heavy/light"}
    assert set(metrics["scores"]["discriminative"]) == {"W1-NC", "W2-NC", "W1-C", "W2-C"}
    client = MlflowClient(tracking_uri=f"sqlite:///{tmp_path}/mlflow.db")
    exp = client.get_experiment_by_name("kinegen")
    (run,) = client.search_runs([exp.experiment_id], filter_string="tags.`kinegen.stage` = 'evaluate'")
    assert run.info.status == "FINISHED" and any(k.startswith("discrimination.tables") for k in run.data.metrics)
    assert {a.path for a in client.list_artifacts(run.info.run_id, "report")} >= {"report/report.html",
                                                                                     "report/metrics.json"}
    for stage in ("replay", "legibility"):
        (run,) = client.search_runs([exp.experiment_id], filter_string=f"tags.`kinegen.stage` = '{stage}'")
        assert run.info.status == "FINISHED" and run.data.metrics


def test_evaluate_without_synthetic_sets_says_what_to_run(tmp_path):
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=12)
    res = run_cli("stage=evaluate", "profile=smoke", "data=manifest", f"data.manifest={manifest}",
                  "data.min_trials=2", "logger=none", root=tmp_path)
    assert res.returncode == 2
    assert "no synthetic set for class W1-NC" in res.stderr and "python run.py -m class=" in res.stderr
