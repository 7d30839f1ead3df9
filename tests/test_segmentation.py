"""Segmentation on recordings as others make them: noise, drift, sway, and a recording that starts
mid-movement. The fixture is 10 s at 120 Hz with one minimum-jerk movement whose extent above 5 %
of its peak is 1 s (its full duration is 1 / 0.881 s), still before and after it."""

import numpy as np
import pandas as pd
import pytest

from kinegen.data.preprocessing import Preprocessing, cut_by_recording, segment, stillest_level
from kinegen.data.trial import Trial, TrialRejected
from kinegen.kinematics import movement_duration

RATE, FS = 120.0, 22.0
EXTENT = 1 / 0.881  # min-jerk speed is above 5 % of its peak for 88.1 % of the movement


def recording(seed: int, noise: float = 0.0, drift: float = 0.0, sway: float = 0.0, total: float = 10.0,
              start: float | None = None) -> Trial:
    """Positions in m: the movement (0.3 m along x), white noise (m), a drift along y (m/s), a 0.5 Hz
    sway along z (m); `start` = the movement's phase at the first sample (a recording begun late)."""
    t = np.arange(0, total, 1 / RATE)
    onset = (total - EXTENT) / 2 if start is None else -start * EXTENT
    tau = np.clip((t - onset) / EXTENT, 0, 1)
    x = 0.3 * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
    rng = np.random.default_rng(seed)
    xyz = np.column_stack([x, np.zeros_like(x), np.full_like(x, 0.8)]) + rng.normal(0, noise, (len(t), 3))
    xyz[:, 1] += drift * t
    xyz[:, 2] += sway * np.sin(2 * np.pi * 0.5 * t + seed)
    return Trial(f"r{seed}", "S1", t, xyz, source=f"r{seed}.csv")


def kept_s(pre: Preprocessing, trial: Trial) -> float:
    return movement_duration(pre.process(trial)[0], pre.fs)


FIXTURES = {"noisy": {"noise": 0.005}, "drifting": {"drift": 0.04, "noise": 0.003},
            "swaying": {"sway": 0.02, "noise": 0.003}, "drifting and swaying": {"sway": 0.02, "drift": 0.03, "noise": 0.004}}


def test_a_clean_recording_keeps_its_one_second_either_way():
    for floor in (0.0, 5.0):
        assert kept_s(Preprocessing(fs=FS, noise_floor=floor), recording(0)) == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("name", FIXTURES)
def test_the_noise_floor_keeps_the_one_second_movement_of_a_ten_second_recording(name):
    seeds = range(16)
    pre = Preprocessing(fs=FS, noise_floor=5.0)
    kept = np.array([kept_s(pre, recording(s, **FIXTURES[name])) for s in seeds])
    # 1 s +- 10 % in the median; every recording within 3 samples at 22 Hz (+- 14 %)
    assert abs(np.median(kept) - 1.0) <= 0.10, kept
    assert np.all(np.abs(kept - 1.0) <= 3 / FS + 1e-9), kept


def test_the_study_threshold_alone_keeps_seconds_of_drift_and_sway():
    # what the issue saw on third-party recordings: speed above 5 % of the peak for seconds
    pre = Preprocessing(fs=FS)
    for name in ("drifting", "swaying"):
        kept = np.array([kept_s(pre, recording(s, **FIXTURES[name])) for s in range(16)])
        assert np.median(kept) > 1.3, (name, kept)


def test_the_stillest_stretch_measures_the_floor_not_the_movement():
    speed = np.r_[np.full(40, 0.02), np.hanning(30), np.full(40, 0.05)]
    assert stillest_level(speed, FS) == pytest.approx(0.02)
    assert stillest_level(np.hanning(15), FS) == 0.0  # too short to hold a rest


def test_a_noise_floor_of_zero_is_the_study_segmentation():
    rng = np.random.default_rng(3)
    speed = np.abs(rng.normal(0, 0.03, 200)) + np.r_[np.zeros(80), np.hanning(40), np.zeros(80)]
    kept, level = segment(speed, 0.05, "main", fs=FS, noise_floor=0.0)
    peak = int(np.argmax(speed))
    above = speed >= 0.05 * speed[peak]
    assert level == pytest.approx(0.05 * speed.max())
    assert above[kept].all() and not above[kept.start - 1] and not above[kept.stop]


def test_a_recording_begun_mid_movement_is_counted_and_can_be_dropped():
    late = recording(0, total=3.0, start=0.4)
    profile, notes = Preprocessing(fs=FS).process(late)
    assert notes["cut_by_recording"] == "start" and profile[0] > 0.5 * profile.max()  # no rise
    assert Preprocessing(fs=FS).process(recording(0))[1]["cut_by_recording"] == ""
    with pytest.raises(TrialRejected, match="began mid-movement") as exc:
        Preprocessing(fs=FS, cut_by_recording="drop").process(late)
    assert exc.value.reason == "cut by the recording"
    speed = np.r_[np.linspace(1, 0, 10), np.zeros(5), np.linspace(0, 1, 10)]
    assert cut_by_recording(speed, slice(0, 25), 0.05) == "both"


def test_bad_noise_settings_are_refused_with_their_field():
    with pytest.raises(Exception, match="data.preprocessing.noise_floor"):
        Preprocessing(noise_floor=-1)
    with pytest.raises(Exception, match="data.preprocessing.cut_by_recording"):
        Preprocessing(cut_by_recording="maybe")


def test_the_summary_and_trials_table_count_trials_cut_by_the_recording(tmp_path, compose_cfg):
    from kinegen.data.prepare import build_profiles, write_summary

    rows = []
    for k in range(6):
        trial = recording(k, total=3.0, start=0.3 if k % 3 == 0 else None, noise=0.001)
        name = f"t{k}.csv"
        pd.DataFrame({"time": trial.time, "x": trial.values[:, 0], "y": trial.values[:, 1],
                      "z": trial.values[:, 2]}).to_csv(tmp_path / name, index=False)
        rows.append({"path": name, "subject": f"S{k % 3}", "weight": 1 + k % 2, "carefulness": 0})
    pd.DataFrame(rows).to_csv(tmp_path / "manifest.csv", index=False)
    cfg = compose_cfg("data=manifest", f"data.manifest={tmp_path / 'manifest.csv'}", "data.reader.units=m")
    dataset = build_profiles(cfg.data)
    write_summary(dataset, tmp_path)
    text = (tmp_path / "summary.md").read_text()
    assert "2 of 6 trials kept are cut by the recording" in text and "start: 2" in text
    table = pd.read_csv(tmp_path / "trials.csv", keep_default_na=False)
    assert (table["cut_by_recording"] == "start").sum() == 2
    assert sum(row["cut_by_recording"] for row in dataset.info["summary"].values()) == 2
    cfg = compose_cfg("data=manifest", f"data.manifest={tmp_path / 'manifest.csv'}", "data.reader.units=m",
                      "data.preprocessing.cut_by_recording=drop", "data.on_bad_trial=drop")
    assert build_profiles(cfg.data).info["n_dropped"] == 2
