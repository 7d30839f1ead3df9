"""Real recordings as they come: every malformed trial ends in a located error or a counted drop.

A property-based test writes random mixes of good trials and trials with one real-world defect,
plus a manifest, and runs the real reader and preprocessing chain in both `on_bad_trial` modes.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf import OmegaConf

from kinegen.data.prepare import build_profiles
from kinegen.data.preprocessing import fill_gaps, remove_jumps
from kinegen.data.trial import TrialRejected
from kinegen.errors import KinegenError
from tests.conftest import CONF, min_jerk_positions, run_cli, write_lab_export

# defect -> the drop category it must end in (None: repaired, the trial is kept)
DEFECTS = {
    "zero_bytes": "too few samples", "empty": "too few samples", "one_row": "too few samples", "three_rows": "too few samples",
    "all_nan": "no valid samples", "long_gap": "gap too long", "duplicate_time": "bad time",
    "restart_time": "bad time", "missing_file": "missing file", "duplicate_row": "duplicate manifest row",
    "non_numeric": "non-numeric value", "no_header": "layout", "missing_column": "layout",
    "frames_without_rate": "frame-index time", "swapped_for_good": "marker jumps", "ghost_marker": None,
    "bom": None, "whitespace": None, "comma_decimal": None, "extra_columns": None, "upper_case": None,
    "short_gap": None, "gap_at_limit": None, "marker_swap": None,
}
SAME_PROFILE = {"bom", "whitespace", "comma_decimal", "extra_columns", "upper_case"}  # format only


def trial_table(duration: float, seed: int) -> pd.DataFrame:
    t, xyz = min_jerk_positions(duration)
    xyz = xyz + np.random.default_rng(seed).normal(0, 0.2, xyz.shape)
    return pd.DataFrame({"time": t, "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]})


def write_trial(folder: Path, name: str, defect: str | None, table: pd.DataFrame) -> None:
    """One trial file with one defect (None: clean)."""
    path = folder / name
    t = table.copy()
    mid = len(t) // 2
    if defect == "missing_file":
        return
    if defect == "zero_bytes":
        path.write_bytes(b"")
        return
    if defect == "empty":
        t = t.iloc[:0]
    elif defect == "one_row":
        t = t.iloc[:1]
    elif defect == "three_rows":
        t = t.iloc[:3]
    elif defect == "all_nan":
        t[["x", "y", "z"]] = np.nan
    elif defect == "long_gap":
        t.loc[mid:mid + 49, ["x", "y", "z"]] = np.nan  # 0.5 s at 100 Hz
    elif defect == "short_gap":
        t.loc[mid:mid + 4, ["x", "y", "z"]] = np.nan
    elif defect == "gap_at_limit":
        t.loc[mid:mid + 19, ["x", "y", "z"]] = np.nan  # 20 samples = 0.200 s, the default limit
    elif defect == "duplicate_time":
        t.loc[mid, "time"] = t.loc[mid - 1, "time"]
    elif defect == "restart_time":
        t.loc[mid:, "time"] = t.loc[mid:, "time"] - t.loc[mid, "time"]
    elif defect == "non_numeric":
        t["x"] = t["x"].astype(object)
        t.loc[mid, "x"] = "n/a?"
    elif defect == "missing_column":
        t = t.drop(columns=["y"])
    elif defect == "frames_without_rate":
        t["time"] = np.arange(len(t))
    elif defect == "marker_swap":
        t.loc[mid:mid + 2, "x"] += 300.0  # 0.3 m away for 3 samples, then back
    elif defect == "ghost_marker":
        t.loc[1:, "x"] += 2000.0  # the first sample is a ghost 2 m from all the others
    elif defect == "swapped_for_good":
        t.loc[int(0.4 * len(t)):, "y"] += 400.0  # another marker from 40 % of the trial on
    elif defect == "extra_columns":
        t.insert(0, "frame", np.arange(len(t)))
        t["marker_quality"] = 1.0
    elif defect == "upper_case":
        t.columns = ["Time", "X", "Y", "Z"]
    if defect == "no_header":
        t.to_csv(path, index=False, header=False)
    elif defect == "bom":
        path.write_text("\ufeff" + t.to_csv(index=False), encoding="utf-8")
    elif defect == "whitespace":
        path.write_text("\n".join(["time , x , y , z "] + [" , ".join(f"{float(v)!r} " for v in row)
                                                           for row in t.to_numpy()]) + "\n")
    elif defect == "comma_decimal":
        path.write_text(t.to_csv(index=False, sep=";", decimal=","))
    else:
        t.to_csv(path, index=False)


def data_cfg(manifest: Path, on_bad_trial: str):
    pre = OmegaConf.load(CONF / "data" / "preprocessing" / "default.yaml")
    return OmegaConf.create({
        "name": "lab", "root": None, "on_bad_trial": on_bad_trial, "outlier_std": 3.0, "preprocessing": pre,
        "scheme": OmegaConf.load(CONF / "scheme" / "garello2021.yaml"),
        "reader": {"_target_": "kinegen.data.readers.ManifestReader", "manifest": str(manifest)}})


def write_set(folder: Path, defects: list[str | None], seed: int) -> tuple[Path, list[dict]]:
    """Trials (clean where the defect is None) and their manifest; a duplicate row repeats trial 0."""
    rows, plan = [], []
    for i, defect in enumerate(defects):
        name = f"trial_{i:02d}.csv"
        if defect == "duplicate_row":
            rows.append({**rows[0]})
            plan.append({"name": rows[0]["path"], "defect": defect, "line": len(rows) + 1})
            continue
        table = trial_table(1.2 + 0.1 * (i % 5), seed + i)
        write_trial(folder, name, defect, table)
        rows.append({"path": name, "subject": f"S{i % 3}", "weight": 1 + i % 2, "carefulness": i % 2})
        plan.append({"name": name, "defect": defect, "line": len(rows) + 1, "table": table})
    manifest = folder / "manifest.csv"
    pd.DataFrame(rows).to_csv(manifest, index=False)
    return manifest, plan


defect_lists = st.lists(st.sampled_from(sorted(DEFECTS)), min_size=1, max_size=5)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(defects=defect_lists, n_good=st.integers(2, 3), seed=st.integers(0, 10_000), data=st.data())
def test_malformed_trials_end_in_a_counted_drop_or_a_located_error(defects, n_good, seed, data):
    order = [None, *data.draw(st.permutations([None] * (n_good - 1) + defects))]  # a clean first row

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        manifest, plan = write_set(folder, list(order), seed)
        dataset = build_profiles(data_cfg(manifest, "drop"))
        dropped = {d["trial"]: d for d in dataset.info["dropped"]}
        kept = dict(zip(dataset.meta["trial_id"], dataset.profiles))
        clean = {}
        for item in plan:
            expected = DEFECTS.get(item["defect"]) if item["defect"] else None
            if item["defect"] == "duplicate_row":
                assert item["name"] in kept  # the first row is kept, the repeat dropped
                continue
            if expected is None:
                assert item["name"] in kept, (item["defect"], dropped.get(item["name"]))
            else:
                assert dropped[item["name"]]["category"] == expected, dropped.get(item["name"])
                assert item["name"] in dropped[item["name"]]["reason"] and item["name"] not in kept
        assert dataset.info["n_dropped"] == sum(DEFECTS[d] is not None for d in order if d)
        # the good and the format-only trials come through exactly as their clean files do
        reference = Path(tmp) / "clean"
        reference.mkdir()
        for item in plan:
            if item["defect"] is None or item["defect"] in SAME_PROFILE:
                write_trial(reference, item["name"], None, item["table"])
                clean[item["name"]] = item
        ref_manifest = reference / "manifest.csv"
        pd.DataFrame([{"path": n, "subject": "S", "weight": 1, "carefulness": 0} for n in clean]).to_csv(
            ref_manifest, index=False)
        ref = build_profiles(data_cfg(ref_manifest, "error"))
        for name, profile in zip(ref.meta["trial_id"], ref.profiles):
            np.testing.assert_allclose(kept[name], profile, rtol=1e-6, atol=1e-9)
        # error mode: the first bad trial stops the run with its file named, never a traceback
        first_bad = next((p for p in plan if p["defect"] and DEFECTS[p["defect"]]), None)
        if first_bad is None:
            build_profiles(data_cfg(manifest, "error"))
        else:
            with pytest.raises(KinegenError) as info:
                build_profiles(data_cfg(manifest, "error"))
            assert first_bad["name"] in str(info.value)
            if first_bad["defect"] == "non_numeric":  # the file's line and column
                assert f"{first_bad['name']}:{len(first_bad['table']) // 2 + 2} field 'x'" in str(info.value)
            if first_bad["defect"] == "duplicate_row":  # the manifest's line
                assert f"manifest.csv:{first_bad['line']} field 'path'" in str(info.value)


def test_gap_as_long_as_the_limit_is_filled_and_one_sample_longer_is_not():
    t = np.arange(200) / 120.0 + np.random.default_rng(1).normal(0, 1e-4, 200)  # 120 Hz with jitter
    x = np.column_stack([np.sin(t), np.cos(t), t])
    holed = x.copy()
    holed[50:62] = np.nan  # 12 samples = 0.100 s at 120 Hz
    filled, longest, _ = fill_gaps(t, holed, 0.1, method="cubic")
    assert longest == pytest.approx(0.1, abs=2e-3)
    np.testing.assert_allclose(filled, x, atol=1e-5)  # a cubic along a smooth curve: near exact (linear: ~1e-3)
    holed[62] = np.nan
    with pytest.raises(TrialRejected, match="13 samples") as info:
        fill_gaps(t, holed, 0.1, method="cubic")
    assert info.value.reason == "gap too long"


def test_cubic_fill_beats_linear_on_a_curved_path():
    t = np.arange(300) / 100.0
    x = np.column_stack([np.sin(2 * t), np.cos(2 * t), t ** 2])
    holed = x.copy()
    holed[100:115] = np.nan
    cubic, _, _ = fill_gaps(t, holed, 0.2, method="cubic")
    linear, _, _ = fill_gaps(t, holed, 0.2, method="linear")
    assert np.abs(cubic - x).max() < 0.2 * np.abs(linear - x).max()


def test_a_marker_swap_becomes_a_gap_and_the_rest_is_untouched():
    t = np.arange(100) / 100.0
    x = np.column_stack([0.5 * t, 0 * t, 0 * t + 0.8])
    swapped = x.copy()
    swapped[40:44, 1] += 0.3
    out, removed = remove_jumps(t, swapped, max_speed=5.0)
    assert removed == 4 and np.isnan(out[40:44]).all()
    np.testing.assert_array_equal(np.delete(out, range(40, 44), axis=0), np.delete(x, range(40, 44), axis=0))


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_a_messy_lab_export_is_prepared_with_every_drop_counted(tmp_path):
    manifest = write_lab_export(tmp_path / "lab")
    res = run_cli("stage=prepare", "data=manifest", f"data.manifest={manifest}", "data.reader.rate_hz=120",
                  "data.min_trials=2", "logger=none", root=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    folder = tmp_path / "outputs" / "data" / "manifest"
    summary = (folder / "summary.md").read_text()
    assert summary.startswith("# Dataset manifest: 13 trials kept, 4 dropped")
    for column in ("dropped: duplicate manifest row", "dropped: gap too long", "dropped: missing file",
                   "dropped: too few samples"):
        assert column in summary
    assert "Time columns read as frames: 5 trials, frame indices detected, read at 120 Hz" in summary
    trials = pd.read_csv(folder / "trials.csv")
    assert len(trials) == 17 and (trials["status"] == "dropped").sum() == 4
    assert trials.loc[trials["trial"].str.endswith("trial_05.csv") & (trials["status"] == "kept"),
                      "jump_samples"].item() == 4
    assert trials["longest_gap_s"].max() == pytest.approx(0.15, abs=1e-6)
    assert "13 trials kept" in res.stderr + res.stdout  # the summary is printed too
    # error mode: the first bad trial, located, in one line
    res = run_cli("stage=prepare", "data=manifest", f"data.manifest={manifest}", "data.reader.rate_hz=120",
                  "data.on_bad_trial=error", "logger=none", root=tmp_path)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (line,) = [l for l in res.stderr.splitlines() if l.startswith("error: ")]
    assert "trial_06.csv" in line and "gap of 60 samples (0.500 s)" in line


def test_labels_as_people_write_them_are_mapped_in_config_and_unknown_ones_located(tmp_path, compose_cfg):
    from kinegen.data.prepare import prepare_dataset

    manifest = write_lab_export(tmp_path / "lab")
    table = pd.read_csv(manifest)
    table["weight"] = table["weight"].map({"light": "glass 167 g", "heavy": "glass 667 g"})
    table["carefulness"] = table["carefulness"].map({"not careful": "empty", "careful": "full of water"})
    table.to_csv(manifest, index=False)
    common = ["data=manifest", f"data.manifest={manifest}", "data.reader.rate_hz=120", "data.min_trials=2"]
    with pytest.raises(KinegenError, match=r"manifest.csv:2 field 'weight': unknown weight label 'glass 167 g'.*"
                                           r"data.properties.weight.map"):
        prepare_dataset(compose_cfg(*common).data)
    cfg = compose_cfg(*common)  # maps with spaces in their keys live in a config file; set them here
    OmegaConf.update(cfg, "data.properties", {"weight": {"map": {"glass 167 g": 1, "Glass 667 g": 2}},
                                              "careful": {"map": {"empty": 0, "full of water": "C"}}}, force_add=True)
    dataset = prepare_dataset(cfg.data)
    assert dict(dataset.info["counts"]) == {"W1-NC": 4, "W2-NC": 3, "W1-C": 2, "W2-C": 4}
