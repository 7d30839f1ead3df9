"""The whole study on the smoke profile: four classes trained, then one report with everything."""

import json
import re

import pytest

from mlflow.tracking import MlflowClient

from tests import browser
from tests.conftest import run_cli, write_manifest_dataset

TABLES = ["Dataset: 48 trials kept, 0 dropped", "Details: each generator", "timegan: Table I, TSTR", "timegan: Table II, TRTS", "timegan: TRTR", "timegan: all-classes task (4 classes) accuracy",
          "timegan: fidelity per class", "timegan: features, held-out real vs synthetic", "timegan: TimeGAN post-hoc scores"]
FIGURES = ["timegan_mean_profiles.png", "timegan_durations.png", "timegan_embeddings.png", "timegan_tsne_all.png",
           "timegan_confusion.png", "timegan_features.png", "battery_new_people.png", "battery_fitted.png"]


def _table(md: str, title_start: str) -> list[list[str]]:
    """Rows of the markdown table whose heading starts with title_start (header and rule dropped)."""
    block = md.split(f"## {title_start}", 1)[1].split("\n\n", 2)[1]
    return [[c.strip() for c in line.strip("|").split("|")] for line in block.splitlines()[2:]]


@pytest.fixture(scope="module")
def smoke_study(tmp_path_factory):
    """Four classes trained, one replay, the legibility loop and the report: once for this module."""
    tmp_path = tmp_path_factory.mktemp("study")
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=12)
    # progress bars on, as in make run: the output is a log here (not a terminal)
    common = ["profile=smoke", "data=manifest", f"data.manifest={manifest}", "data.min_trials=2",
              "trainer.enable_progress_bar=true"]
    logs = []
    res = run_cli("-m", "class=W1-NC,W2-NC,W1-C,W2-C", *common, root=tmp_path)
    logs.append(res.stdout + res.stderr)
    assert res.returncode == 0, res.stderr[-3000:]
    res = run_cli("stage=replay", "class=W2-C", "robot.render.fps=5", "robot.render.width=160",
                  "robot.render.height=120", *common, root=tmp_path)
    logs.append(res.stdout + res.stderr)
    assert res.returncode == 0, res.stderr[-3000:]
    replay = tmp_path / "outputs" / "replay" / "smoke" / "timegan" / "seed0" / "W2-C"
    assert {p.name for p in replay.iterdir()} == {
        "trajectory_synthetic.csv", "trajectory_synthetic.npz", "trajectory_real.csv", "trajectory_real.npz",
        "replay.rrd", "replay.mp4", "keyframes.png", "speed.png", "summary.json"}
    summary = json.loads((replay / "summary.json").read_text())
    assert summary["synthetic"]["speed_rel_rmse"] < 0.05 and summary["real"]["speed_rel_rmse"] < 0.05
    res = run_cli("stage=legibility", "robot.legibility.per_class=3", *common, root=tmp_path)
    logs.append(res.stdout + res.stderr)
    assert res.returncode == 0, res.stderr[-3000:]
    legibility = json.loads((tmp_path / "outputs" / "legibility" / "smoke" / "timegan" / "seed0" /
                             "legibility.json").read_text())
    assert legibility["robot"]["n"] == 12 and len(legibility["robot"]["confusion"]) == 4
    assert legibility["synthetic_profiles_through_the_data_chain"]["n"] == 12
    res = run_cli("stage=evaluate", *common, root=tmp_path)
    logs.append(res.stdout + res.stderr)
    assert res.returncode == 0, res.stderr[-3000:]
    (tmp_path / "study.log").write_text("\n".join(logs))
    return tmp_path


@pytest.mark.slow  # end to end: make test-all
def test_the_study_logged_to_a_file_has_progress_lines_and_no_redraws(smoke_study):
    log = (smoke_study / "study.log").read_text()
    assert "\r" not in log and max(len(line) for line in log.splitlines()) < 400
    assert len(log.encode()) < 100_000, len(log.encode())
    assert "it/s" in log or "s/it" in log  # the training bars' ends are there


@pytest.mark.slow  # end to end: make test-all
def test_smoke_study_writes_a_complete_report(smoke_study):
    tmp_path = smoke_study
    report = tmp_path / "outputs" / "report"
    md, page = (report / "report.md").read_text(), (report / "report.html").read_text()
    for title in TABLES:
        assert title in md and title in page
    for fig in FIGURES:
        assert (report / fig).stat().st_size > 5_000
        assert f"]({fig})" in md
    assert "timegan: robot replay, iCub carries the glass" in md and "timegan: legibility, observer trained" in md
    assert "Legibility per generator" in md
    assert (report / "timegan_replay_W2-C_keyframes.png").stat().st_size > 5_000
    assert (report / "timegan_replay_W2-C_replay.mp4").is_file() and "<video" in page
    assert "src='timegan_replay_W2-C_replay.mp4'" in page and str(tmp_path) not in page  # relative, not absolute
    assert len(re.findall(r"src='data:image/png;base64,", page)) == len(FIGURES) + 3  # keyframes, speed, legibility
    assert "97.40 ± 1.08" in md  # the paper's numbers stand beside ours
    assert "Held-out test set: subjects" in md
    assert md.index("## Dataset:") < md.index("## Details")  # what the data was, before any score
    assert "Point estimates" not in md and "★ lowest" not in md  # one verdict: the battery's
    assert page.index("The battery against") < page.index("<table")  # the battery's pictures before the tables
    # the trained sets topped up from the saved models: every battery repeat read rows of its own
    assert "(each its own synthetic rows)" in md and "subsamples of one set" not in md
    metrics = json.loads((report / "metrics.json").read_text())
    assert list(metrics["leaderboard"]["rows"]) == ["floor", "timegan"]
    m = metrics["generators"]["timegan"]
    # 7 tasks (the six tables' and the four-class one) x TSTR, TRTS x the smoke profile's 2 folds
    assert m["discrimination"]["n_classifiers"] == 7 * 2 * 2 and m["discrimination"]["held_out"]
    assert set(m["discrimination"]["tables"]) == {
        "all, heavy/light", "all, careful/not careful", "heavy, careful/not careful",
        "light, careful/not careful", "careful, heavy/light", "not careful, heavy/light"}
    assert set(m["scores"]["discriminative"]) == {"W1-NC", "W2-NC", "W1-C", "W2-C"}
    # the "ours" cells are the numbers in metrics.json
    for row in _table(md, "timegan: Table I, TSTR"):
        cell = m["discrimination"]["tables"][row[0]]["TSTR"]["test"]
        assert row[2].startswith(f"{cell['acc'][0]:.2f} ± {cell['acc'][1]:.2f}")
        assert row[3] == f"{cell['majority'][0]:.2f} ± {cell['majority'][1]:.2f}"
        assert ("⚠" in row[2]) == cell["at_majority"]
    board = {r[0]: r[1:] for r in _table(md, "Details")}
    assert board["timegan"][0].split()[0] == f"{metrics['leaderboard']['rows']['timegan']['auc_shape']:.3f}"
    client = MlflowClient(tracking_uri=f"sqlite:///{tmp_path}/mlflow.db")
    exp = client.get_experiment_by_name("kinegen")
    (run,) = client.search_runs([exp.experiment_id], filter_string="tags.`kinegen.stage` = 'evaluate'")
    assert run.info.status == "FINISHED" and run.data.tags["kinegen.generator"] == "timegan"
    assert any(k.startswith("leaderboard.") for k in run.data.metrics)
    (parent,) = client.search_runs([exp.experiment_id], filter_string="tags.`kinegen.stage` = 'report'")
    assert run.data.tags["mlflow.parentRunId"] == parent.info.run_id
    assert {a.path for a in client.list_artifacts(parent.info.run_id, "report")} >= {"report/report.html",
                                                                                        "report/metrics.json"}
    for stage in ("replay", "legibility"):
        (run,) = client.search_runs([exp.experiment_id], filter_string=f"tags.`kinegen.stage` = '{stage}'")
        assert run.info.status == "FINISHED" and run.data.metrics


@pytest.mark.slow  # end to end: make test-all
def test_the_report_renders_in_a_browser_with_every_image_and_video_loaded(smoke_study, tmp_path):
    if browser.chromium() is None:
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium); the browser check needs it")
    report = smoke_study / "outputs" / "report" / "report.html"
    shot = browser.screenshot(report, tmp_path / "report.png")
    assert shot.stat().st_size > 20_000  # a rendered page, not a blank one
    media = browser.loaded_media(report)
    assert media["images"] >= len(FIGURES) and media["videos"] >= 1
    assert media["bad_images"] == [] and media["bad_videos"] == [], media
    assert all(w > 0 and h > 0 for w, h in media["video_sizes"])  # the MP4 decodes in the browser


def test_evaluate_without_synthetic_sets_says_what_to_run(tmp_path, stage_error):
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=12)
    line = stage_error("stage=evaluate", "profile=smoke", "data=manifest", f"data.manifest={manifest}",
                       "data.min_trials=2", "logger=none")
    assert "no synthetic set for class W1-NC" in line and "python run.py -m class=" in line
