import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from kinegen.data.readers import LastricoReader, ManifestReader
from kinegen.data.trial import Rejected
from kinegen.errors import KinegenError
from tests.conftest import STUDY, min_jerk_positions, write_manifest_dataset


def write_lastrico(root: Path, sheet_format: str = "csv", hide_marker_rows: slice | None = None) -> Path:
    """Two participants, two trials each, 15 markers, hand markers 1-3 offset around the hand."""
    offsets = np.array([[10, 0, 0], [-10, 0, 0], [0, 20, 0]] + [[0, 0, 50]] * 12, dtype=float)
    for p in ("P01", "P02"):
        folder = root / p
        folder.mkdir(parents=True)
        rows = []
        for k, (w, c) in enumerate([(1, 0), (2, 1)]):
            t, hand = min_jerk_positions(1.5 + k)
            cols = {"ID": np.arange(len(t)), "timestamp_yarp": 1.7e9 + t}
            for m in range(15):
                xyz = hand + offsets[m]
                vis = np.zeros(len(t), dtype=int)
                if hide_marker_rows is not None and m < 3:
                    vis[hide_marker_rows] = 1
                    xyz[hide_marker_rows] = 0.0
                for a, axis in enumerate("xyz"):
                    cols[f"mkr{m + 1}_{axis}"] = xyz[:, a]
                cols[f"mkr{m + 1}_visibility"] = vis
            pd.DataFrame(cols).to_csv(folder / f"trial_{k + 1:03d}.csv", index=False)
            rows.append({"trial": f"trial_{k + 1:03d}", "weight": w, "carefulness": c, "direction": k % 2})
        sheet = pd.DataFrame(rows)
        if sheet_format == "xlsx":
            sheet.to_excel(folder / "trials.xlsx", index=False)
        else:
            sheet.to_csv(folder / "trials.csv", index=False)
    return root


@pytest.mark.parametrize("sheet_format", ["csv", "xlsx"])
def test_lastrico_layout_reads_hand_point_and_labels(tmp_path, sheet_format):
    trials = list(LastricoReader(str(write_lastrico(tmp_path, sheet_format)), scheme=STUDY))
    assert len(trials) == 4
    first = trials[0]
    assert (first.subject, first.levels, first.direction) == ("P01", {"weight": 1, "careful": False}, "to_shelf")
    assert STUDY.class_name(trials[1].levels) == "W2-C" and trials[1].direction == "to_scale"
    t, hand = min_jerk_positions(1.5)
    # mean of markers 1-3 = hand + mean offset (0, 20/3, 0), in metres
    np.testing.assert_allclose(first.values, (hand + [0, 20 / 3, 0]) / 1000, atol=1e-6)
    np.testing.assert_allclose(first.time - first.time[0], t, atol=1e-6)


def test_lastrico_hidden_hand_markers_become_missing(tmp_path):
    trials = list(LastricoReader(str(write_lastrico(tmp_path, hide_marker_rows=slice(30, 33))), scheme=STUDY))
    assert np.isnan(trials[0].values[30:33]).all() and not np.isnan(trials[0].values[:30]).any()


def test_lastrico_missing_column_names_file_and_field(tmp_path):
    write_lastrico(tmp_path)
    path = tmp_path / "P01" / "trial_001.csv"
    pd.read_csv(path).drop(columns=["mkr2_y"]).to_csv(path, index=False)
    items = list(LastricoReader(str(tmp_path), scheme=STUDY))
    (bad,) = [t for t in items if isinstance(t, Rejected)]  # the trial sheet's other trials still come
    assert len(items) == 4 and bad.trial_id == "P01/trial_001" and bad.error.reason == "layout"
    assert re.search(r"trial_001.csv field 'mkr2_y': missing column", str(bad.error))


def test_lastrico_unknown_label_names_row(tmp_path):
    write_lastrico(tmp_path)
    sheet = tmp_path / "P02" / "trials.csv"
    table = pd.read_csv(sheet, dtype=str)
    table.loc[1, "carefulness"] = "maybe"
    table.to_csv(sheet, index=False)
    with pytest.raises(KinegenError, match=r"trials.csv:3 field 'carefulness': unknown carefulness label 'maybe'"):
        list(LastricoReader(str(tmp_path), scheme=STUDY))


def test_manifest_with_header_positions_in_mm(tmp_path):
    trials = list(ManifestReader(str(write_manifest_dataset(tmp_path)), scheme=STUDY))
    assert len(trials) == 12 and {STUDY.class_name(t.levels) for t in trials} == {"W1-NC", "W2-NC", "W1-C", "W2-C"}
    assert trials[0].values[:, 2].mean() == pytest.approx(0.8, abs=1e-3)  # 800 mm -> m


def test_manifest_without_header_by_column_index(tmp_path):
    manifest = write_manifest_dataset(tmp_path, header=False)
    trials = list(ManifestReader(str(manifest), header=False, time=0, position=[1, 2, 3], units="mm", scheme=STUDY))
    assert len(trials) == 12 and trials[0].values.shape[1] == 3


def test_manifest_velocity_columns(tmp_path):
    t = np.arange(0, 2, 0.01)
    pd.DataFrame({"t_ms": t * 1000, "vx": np.sin(np.pi * t / 2), "vy": 0 * t, "vz": 0 * t}).to_csv(
        tmp_path / "v.csv", index=False)
    pd.DataFrame([{"path": "v.csv", "subject": "S", "weight": "heavy", "carefulness": "C", "note": "x"}]).to_csv(
        tmp_path / "m.csv", index=False)
    (trial,) = ManifestReader(str(tmp_path / "m.csv"), time="t_ms", time_units="ms", position=None,
                              velocity=["vx", "vy", "vz"], units="m", scheme=STUDY)
    assert trial.kind == "velocity" and STUDY.class_name(trial.levels) == "W2-C" and trial.extra == {"note": "x"}
    assert trial.time[-1] == pytest.approx(1.99)


def test_manifest_non_numeric_and_missing_file(tmp_path):
    manifest = write_manifest_dataset(tmp_path)
    path = tmp_path / "w1c0_1.csv"
    table = pd.read_csv(path)
    table["x"] = table["x"].astype(object)
    table.loc[7, "x"] = "oops"
    table.to_csv(path, index=False)
    (bad,) = [t for t in ManifestReader(str(manifest), scheme=STUDY) if isinstance(t, Rejected)]
    assert bad.error.reason == "non-numeric value"
    assert re.search(r"w1c0_1.csv:9 field 'x': non-numeric value 'oops'", str(bad.error))
    path.unlink()
    (bad,) = [t for t in ManifestReader(str(manifest), scheme=STUDY) if isinstance(t, Rejected)]
    assert bad.error.reason == "missing file" and re.search(r"w1c0_1.csv: file not found", str(bad.error))
