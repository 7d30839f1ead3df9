"""The person as a condition of the learned shape models and of their duration model: samples as
a training person are that person's, samples as a new person are nobody's in particular."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.generators.base import Condition
from kinegen.generators.persons import drawn_persons
from kinegen.generators.shapes.durations import DurationModel
from kinegen.scheme import Scheme
from tests.test_fpca import FS, clustered_people


def test_the_duration_model_keeps_each_persons_intercept_and_draws_new_ones_from_their_spread():
    """Random intercepts of sd 0.3 beside a within-person sd of 0.1: the fit finds the spread, a
    person's draws sit at their own mean, a new person's spread is the people's, and without
    persons the pooled draws are unchanged."""
    rng = np.random.default_rng(0)
    people, per = 40, 30
    effects = rng.normal(0, 0.3, people)
    persons = np.repeat(np.arange(people), per)
    log_d = 0.4 + effects[persons] + rng.normal(0, 0.1, people * per)
    props = np.zeros((len(log_d), 1))
    model = DurationModel(smoothing="shrunk").fit(log_d, props, persons)
    total = log_d.std()
    assert model.person_sd * total == pytest.approx(effects.std(), rel=0.2)
    draw = lambda who, n=4000: np.log(model.sample(np.zeros((n, 1)), np.random.default_rng(1), np.full(n, who)))
    for j in (0, 7):
        own = draw(j)
        assert own.mean() == pytest.approx(log_d[persons == j].mean(), abs=0.03)
        assert own.std() == pytest.approx(0.1, rel=0.25)  # the within-person spread, not the people's
    assert draw(-1).std() == pytest.approx(total, rel=0.1)  # a new person each: the population's spread
    pooled = DurationModel(smoothing="shrunk").fit(log_d, props)
    a = pooled.sample(np.zeros((50, 1)), np.random.default_rng(2))
    assert np.allclose(a, model.sample(np.zeros((50, 1)), np.random.default_rng(2)))  # persons=None: pooled


def test_population_draws_persons_in_proportion_to_their_trials():
    rng = np.random.default_rng(0)
    idx = drawn_persons(20_000, None, ["a", "b", "c"], [10, 30, 60], "test", rng)
    assert np.bincount(idx) / len(idx) == pytest.approx([0.1, 0.3, 0.6], abs=0.01)
    assert set(drawn_persons(5, "b", ["a", "b", "c"], [1, 1, 1], "test", rng)) == {1}
    assert set(drawn_persons(5, "new", ["a", "b", "c"], [1, 1, 1], "test", rng)) == {-1}


@pytest.mark.slow  # a flow trained for 1500 steps: make test-slow
def test_the_flow_with_person_embeddings_samples_as_one_person_or_as_a_new_person():
    """As person k: closer (two-sample AUC lower) to k's trials than to any other person's; as a new
    person: farther from every training person than that person's own other trials are."""
    import torch

    from kinegen.evaluation.two_sample import classifier_auc, shape_features
    from kinegen.generators.flow.generator import FlowGenerator

    torch.set_num_threads(2)
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=8, per_person=40, seed=3)
    model = FlowGenerator(steps=1500, channels=16, persons="embedding", progress=False).fit(real, scheme, seed=0)
    cls = scheme.classes[0]
    feats = lambda ps: shape_features(ps, FS)
    own = {p: feats(real.select(real.meta["subject"] == p).profiles) for p in sorted(set(real.meta["subject"]))}
    rng = np.random.default_rng(2)
    for who in ("P0", "P3"):
        auc = {p: classifier_auc(feats(model.sample(40, Condition(scheme.levels_of(cls), cls, person=who), rng)),
                                 f, seed=0) for p, f in own.items()}
        assert auc[who] < min(v for p, v in auc.items() if p != who) - 0.1, auc
    new = feats(model.sample(40, Condition(scheme.levels_of(cls), cls, person="new"), rng))
    halves = [classifier_auc(f[::2], f[1::2], seed=0) for f in own.values()]
    assert min(classifier_auc(new, f, seed=0) for f in own.values()) > max(halves), halves
