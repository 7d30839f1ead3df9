import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation.bank import reverse_within_lengths
from kinegen.evaluation.classifier import BankClassifier
from kinegen.evaluation.discrimination import confusion, train_jobs
from kinegen.evaluation.features import compare_features
from kinegen.evaluation.protocol import SCHEMES, Job, Pool, build_pool, cv_jobs
from kinegen.evaluation.scores import timegan_scores
from kinegen.kinematics import features
from kinegen.nn.fused_rnn import available
from tests.conftest import CLASS_NAMES, STUDY

TASKS = [t.name for t in STUDY.tasks]  # the paper's six and "4 classes"
FOUR_CLASS = STUDY.class_task.name


def min_jerk_speed(duration: float, distance: float, fs: float = 22.0) -> np.ndarray:
    t = np.arange(int(round(duration * fs)) + 1) / fs
    tau = t / duration
    return distance / duration * 30 * tau ** 2 * (1 - tau) ** 2


def test_features_of_an_analytic_minimum_jerk_profile():
    v = min_jerk_speed(2.0, 0.6)
    f = features(v, 22.0)
    assert f["MD"] == pytest.approx(len(v) / 22.0)
    assert f["AD/MD"] == pytest.approx(0.5, abs=0.01)
    assert f["PA"] == pytest.approx(1.875 * 0.6 / 2.0, rel=1e-3)


def test_feature_comparison_separates_same_from_different():
    rng = np.random.default_rng(0)
    a = {"W1-NC": [min_jerk_speed(d, 0.6) for d in rng.normal(1.5, 0.1, 80)]}
    b = {"W1-NC": [min_jerk_speed(d, 0.6) for d in rng.normal(1.5, 0.1, 80)]}
    c = {"W1-NC": [min_jerk_speed(d, 0.6) for d in rng.normal(3.0, 0.1, 80)]}
    same, diff = compare_features(a, b, 22.0)["W1-NC"]["MD"], compare_features(a, c, 22.0)["W1-NC"]["MD"]
    assert same["ks_pvalue"] > 0.01 and diff["ks_pvalue"] < 1e-10
    assert diff["wasserstein"] == pytest.approx(1.5, abs=0.1) and same["wasserstein"] < 0.1


def _toy_pool(n: int = 120, seed: int = 0, held_out: int = 0) -> Pool:
    """Real and synthetic halves; class decided by duration, a trivially separable toy set.

    12 subjects; held_out > 0 moves that many subjects' real trials into the held-out test part.
    """
    rng = np.random.default_rng(seed)
    names = np.array(CLASS_NAMES)[rng.integers(0, 4, 2 * n)]
    durations = np.where(np.char.endswith(names.astype(str), "-C"), 2.5, 1.0) * np.where(
        np.char.startswith(names.astype(str), "W2"), 1.4, 1.0) + rng.normal(0, 0.03, 2 * n)
    profiles = [min_jerk_speed(d, 0.6) for d in durations]
    subjects = np.array([f"S{i % 12}" for i in range(n)])
    real = ProfileSet(profiles[:n], 22.0, {"class_name": names[:n], "subject": subjects})
    synth = {c: ProfileSet([p for p, k in zip(profiles[n:], names[n:]) if k == c], 22.0) for c in CLASS_NAMES}
    if not held_out:
        return build_pool(real, None, synth, STUDY)
    test = np.isin(subjects, [f"S{i}" for i in range(held_out)])
    return build_pool(real.select(~test), real.select(test), synth, STUDY)


def test_held_out_subjects_are_only_tested_on_and_folds_keep_subjects_together():
    pool = _toy_pool(held_out=3)
    assert pool.held_out and not np.any(pool.real_train & pool.real_test)
    for task in TASKS:
        tstr = cv_jobs(pool, task, "TSTR", folds=5)
        trts = cv_jobs(pool, task, "TRTS", folds=5, folds_by="subject")
        for job in tstr:  # the generator's data trains, the held-out people test
            assert np.all(pool.source[job.train] == "synthetic") and np.all(pool.real_test[job.test])
        for job in trts:
            assert np.all(pool.real_train[job.train]) and np.all(pool.real_train[job.val])
            assert np.all(pool.real_test[job.real_test]) and np.all(pool.source[job.test] == "synthetic")
            assert not set(pool.subject[job.train]) & set(pool.subject[job.val])  # no person on both sides
        vals = np.concatenate([j.val for j in trts])
        assert len(vals) == len(set(vals)) == np.sum((trts[0].labels >= 0) & pool.real_train)
    trial_folds = cv_jobs(pool, "all, careful/not careful", "TRTS", folds=5, folds_by="trial")
    assert any(set(pool.subject[j.train]) & set(pool.subject[j.val]) for j in trial_folds)  # the paper's folds mix


def test_paper_protocol_tests_on_the_trials_the_generator_saw():
    pool = _toy_pool()
    assert not pool.held_out and np.array_equal(pool.real_train, pool.real_test)
    assert all(j.real_test is None for j in cv_jobs(pool, FOUR_CLASS, "TRTS", folds=5, folds_by="trial"))


def test_splits_never_leak_the_test_source():
    pool = _toy_pool()
    for scheme, (train_source, test_source) in SCHEMES.items():
        for task in TASKS:
            jobs = cv_jobs(pool, task, scheme, folds=5, folds_by="trial")
            assert len(jobs) == 5
            for job in jobs:
                assert np.all(pool.source[job.train] == train_source) and np.all(pool.source[job.val] == train_source)
                assert np.all(pool.source[job.test] == test_source)
                assert not set(job.train) & set(job.val)
                assert np.all(job.labels[np.concatenate([job.train, job.val, job.test])] >= 0)
            vals = np.concatenate([j.val for j in jobs])
            assert len(vals) == len(set(vals)) == np.sum((job.labels >= 0) & (pool.source == train_source))


CFG = OmegaConf.create({"units": 16, "fc_units": 16, "lr": 3e-3, "batch_size": 16, "epochs": 30, "folds": 5,
                        "impl": "auto", "min_steps": 0, "balanced": True})


def test_classifier_learns_a_separable_set_and_not_shuffled_labels():
    pool = _toy_pool()
    task = "all, careful/not careful"
    jobs = cv_jobs(pool, task, "TRTS", folds=5, folds_by="trial")[:2]
    labels = jobs[0].labels
    # controls train on shuffled labels and are tested against the true ones; each shuffle gives
    # half of each true class each label, so no agreement with the truth is left to learn. One
    # control can still land near 0 or 100 % by an arbitrary function of duration (the toy classes
    # differ by duration alone), in either direction with equal chance: their mean is the test.
    controls, rng = [], np.random.default_rng(1)
    for k in range(10):
        shuffled = labels.copy()
        for c in (0, 1):
            members = rng.permutation(jobs[0].train[labels[jobs[0].train] == c])
            shuffled[members] = np.arange(len(members)) % 2
        controls.append(Job("TRTS", task, 9 + k, shuffled, jobs[0].train, jobs[0].val, jobs[0].test))
    results, _ = train_jobs(pool, jobs + controls, 2, CFG, seed=0, description="toy", progress=False)
    assert results[0]["val_acc"] > 95 and results[1]["test_acc"] > 95
    true_test = [100 * np.mean(r["test_pred"] == labels[jobs[0].test]) for r in results[2:]]
    assert 20 < np.mean(true_test) < 80  # about chance on the true labels, on average


def test_reference_scores_and_the_majority_flag():
    from kinegen.evaluation.discrimination import cell, reference_scores

    pool = _toy_pool(held_out=3)
    jobs = cv_jobs(pool, "all, careful/not careful", "TRTS", folds=5)
    # a "classifier" that always says 0: its cells must sit at the majority rate and be flagged
    results = [{"val_acc": 100 * np.mean(j.labels[j.val] == 0), "test_acc": 100 * np.mean(j.labels[j.test] == 0),
                "real_test_acc": 100 * np.mean(j.labels[j.real_test] == 0)} for j in jobs]
    reference_scores(pool, jobs, results)
    for r, j in zip(results, jobs):
        majority = np.bincount(j.labels[j.train]).argmax()
        assert r["test_majority"] == pytest.approx(100 * np.mean(j.labels[j.test] == majority))
        assert r["real_test_features"] > 95  # duration separates careful from not careful
    flagged = cell(results, "real_test")
    assert flagged["features"][0] > 95
    assert flagged["at_majority"] == (flagged["acc"][0] <= flagged["majority"][0] + 2)
    good = cell([{**r, "real_test_acc": 100.0} for r in results], "real_test")
    assert not good["at_majority"]


def test_confusion_matrix_rows_sum_to_100():
    m = confusion(np.array([0, 0, 1, 2, 3, 3]), np.array([0, 1, 1, 2, 3, 0]), 4)
    np.testing.assert_allclose(m.sum(axis=1), 100)
    assert m[0, 0] == 50 and m[2, 2] == 100


def test_reverse_within_lengths_keeps_padding_in_place():
    seq = torch.arange(5.0).view(5, 1, 1).repeat(1, 2, 1)
    out = reverse_within_lengths(seq, torch.tensor([3, 5]))
    assert out[:, 0, 0].tolist() == [2, 1, 0, 3, 4] and out[:, 1, 0].tolist() == [4, 3, 2, 1, 0]


@pytest.mark.skipif(not available(), reason="no C compiler for the fused kernels")
def test_bank_fused_and_stock_agree_and_models_stay_independent():
    torch.manual_seed(0)
    x, lengths = torch.rand(3, 4, 12, dtype=torch.float64), torch.randint(2, 13, (3, 4))
    stock = BankClassifier(3, 2, units=8, fc_units=8, impl="stock").double()
    fused = BankClassifier(3, 2, units=8, fc_units=8, impl="fused").double()
    fused.load_state_dict(stock.state_dict())
    a, b = stock(x, lengths), fused(x, lengths)
    assert torch.allclose(a, b, atol=1e-10)
    ga = torch.autograd.grad(a[1].sum(), list(stock.parameters()))
    gb = torch.autograd.grad(b[1].sum(), list(fused.parameters()))
    for p, q in zip(ga, gb):
        assert torch.allclose(p, q, atol=1e-10)
        assert p[0].abs().max() == 0 and p[2].abs().max() == 0  # model 1's loss touches only model 1


SCORE_CFG = OmegaConf.create({"repeats": 2, "units": 8, "lr": 1e-2, "batch_size": 32, "discriminator_steps": 150,
                              "predictor_steps": 150, "test_fraction": 0.3, "impl": "auto"})


def test_discriminative_score_near_zero_for_same_and_half_for_different_distributions():
    rng = np.random.default_rng(0)
    draw = lambda mean, n=100: [min_jerk_speed(d, 0.6) for d in rng.normal(mean, 0.1, n)]
    real = {"W1-NC": draw(1.5), "W2-C": draw(1.5)}
    synthetic = {"W1-NC": draw(1.5), "W2-C": [0.5 * p[::-1] ** 0.5 for p in draw(3.0)]}
    scores = timegan_scores(real, synthetic, SCORE_CFG, seed=0, progress=False)
    assert scores["discriminative"]["W1-NC"][0] < 0.15
    assert scores["discriminative"]["W2-C"][0] > 0.4
    assert scores["predictive"]["W1-NC"][0] < scores["predictive"]["W2-C"][0]


def test_pool_predictions_do_not_depend_on_the_memory_bound_chunking():
    torch.manual_seed(0)
    bank = BankClassifier(3, 2, units=8, fc_units=8)
    rng = np.random.default_rng(0)
    x, lengths = rng.random((23, 17)).astype(np.float32), rng.integers(2, 18, 23)
    whole = bank.predict_pool(x, lengths)
    small = bank.predict_pool(x, lengths, row_steps=3 * 17 * 2)  # two sequences per chunk
    assert whole.shape == (3, 23, 2) and np.allclose(whole, small, atol=1e-6)


def test_real_trained_classifiers_are_trained_once_and_shared_by_every_generator():
    from kinegen.evaluation.discrimination import discriminating_power

    cfg = OmegaConf.merge(CFG, {"epochs": 2, "folds": 3, "folds_by": "subject"})
    first, second = _toy_pool(96, seed=0, held_out=3), _toy_pool(96, seed=0, held_out=3)
    # the second generator: the same synthetic sequences under shuffled classes (a generator that
    # ignores its condition), the same real part
    syn = np.flatnonzero(second.source == "synthetic")
    perm = np.random.default_rng(5).permutation(syn)
    second.x[syn], second.lengths[syn] = second.x[perm], second.lengths[perm]
    banks: dict = {}
    a = discriminating_power(first, cfg, seed=0, progress=False, real_banks=banks)
    b = discriminating_power(second, cfg, seed=0, progress=False, real_banks=banks)
    assert a["n_trained"] == a["n_classifiers"] == 42 and b["n_trained"] == 21  # only its TSTR banks
    for task in a["tables"]:  # the same real-trained models on the same held-out people
        assert a["tables"][task]["TRTR"] == b["tables"][task]["TRTR"]
    assert any(a["tables"][t]["TRTS"]["test"]["acc"] != b["tables"][t]["TRTS"]["test"]["acc"] for t in a["tables"])


def test_a_one_property_scheme_gets_its_tstr_gap_from_the_all_classes_task():
    # its one property task is the all-classes task, so the property tables are empty
    from kinegen.evaluation import leaderboard

    per_class = {c: {k: 0.5 for k, _, _, how in leaderboard.COLUMNS if how in ("worst", "min")} for c in ("A", "B")}
    task = {"TSTR": {"acc": [0.70, 0.6, 0.8]}, "TRTR": {"acc": [0.82, 0.7, 0.9]}}
    row = leaderboard.row(per_class, {}, task, None)
    assert row["tstr_gap"] == pytest.approx(0.12) and row["classes_tstr"] == pytest.approx(0.70)
    assert np.isnan(leaderboard.row(per_class, None, None, None)["tstr_gap"])
