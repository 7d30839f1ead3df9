"""The two-sample battery: it sees what one 32-point AUC misses, flags copies, knows when it is too
weak, and its floors behave like floors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.errors import KinegenError
from kinegen.evaluation import battery as B
from kinegen.evaluation.battery_report import battery_lines, battery_tables, power_line, state, verdict_text

FS = 60.0


def settings(**over) -> OmegaConf:
    base = {"tests": ["shape", "native", "sequence", "dtw"], "folds": 5, "grid": 32, "kernels": 84, "dtw_window": 0.1,
            "repeats": 3, "floor_draws": 6, "max_per_side": 60, "rounds": 30, "floor_range": "draws",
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


def test_a_generator_flagged_as_near_copies_is_never_the_best():
    """The smallest margin is starred only where it separates; a near-copy's small margin is its
    copying, so it is left out and the best of the others is starred (or none)."""
    def v(excess: float, **flags) -> B.Verdict:
        return B.Verdict("fitted", worst_excess=excess, worst_interval=(excess - 0.5, excess + 0.5), **flags)

    assert B.best_separated({"near": v(-1.0), "good": v(1.0), "bad": v(4.0)}) == "near"
    assert B.best_separated({"near": v(-1.0, nearer=["native (c)"]), "good": v(1.0), "bad": v(4.0)}) == "good"
    assert B.best_separated({"near": v(-1.0, copies=["c"]), "good": v(1.0), "bad": v(1.5)}) is None
    assert B.best_separated({"near": v(-1.0, copies=["c"])}) is None


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_promps_upsampling_kinks_are_caught_by_the_battery_though_the_shape_auc_misses_them(surrogate_dataset):
    """ProMP fits weights on a 64-point phase grid and resamples linearly to the native length: a kink
    at every grid point. The 32-point shape AUC puts it within its floor; the native-rate test does not
    (read against the first design's new-people floor, `halves`, where the shape test's small margin
    stays inside: the centred floor, lower, tells its shapes apart too)."""
    from kinegen.generators.base import Condition
    from kinegen.generators.promp import ProMP
    from kinegen.scheme import scheme_of

    train_set, test_set = surrogate_class(surrogate_dataset)
    scheme = scheme_of(surrogate_dataset)
    promp = ProMP().fit(train_set, scheme, seed=0)
    synthetic = promp.sample(len(train_set), Condition.of_class(scheme, "W1-NC"), np.random.default_rng(0))
    train, test = (B.Sample(s.profiles, s.meta["subject"]) for s in (train_set, test_set))
    result = B.evaluate_battery({"W1-NC": train}, {"W1-NC": test}, {"promp": {"W1-NC": synthetic}},
                                surrogate_dataset.fs, settings(floor_draws=8, new_people_floor="halves"), seed=0)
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


def test_rescaled_copies_pass_the_copying_ratio_but_a_classifier_reads_them_nearer(population):
    """Training trials at another peak (x N(1, 0.15)) are far from their sources in m/s, so the copying
    ratio calls them new; the native-rate features are peak-normalised, so each one looks like its
    source in the other fold and the classifier's AUC falls below the real-vs-real floor: `nearer`,
    marked ▽ and said in a line, and not within the floor (near-copies, not told apart), so never
    best. New trials of other people of the same kind are not flagged (told apart instead: at trial
    level the training people's own structure tells other people apart)."""
    train, test = population
    rng = np.random.default_rng(0)
    rescaled = [train.profiles[i] * rng.normal(1, 0.15) for i in rng.choice(len(train), 150, replace=False)]
    fresh = people(9, 20, seed=5).profiles[:150]
    result = B.evaluate_battery({"c": train}, {"c": test}, {"rescaled": {"c": rescaled}, "fresh": {"c": fresh}}, FS,
                                settings(tests=["native"]), seed=0)
    got = result["generators"]
    assert got["rescaled"]["copies"] == [] and got["rescaled"]["nearer"] == ["native (c)"], got["rescaled"]["nearer"]
    assert got["fresh"]["nearer"] == []
    fitted = {g: got[g]["verdicts"]["fitted"] for g in got}
    assert not fitted["rescaled"]["within"] and not fitted["rescaled"]["told_apart"], fitted["rescaled"]
    assert state(fitted["rescaled"]) == "near-copies" and "near-copies" in verdict_text(fitted["rescaled"])
    assert state(fitted["fresh"]) == "told apart" and "near-copies" not in verdict_text(fitted["fresh"])
    assert fitted["rescaled"]["worst_excess"] < fitted["fresh"]["worst_excess"]  # smaller margin, yet not best
    stored = json.loads(json.dumps(result))  # as an earlier run stored it, judged by the rule before the flags
    for r in stored["generators"].values():
        r["verdicts"]["fitted"] = {k: v for k, v in r["verdicts"]["fitted"].items() if k not in ("nearer", "copies")}
        r["verdicts"]["fitted"]["within"], r["nearer"] = not r["verdicts"]["fitted"]["told_apart"], []
    again = B.rejudged(stored)
    assert again["generators"] == result["generators"] and again["best"] == result["best"]
    table = battery_tables(result)[1]
    row = next(r for r in table[2] if r[0].startswith("rescaled"))
    assert row[table[1].index(result["tests"]["native"])].endswith("▽")
    assert any(line.startswith("Nearer") and "rescaled on native (c)" in line for line in battery_lines(result))


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_the_floor_of_two_halves_of_one_distribution_contains_half_and_new_people_sit_within_theirs():
    """Training-people ways: two halves of one population read 0.5. New-people way: its floor (the
    other people against the held-out ones, person-grouped) need not contain 0.5 (a few people
    differ from a few others), but more people of the same population sit within it."""
    real = people(12, 20, seed=3)
    train, test = split(real, held=3)
    folds, size = B.fold_plan(train, test, 150, 150)
    floor = B.floors(train, folds, size, FS, settings(floor_draws=8), seed=0, name="c", modes=B.ALL_MODES)
    for mode in ("fitted", "fitted_grouped"):
        for test_name, f in floor[mode].items():
            assert f["lo"] <= 0.5 <= f["hi"], (mode, test_name, f)
            assert f["lo"] < f["hi"]  # a distribution, not one draw
    assert floor["copying"]["lo"] <= 1.0 <= floor["copying"]["hi"] + 0.1
    others = people(9, 20, seed=11, tag="Q")  # new people of the same population, as a "generator"
    result = B.evaluate_battery({"c": train}, {"c": test}, {"people": {"c": others.profiles}}, FS,
                                settings(floor_draws=8), seed=0)
    assert result["generators"]["people"]["verdicts"]["new_people"]["within"], result["generators"]["people"]["verdicts"]


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_the_power_check_fails_on_a_tiny_held_out_set_and_passes_at_the_surrogates_size(surrogate_dataset):
    cfg = settings(floor_draws=6)
    tiny_train, tiny_test = split(people(4, 2, seed=4), held=2)
    folds, size = B.fold_plan(tiny_train, tiny_test, 150, 150)
    floor = B.floors(tiny_train, folds, size, FS, cfg, 0, "c", modes=("new_people",))
    tiny = B.power_check(tiny_train, folds, size, floor, FS, cfg, 0, "c")
    assert tiny["n"] <= 4 and not tiny["enough"]
    assert "Too small to judge" in power_line(tiny)

    cls = surrogate_dataset.of_class("W1-C")
    real = B.Sample(cls.profiles, cls.meta["subject"])
    train, test = split(real, held=3)
    folds, size = B.fold_plan(train, test, 150, 150)
    floor = B.floors(train, folds, size, surrogate_dataset.fs, cfg, 0, "W1-C", modes=("new_people",))
    enough = B.power_check(train, folds, size, floor, surrogate_dataset.fs, cfg, 0, "W1-C")
    assert enough["n"] >= 40 and enough["enough"], enough


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_draws_do_not_depend_on_which_generator_came_first(population):
    train, test = population
    a, b = people(9, 20, seed=5).profiles, people(9, 20, seed=6).profiles
    cfg = settings(tests=["shape", "dtw"], repeats=2, floor_draws=2, power={"draws": 1})
    one = B.evaluate_battery({"c": train}, {"c": test}, {"a": {"c": a}, "b": {"c": b}}, FS, cfg, seed=0)
    two = B.evaluate_battery({"c": train}, {"c": test}, {"b": {"c": b}, "a": {"c": a}}, FS, cfg, seed=0)
    assert one["generators"]["a"]["scores"] == two["generators"]["a"]["scores"]
    # the same numbers from two worker processes as from one (every floor and score its own seeded job)
    parallel = B.evaluate_battery({"c": train}, {"c": test}, {"a": {"c": a}, "b": {"c": b}}, FS, cfg, seed=0, jobs=2)
    assert parallel == one


def test_the_battery_uses_every_core_unless_the_run_is_pinned_to_one_thread():
    import os

    assert B.battery_jobs("auto", None) == max(1, min(4, os.cpu_count() or 1))
    assert B.battery_jobs("auto", 1) == 1 and B.battery_jobs(3, 1) == 3 and B.battery_jobs(None, None) >= 1


def test_folds_keep_a_persons_trials_together_and_an_unknown_test_is_located():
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


def distinct_people(n_people: int, per_person: int, seed: int) -> tuple[B.Sample, np.ndarray]:
    """People whose timing differs far more between them than between their own trials; with each
    trial's (duration, skew, peak)."""
    rng = np.random.default_rng(seed)
    profiles, subjects, params = [], [], []
    for k in range(n_people):
        dur, skew, peak = rng.normal(1.0, 0.15), rng.normal(1.0, 0.2), rng.normal(1.0, 0.15)
        for _ in range(per_person):
            row = (dur * rng.normal(1, 0.02), skew * rng.normal(1, 0.02), peak * rng.normal(1, 0.02))
            profiles.append(bell(int(round(FS * row[0])), row[1], row[2]))
            subjects.append(f"P{k}")
            params.append(row)
    return B.Sample(profiles, np.array(subjects)), np.array(params)


def test_a_generator_that_blurs_the_people_into_one_population_is_told_apart_trial_level_not_grouped():
    """The training people's way at trial level sees that the people are missing (their trials
    cluster, the blurred population fills the gaps); the person-grouped way cannot, since each of
    its test folds holds people its classifier never saw."""
    real, params = distinct_people(10, 20, seed=0)
    rng = np.random.default_rng(1)
    blurred = [bell(int(round(FS * d)), s, p)
               for d, s, p in rng.multivariate_normal(params.mean(0), np.cov(params.T), len(real))]
    cfg = settings(tests=["shape"], modes=["fitted", "fitted_grouped"], repeats=4, floor_draws=8)
    result = B.evaluate_battery({"c": real}, {"c": real}, {"blur": {"c": blurred}}, FS, cfg, seed=0, held_out=False)
    v = result["generators"]["blur"]["verdicts"]
    assert not v["fitted"]["within"] and v["fitted_grouped"]["within"], v
    f = result["floor"]["c"]["fitted"]["shape"]
    assert f["lo"] <= 0.5 <= f["hi"], f


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_cross_fitting_pools_every_fold_and_a_generator_with_fewer_folds_gets_the_floor_of_those():
    """Folds 1..k-1 hold out the training people in turn; the pooled size is their sum; a
    generator cross-fitted on every fold is judged on all, one with fold 0 only on fold 0's floor;
    and a set 25 % too slow is told apart pooled."""
    from types import SimpleNamespace

    real = people(12, 15, seed=8)
    train, test = split(real, held=2)
    names = sorted(set(train.subjects))
    people_folds = [sorted(set(test.subjects))] + [names[i::3] for i in range(3)]
    everyone = train + test

    def fitted_without(group, slow=1.0):  # a "generator": the other people's trials, resampled
        pool = everyone.without_people(group).profiles
        idx = np.random.default_rng(len(group)).choice(len(pool), 50, replace=False)
        return [B.stretched(pool[i], slow) for i in idx]

    crossfit = {g: {k: {"c": fitted_without(people_folds[k], slow)} for k in (1, 2, 3)}
                for g, slow in (("good", 1.0), ("slow", 1.25))}
    synthetic = {"good": {"c": fitted_without(people_folds[0])}, "slow": {"c": fitted_without(people_folds[0], 1.25)},
                 "fold0": {"c": fitted_without(people_folds[0])}}
    cfg = settings(tests=["shape", "spread"], modes=["new_people"], repeats=3, floor_draws=6)
    result = B.evaluate_battery({"c": train}, {"c": test}, synthetic, FS, cfg, seed=0, crossfit=crossfit,
                                people=people_folds)
    gens = result["generators"]
    assert gens["good"]["folds"] == [0, 1, 2, 3] and gens["fold0"]["folds"] == [0]
    sizes = result["sizes"]["c"]
    assert sizes["new_people"] == sum(sizes["folds"].values()) and len(sizes["folds"]) == 4
    assert result["power"]["new_people"]["n"] == sizes["new_people"]
    assert gens["fold0"]["floor"]["c"]["new_people"] != gens["good"]["floor"]["c"]["new_people"]
    assert gens["good"]["verdicts"]["new_people"]["within"], gens["good"]["verdicts"]
    assert not gens["slow"]["verdicts"]["new_people"]["within"], gens["slow"]["verdicts"]
    table = battery_tables(result)[0]
    assert any("1 of 4 people folds" in row[0] for row in table[2])


def test_a_generator_collapsed_to_the_mean_person_loses_coverage_of_new_people_not_precision():
    train, test = split(people(12, 20, seed=2), held=3)
    rng = np.random.default_rng(4)  # the population's mean person (duration 1 s, skew 1, peak 1), little spread
    collapsed = [bell(int(round(FS * d)), s, p) for d, s, p in rng.normal(1, 0.02, (150, 3))]
    cfg = settings(tests=["coverage", "precision"], modes=["new_people"], repeats=4, floor_draws=8)
    result = B.evaluate_battery({"c": train}, {"c": test}, {"mean person": {"c": collapsed}}, FS, cfg, seed=0)
    s = result["generators"]["mean person"]["scores"]["c"]["new_people"]
    f = result["floor"]["c"]["new_people"]
    assert s["coverage"]["lo"] > f["coverage"]["hi"], (s["coverage"], f["coverage"])
    assert s["precision"]["mean"] < s["coverage"]["mean"]
    from kinegen.evaluation.two_sample import manifold_scores

    x = np.random.default_rng(0).normal(size=(80, 3))
    same = manifold_scores(x[:40], x[40:])
    assert same["coverage"] > 0.7 and same["precision"] > 0.7
    assert manifold_scores(x[:40] * 0.05, x[40:])["coverage"] < 0.3


def test_precision_and_coverage_agree_with_prdc():
    """Our one-thread k-NN balls give prdc's numbers (the reference implementation, MIT)."""
    from prdc import compute_prdc

    from kinegen.evaluation.two_sample import manifold_scores

    rng = np.random.default_rng(5)
    real, fake = rng.normal(size=(60, 4)), rng.normal(0.3, 1.2, size=(50, 4))
    mu, sd = real.mean(0), real.std(0) + 1e-9
    ref = compute_prdc((real - mu) / sd, (fake - mu) / sd, 5)
    ours = manifold_scores(fake, real, 5)
    assert ours["precision"] == pytest.approx(ref["precision"]) and ours["coverage"] == pytest.approx(ref["coverage"])
    assert 0 < ours["coverage"] < 1 and 0 < ours["precision"] < 1


def test_the_familywise_range_keeps_new_trials_of_the_same_people_within_a_way_of_many_cells():
    """Simulated floors: per cell 10 real draws and one new draw of the same distribution (new trials
    of the same people, one number per cell). Read per cell (the central 95 % of 10 draws), a way of
    28 cells fails such a set most of the time; read family-wise, about alpha of the time."""
    rng = np.random.default_rng(0)
    sims, cells = 2000, 28
    fails = {r: 0 for r in B.FLOOR_RANGES}
    for _ in range(sims):
        floors, new = rng.normal(0.5, 0.03, (cells, 10)), rng.normal(0.5, 0.03, cells)
        for r in B.FLOOR_RANGES:
            rule = B.Rule(r, 0.05)
            fails[r] += any(not (lo <= x <= hi) for x, (lo, hi) in zip(new, (rule.range(f, 2 * cells) for f in floors)))
    assert fails["draws"] / sims > 0.8, fails
    assert 0.01 < fails["familywise"] / sims < 0.08, fails
    draws = rng.normal(0.5, 0.03, 10)
    wide, narrow = B.Rule("familywise", 0.05).range(draws, 48), B.Rule("familywise", 0.05).range(draws, 4)
    assert wide[0] < narrow[0] < narrow[1] < wide[1]  # more judgements, a wider range for each
    with pytest.raises(Exception, match="floor_range"):
        B.Rule.of(OmegaConf.create({"floor_range": "percentile"}))
    with pytest.raises(Exception, match="alpha"):
        B.Rule.of(OmegaConf.create({"alpha": 1.5}))


def test_rejudged_reads_every_floor_range_by_the_rule_it_is_given(population):
    """One stored result, judged per cell and then family-wise: the family-wise floors are wider
    everywhere (shared, the generator's, the power check's), the result says by which rule, and a
    generator told apart by a margin the per-cell rule calls real but the family-wise one does not
    turns within; one told apart by far stays told apart."""
    train, test = population
    idx = np.random.default_rng(1).choice(len(train), 60, replace=False)
    slower = [B.stretched(train.profiles[i], 1.06) for i in idx]  # told apart by shape per cell (+2.7 floor SDs)
    much = [B.stretched(train.profiles[i], 1.13) for i in idx]  # +6 floor SDs
    result = B.evaluate_battery({"c": train}, {"c": test}, {"slower": {"c": slower}, "much": {"c": much}}, FS,
                                settings(tests=["shape", "native"], floor_draws=10), seed=0, held_out=False)
    assert result["rule"]["floor_range"] == "draws"
    per_cell = json.loads(json.dumps(result))
    wide = B.rejudged(json.loads(json.dumps(result)), B.Rule("familywise", 0.05))
    assert wide["rule"] == {"floor_range": "familywise", "alpha": 0.05}
    for t, f in wide["floor"]["c"]["fitted"].items():
        old = per_cell["floor"]["c"]["fitted"][t]
        assert f["lo"] < old["lo"] and f["hi"] > old["hi"] and f["draws"] == old["draws"], (t, f, old)
        assert wide["generators"]["slower"]["floor"]["c"]["fitted"][t]["hi"] == f["hi"]
    for d in wide["power"]["fitted"]["differences"].values():
        assert all(v["floor_hi"] == wide["floor"]["c"]["fitted"][t]["hi"] for t, v in d["tests"].items())
    assert wide["generators"]["much"]["verdicts"]["fitted"]["told_apart"]
    assert per_cell["generators"]["slower"]["verdicts"]["fitted"]["told_apart"] == ["shape (c)"]
    assert wide["generators"]["slower"]["verdicts"]["fitted"]["within"]
    again = B.rejudged(json.loads(json.dumps(wide)))  # judged again by the rule it carries: unchanged
    assert again["generators"] == wide["generators"] and again["floor"] == wide["floor"]


def conditions(n_people: int, n_cond: int, trial_seed: int) -> B.Sample:
    """Like the surrogate: each person does each of n_cond conditions once per set, and a condition
    (its own duration and skew) matters more than a trial's noise, so the same condition drawn
    again (trial_seed) is a near-twin; the people and their conditions are fixed."""
    fixed, rng = np.random.default_rng(42), np.random.default_rng(trial_seed)
    profiles, subjects = [], []
    for k in range(n_people):
        for dur, skew in zip(fixed.normal(1.0, 0.15, n_cond), fixed.normal(1.0, 0.15, n_cond)):
            n = int(round(FS * dur * rng.normal(1, 0.015)))
            profiles.append(bell(n, skew * rng.normal(1, 0.015), rng.normal(1.0, 0.02)))
            subjects.append(f"P{k}")
    return B.Sample(profiles, np.array(subjects))


def test_where_each_condition_appears_once_the_floor_of_new_trials_sits_where_new_trials_read():
    """Two halves of such a set hold no repeat of a condition; new trials of the same people do, so
    they read nearer the training trials than one half does to the other (the surrogate's case,
    docs/evaluation.md round 10: there the simulator's new trials read below the halves' floor).
    The floor drawn from other new trials (`fresh`) sits lower, where a third set of new trials
    reads, and that set is within it."""
    train, fresh, new = conditions(10, 16, 0), [conditions(10, 16, 1), conditions(10, 16, 2)], conditions(10, 16, 3)
    cfg = settings(tests=["native"], floor_draws=10, repeats=5, max_per_side=120)
    run = lambda **kw: B.evaluate_battery({"c": train}, {"c": conditions(2, 16, 9)}, {"new": {"c": new.profiles}}, FS,
                                          cfg, seed=0, held_out=False, **kw)
    halves, judged = run(), run(fresh={"c": fresh})
    assert halves["fitted_floor"] == "halves" and judged["fitted_floor"] == "fresh"
    reads = judged["generators"]["new"]["scores"]["c"]["fitted"]["native"]["mean"]
    lower, upper = (r["floor"]["c"]["fitted"]["native"]["mean"] for r in (judged, halves))
    assert lower < upper - 0.03 and abs(reads - lower) < abs(reads - upper), (reads, lower, upper)
    assert judged["generators"]["new"]["verdicts"]["fitted"]["within"], judged["generators"]["new"]["verdicts"]


def test_the_fitted_floor_setting_is_checked_against_the_data():
    from kinegen.data.fresh import wants_fresh

    recorded, simulated = OmegaConf.create({"name": "handovers"}), OmegaConf.create({"name": "s", "surrogate": {"seed": 0}})
    assert wants_fresh(simulated, OmegaConf.create({"fitted_floor": "auto"}))
    assert not wants_fresh(recorded, OmegaConf.create({"fitted_floor": "auto"}))
    assert not wants_fresh(simulated, OmegaConf.create({"fitted_floor": "halves"}))
    with pytest.raises(Exception, match="fitted_floor"):
        wants_fresh(recorded, OmegaConf.create({"fitted_floor": "fresh"}))
    with pytest.raises(Exception, match="fitted_floor"):
        wants_fresh(simulated, OmegaConf.create({"fitted_floor": "twins"}))


def test_the_energy_test_tells_a_changed_population_apart_that_the_same_people_pass(population):
    """A population one person-level shift off (every trial 15 % longer and more skewed) is above
    the energy test's floor in the trial-level way; another draw of the same trials is inside it;
    the statistic is symmetric and 0 for a set against itself."""
    train, test = population
    rng = np.random.default_rng(5)
    shifted = [bell(int(round(len(p) * 1.15)), 1.15, p.max()) for p in train.profiles[:60]]
    same = train.take(rng.choice(len(train), 60, replace=False)).profiles
    result = B.evaluate_battery({"c": train}, {"c": test}, {"shifted": {"c": shifted}, "same": {"c": same}}, FS,
                                settings(tests=["energy"], floor_draws=10), seed=0)
    floor = result["floor"]["c"]["fitted"]["energy"]
    got = {g: result["generators"][g]["scores"]["c"]["fitted"]["energy"] for g in ("shifted", "same")}
    assert got["shifted"]["lo"] > floor["hi"], (got, floor)
    assert got["same"]["lo"] <= floor["hi"], (got, floor)
    a, b = B.Sample.synthetic(shifted[:30]), B.Sample.synthetic(same[:30])
    assert B._energy(a, b, FS, settings(), 0) == pytest.approx(B._energy(b, a, FS, settings(), 0))
    assert B._energy(a, a, FS, settings(), 0) == pytest.approx(0.0, abs=1e-9)


def test_the_centred_new_people_floor_keeps_the_spread_and_takes_the_mean_of_all_the_other_people():
    """Per fold and test the centred floor's draws are the halves' draws shifted by one constant, to
    the mean of all the other people against the fold; a misspelt setting is named."""

    real = people(12, 15, seed=8)
    train, test = split(real, held=3)
    folds, size = B.fold_plan(train, test, 60, 60)
    common = dict(tests=["shape", "energy"], floor_draws=6, centre_draws=4)
    halves = B.floors(train, folds, size, FS, settings(new_people_floor="halves", **common), 0, "c", modes=("new_people",))
    moved = B.floors(train, folds, size, FS, settings(new_people_floor="centred", **common), 0, "c", modes=("new_people",))
    whole = B._fold_draws(folds, size, FS, settings(**common), 0, 4, ("c", "new_people", "centre"), B.all_other_people)
    for k, draws in moved["new_people_folds"].items():
        for t in ("shape", "energy"):
            shift = np.array([d[t] for d in draws]) - np.array([d[t] for d in halves["new_people_folds"][k]])
            assert np.allclose(shift, shift[0])  # one shift: the spread is the halves'
            assert np.mean([d[t] for d in draws]) == pytest.approx(np.mean([d[t] for d in whole[k]]))
    assert moved["new_people"]["energy"]["mean"] != pytest.approx(halves["new_people"]["energy"]["mean"])
    with pytest.raises(KinegenError, match="new_people_floor"):
        B.floors(train, folds, size, FS, settings(new_people_floor="thirds"), 0, "c", modes=("new_people",))


def test_a_fold_set_larger_than_the_fold_is_subsampled_by_each_repeat_one_of_its_size_is_one_draw():
    """Why `stage=crossfit` draws `crossfit.set_size` a class (more than the fold holds): the
    new-people way reads n = the fold's trials a side and subsamples each repeat from the set, so a
    set of exactly n is read as one draw by every repeat (an interval blind to the draws' spread),
    a larger one as a fresh subsample each time, as fold 0's trained set and the floor's draws are."""
    real = people(12, 15, seed=8)
    train, test = split(real, held=2)
    names = sorted(set(train.subjects))
    people_folds = [sorted(set(test.subjects))] + [names[i::3] for i in range(3)]
    everyone = train + test

    def others(group, n):  # a "generator": n of the other people's trials
        pool = everyone.without_people(group).profiles
        return [pool[i] for i in np.random.default_rng(len(group)).choice(len(pool), n, replace=n > len(pool))]

    fold_n = {k: int(np.isin(everyone.subjects, g).sum()) for k, g in enumerate(people_folds)}
    spread, short = {}, {}
    for label, times, how in (("one draw", 1, "overlapping"), ("subsampled", 2, "overlapping"),
                              ("too few for own rows", 2, "disjoint"), ("own rows", 4, "disjoint")):
        cfg = settings(tests=["coverage"], modes=["new_people"], repeats=4, floor_draws=6, synthetic_draws=how,
                       streams="shared")  # shared: every label read on the same draws
        result = B.evaluate_battery({"c": train}, {"c": test}, {label: {"c": others(people_folds[0], times * fold_n[0])}},
                                    FS, cfg, seed=0, people=people_folds,
                                    crossfit={label: {k: {"c": others(people_folds[k], times * fold_n[k])}
                                                      for k in (1, 2, 3)}})
        assert result["sizes"]["c"]["folds"] == {str(k): n for k, n in fold_n.items()}
        spread[label] = np.ptp(result["generators"][label]["scores"]["c"]["new_people"]["coverage"]["draws"])
        short[label] = result["generators"][label]["overlapping"]
    assert spread["one draw"] == 0.0 and spread["subsampled"] > 0.0 and spread["own rows"] > 0.0, spread
    # disjoint where the set holds repeats x n; a smaller set falls back and is named as such
    assert short == {"one draw": ["new_people"], "subsampled": ["new_people"], "too few for own rows": ["new_people"],
                     "own rows": []}, short
    assert spread["too few for own rows"] == spread["subsampled"]  # the fallback is the first design's draws
    with pytest.raises(KinegenError, match="synthetic_draws"):
        B.evaluate_battery({"c": train}, {"c": test}, {"g": {"c": others(people_folds[0], fold_n[0])}}, FS,
                           settings(tests=["coverage"], modes=["new_people"], synthetic_draws="fresh"), seed=0,
                           people=people_folds)


def test_disjoint_draws_read_each_row_of_the_synthetic_set_once_and_the_board_says_when_they_cannot():
    """`synthetic_draws: disjoint`: the repeats' rows are chunks of one permutation (each row read
    by one repeat, every repeat n rows), so the draws differ by the generator's own sampling, not
    only by which of one set's rows were read (round 21: one set of 150 a fold held fpca's duration
    spread 2.3 of its own sampling SDs off); too small a set, or `overlapping`, gives None (each
    repeat subsamples the set), and the report names the generators read so."""
    from kinegen.evaluation.battery_report import draws_note

    x = B.Sample.synthetic([np.full(3, float(i)) for i in range(23)])
    chunks = B.own_rows(x, 5, 4, "disjoint", np.random.default_rng(0))
    rows = [float(p[0]) for c in chunks for p in c.profiles]
    assert [len(c) for c in chunks] == [5] * 4 and len(set(rows)) == 20 and set(rows) <= set(range(23))
    assert B.own_rows(x, 6, 4, "disjoint", np.random.default_rng(0)) is None  # 24 rows needed
    assert B.own_rows(x, 5, 4, "overlapping", np.random.default_rng(0)) is None
    assert B.sets_read(settings(repeats=5)) == 5 and B.sets_read(settings(repeats=5, synthetic_draws="overlapping")) == 1
    result = {"synthetic_draws": "disjoint", "generators": {"a": {"overlapping": []}, "b": {"overlapping": ["fitted"]}}}
    assert "b: subsamples of one set" in draws_note(result, "fitted", ["a", "b"])
    assert "subsamples" not in draws_note(result, "new_people", ["a", "b"])
    assert "blind" in draws_note({"synthetic_draws": "overlapping", "generators": {}}, "fitted", ["a"])


def test_the_forest_tests_tell_a_changed_population_apart_that_the_same_people_pass(population):
    """The second tests' learner (a random forest on the DCT and on the native-rate features): a
    population one person-level shift off is above each floor in the trial-level way; copies of the
    training trials are not told apart."""
    train, test = population
    rng = np.random.default_rng(5)
    shifted = [bell(int(round(len(p) * 1.15)), 1.15, p.max()) for p in train.profiles[:60]]
    same = train.take(rng.choice(len(train), 60, replace=False)).profiles
    result = B.evaluate_battery({"c": train}, {"c": test}, {"shifted": {"c": shifted}, "same": {"c": same}}, FS,
                                settings(tests=["forest_dct", "forest_native"], forest_trees=20, floor_draws=4, repeats=2,
                                         modes=["fitted"]), seed=0)
    for test_name in ("forest_dct", "forest_native"):
        floor = result["floor"]["c"]["fitted"][test_name]
        got = {g: result["generators"][g]["scores"]["c"]["fitted"][test_name] for g in ("shifted", "same")}
        assert got["shifted"]["lo"] > floor["hi"], (test_name, got, floor)
        assert got["same"]["lo"] <= floor["hi"], (test_name, got, floor)
    assert result["generators"]["shifted"]["verdicts"]["fitted"]["told_apart"]
    assert not result["generators"]["same"]["verdicts"]["fitted"]["told_apart"]


def test_shared_streams_read_two_generators_on_the_same_draws_so_one_set_reads_alike_under_two_names(population):
    """stage=ablation's paired comparison (`streams: shared`): the same set under two names reads the
    same numbers on every draw, where under streams of their own it reads two draws' numbers (the
    same fit read 0.608 and 0.619 under two rows' names, round 17); a misspelt value is located."""
    train, test = population
    same = people(9, 20, seed=5).profiles
    for streams, alike in (("shared", True), ("generator", False)):
        cfg = settings(tests=["coverage", "spread"], repeats=3, floor_draws=2, power={"draws": 1}, streams=streams)
        got = B.evaluate_battery({"c": train}, {"c": test}, {"a": {"c": same}, "b": {"c": same}}, FS, cfg, seed=0)
        a, b = (got["generators"][g]["scores"]["c"] for g in ("a", "b"))
        assert got["streams"] == streams
        for mode in ("new_people", "fitted"):
            assert (a[mode]["coverage"]["draws"] == b[mode]["coverage"]["draws"]) is alike, (streams, mode)
    with pytest.raises(Exception, match="evaluation.battery.streams"):
        B.evaluate_battery({"c": train}, {"c": test}, {"a": {"c": same}}, FS, settings(streams="paired"), seed=0)
