"""Worked examples beyond the study's 2 x 2, end to end through the stages in this process:
three ordered fill levels x a weight in grams (tasks generated from the scheme), and one
condition (fidelity only, said so in the report); `stage=sample` for values between levels."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from kinegen.data.profiles import ProfileSet
from tests.conftest import min_jerk_positions

FILLS = {"empty": 0, "half full": 1, "full": 2}


def write_fill_export(folder: Path, weights=(300, 900), per_class: int = 6, subjects: int = 6) -> Path:
    """A lab export labelled by fill level in words and by weight in grams ("300 g"); returns the manifest."""
    folder.mkdir(parents=True, exist_ok=True)
    rng, rows = np.random.default_rng(4), []
    for fill, rank in FILLS.items():
        for grams in weights:
            for k in range(per_class):
                duration = 1.2 * (1 + 0.45 * rank) * (1 + grams / 3000) + rng.normal(0, 0.05)
                t, xyz = min_jerk_positions(duration)
                name = f"{fill.replace(' ', '_')}_{grams}_{k}.csv"
                pd.DataFrame({"time": t, "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]}).to_csv(folder / name, index=False)
                rows.append({"path": name, "subject": f"P{k % subjects}", "fill": fill, "weight": f"{grams} g"})
    manifest = folder / "manifest.csv"
    pd.DataFrame(rows).to_csv(manifest, index=False)
    return manifest


def _run(compose_cfg, *overrides):
    from kinegen.stages.dispatch import run_stage

    return run_stage(compose_cfg(*overrides))


COMMON = ["profile=smoke", "data=manifest", "data.min_trials=2", "logger=none", "evaluation.holdout=none",
          "evaluation.classifier.folds_by=trial", "evaluation.two_sample.folds=2"]  # smoke: 2 classifier folds


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_one_condition_runs_prepare_train_evaluate_with_fidelity_only(tmp_path, compose_cfg):
    manifest = write_fill_export(tmp_path / "lab", weights=(300,))
    table = pd.read_csv(manifest).drop(columns=["fill", "weight"])  # one condition: no property column at all
    table.to_csv(manifest, index=False)
    common = [*COMMON, "scheme=none", f"data.manifest={manifest}"]
    _run(compose_cfg, *common, "stage=prepare")
    dataset = ProfileSet.load(tmp_path / "outputs" / "data" / "manifest" / "processed.npz")
    assert len(dataset) == 18 and set(dataset.meta["class_name"]) == {"all"}
    for generator in ("minjerk", "promp"):
        _run(compose_cfg, *common, f"generator={generator}")
    metrics = _run(compose_cfg, *common, "stage=evaluate")
    assert metrics["tasks"] == [] and set(metrics["generators"]) == {"minjerk", "promp"}
    assert all(m["discrimination"] is None for m in metrics["generators"].values())
    report = (tmp_path / "outputs" / "report" / "report.md").read_text()
    assert "no classification task" in report and "Table I" not in report
    assert "promp: fidelity per class" in report


@pytest.mark.slow  # every generator on a 3 x 2 scheme: make test-slow
def test_fill_levels_and_grams_run_every_generator_to_a_report_with_generated_tasks(tmp_path, compose_cfg):
    manifest = write_fill_export(tmp_path / "lab")
    common = [*COMMON, "scheme=fill3_grams", f"data.manifest={manifest}",
              "+data.properties.fill.map={half full: 1}"]
    _run(compose_cfg, *common, "stage=prepare")
    dataset = ProfileSet.load(tmp_path / "outputs" / "data" / "manifest" / "processed.npz")
    assert sorted(set(dataset.meta["class_name"])) == sorted(
        f"{f}-{g}g" for f in ("empty", "half", "full") for g in (300, 900))
    assert sorted(set(dataset.meta["weight_g"].tolist())) == [300.0, 900.0]
    for generator in ("timegan", "minjerk", "promp", "flow"):
        _run(compose_cfg, *common, f"generator={generator}", "generator.model.n_basis=3" if generator == "promp"
             else "generation.n=null")
    metrics = _run(compose_cfg, *common, "stage=evaluate")
    assert metrics["tasks"][:2] == ["all, full/half full/empty", "all, 900g/300g"] and metrics["tasks"][-1] == "6 classes"
    assert set(metrics["generators"]) == {"timegan", "minjerk", "promp", "flow"}
    tables = metrics["generators"]["promp"]["discrimination"]["tables"]
    assert "empty, 900g/300g" in tables and "300g, full/half full/empty" in tables
    assert {r["property"] for r in metrics["generators"]["flow"]["interpolation"]} == {"fill", "weight_g"}
    # the flow between the levels: a 600 g half-full glass, five profiles as CSV and npz
    _run(compose_cfg, *common, "stage=sample", "generator=flow", "sample.n=5",
         "sample.values={fill: 1, weight_g: 600}", "sample.name=half-600g")
    out = tmp_path / "outputs" / "samples" / "smoke" / "flow" / "seed0" / "half-600g"
    assert len(ProfileSet.load(out / "profiles.npz")) == 5
    assert json.loads((out / "request.json").read_text())["values"] == {"fill": 1, "weight_g": 600}
    assert pd.read_csv(out / "profiles.csv")["profile"].nunique() == 5


def test_sample_stage_gives_a_class_and_refuses_what_a_generator_cannot_take(tmp_path, compose_cfg, stage_error):
    manifest = write_fill_export(tmp_path / "lab", weights=(300,), per_class=6)
    common = [*COMMON, "scheme=fill3", f"data.manifest={manifest}", "+data.reader.columns.fill=fill",
              "+data.properties.fill.map={half full: half}"]
    _run(compose_cfg, *common, "generator=promp", "generator.model.n_basis=3", "class=full")
    _run(compose_cfg, *common, "stage=sample", "generator=promp", "class=full", "sample.n=4")
    out = tmp_path / "outputs" / "samples" / "smoke" / "promp" / "seed0" / "full"
    assert len(ProfileSet.load(out / "profiles.npz")) == 4
    line = stage_error(*common, "stage=sample", "generator=promp", "sample.values={fill: 1.5}")
    assert "sample.values" in line and "promp" in line
    line = stage_error(*common, "stage=sample", "generator=promp", "class=full", "sample.duration_s=2")
    assert "field 'sample.duration_s'" in line and "cannot be given one" in line
    line = stage_error(*common, "stage=sample", "generator=promp", "class=huge")
    assert "field 'class'" in line and "huge" in line and "empty, half, full" in line


def test_a_property_column_the_manifest_lacks_and_a_weight_outside_the_range_are_located(tmp_path, stage_error):
    manifest = write_fill_export(tmp_path / "lab", weights=(300,), per_class=2)
    line = stage_error(*COMMON, "stage=prepare", "scheme=size3", f"data.manifest={manifest}")
    assert "manifest.csv" in line and "size" in line, line
    table = pd.read_csv(manifest)
    table.loc[3, "weight"] = "5000 g"
    table.to_csv(manifest, index=False)
    line = stage_error(*COMMON, "stage=prepare", "scheme=fill3_grams", f"data.manifest={manifest}")
    assert "manifest.csv:5 field 'weight'" in line and "outside the scheme's range [50, 2000] g" in line, line


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_a_synthetic_set_trained_on_another_split_is_refused_by_name(tmp_path, compose_cfg, stage_error):
    """Trained with holdout=none (it saw every person), evaluated against held-out people: not a test."""
    manifest = write_fill_export(tmp_path / "lab", weights=(300,))
    common = [*COMMON, "scheme=fill3", "+data.properties.fill.map={half full: 1}", f"data.manifest={manifest}"]
    _run(compose_cfg, *common, "generator=minjerk")
    held_out = [o for o in common if o != "evaluation.holdout=none"]
    line = stage_error(*held_out, "stage=evaluate")
    assert "minjerk" in line and "summary.json" in line and "holdout: trained on 'none', now 'subject'" in line
    assert "force=true" in line and "evaluation.stale=warn" in line
    metrics = _run(compose_cfg, *held_out, "stage=evaluate", "evaluation.stale=warn")  # scored, with a warning
    assert set(metrics["generators"]) == {"minjerk"}
