"""What real exports need from the readers, each on a small fixture: labels in file names, pixels,
a detector's confidence and missing code, irregular time stamps, a held tail, event windows, and
the main movement of a recording that holds several."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from kinegen.data.prepare import build_profiles
from kinegen.data.preprocessing import Preprocessing
from kinegen.data.readers import FolderReader, ManifestReader
from kinegen.data.trial import Rejected, Trial, TrialRejected
from kinegen.errors import KinegenError
from tests.conftest import ROOT, shipped_scheme

SIZE = shipped_scheme("size3")
NONE = shipped_scheme("none")
RATE = 60.0


def bell(t: np.ndarray, start: float, duration: float, distance: float) -> np.ndarray:
    """Minimum-jerk displacement of one movement starting at `start` (0 before, distance after)."""
    tau = np.clip((t - start) / duration, 0, 1)
    return distance * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)


def reach_table(duration: float = 0.6, rest: float = 0.8, distance_px: float = 200.0, seed: int = 0,
                rate: float = RATE) -> pd.DataFrame:
    """A 2-D wrist track in pixels (Time, RWrist.x, RWrist.y, RWrist.prob) with jittered time stamps."""
    rng = np.random.default_rng(seed)
    n = int((2 * rest + duration) * rate)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.8, 1.2, n - 1) / rate])
    x = 100 + bell(t, rest, duration, distance_px)
    return pd.DataFrame({"Time": np.round(t, 4), "RWrist.x": x, "RWrist.y": 50 + 0.2 * x,
                         "RWrist.prob": np.full(n, 0.8)})


def write_reach_files(root: Path, names: list[str], **kw) -> Path:
    for i, name in enumerate(names):
        folder = root / name.split("_")[0]
        folder.mkdir(parents=True, exist_ok=True)
        reach_table(seed=i, **kw).to_csv(folder / f"{name}.csv", index=False)
    return root


def folder_reader(root: Path, **kw) -> FolderReader:
    settings = dict(root=str(root), files="*/*.csv", pattern="{subject}_{size}_{trial}", time="Time",
                    position=["RWrist.x", "RWrist.y"], units="px", confidence="RWrist.prob", missing_value=0,
                    scheme=SIZE)
    return FolderReader(**{**settings, **kw})


def px_trial(table: pd.DataFrame, **kw) -> Trial:
    return Trial("t", "P1", table["Time"].to_numpy(float),
                 table[["RWrist.x", "RWrist.y"]].to_numpy(float), source="t.csv", **kw)


PX = dict(max_gap_s=0.1, fs=60.0, max_speed=None, min_length=8)


# ---- labels from file names

def test_labels_come_from_the_file_name_pattern(tmp_path):
    root = write_reach_files(tmp_path, ["P1_S_01", "P1_L_02", "P2_M_01"])
    trials = list(folder_reader(root))
    got = {t.trial_id: (t.subject, t.levels["size"], t.extra["trial"]) for t in trials}
    assert got == {"P1/P1_S_01": ("P1", 0, "01"), "P1/P1_L_02": ("P1", 2, "02"), "P2/P2_M_01": ("P2", 1, "01")}


def test_a_file_name_the_pattern_does_not_match_is_a_located_error(tmp_path):
    root = write_reach_files(tmp_path, ["P1_S_01", "P1_X-02"])
    with pytest.raises(KinegenError) as err:
        list(folder_reader(root))
    text = str(err.value)
    assert "P1_X-02.csv" in text and "data.reader.pattern" in text and "does not match" in text


def test_an_unknown_label_in_a_file_name_names_the_file(tmp_path):
    root = write_reach_files(tmp_path, ["P1_S_01", "P1_XL_02"])
    with pytest.raises(KinegenError, match=r"P1_XL_02\.csv.*'XL'|P1_XL_02\.csv.*XL"):
        list(folder_reader(root))


def test_a_pattern_without_a_property_field_is_refused_before_any_file(tmp_path):
    root = write_reach_files(tmp_path, ["P1_S_01"])
    with pytest.raises(KinegenError, match=r"data.reader.pattern.*no field \{size\}"):
        list(folder_reader(root, pattern="{subject}_{trial}"))


# ---- pixels and their scale

def test_pixels_stay_pixels_unless_a_scale_to_metres_is_given(tmp_path):
    root = write_reach_files(tmp_path, ["P1_S_01"])
    pre = Preprocessing(**PX)
    (px,) = folder_reader(root)
    (metres,) = folder_reader(root, scale_m=0.002)
    assert folder_reader(root).speed_unit == "px/s" and folder_reader(root, scale_m=0.002).speed_unit == "m/s"
    a, b = pre.velocity_profile(px), pre.velocity_profile(metres)
    np.testing.assert_allclose(b, 0.002 * a, rtol=1e-9)
    assert 300 < a.max() < 800  # a 200 px reach in 0.6 s peaks at 1.875 * 200 / 0.6 = 625 px/s
    with pytest.raises(KinegenError, match="scale_m"):
        folder_reader(root, units="mm", scale_m=0.002).speed_unit


def test_the_processed_set_says_its_speed_unit(tmp_path):
    root = write_reach_files(tmp_path, [f"P{p}_{s}_0{k}" for p in (1, 2) for s in "SML" for k in (1, 2)])
    cfg = OmegaConf.create({"on_bad_trial": "error", "outlier_std": 3.0, "scheme": OmegaConf.load(ROOT / "conf/scheme/size3.yaml"),
                            "reader": {"_target_": "kinegen.data.readers.FolderReader", "root": str(root),
                                       "files": "*/*.csv", "pattern": "{subject}_{size}_{trial}", "time": "Time",
                                       "position": ["RWrist.x", "RWrist.y"], "units": "px"},
                            "preprocessing": {"_target_": "kinegen.data.preprocessing.Preprocessing", **PX}})
    data = build_profiles(cfg)
    assert data.info["speed_unit"] == "px/s" and data.info["counts"] == {"S": 4, "M": 4, "L": 4}
    assert data.fs == 60.0


# ---- a detector's confidence and missing code

def test_confidence_and_the_missing_code_become_gaps_that_are_filled_or_reject(tmp_path):
    table = reach_table()
    mid = len(table) // 2
    short = table.copy()
    short.loc[mid:mid + 2, ["RWrist.x", "RWrist.y", "RWrist.prob"]] = 0.0  # not detected: 0, 0 with prob 0
    short.loc[mid + 5, "RWrist.prob"] = 0.0  # a low-confidence detection at a wrong place
    short.loc[mid + 5, "RWrist.x"] = 900.0
    long = table.copy()
    long.loc[mid:mid + 20, ["RWrist.x", "RWrist.y", "RWrist.prob"]] = 0.0
    for name, t in (("P1_S_01", short), ("P1_S_02", long), ("P1_S_03", table)):
        (tmp_path / "P1").mkdir(exist_ok=True)
        t.to_csv(tmp_path / "P1" / f"{name}.csv", index=False)
    trials = {t.trial_id: t for t in folder_reader(tmp_path)}
    values = trials["P1/P1_S_01"].values
    assert np.isnan(values[mid:mid + 3]).all() and np.isnan(values[mid + 5]).all()
    assert np.isfinite(values[mid + 3]).all()
    pre = Preprocessing(**PX)
    repaired, notes = pre.process(trials["P1/P1_S_01"])
    clean = pre.velocity_profile(trials["P1/P1_S_03"])
    assert notes["longest_gap_s"] > 0 and repaired.max() < 1.2 * clean.max()  # the 900 px ghost is gone
    with pytest.raises(TrialRejected) as err:
        pre.process(trials["P1/P1_S_02"])
    assert err.value.reason == "gap too long" and "inside the movement" in str(err.value)


# ---- irregular time stamps

def test_a_hole_between_time_stamps_rejects_only_inside_the_movement():
    table = reach_table()
    t = table["Time"].to_numpy()
    inside = table[(t < 1.0) | (t > 1.2)]  # 0.2 s of video lost mid-reach (0.8-1.4 s)
    before = table[(t < 0.2) | (t > 0.45)]  # lost while the hand rests
    pre = Preprocessing(**PX)
    with pytest.raises(TrialRejected) as err:
        pre.process(px_trial(inside))
    assert err.value.reason == "gap too long" and "hole between time stamps" in str(err.value)
    profile, notes = pre.process(px_trial(before))
    assert notes["long_gaps_outside"] == 1
    np.testing.assert_allclose(len(profile) / 60.0, 0.6, atol=0.12)


def test_stray_time_rows_are_dropped_and_counted_or_reject():
    table = reach_table()
    table.loc[len(table)] = [table["Time"].iloc[-1], *table.iloc[-1, 1:]]  # the last stamp repeated
    table.loc[len(table)] = [-1.6e9, *table.iloc[-1, 1:]]  # a broken last stamp
    with pytest.raises(TrialRejected) as err:
        Preprocessing(**PX).process(px_trial(table))
    assert err.value.reason == "bad time"
    profile, notes = Preprocessing(**PX, time_rows="drop").process(px_trial(table))
    assert notes["time_rows_dropped"] == 2 and len(profile) > 20
    restart = reach_table()
    restart["Time"] = np.r_[restart["Time"][:50], restart["Time"][50:] - 0.5]  # a clock restart: many rows
    with pytest.raises(TrialRejected, match="time goes back"):
        Preprocessing(**PX, time_rows="drop").process(px_trial(restart))


# ---- a held tail

def test_a_held_position_tail_is_trimmed():
    moving = reach_table(rest=0.3)
    moving = moving[moving["Time"] < 0.85]  # ends while the hand still slows down
    held = pd.concat([moving, pd.DataFrame({"Time": moving["Time"].iloc[-1] + np.arange(1, 31) / RATE,
                                            **{c: moving[c].iloc[-1] for c in ("RWrist.x", "RWrist.y", "RWrist.prob")}})])
    pre = Preprocessing(**PX, hold_tail="trim")
    kept, notes = pre.process(px_trial(held))
    np.testing.assert_allclose(notes["held_tail_s"], 30 / RATE, atol=1e-6)
    np.testing.assert_allclose(notes["recorded_s"], moving["Time"].iloc[-1] - moving["Time"].iloc[0])
    untrimmed = Preprocessing(**PX).velocity_profile(px_trial(held))
    assert len(untrimmed) > len(kept)  # the filter smears the stop into the held rows


# ---- event windows

def test_segments_come_from_the_events_table_per_file(tmp_path):
    names = ["P1_S_01", "P1_M_01", "P1_L_01"]
    root = write_reach_files(tmp_path / "trials", names, rest=1.0)
    events = pd.DataFrame({"Movement": ["P1_S_01.csv", "P1_M_01.csv"], "RtG onset": [0.9, 1.0], "RtG end": [1.3, 1.7]})
    events.to_csv(tmp_path / "events.csv", index=False)
    reader = folder_reader(root, events={"table": "../events.csv", "file": "Movement", "onset": "RtG onset",
                                         "end": "RtG end"})
    trials = {t.trial_id: t for t in reader}
    assert trials["P1/P1_S_01"].window == (0.9, 1.3) and trials["P1/P1_L_01"].window is None
    pre = Preprocessing(**PX, segment="events")
    short, notes = pre.process(trials["P1/P1_S_01"])
    # the reach runs 1.0-1.6 s: kept from its 5 % crossing (0.035 s in) to the window's end, mid-movement
    np.testing.assert_allclose(len(short) / 60.0, 1.3 - 1.035, atol=2 / 60)
    assert notes["moving_cut_s"] > 0.1
    whole = pre.velocity_profile(trials["P1/P1_M_01"])  # the window holds the whole reach
    np.testing.assert_allclose(len(whole) / 60.0, 0.6, atol=0.12)
    with pytest.raises(TrialRejected) as err:
        pre.process(trials["P1/P1_L_01"])
    assert err.value.reason == "no event window"


def test_an_events_table_with_a_file_twice_is_a_located_error(tmp_path):
    root = write_reach_files(tmp_path / "trials", ["P1_S_01"])
    pd.DataFrame({"file": ["P1_S_01", "P1_S_01"], "onset": [0.5, 0.6], "end": [1.0, 1.1]}).to_csv(
        tmp_path / "events.csv", index=False)
    with pytest.raises(KinegenError, match=r"events\.csv:3 field 'file'.*two rows"):
        list(folder_reader(root, events={"table": str(tmp_path / "events.csv")}))


# ---- the main movement of a long recording

def three_movements() -> Trial:
    """A recording with three movements: peaks about 0.4, 1.0 and 0.6 m/s, rests between them."""
    t = np.arange(0, 7.0, 1 / 100.0)
    x = bell(t, 0.5, 1.0, 0.2) + bell(t, 2.5, 1.0, 0.53) + bell(t, 4.5, 1.5, 0.48)
    return Trial("three", "P1", t, np.column_stack([x, np.zeros_like(x), np.zeros_like(x)]), source="three.csv")


def test_main_keeps_the_movement_with_the_largest_peak_and_says_how_much_was_cut():
    trial = three_movements()
    pre = dict(max_gap_s=0.1, fs=22.0, min_length=8)
    main, notes = Preprocessing(**pre, segment="main").process(trial)
    np.testing.assert_allclose(main.max(), 1.875 * 0.53, rtol=0.05)
    np.testing.assert_allclose(len(main) / 22.0, 1.0, atol=0.25)
    assert 1.5 < notes["moving_cut_s"] < 2.6  # the other two movements (1.0 s and 1.5 s, less their quiet ends)
    assert notes["recorded_s"] == pytest.approx(6.99)
    whole, whole_notes = Preprocessing(**pre, segment="whole").process(trial)
    assert 4.5 < len(whole) / 22.0 < 5.6 and whole_notes["moving_cut_s"] == 0


def test_the_embedded_real_sets_prepare_on_a_subset(tmp_path):
    """The shipped configs read the vendored files: reach_size's first person, handovers' first rows."""
    from hydra import compose, initialize_config_dir

    manifest = pd.read_csv(ROOT / "data/public/handovers/manifest.csv").iloc[:30]
    manifest["path"] = [str(ROOT / "data/public/handovers" / p) for p in manifest["path"]]
    manifest.to_csv(tmp_path / "manifest.csv", index=False)
    with initialize_config_dir(str(ROOT / "conf"), version_base=None):
        reach = compose("config", [f"paths.root={tmp_path}", "data=reach_size", "data.reader.files='P1/*_0[1-4].csv'",
                                   f"data.reader.root={ROOT}/data/public/reach_size/trials"])
        hand = compose("config", [f"paths.root={tmp_path}", "data=handovers",
                                  f"data.reader.manifest={tmp_path / 'manifest.csv'}"])
    assert reach.scheme.name == "size3" and hand.scheme.name == "none"
    assert reach.paths.outputs == f"{tmp_path}/outputs/reach_size"
    r = build_profiles(reach.data)
    assert r.info["speed_unit"] == "px/s" and r.fs == 60.0 and sum(r.info["counts"].values()) == 12
    assert all(0.3 < d < 0.9 for d in r.meta["duration"])  # the authors' reach-to-grasp: 0.35-0.90 s
    h = build_profiles(hand.data)
    assert h.info["counts"] == {"all": 30} and h.info["speed_unit"] == "m/s" and h.fs == 24.0
    assert all("held_tail_s" in t for t in h.info["trials"])
