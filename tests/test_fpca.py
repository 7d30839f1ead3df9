"""The functional-PCA baseline: a smooth basis from the data, a mixture chosen by held-out
likelihood, the people's own clusters kept."""

from __future__ import annotations

import numpy as np
from omegaconf import OmegaConf

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation import battery as B
from kinegen.generators.base import Condition
from kinegen.generators.fpca import FPCA
from kinegen.scheme import Scheme

FS = 60.0


def clustered_people(n_people: int = 8, per_person: int = 25, seed: int = 0) -> ProfileSet:
    """People far apart in duration and skew, their own trials close together (one class); each
    profile cut where it is under 5 % of its peak, as the data chain segments real ones."""
    rng = np.random.default_rng(seed)
    profiles, subjects = [], []
    for k in range(n_people):
        dur, skew = rng.normal(1.0, 0.2), rng.normal(1.0, 0.25)
        for _ in range(per_person):
            n = int(round(FS * dur * rng.normal(1, 0.02)))
            tau = (np.arange(n) + 0.5) / n
            a, b = 2.0 * skew * rng.normal(1, 0.02), 2.0 / skew
            v = tau ** a * (1 - tau) ** b
            v = v[v >= 0.05 * v.max()]
            profiles.append(0.6 * rng.normal(1, 0.03) * v / v.max())
            subjects.append(f"P{k}")
    return ProfileSet(profiles, FS, {"class_name": np.full(len(profiles), "all"), "subject": np.array(subjects)})


def test_fpca_keeps_the_peoples_clusters_where_one_gaussian_blurs_them():
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people()
    model = FPCA().fit(real, scheme, seed=0)
    assert model.chosen != "1" and model.scores_held_out[model.chosen] > model.scores_held_out["1"]
    rng = np.random.default_rng(1)
    condition = Condition.of_class(scheme, scheme.classes[0])
    fitted = model.sample(len(real), condition, rng)
    one = FPCA(max_mixture=1)
    one._candidates = lambda n_people, rows: ["1"]  # the same model with one Gaussian: people blurred
    blurred = one.fit(real, scheme, seed=0).sample(len(real), condition, rng)
    cfg = OmegaConf.create({"tests": ["shape"], "modes": ["fitted"], "folds": 5, "grid": 32, "rounds": 30,
                            "repeats": 4, "floor_draws": 8, "max_per_side": 100,
                            "power": {"stretch": 0.1, "jerk_noise": 0.02, "draws": 1}})
    sample = B.Sample(real.profiles, real.meta["subject"])
    result = B.evaluate_battery({"c": sample}, {"c": sample}, {"fpca": {"c": fitted}, "one": {"c": blurred}}, FS, cfg,
                                seed=0, held_out=False)
    v = {g: result["generators"][g]["verdicts"]["fitted"] for g in ("fpca", "one")}
    assert v["fpca"]["within"] and not v["one"]["within"], v
    jerk = lambda ps: np.median([np.abs(np.diff(p, 2)).max() / p.max() for p in ps])
    assert jerk(fitted) < 2 * jerk(real.profiles)  # the spline through the grid adds no roughness


def test_fpca_samples_as_one_person_or_as_a_new_person():
    """As person k: closer (two-sample AUC lower) to person k's trials than to another person's. As a
    new person: not as close to any one training person as that person's own other trials are."""
    from kinegen.errors import KinegenError
    from kinegen.evaluation.two_sample import classifier_auc, shape_features

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=8, per_person=40, seed=3)
    model = FPCA().fit(real, scheme, seed=0)
    cls = scheme.classes[0]
    feats = lambda ps: shape_features(ps, FS)
    own = {p: feats(real.select(real.meta["subject"] == p).profiles) for p in model.persons["names"]}
    rng = np.random.default_rng(2)
    as_p0 = feats(model.sample(40, Condition(scheme.levels_of(cls), cls, person="P0"), rng))
    auc = {p: classifier_auc(as_p0, own[p], seed=0) for p in own}
    assert auc["P0"] < min(v for p, v in auc.items() if p != "P0"), auc
    new = feats(model.sample(40, Condition(scheme.levels_of(cls), cls, person="new"), rng))
    halves = [classifier_auc(f[::2], f[1::2], seed=0) for f in own.values()]  # a person's own other trials
    assert min(classifier_auc(new, f, seed=0) for f in own.values()) > max(halves), halves
    try:
        model.sample(2, Condition(scheme.levels_of(cls), cls, person="P99"), rng)
    except KinegenError as exc:
        assert "sample.person" in str(exc) and "P0" in str(exc)
    else:
        raise AssertionError("an unknown person was sampled")


def test_a_person_asked_of_a_generator_that_does_not_model_people_is_located(compose_cfg):
    from kinegen.errors import KinegenError
    from kinegen.generators.promp import ProMP
    from kinegen.stages.sample import requested

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=10)
    cls = scheme.classes[0]
    model = ProMP(n_basis=4).fit(real, scheme)
    try:
        model.sample(2, Condition(scheme.levels_of(cls), cls, person="new"), np.random.default_rng(0))
    except KinegenError as exc:
        assert "sample.person" in str(exc) and "fpca" in str(exc)
    else:
        raise AssertionError("promp took a person")
    study = Scheme.from_config(compose_cfg().scheme)
    assert requested(compose_cfg("class=W2-C", "sample.person=new"), study).person == "new"
    assert requested(compose_cfg("class=W2-C"), study).person is None  # population, the default
