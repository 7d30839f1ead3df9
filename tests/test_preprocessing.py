import numpy as np
import pytest

from kinegen.data.preprocessing import (MinMaxScaler, Preprocessing, check_time_increasing, differentiate,
                                        fill_gaps, flag_duration_outliers, lowpass, pad_to_longest, resample,
                                        restore_length, segment_at_peak_fraction, to_uniform_grid, velocity_norm)
from kinegen.data.trial import Trial, TrialRejected
from tests.conftest import min_jerk_positions


def test_fill_gaps_interpolates_short_runs_and_rejects_long_ones():
    t = np.arange(20) * 0.01
    x = np.column_stack([t * 2, t, -t])
    holed = x.copy()
    holed[5:8] = np.nan
    filled, longest, _ = fill_gaps(t, holed, max_gap_s=0.05)
    np.testing.assert_allclose(filled, x, atol=1e-12)
    assert longest == pytest.approx(0.03)
    holed[5:15] = np.nan
    with pytest.raises(TrialRejected, match="gap-fill limit"):
        fill_gaps(t, holed, max_gap_s=0.05, source="trial.csv")


def test_time_must_increase():
    check_time_increasing(np.array([0.0, 0.1, 0.2]))
    with pytest.raises(TrialRejected, match="sample 2"):
        check_time_increasing(np.array([0.0, 0.1, 0.1, 0.3]))


def test_uniform_grid_removes_jitter():
    rng = np.random.default_rng(0)
    t = np.arange(200) * 0.01 + rng.normal(0, 0.001, 200)
    t.sort()
    values, fs = to_uniform_grid(t, np.column_stack([t, t, t]))
    assert fs == pytest.approx(100, rel=0.02)
    np.testing.assert_allclose(np.diff(values[:, 0]), 1 / fs, rtol=1e-6)


def test_lowpass_keeps_slow_and_removes_fast_signal():
    fs = 100.0
    t = np.arange(0, 4, 1 / fs)
    slow, fast = np.sin(2 * np.pi * 1 * t), 0.5 * np.sin(2 * np.pi * 30 * t)
    out = lowpass((slow + fast)[:, None], fs, 6.0)[:, 0]
    assert np.max(np.abs(out - slow)[50:-50]) < 0.02


def test_differentiate_and_norm_of_a_known_motion():
    fs = 100.0
    t = np.arange(0, 1, 1 / fs)
    pos = np.column_stack([3 * t, 4 * t, 0 * t])
    v = differentiate(pos, fs)
    np.testing.assert_allclose(velocity_norm(v), 5.0, rtol=1e-9)


def test_resample_to_22_hz_keeps_duration_and_values():
    fs_in = 100.0
    t = np.arange(0, 2.0 + 1e-9, 1 / fs_in)
    out = resample(np.sin(t), fs_in, 22.0)
    assert len(out) == 45  # 2 s at 22 Hz plus the first sample
    np.testing.assert_allclose(out, np.sin(np.arange(45) / 22.0), atol=1e-4)


def test_segment_at_five_percent_of_the_peak():
    speed = np.array([0.0, 0.01, 0.04, 0.2, 1.0, 0.5, 0.06, 0.04, 0.3])
    s = segment_at_peak_fraction(speed, 0.05)
    assert (s.start, s.stop) == (3, 7)  # 0.04 < 0.05 on both sides; the later bump is not joined


def test_pad_restore_and_scale_round_trip():
    profiles = [np.array([0.1, 0.5, 0.2]), np.array([0.3, 0.9])]
    padded, lengths = pad_to_longest(profiles)
    assert padded.shape == (2, 3) and lengths.tolist() == [3, 2] and padded[1, 2] == 0
    scaler = MinMaxScaler.fit(padded)
    np.testing.assert_allclose(scaler.inverse(scaler.transform(padded)), padded, atol=1e-9)
    assert scaler.transform(padded).max() == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_array_equal(restore_length(padded[1], 0.005), profiles[1])


def test_outlier_flags_beyond_three_std():
    d = np.concatenate([np.full(50, 1.0) + np.linspace(-0.1, 0.1, 50), [3.0]])
    flags = flag_duration_outliers(d, 3.0)
    assert flags.tolist() == [False] * 50 + [True]


def test_chain_measures_a_minimum_jerk_reach():
    duration = 1.5
    t, xyz = min_jerk_positions(duration)
    trial = Trial("t", "s", t, xyz / 1000.0)
    profile = Preprocessing().velocity_profile(trial)
    # min-jerk speed stays above 5 % of its peak for 88.1 % of the movement
    assert len(profile) / 22.0 == pytest.approx(0.881 * duration, abs=0.06)
    assert profile.max() == pytest.approx(1.875 * 0.5 / duration, rel=0.03)


def test_chain_rejects_too_short_trials():
    t, xyz = min_jerk_positions(0.2)
    with pytest.raises(TrialRejected, match="after segmentation"):
        Preprocessing(min_length=8).velocity_profile(Trial("t", "s", t, xyz / 1000.0, source="x.csv"))
