"""Calibration of the embedded surrogate against the paper's real-data figures (PAPER.md)."""

import hashlib

import numpy as np

import pytest

from tests.conftest import CLASS_NAMES
from kinegen.data.calibration import calibration_figures
from kinegen.data.surrogate import SurrogateRecordings

PAPER = {"W1-NC": (248, 1.44, 0.17, 55), "W2-NC": (251, 1.61, 0.19, 50),
         "W1-C": (254, 2.62, 0.63, 127), "W2-C": (248, 3.04, 0.69, 131)}


@pytest.fixture(scope="module")
def figures(surrogate_dataset):
    return calibration_figures(surrogate_dataset)


@pytest.mark.slow  # end to end: make test-all
def test_trial_counts_match_the_paper(surrogate_dataset):
    assert surrogate_dataset.info["counts"] == {k: v[0] for k, v in PAPER.items()}
    assert surrogate_dataset.info["n_dropped"] == 0


@pytest.mark.slow  # end to end: make test-all
@pytest.mark.parametrize("name", CLASS_NAMES)
def test_duration_mean_and_std_within_5_percent(figures, name):
    c = figures["classes"][name]
    _, mean, std, padded = PAPER[name]
    assert c["MD_mean"] == pytest.approx(mean, rel=0.05)
    assert c["MD_std"] == pytest.approx(std, rel=0.05)
    assert abs(c["padded_length"] - padded) <= 3


@pytest.mark.slow  # end to end: make test-all
def test_about_two_percent_outliers(figures):
    assert 0.015 <= figures["outlier_fraction"] <= 0.03


@pytest.mark.slow  # end to end: make test-all
def test_careful_is_slower_peaked_and_decelerates_longer(figures):
    c = figures["classes"]
    for w in ("W1", "W2"):
        assert c[f"{w}-C"]["PA_mean"] < 0.8 * c[f"{w}-NC"]["PA_mean"]
        assert c[f"{w}-C"]["AD/MD_mean"] < c[f"{w}-NC"]["AD/MD_mean"] - 0.02
    for care in ("NC", "C"):
        assert c[f"W2-{care}"]["MD_mean"] > c[f"W1-{care}"]["MD_mean"]


@pytest.mark.slow  # end to end: make test-all
def test_separability_is_near_the_papers_real_data(figures):
    acc = figures["proxy_accuracy"]
    for task in ("all, careful/not careful", "heavy, careful/not careful", "light, careful/not careful"):
        assert 93 <= acc[task] <= 99.5, (task, acc[task])
    for task in ("all, heavy/light", "careful, heavy/light"):
        assert 62 <= acc[task] <= 80, (task, acc[task])
    assert 70 <= acc["not careful, heavy/light"] <= 86


def _digest(root):
    h = hashlib.sha256()
    for f in sorted(root.rglob("*")):
        if f.is_file():
            h.update(f.relative_to(root).as_posix().encode() + f.read_bytes())
    return h.hexdigest()


def test_deterministic_for_a_seed(tmp_path):
    small = {name: {**t, "n_trials": 6} for name, t in SurrogateRecordings().targets.items()}
    a = SurrogateRecordings(seed=3, n_subjects=2, targets=small).write(tmp_path / "a")
    b = SurrogateRecordings(seed=3, n_subjects=2, targets=small).write(tmp_path / "b")
    c = SurrogateRecordings(seed=4, n_subjects=2, targets=small).write(tmp_path / "c")
    assert _digest(a) == _digest(b) != _digest(c)
    assert len(list(a.glob("P*/trial_*.csv"))) == 24


def test_a_trial_seed_draws_new_trials_of_the_same_people(tmp_path):
    """`trial_seed`: the people (speed, care, markers...) stay those of `seed`, the recorded trials
    are new ones, and the same trial seed writes the same recordings."""
    small = {name: {**t, "n_trials": 6} for name, t in SurrogateRecordings().targets.items()}
    make = lambda k: SurrogateRecordings(seed=3, n_subjects=2, targets=small, trial_seed=k)
    people = [make(k)._subjects(np.random.default_rng(3)) for k in (None, 1)]
    assert all(np.array_equal(a["markers"], b["markers"]) and a["speed"] == b["speed"] for a, b in zip(*people))
    base, fresh, again = (make(k).write(tmp_path / name) for k, name in ((None, 'a'), (1, 'b'), (1, 'c')))
    assert _digest(base) != _digest(fresh) == _digest(again) and len(list(fresh.glob("P*/trial_*.csv"))) == 24


def test_the_fast_csv_writer_writes_what_pandas_writes():
    import pandas as pd

    from kinegen.data.surrogate import csv_text

    rng = np.random.default_rng(0)
    n = 50
    columns = {"ID": np.arange(n), "timestamp_yarp": 1.7e9 + np.cumsum(rng.uniform(0, 0.02, n)),
               "mkr1_x": rng.normal(0, 500, n) * (rng.random(n) > 0.2), "mkr1_visibility": (rng.random(n) < 0.2).astype(int)}
    columns["mkr1_x"][:2] = [-0.0, -0.0004]  # negative zeros print as pandas prints them
    assert csv_text(columns) == pd.DataFrame(columns).to_csv(index=False, float_format="%.3f")
