"""The two-sample battery: it sees what one 32-point AUC misses, flags copies, knows when it is too
weak, and its floors behave like floors."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.evaluation import battery as B
from kinegen.evaluation.battery_report import battery_lines, battery_tables, power_line

FS = 60.0


def settings(**over) -> OmegaConf:
    base = {"tests": ["shape", "native", "sequence", "dtw"], "folds": 5, "grid": 32, "kernels": 84, "dtw_window": 0.1,
            "repeats": 3, "floor_draws": 6, "max_per_side": 60, "rounds": 30,
            "power": {"stretch": 0.1, "jerk_noise": 0.02, "draws": 2}}
    return OmegaConf.merge(OmegaConf.create(base), OmegaConf.create(over))


def bell(n: int, skew: float, peak: float) -> np.ndarray:
    """A smooth skewed bell of n samples (speed), tau^a (1 - tau)^b."""
    tau = (np.arange(n) + 0.5) / n
    a, b = 2.0 * skew, 2.0 / skew
    v = tau ** a * (1 - tau) ** b
    return peak * v / v.max()


def people(n_people: int, per_person: int, seed: int, tag: str = "P") -> B.Sample:
    """Each person their own mean duration and skew; trials vary around them (people differ)."""
    rng = np.random.default_rng(seed)
    profiles, subjects = [], []
    for k in range(n_people):
        dur, skew = rng.normal(1.0, 0.08), rng.normal(1.0, 0.1)
        for _ in range(per_person):
            n = int(round(FS * dur * rng.normal(1, 0.06)))
            profiles.append(bell(n, skew * rng.normal(1, 0.06), rng.normal(1.0, 0.1)))
            subjects.append(f"{tag}{k}")
    return B.Sample(profiles, np.array(subjects))


def split(real: B.Sample, held: int) -> tuple[B.Sample, B.Sample]:
    names = sorted(set(real.subjects))
    mask = np.isin(real.subjects, names[:held])
    return real.take(np.flatnonzero(~mask)), real.take(np.flatnonzero(mask))


@pytest.fixture(scope="module")
def population():
    train, test = split(people(12, 20, seed=0), held=3)
    return train, test


def surrogate_class(dataset, name: str = "W1-NC"):
    """One surrogate class: its training people (the subset fitted) and three held-out people."""
    cls = dataset.of_class(name)
    names = sorted(set(cls.meta["subject"].astype(str)))
    held = np.isin(cls.meta["subject"].astype(str), names[:3])
    return cls.select(~held), cls.select(held)


def test_promps_upsampling_kinks_are_caught_by_the_battery_though_the_shape_auc_misses_them(surrogate_dataset):
    """ProMP fits weights on a 64-point phase grid and resamples linearly to the native length: a kink
    at every grid point. The 32-point shape AUC puts it within its floor; the native-rate test does not."""
    from kinegen.generators.base import Condition
    from kinegen.generators.promp import ProMP
    from kinegen.scheme import scheme_of

    train_set, test_set = surrogate_class(surrogate_dataset)
    scheme = scheme_of(surrogate_dataset)
    promp = ProMP().fit(train_set, scheme, seed=0)
    synthetic = promp.sample(len(train_set), Condition.of_class(scheme, "W1-NC"), np.random.default_rng(0))
    train, test = (B.Sample(s.profiles, s.meta["subject"]) for s in (train_set, test_set))
    result = B.evaluate_battery({"W1-NC": train}, {"W1-NC": test}, {"promp": {"W1-NC": synthetic}},
                                surrogate_dataset.fs, settings(floor_draws=8), seed=0)
    told = result["generators"]["promp"]["verdicts"]["new_people"]["told_apart"]
    assert "shape (W1-NC)" not in told and "native (W1-NC)" in told, told
    assert not result["generators"]["promp"]["verdicts"]["new_people"]["within"]
    table = battery_tables(result)[0]
    native = table[1].index(result["tests"]["native"])
    assert table[2][0][native].endswith("✗") and not table[2][0][1].endswith("✗")


def test_a_set_that_copies_training_trials_is_flagged(population):
    train, test = population
    copies = [train.profiles[i] for i in np.random.default_rng(0).choice(len(train), 150, replace=False)]
    result = B.evaluate_battery({"c": train}, {"c": test}, {"copy": {"c": copies}}, FS, settings(tests=["dtw"]), seed=0)
    assert result["generators"]["copy"]["copies"] == ["c"]
    assert result["generators"]["copy"]["scores"]["c"]["copying"]["hi"] < result["floor"]["c"]["copying"]["lo"]
    assert any("Copying" in line and "copy on c" in line for line in battery_lines(result))


def test_the_floor_of_two_halves_of_one_distribution_contains_half():
    real = people(12, 20, seed=3)
    train, test = split(real, held=3)
    size = B.sizes(150, train, test, 150)
    floor = B.floors(train, test, size, FS, settings(floor_draws=8), seed=0, name="c")
    for mode in B.MODES:
        for test_name, f in floor[mode].items():
            assert f["lo"] <= 0.5 <= f["hi"], (mode, test_name, f)
            assert f["lo"] < f["hi"]  # a distribution, not one draw
    assert floor["copying"]["lo"] <= 1.0 <= floor["copying"]["hi"] + 0.1


def test_the_power_check_fails_on_a_tiny_held_out_set_and_passes_at_the_surrogates_size(surrogate_dataset):
    cfg = settings(floor_draws=6)
    tiny_train, tiny_test = split(people(4, 2, seed=4), held=2)
    size = B.sizes(150, tiny_train, tiny_test, 150)
    floor = B.floors(tiny_train, tiny_test, size, FS, cfg, 0, "c", modes=("new_people",))
    tiny = B.power_check(tiny_train, tiny_test, size, floor, FS, cfg, 0, "c")
    assert tiny["n"] == 4 and not tiny["enough"]
    assert "Too small to judge" in power_line(tiny)

    cls = surrogate_dataset.of_class("W1-C")
    real = B.Sample(cls.profiles, cls.meta["subject"])
    train, test = split(real, held=3)
    size = B.sizes(150, train, test, 150)
    floor = B.floors(train, test, size, surrogate_dataset.fs, cfg, 0, "W1-C", modes=("new_people",))
    enough = B.power_check(train, test, size, floor, surrogate_dataset.fs, cfg, 0, "W1-C")
    assert enough["n"] >= 40 and enough["enough"], enough


def test_draws_do_not_depend_on_which_generator_came_first(population):
    train, test = population
    a, b = people(9, 20, seed=5).profiles, people(9, 20, seed=6).profiles
    cfg = settings(tests=["shape", "dtw"], repeats=2, floor_draws=2, power={"draws": 1})
    one = B.evaluate_battery({"c": train}, {"c": test}, {"a": {"c": a}, "b": {"c": b}}, FS, cfg, seed=0)
    two = B.evaluate_battery({"c": train}, {"c": test}, {"b": {"c": b}, "a": {"c": a}}, FS, cfg, seed=0)
    assert one["generators"]["a"]["scores"] == two["generators"]["a"]["scores"]


def test_folds_keep_a_persons_trials_together_and_an_unknown_test_is_located():
    from kinegen.errors import KinegenError
    from kinegen.evaluation.two_sample import folds_of

    y = np.r_[np.zeros(12), np.ones(12)]
    groups = np.r_[np.repeat(["A", "B", "C"], 4), np.full(12, "")]
    folds = folds_of(y, groups, 5, 0)
    assert len(folds) == 3  # as many as the side with the fewest people allows
    for train, held in folds:
        people_held = set(groups[held][groups[held] != ""])
        assert len(people_held) == 1 and not people_held & set(groups[train])
    with pytest.raises(KinegenError, match="evaluation.battery.tests"):
        B.check_tests(["shape", "wavelet"])


def test_the_spread_test_tells_a_too_wide_duration_spread_from_another_group_of_people(population):
    """Durations spread 60 % wider around the same mean: the spread test lies above its floor's range,
    while a sample of the same people stays inside it."""
    train, test = population
    rng = np.random.default_rng(3)
    mean_n = np.mean([len(p) for p in train.profiles])
    wide = [B.stretched(p, max(0.3, 1 + 1.6 * (len(p) / mean_n - 1))) for p in train.profiles[:60]]
    same = train.take(rng.choice(len(train), 60, replace=False)).profiles
    result = B.evaluate_battery({"c": train}, {"c": test}, {"wide": {"c": wide}, "same": {"c": same}}, FS,
                                settings(tests=["spread"]), seed=0)
    floor = result["floor"]["c"]["fitted"]["spread"]
    wide_s = result["generators"]["wide"]["scores"]["c"]["fitted"]["spread"]
    same_s = result["generators"]["same"]["scores"]["c"]["fitted"]["spread"]
    assert wide_s["lo"] > floor["hi"], (wide_s, floor)
    assert same_s["lo"] <= floor["hi"], (same_s, floor)
    assert B._spread(B.Sample.synthetic(wide), B.Sample.synthetic(wide), FS, None, 0) == 0.0
