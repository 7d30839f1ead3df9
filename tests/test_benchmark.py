"""The cross-dataset benchmark on tiny subsets of the embedded real sets: train, score, one board.

reach_size: trials 01-03 of each person and size (69 files, 8 people); handovers: five trials per
pair (60 trials, 12 pairs). The closed-form baselines train in seconds; the board must show both
datasets, each generator beside the dataset's floor, TRTR − TSTR where the scheme has a task, and
one MLflow run per dataset × generator.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest
from mlflow.tracking import MlflowClient

from kinegen.evaluation.battery import MODES
from kinegen.evaluation.benchmark import best_generator
from tests.conftest import ROOT

GENERATORS = ("minjerk", "promp")
SMALL = ["profile=smoke", "evaluation.two_sample.folds=2", "benchmark.robot=false",
         f"benchmark.generators=[{','.join(GENERATORS)}]", "evaluation.people_folds=3"]


def _run(compose_cfg, *overrides):
    from kinegen.stages.dispatch import run_stage

    return run_stage(compose_cfg(*overrides))


def subsets(tmp_path) -> dict[str, list[str]]:
    hand = pd.read_csv(ROOT / "data/public/handovers/manifest.csv").groupby("pair").head(5).copy()
    hand["path"] = [str(ROOT / "data/public/handovers" / p) for p in hand["path"]]
    hand.to_csv(tmp_path / "handovers.csv", index=False)
    return {"reach_size": ["data=reach_size", f"data.reader.root={ROOT}/data/public/reach_size/trials",
                           "data.reader.files='P*/*_0[1-3].csv'"],
            "handovers": ["data=handovers", f"data.reader.manifest={tmp_path / 'handovers.csv'}"]}


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_the_benchmark_scores_every_dataset_on_one_board(tmp_path, compose_cfg, stage_error):
    data = subsets(tmp_path)
    for name, overrides in data.items():
        for g in GENERATORS:
            _run(compose_cfg, *overrides, *SMALL, "logger=none", f"generator={g}")
        if name == "handovers":  # promp cross-fitted over the people folds, minjerk on the held-out split only
            fitted = _run(compose_cfg, *overrides, *SMALL, "logger=none", "generator=promp", "stage=crossfit")
            assert len(fitted["people"]) == 3 and set(fitted["fit_s"]) == {"1", "2"}
        entry = _run(compose_cfg, *overrides, *SMALL, "stage=benchmark")
        assert set(entry["rows"]) == {"floor", *GENERATORS} and entry["best"] in GENERATORS
    board = json.loads((tmp_path / "outputs/benchmark/metrics.json").read_text())["datasets"]
    assert list(board) == ["handovers", "reach_size"]  # conf's benchmark.datasets order
    reach, hand = board["reach_size"], board["handovers"]
    assert reach["speed_unit"] == "px/s" and hand["speed_unit"] == "m/s"
    assert len(reach["held_subjects"]) >= 2 and set(reach["held_subjects"]) <= {f"P{k}" for k in range(1, 9)}
    n_dropped = lambda d: sum(sum(s["dropped"].values()) for s in d["summary"].values())
    files = len(list((ROOT / "data/public/reach_size/trials").glob("P*/*_0[1-3].csv")))  # 69: 3 excluded by the authors
    assert reach["n_train"] + reach["n_test"] + n_dropped(reach) == files
    assert hand["n_train"] + hand["n_test"] + n_dropped(hand) == 60
    for entry in (reach, hand):
        floor = entry["rows"]["floor"]["auc_shape"]
        assert 0.0 <= floor <= 1.0
        assert entry["best"] == best_generator(entry["battery"])
        assert set(entry["battery"]["generators"]) == set(GENERATORS) and entry["battery"]["modes"] == list(MODES)
        for g in GENERATORS:  # every test of the battery, both ways, on every class, with intervals
            for c, s in entry["battery"]["generators"][g]["scores"].items():
                for mode in MODES:
                    assert set(s[mode]) == set(entry["battery"]["tests"])
                    assert all(v["lo"] <= v["mean"] <= v["hi"] for v in s[mode].values())
    crossed = hand["battery"]
    assert crossed["generators"]["promp"]["folds"] == [0, 1, 2] and crossed["generators"]["minjerk"]["folds"] == [0]
    everyone = [p for f in crossed["people_folds"] for p in f]  # every pair held out once
    assert len(crossed["people_folds"]) == 3 and sorted(everyone) == sorted(f"P{k}" for k in range(1, 13))
    assert crossed["power"]["new_people"]["folds"] == 3
    assert reach["battery"]["generators"]["promp"]["folds"] == [0]  # not cross-fitted there
    assert all((tmp_path / "outputs/benchmark" / f).is_file() for d in (reach, hand) for f in d["forest"].values())
    assert "tstr_gap" in reach["rows"]["promp"] and reach["task"] == "3 classes"
    assert hand["task"] is None and hand["rows"]["promp"]["tstr_gap"] != hand["rows"]["promp"]["tstr_gap"]  # NaN
    page = (tmp_path / "outputs/benchmark/report.html").read_text()
    first = page.split("</table>")[0]  # the first screen: one compact table, generator x (dataset, way)
    assert "handovers (real): new people" in first and "reach_size (real): training people" in first
    assert first.count(" sd (") == 2 * 2 * len(GENERATORS)  # 2 datasets x 2 ways, one short cell each
    assert "1 of 3 people folds" in first and "power (a known" in first and "vs floor" not in first
    assert page.index("forest_new_people.png") < page.index("<ul>")  # the pictures before the sentences
    assert (tmp_path / "outputs/reach_size/data/reach_size/summary.md").is_file()  # each dataset's own outputs
    client = MlflowClient(tracking_uri=f"sqlite:///{tmp_path}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("kinegen").experiment_id],
                              "tags.`kinegen.stage` = 'benchmark'")
    assert sorted(r.info.run_name for r in runs) == sorted(f"benchmark-{d}-{g}" for d in data for g in GENERATORS)
    assert all("benchmark.auc_shape" in r.data.metrics and "floor.auc_shape" in r.data.metrics for r in runs)
    assert all("battery.new_people.worst_excess" in r.data.metrics and "battery.fitted.native" in r.data.metrics
               for r in runs)
    second = _run(compose_cfg, *data["handovers"], *SMALL, "logger=none", "stage=independent",
                  f"independent.generators=[{','.join(GENERATORS)}]", "independent.trial_tests=false")["battery"]
    # the new-people way again with other learners (the trial-level tests: tests/test_independent.py)
    assert second["tests"].keys() == {"forest_dct", "forest_native"} and second["modes"] == ["new_people"]
    assert second["generators"]["promp"]["folds"] == [0, 1, 2] and second["generators"]["minjerk"]["folds"] == [0]
    assert second["people_folds"] == crossed["people_folds"]
    written = (tmp_path / "outputs/handovers/independent/smoke/seed0.md").read_text()
    assert "forest_dct" in written and "promp: new people:" in written and "Power against new people" in written
    # the board rebuilt with the second test's column beside handovers' ways; left off once the sets differ
    head = "handovers (real): new people, second test (forest_dct, forest_native"
    first = (tmp_path / "outputs/benchmark/report.html").read_text().split("</table>")[0]
    assert head in first and first.count(" sd (") == (2 * 2 + 1) * len(GENERATORS)
    stored_file = tmp_path / "outputs/handovers/independent/smoke/seed0.json"
    stored = json.loads(stored_file.read_text())
    stored_file.write_text(json.dumps({**stored, "sets": {**stored["sets"], "promp": "retrained since"}}))
    from kinegen.stages.benchmark import rebuild_board

    rebuild_board(compose_cfg(*data["handovers"], *SMALL, "stage=benchmark"))
    assert head not in (tmp_path / "outputs/benchmark/report.html").read_text()
    other_folds = [o for o in SMALL if not o.startswith("evaluation.people_folds")] + ["evaluation.people_folds=4"]
    line = stage_error(*data["handovers"], *other_folds, "logger=none", "stage=benchmark")  # before any work
    assert "crossfit.json" in line and "people" in line and "stage=crossfit generator=promp" in line


def test_the_benchmark_names_what_to_train_first(tmp_path, stage_error):
    line = stage_error(*subsets(tmp_path)["reach_size"], *SMALL, "logger=none", "stage=benchmark")
    assert "no synthetic set" in line and "generator=minjerk" in line


def test_the_replayed_generator_is_the_one_least_above_its_floor_in_the_worse_way():
    def gen(new: float, fitted: float) -> dict:
        return {"verdicts": {"new_people": {"worst_excess": new}, "fitted": {"worst_excess": fitted}}}

    battery = {"generators": {"a": gen(0.05, 0.40), "b": gen(0.20, 0.10), "c": gen(0.30, 0.30)}}
    assert best_generator(battery) == "b"  # a is best on new people but far off on the training people
    battery["generators"]["c"] = gen(0.20, 0.05)  # a tie on the worse way goes to the name
    assert best_generator(battery) == "b"
    battery["generators"]["c"] = gen(0.09, 0.01)
    assert best_generator(battery) == "c"
    battery["generators"]["c"]["verdicts"]["fitted"]["nearer"] = ["native (W1-C)"]  # its small margin is copying
    assert best_generator(battery) == "b"
    for g in "ab":
        battery["generators"][g]["verdicts"]["fitted"]["copies"] = ["W1-C"]
    assert best_generator(battery) == "c"  # all flagged: the smallest margin again
    assert best_generator({"generators": {}}) is None


@pytest.mark.slow  # the robot clip renders on iCub: make test-slow
def test_the_benchmark_replays_the_best_generator_on_icub(tmp_path, compose_cfg):
    overrides = subsets(tmp_path)["handovers"]
    for g in GENERATORS:
        _run(compose_cfg, *overrides, *SMALL, "logger=none", f"generator={g}")
    entry = _run(compose_cfg, *overrides, *[o for o in SMALL if o != "benchmark.robot=false"], "logger=none",
                 "stage=benchmark", "robot.render.width=160", "robot.render.height=120", "robot.render.fps=5")
    clip = entry["robot"]
    assert clip["generator"] == entry["best"] and clip["class"] == "all" and clip["duration_s"] > 0.3
    assert (tmp_path / "outputs/benchmark" / clip["video"]).stat().st_size > 1000
    assert clip["speed_rel_rmse"] < 0.2
    assert f"<video controls muted src='{clip['video']}'" in (tmp_path / "outputs/benchmark/report.html").read_text()


def test_benchmark_settings_do_not_change_what_a_training_run_depends_on(compose_cfg):
    from kinegen.stages.train import training_config

    plain = training_config(compose_cfg("generator=promp"))
    assert plain == training_config(compose_cfg("generator=promp", "benchmark.robot=false",
                                                "benchmark.generators=[promp]"))
    assert plain == training_config(compose_cfg("generator=promp", "ablation=grid", "generalise.n=10",
                                                "paths.ablation=elsewhere", "paths.benchmark=elsewhere"))
    assert plain != training_config(compose_cfg("generator=promp", "evaluation.holdout_seed=1"))  # the split does


def test_more_people_folds_than_people_is_refused_before_any_fit_with_what_to_set(tmp_path, stage_error):
    line = stage_error(*subsets(tmp_path)["handovers"], *[o for o in SMALL if "people_folds" not in o], "logger=none",
                       "stage=crossfit", "generator=promp", "evaluation.people_folds=50")
    assert "evaluation.people_folds" in line and "set evaluation.people_folds=" in line


def test_too_few_training_people_for_the_classifier_folds_is_refused_before_any_work(tmp_path, stage_error):
    line = stage_error(*subsets(tmp_path)["reach_size"], *SMALL,
                       "logger=none", "stage=evaluate", "evaluation.classifier.folds=7")
    assert "evaluation.classifier.folds" in line and "set evaluation.classifier.folds=" in line
    line = stage_error(*subsets(tmp_path)["reach_size"], *SMALL, "logger=none", "stage=evaluate", "model.lr=-1")
    assert "model.lr" in line


def test_people_folds_do_not_move_with_the_project_folder(tmp_path, compose_cfg):
    """The split's key hashes the data config, paths included; the people folds are drawn from the
    split's seed, so the same data in another folder gets the same folds."""
    from kinegen.data.split import load_parts

    folds = []
    for where in ("a", "b"):
        cfg = compose_cfg(*subsets(tmp_path)["handovers"], *SMALL, f"paths.root={tmp_path / where}")
        parts = load_parts(cfg.data, cfg.evaluation)
        folds.append(parts.people_folds(3))
    assert folds[0] == folds[1] and len(folds[0]) == 3


def test_the_battery_reads_the_trained_sets_topped_up_by_their_saved_model_for_disjoint_draws(tmp_path, caplog,
                                                                                              monkeypatch):
    """`synthetic_draws: disjoint`: the training-people way reads repeats x n rows (n: half a class's
    training trials, at most max_per_side), more than a trained set holds; the saved model draws the
    rest, the trained rows first; overlapping draws read the trained sets as they are, and a model
    that does not load leaves its sets as they are, with a warning naming it."""
    import numpy as np
    from omegaconf import OmegaConf

    from kinegen.errors import KinegenError
    from kinegen.stages.benchmark import battery_sets

    class Trained:
        def __init__(self, n):
            self.profiles = [np.full(5, -1.0) for _ in range(n)]

    class Model:
        def sample(self, n, condition, rng):
            return [np.full(5, float(i)) for i in range(n)]

    class Layout:
        def __init__(self, loads):
            self.loads, self.asked = loads, []

        def joint_dir(self, g):
            return tmp_path / g

        def load_generator(self, g, c):
            self.asked.append((g, c))
            if not self.loads:
                raise KinegenError(f"no model of {g} for {c}")
            return Model()

    class Training:
        def of_class(self, c):
            return [None] * {"A": 40, "B": 400}[c]

    scheme = OmegaConf.create({"classes": ["A", "B"], "name": "two"})
    cfg = OmegaConf.create({"seed": 0, "evaluation": {"battery": {"repeats": 5, "synthetic_draws": "disjoint",
                                                                  "max_per_side": 150}}})
    synthetic = {"g": {"A": Trained(40), "B": Trained(400)}}
    from kinegen.generators.base import Condition
    monkeypatch.setattr(Condition, "of_class", staticmethod(lambda scheme, c: c))  # the stub model reads none
    out = battery_sets(cfg, Layout(True), synthetic, Training(), scheme)
    assert [len(out["g"][c]) for c in "AB"] == [5 * 20, 5 * 150]
    assert all(p[0] == -1.0 for p in out["g"]["A"][:40]) and out["g"]["A"][40][0] == 0.0  # trained rows first
    plain = battery_sets(OmegaConf.merge(cfg, {"evaluation": {"battery": {"synthetic_draws": "overlapping"}}}),
                         Layout(True), synthetic, Training(), scheme)
    assert [len(plain["g"][c]) for c in "AB"] == [40, 400]
    with caplog.at_level("WARNING"):
        failed = battery_sets(cfg, Layout(False), synthetic, Training(), scheme)
    assert [len(failed["g"][c]) for c in "AB"] == [40, 400] and "g's saved model did not load" in caplog.text
