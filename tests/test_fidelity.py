"""Two-sample tests, memorisation, the held-out split and the minimum-jerk baseline."""

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation.fidelity import fidelity, fidelity_floor
from kinegen.data.split import choose_subjects, holdout_split
from kinegen.evaluation.two_sample import length_auc, memorisation_ratio, nn_dtw_accuracy, shape_auc
from kinegen.generators.base import Condition
from kinegen.generators.minjerk import MinimumJerk, minimum_jerk_profile
from tests.conftest import STUDY
from kinegen.kinematics import acceleration_fraction, log_dimensionless_jerk, travelled_distance

FS = 22.0


def bells(rng, n, duration=1.5, spread=0.15, peak_at=0.45, distance=0.5):
    return [minimum_jerk_profile(max(8, int(round(d * FS))), distance * rng.uniform(0.9, 1.1), peak_at, FS)
            for d in rng.normal(duration, spread, n)]


def test_two_sample_tests_are_half_on_one_distribution_and_one_on_two():
    rng = np.random.default_rng(0)
    a, b = bells(rng, 120), bells(rng, 120)
    other = bells(rng, 120, peak_at=0.3, duration=2.2)
    assert abs(shape_auc(a, b, FS) - 0.5) < 0.12 and shape_auc(a, other, FS) > 0.95
    assert abs(length_auc(a, b) - 0.5) < 0.12 and length_auc(a, other) > 0.95
    assert abs(nn_dtw_accuracy(a, b) - 0.5) < 0.15 and nn_dtw_accuracy(a, other) > 0.9
    # same lengths, different shape: the length-only test cannot see it, the shape test can
    skewed = [minimum_jerk_profile(len(p), travelled_distance(p, FS), 0.25, FS) for p in b]
    assert abs(length_auc(a, skewed) - 0.5) < 0.12 and shape_auc(a, skewed, FS) > 0.9


def test_memorisation_flags_a_generator_that_returns_training_trials():
    rng = np.random.default_rng(1)
    train, held = bells(rng, 100), bells(rng, 40)
    copies = [train[i].copy() for i in rng.integers(0, len(train), 60)]
    fresh = bells(rng, 60)
    assert memorisation_ratio(copies, train, held) < 0.05
    assert memorisation_ratio(fresh, train, held) == pytest.approx(1.0, abs=0.35)


def test_fidelity_reports_every_class_and_the_pooled_set_beside_the_floor():
    rng = np.random.default_rng(2)
    cfg = OmegaConf.create({"grid": 16, "dtw_max": 40})
    train = {"A": bells(rng, 80), "B": bells(rng, 80, duration=2.5)}
    test = {"A": bells(rng, 30), "B": bells(rng, 30, duration=2.5)}
    narrow = {"A": bells(rng, 80, spread=0.01), "B": bells(rng, 80, duration=2.5, spread=0.01)}
    fid, floor = fidelity(narrow, train, test, FS, cfg), fidelity_floor(train, test, FS, cfg)
    assert set(fid) == set(floor) == {"A", "B", "pooled"}
    assert fid["A"]["duration_std_ratio"] < 0.2 and 0.6 < floor["A"]["duration_std_ratio"] < 1.6
    assert fid["A"]["MD.ks"] > floor["A"]["MD.ks"] and floor["A"]["memorisation"] == 1.0


def test_held_out_subjects_are_whole_people_in_every_class(tmp_path):
    subjects = np.array([f"S{i}" for i in range(16)] * 4)
    classes = np.repeat(["W1-NC", "W2-NC", "W1-C", "W2-C"], 16)
    held = choose_subjects(subjects, classes, 0.2, 2, seed=0)
    assert len(held) == 3 and held == choose_subjects(subjects, classes, 0.2, 2, seed=0)
    assert held != choose_subjects(subjects, classes, 0.2, 2, seed=1)
    dataset = ProfileSet([np.ones(10)] * len(subjects), FS, {"subject": subjects, "class_name": classes},
                         {"config_hash": "x"})
    cfg = OmegaConf.create({"holdout": "subject", "holdout_fraction": 0.2, "holdout_min_subjects": 2,
                            "holdout_seed": 0})
    data = OmegaConf.create({"processed": str(tmp_path / "processed.npz")})
    split = holdout_split(data, cfg, dataset)
    assert (tmp_path / "holdout.json").is_file() and list(split.held_subjects) == held
    test, train = split.test_part(dataset), split.training_part(dataset)
    assert len(test) == 12 and len(train) == 52
    assert not set(test.meta["subject"]) & set(train.meta["subject"])
    none = holdout_split(data, OmegaConf.merge(cfg, {"holdout": "none"}), dataset)
    assert len(none.test_part(dataset)) == len(none.training_part(dataset)) == 64


ANY = Condition(STUDY.levels_of("W1-NC"), "W1-NC")  # an unlabelled set: any class of the scheme


def test_minimum_jerk_baseline_fits_duration_distance_and_peak_position():
    rng = np.random.default_rng(3)
    real = bells(rng, 200, duration=2.0, spread=0.3, peak_at=0.4)
    model = MinimumJerk(asymmetric=True).fit(ProfileSet(real, FS), STUDY)
    out = model.sample(400, ANY, np.random.default_rng(0))
    dur = lambda ps: np.array([len(p) / FS for p in ps])
    assert dur(out).mean() == pytest.approx(dur(real).mean(), rel=0.05)
    assert dur(out).std() == pytest.approx(dur(real).std(), rel=0.2)
    assert np.mean([acceleration_fraction(p) for p in out]) == pytest.approx(0.4, abs=0.03)
    assert np.mean([travelled_distance(p, FS) for p in out]) == pytest.approx(0.5, rel=0.05)
    symmetric = MinimumJerk(asymmetric=False).fit(ProfileSet(real, FS), STUDY).sample(50, ANY, np.random.default_rng(0))
    assert np.mean([acceleration_fraction(p) for p in symmetric]) == pytest.approx(0.5, abs=0.03)
    rebuilt = MinimumJerk(**model.state())
    rebuilt.scheme = STUDY
    assert rebuilt.sample(5, ANY, np.random.default_rng(7))[0].tolist() == \
        model.sample(5, ANY, np.random.default_rng(7))[0].tolist()


def test_smoothness_prefers_a_bell_to_a_noisy_bell():
    bell = minimum_jerk_profile(44, 0.5, 0.5, FS)
    noisy = bell + np.random.default_rng(0).normal(0, 0.02, len(bell))
    assert log_dimensionless_jerk(bell, FS) > log_dimensionless_jerk(noisy, FS)
