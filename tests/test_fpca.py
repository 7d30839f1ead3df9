"""The functional-PCA baseline: a smooth basis from the data, a mixture chosen by held-out
likelihood, the people's own clusters kept."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation import battery as B
from kinegen.generators.base import Condition
from kinegen.generators.fpca import FPCA
from kinegen.generators.fpca.basis import on_grid, render
from kinegen.generators.fpca.densities import LocalDensity, MixtureDensity, blend_detail, novelty_ratio
from kinegen.generators.fpca.generator import new_detail
from kinegen.scheme import Scheme

FS = 60.0
# the mixture density is the first design, with its truncated basis (a Gaussian mixture over every
# component of a full basis has more dimensions than a class has trials to estimate it from)
BASIS = {"mixture": {"variance": 0.9999, "max_components": 64}, "local": {}}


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


@pytest.mark.parametrize("density", ["mixture", "local"])
def test_fpca_keeps_the_peoples_clusters_where_one_gaussian_blurs_them(density):
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people()
    model = FPCA(density=density, **BASIS[density]).fit(real, scheme, seed=0)
    if density == "mixture":
        d = model.density
        assert d.picked != "1" and d.scores_held_out[d.picked] > d.scores_held_out["1"]
    rng = np.random.default_rng(1)
    condition = Condition.of_class(scheme, scheme.classes[0])
    fitted = model.sample(len(real), condition, rng)
    one = FPCA(density="mixture", max_mixture=1)
    one._new_density = lambda: type("One", (MixtureDensity,), {"_candidates": lambda self, n, rows: ["1"]})(1)
    blurred = one.fit(real, scheme, seed=0).sample(len(real), condition, rng)  # one Gaussian: people blurred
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


@pytest.mark.parametrize("density", ["mixture", "local"])
def test_fpca_samples_as_one_person_or_as_a_new_person(density):
    """As person k: closer (two-sample AUC lower) to person k's trials than to another person's. As a
    new person: not as close to any one training person as that person's own other trials are."""
    from kinegen.errors import KinegenError
    from kinegen.evaluation.two_sample import classifier_auc, shape_features

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=8, per_person=40, seed=3)
    model = FPCA(density=density, **BASIS[density]).fit(real, scheme, seed=0)
    cls = scheme.classes[0]
    feats = lambda ps: shape_features(ps, FS)
    own = {p: feats(real.select(real.meta["subject"] == p).profiles) for p in sorted(set(real.meta["subject"]))}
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


def test_the_grid_round_trip_keeps_a_smooth_profile():
    """on_grid then render (cubic both ways) gives back a smooth profile's own samples: a linear
    resampling there put kinks at the samples that the native-rate test read as jerk."""
    for n in (12, 31, 80):
        tau = (np.arange(n) + 0.5) / n
        v = np.sin(np.pi * tau) ** 2 * (1 + 0.3 * tau)
        back = render(on_grid(v, 64) / v.max(), n, v.max())
        assert np.max(np.abs(back - v)) < 2e-3 * v.max(), n
        linear = render(np.interp((np.arange(64) + 0.5) / 64, tau, v) / v.max(), n, v.max())
        assert np.max(np.abs(np.diff(back - v, 3))) < np.max(np.abs(np.diff(linear - v, 3))), n


def test_local_smoothing_auto_is_the_least_noise_as_new_as_unseen_trials():
    """On an inner split: no smoothing copies (novelty ratio near 0); the ratio grows with the
    smoothing; auto takes the least smoothing that reaches the target, and the saved model draws the
    same samples after a load."""
    rng = np.random.default_rng(0)
    persons = np.repeat([f"P{k}" for k in range(6)], 40)
    x = rng.normal(0, 1, (len(persons), 4)) + 3 * rng.normal(0, 1, (6, 4))[np.repeat(np.arange(6), 40)]
    auto = LocalDensity(neighbours=8, shrunk=False).fit(x, persons, seed=0)
    assert auto.k == 8 and list(auto.ratios) == ["8"]
    ratios = {float(h): v for h, v in auto.ratios["8"].items()}
    hs = sorted(ratios)
    assert ratios[hs[0]] < 0.3 and ratios[hs[-1]] > 1.2, ratios
    assert all(ratios[a] < ratios[b] + 0.1 for a, b in zip(hs, hs[1:])), ratios  # grows (up to draw noise)
    first = min(h for h in hs if ratios[h] >= 1.0)
    below = max(h for h in hs if h < first)
    assert below <= auto.h <= first, (auto.h, ratios)
    copies = LocalDensity(neighbours=8, smoothing=0.0).fit(x, persons, seed=0).draw(50, None, rng)
    assert novelty_ratio(copies, x, x[::7] + 0.5) < 1e-6  # every draw is a fitted trial
    both = LocalDensity(shrunk=False).fit(x, persons, seed=0)  # neighbours auto: the most precise reaching 1
    reached = [k for k, r in both.ratios.items() if max(r.values()) >= 1.0]
    assert str(both.k) in reached and both.precision[str(both.k)] == max(both.precision[k] for k in reached)
    again = LocalDensity.from_state(auto.state())
    assert np.array_equal(again.draw(5, "P2", np.random.default_rng(4)), auto.draw(5, "P2", np.random.default_rng(4)))


def test_match_radius_judges_the_smoothing_with_the_fitted_models_neighbourhoods():
    """The inner split fits about half of the trials: with `match_radius` its k is scaled by that
    share, its neighbourhoods tighter than with the fitted model's k, so reaching the same novelty
    takes more smoothing (and the fitted model keeps the k it was asked for)."""
    for seed in range(3):
        rng = np.random.default_rng(seed)
        centres = 3 * rng.normal(0, 1, (6, 4))
        persons = np.repeat([f"P{k}" for k in range(6)], 60)
        x = rng.normal(0, 1, (len(persons), 4)) + centres[np.repeat(np.arange(6), 60)]
        matched, same = (LocalDensity(neighbours=10, shrunk=False, match_radius=m).fit(x, persons, seed=0)
                         for m in (True, False))
        assert matched.k == same.k == 10
        assert matched.h > same.h, (seed, matched.h, same.h)
    auto = LocalDensity(neighbour_choices=[3, 6], shrunk=False).fit(x, persons, seed=0)
    assert set(auto.ratios) == {"3", "6"} and auto.k in (3, 6)


def test_novelty_among_profiles_reads_the_distances_of_what_render_returns():
    """`render` moves the inner split's novelty from the vectors to their profiles. Profiles that are
    the vectors themselves (ragged lists, zero-padded) give the same ratios; profiles that leave out
    the fine-detail columns (which a sample copies from its source) need less smoothing to be as
    new as new trials, since the coarse noise no longer makes up the detail's distance."""
    rng = np.random.default_rng(0)
    persons = np.repeat([f"P{k}" for k in range(6)], 40)
    x = rng.normal(0, 1, (len(persons), 8)) + 3 * rng.normal(0, 1, (6, 8))[np.repeat(np.arange(6), 40)]
    detail = np.arange(8) >= 4

    def fitted(render=None) -> LocalDensity:
        return LocalDensity(neighbours=8, shrunk=False).fit(x, persons, 0, detail, render)

    vectors = fitted()
    same = fitted(lambda v: list(v))
    assert same.ratios == vectors.ratios and same.h == vectors.h
    coarse = fitted(lambda v: [row[:4] for row in v])
    assert coarse.h < vectors.h, (coarse.h, vectors.h)
    hs = sorted(float(h) for h in coarse.ratios["8"])
    assert coarse.ratios["8"][str(hs[-1])] > vectors.ratios["8"][str(hs[-1])]
    assert novelty_ratio(x[:5, :3], x[5:, :4], x[5:9]) == novelty_ratio(np.c_[x[:5, :3], np.zeros(5)], x[5:, :4],
                                                                       x[5:9])  # narrower rows zero-padded
    with pytest.raises(Exception, match="novelty_space"):
        FPCA(novelty_space="shapes")


def test_novelty_among_the_coarse_columns_leaves_the_copied_detail_out():
    """`novelty_space: coarse` measures the inner split's novelty among the columns that take noise
    (coarse scores, log duration, log peak). Where every trial has its own fine wiggle, which a
    sample copies from its source, the wiggle counts among all the vectors for new trials only, so
    there it takes more smoothing than among the coarse columns."""
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=6, per_person=20)
    rng = np.random.default_rng(1)
    wiggly = ProfileSet([p * (1 + 0.05 * np.sin(2 * np.pi * rng.uniform(6, 9) * np.linspace(0, 1, len(p))
                                                 + rng.uniform(0, 2 * np.pi))) for p in real.profiles],
                        real.fs, real.meta)
    fitted = {space: FPCA(novelty_space=space, neighbours=8, shrunk=False, detail_signs=False).fit(wiggly, scheme, seed=0)
              for space in ("coarse", "vectors")}
    assert fitted["coarse"].density.h < fitted["vectors"].density.h, {k: v.chosen for k, v in fitted.items()}


def test_source_duration_keeps_each_samples_duration_its_source_trials():
    """`source_duration`: the (log) duration is kept with the fine detail, so every drawn duration is
    a training trial's own and a sample's length is its source's; without it the durations move."""
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=15)
    durations = {}
    for kept in (True, False):
        model = FPCA(source_duration=kept, smoothing=1.0).fit(real, scheme, seed=0)
        fitted = np.asarray(model.density.x)[:, -2]
        drawn = model.density.draw(60, None, np.random.default_rng(0))[:, -2]
        durations[kept] = np.isclose(drawn[:, None], fitted[None, :], rtol=0, atol=1e-12).any(1)
    assert durations[True].all() and not durations[False].any()


def test_detail_mix_blends_a_neighbours_detail_at_the_sources_roughness():
    """`detail_mix`: a sample's fine-detail columns are no longer its source's copy (nor any fitted
    trial's) but a blend with a trial of the source's neighbourhood, at exactly the source's norm;
    the coarse columns are untouched by it, and 0 draws the samples it drew before."""
    rng = np.random.default_rng(0)
    persons = np.repeat([f"P{k}" for k in range(4)], 30)
    x = rng.normal(0, 1, (len(persons), 8)) + 3 * rng.normal(0, 1, (4, 8))[np.repeat(np.arange(4), 30)]
    detail = np.arange(8) >= 5
    fitted = {m: LocalDensity(neighbours=6, smoothing=0.0, detail_mix=m).fit(x, persons, 0, detail)
              for m in (0.0, 0.5)}
    plain, mixed = (fitted[m].draw(200, None, np.random.default_rng(1)) for m in (0.0, 0.5))
    assert np.array_equal(plain[:, ~detail], mixed[:, ~detail])  # the same sources, no coarse noise
    own = np.isclose(plain[:, None, detail], x[None, :, detail], atol=1e-12).all(2).any(1)
    copied = np.isclose(mixed[:, None, detail], x[None, :, detail], atol=1e-12).all(2).any(1)
    assert own.all() and not copied.any()
    assert np.allclose(np.linalg.norm(mixed[:, detail], axis=1), np.linalg.norm(plain[:, detail], axis=1))
    assert np.array_equal(fitted[0.0].draw(20, "P1", np.random.default_rng(2)),
                          LocalDensity(neighbours=6, smoothing=0.0).fit(x, persons, 0, detail)
                          .draw(20, "P1", np.random.default_rng(2)))
    # the partner is of the source's neighbourhood; a trial alone keeps its own detail
    hoods = [np.array([0, 1]), np.array([1, 0]), np.array([2])]
    d = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, 4.0]])
    out = blend_detail(d, np.array([0, 1, 2]), hoods, 0.5, np.random.default_rng(0))
    r5 = np.sqrt(5.0)  # both blends are [1, 2] / sqrt(2), rescaled to their source's norm (1, then 2)
    assert np.allclose(out, [[1 / r5, 2 / r5], [2 / r5, 4 / r5], [3.0, 4.0]])
    with pytest.raises(Exception, match="detail_mix"):
        FPCA(detail_mix=1.5)


def test_new_detail_keeps_each_frequencys_energy_and_no_trials_pattern():
    from scipy.fft import dct

    rng = np.random.default_rng(0)
    detail = rng.normal(0, 1, (20, 64)) * np.exp(-np.arange(64) / 20)[None, :]
    new = new_detail(detail, rng)
    assert np.allclose(dct(new, norm="ortho", axis=1) ** 2, dct(detail, norm="ortho", axis=1) ** 2)
    assert np.all(np.abs(new - detail).max(1) > 0.1)  # every curve's pattern changed
    kept = new_detail(detail, rng, start=0.25)  # the lowest quarter keeps its signs
    low, high = (dct(x, norm="ortho", axis=1) for x in (kept, detail))
    assert np.allclose(low[:, :16], high[:, :16]) and np.allclose(low ** 2, high ** 2)
    assert not np.allclose(low[:, 16:], high[:, 16:])


def test_new_detail_by_auto_chooses_among_own_cosine_signs_and_sign_windows(monkeypatch, tmp_path):
    """`new_detail_by: auto` scores three options on the inner split (own, sign windows, cosine
    signs, in that order: the least changed first) and takes the one read nearest 0.5; the fitted model samples by the way
    it chose, and keeps it through save and load."""
    import kinegen.generators.fpca.generator as G

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=12)
    per_option = len(G.INNER_SEEDS) * 2
    for aucs, signs, by in (((0.40, 0.52, 0.60), True, "windows"), ((0.40, 0.56, 0.49), True, "cosine"),
                            ((0.51, 0.58, 0.60), False, "cosine")):
        calls = iter([a for a in aucs for _ in range(per_option)])
        monkeypatch.setattr(G, "classifier_auc", lambda a, b, seed: next(calls))
        model = FPCA(neighbours=5, smoothing=0.5, new_detail_by="auto").fit(real, scheme, seed=0)
        assert (model.signs, model.detail_by) == (signs, by), model.signs_scores
        assert list(model.signs_scores) == ["own", "sign windows", "cosine signs"]
        assert (f"detail by {G.DRAWN_LABEL[by]}" if signs else "detail own") in model.chosen
        model.save(tmp_path)
        assert FPCA.load(tmp_path).detail_by == by
    with pytest.raises(Exception, match="new_detail_by"):
        FPCA(detail_signs=True, new_detail_by="auto")


def test_detail_rule_one_se_keeps_the_least_changed_option_the_inner_splits_cannot_tell_from_the_best(monkeypatch):
    """`detail_splits: 3`: each option scored on three inner splits, the means compared. Sign windows
    read 0.06, 0.02, 0.07 off 0.5 and cosine signs 0.03, 0.05, 0.04 (means 0.05 and 0.04; their
    paired difference 0.01 against a standard error of 0.02): `nearest` takes cosine signs,
    `one_se` the less changed sign windows. Windows read 0.10-0.12 off (0.07 worse, SE 0.006): both
    take cosine signs. The own detail, read 0.10 off (near-copies), is never within."""
    import kinegen.generators.fpca.generator as G

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=12)
    per_option = len(G.INNER_SEEDS) * 2
    own, cosine = (0.40, 0.40, 0.40), (0.53, 0.55, 0.54)
    for windows, rule, by in (((0.56, 0.52, 0.57), "nearest", "cosine"), ((0.56, 0.52, 0.57), "one_se", "windows"),
                              ((0.60, 0.61, 0.62), "one_se", "cosine"), ((0.60, 0.61, 0.62), "nearest", "cosine")):
        calls = iter([auc for split in range(3) for auc in (own[split], windows[split], cosine[split])
                      for _ in range(per_option)])
        monkeypatch.setattr(G, "classifier_auc", lambda a, b, seed: next(calls))
        model = FPCA(neighbours=5, smoothing=0.5, new_detail_by="auto", detail_splits=3, detail_rule=rule).fit(
            real, scheme, seed=0)
        assert (model.signs, model.detail_by) == (True, by), (rule, windows, model.signs_scores)
        assert next(calls, None) is None  # three splits read, each option once per split
        assert model.signs_scores["cosine signs"] == pytest.approx(0.04, abs=1e-4)
    assert G.split_seed(5, 0) == 5 and len({G.split_seed(5, r) for r in range(4)}) == 4
    with pytest.raises(Exception, match="detail_rule"):
        FPCA(detail_rule="one_se")  # one split has no spread
    with pytest.raises(Exception, match="detail_splits"):
        FPCA(detail_splits=0)


def test_new_detail_by_sign_windows_keeps_the_kinks_that_cosine_signs_spread_out():
    """A detail of white noise with one spike per curve: cosine signs drawn anew spread the spike
    over the curve (its peakedness falls towards white noise's); sign windows keep it in place, at
    its size where no window edge crosses it, and keep the energy on average, not the pattern."""
    rng = np.random.default_rng(1)
    detail = rng.normal(0, 0.1, (400, 128))
    detail[np.arange(400), rng.integers(10, 118, 400)] += 2.0
    peaked = lambda x: np.mean(np.abs(x).max(1) / np.abs(x).mean(1))
    cosine, windows = new_detail(detail, rng), new_detail(detail, rng, by="windows", window=1.0)
    assert peaked(cosine) < 0.5 * peaked(detail)
    assert peaked(windows) > 0.8 * peaked(detail)
    assert np.mean(windows ** 2) == pytest.approx(np.mean(detail ** 2), rel=0.1)
    assert np.mean(np.abs(windows - detail).max(1) > 0.5) > 0.5  # most curves' pattern changed
    with pytest.raises(Exception, match="new_detail_by"):
        FPCA(new_detail_by="haar")


def test_new_detail_rescaled_keeps_the_kinks_and_draws_each_samples_amplitude_from_the_trials():
    """`new_detail_by: rescaled`: the pattern's kinks stay (flat signs: no window pulls the detail
    through 0 for long), each curve's RMS is one of `amplitudes` (so the samples' amplitudes spread
    as the trials' do, not as their sources'), and most curves' pattern changes sign somewhere.
    Sign windows instead modulate the magnitude between 0 and sqrt(2) within a curve."""
    rng = np.random.default_rng(2)
    detail = rng.normal(0, 0.1, (400, 128))
    detail[np.arange(400), rng.integers(10, 118, 400)] += 2.0
    peaked = lambda x: np.mean(np.abs(x).max(1) / np.abs(x).mean(1))
    pool = np.array([0.05, 0.2, 0.4])
    out = new_detail(detail, rng, by="rescaled", window=1.0, amplitudes=pool)
    rms = np.sqrt(np.mean(out ** 2, axis=1))
    ratio = rms[:, None] / pool[None, :]
    assert np.all(np.min(np.abs(np.log(ratio)), axis=1) < 1e-6)  # each one of the pool's
    assert {int(np.argmin(np.abs(np.log(r)))) for r in ratio} == {0, 1, 2}
    assert peaked(out) > 0.8 * peaked(detail)
    flips = np.mean(np.sign(out) != np.sign(detail), axis=1)
    assert np.mean(flips > 0.1) > 0.4
    env = new_detail(np.ones((400, 128)), np.random.default_rng(3), by="windows")
    assert env.max() > 1.3 and np.abs(env).min() < 0.1  # the windows' modulation, for contrast
    with pytest.raises(Exception, match="amplitudes"):
        new_detail(detail, rng, by="rescaled")


def kinked_people(seed: int = 0) -> ProfileSet:
    """Clustered people whose every trial has the same narrow bump at 30 % of the movement: fine
    detail that belongs to the movement, as real people's does."""
    real = clustered_people(n_people=6, per_person=25, seed=seed)

    def kink(p: np.ndarray) -> np.ndarray:
        t = (np.arange(len(p)) + 0.5) / len(p)
        return p * (1 + 0.08 * np.exp(-((t - 0.3) / 0.03) ** 2))
    return ProfileSet([kink(p) for p in real.profiles], real.fs, real.meta)


def test_detail_signs_auto_keeps_a_detail_that_belongs_to_the_movement():
    """Drawn anew, the shared bump is scattered over the movement: the inner split's trial-level
    tests read the new detail far from 0.5 and keep each source's own."""
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    model = FPCA().fit(kinked_people(), scheme, seed=0)
    assert model.signs is False and model.signs_scores["drawn anew"] > model.signs_scores["own"] + 0.1, model.chosen
    assert "detail own" in model.chosen


def test_detail_signs_auto_takes_the_option_read_nearer_one_half(monkeypatch):
    """The rule itself: near-copies (read below 0.5) lose to samples read at 0.5; a tie keeps the
    source's own detail. The classifier is replaced by one that reads each option's samples at a
    set AUC (own detail first, as `choose_signs` scores them)."""
    import kinegen.generators.fpca.generator as G

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=12)
    per_option = len(G.INNER_SEEDS) * 2
    for own, anew, signs in ((0.40, 0.52, True), (0.55, 0.70, False), (0.45, 0.55, False)):
        calls = iter([own] * per_option + [anew] * per_option)
        monkeypatch.setattr(G, "classifier_auc", lambda a, b, seed: next(calls))
        model = FPCA(neighbours=5, smoothing=0.5).fit(real, scheme, seed=0)
        assert model.signs is signs, (own, anew, model.signs_scores)
        condition = Condition.of_class(scheme, scheme.classes[0])
        drawn = model.sample(3, condition, np.random.default_rng(1))
        kept = copy.copy(model)
        kept.signs = False
        own_drawn = kept.sample(3, condition, np.random.default_rng(1))
        assert any(len(a) != len(b) or not np.allclose(a, b) for a, b in zip(drawn, own_drawn)) is signs


def test_detail_judged_on_the_unseen_half_too_sees_what_the_fitted_half_cancels(monkeypatch):
    """`detail_judged_on: fitted_and_unseen`: each option read against the fitted half (first) and
    the other half of each person's trials; the stubbed classifier reads the drawn-anew detail at
    0.50 against the fitted half (a near-source coarse part cancelling a lost kink) and 0.62 against
    the unseen half, the own detail at 0.45 and 0.50. On the fitted half alone the new detail wins;
    read on both halves the own detail does (0.025 against 0.06)."""
    import kinegen.generators.fpca.generator as G

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=12)
    per_part = len(G.INNER_SEEDS) * 2
    for judged, signs in (("fitted", True), ("fitted_and_unseen", False)):
        parts = {"own": (0.45, 0.50), "anew": (0.50, 0.62)}
        halves = 2 if judged == "fitted_and_unseen" else 1
        calls = iter([a for option in ("own", "anew") for a in parts[option][:halves] for _ in range(per_part)])
        monkeypatch.setattr(G, "classifier_auc", lambda a, b, seed: next(calls))
        model = FPCA(neighbours=5, smoothing=0.5, detail_judged_on=judged).fit(real, scheme, seed=0)
        assert model.signs is signs, (judged, model.signs_scores)
        assert next(calls, None) is None  # every reading taken: both halves where asked, one otherwise
    with pytest.raises(Exception, match="detail_judged_on"):
        FPCA(detail_judged_on="unseen")


def test_detail_judged_on_new_people_reads_each_option_beside_the_fitted_peoples_own_floor(monkeypatch):
    """`detail_judged_on: fitted_and_new_people`: half of the people fitted, the other half new; the
    fitted people's own trials read 0.62 against the new people (people differ), the own detail
    0.45 against the trials fitted and 0.62 against the new people (0.025 off, the floor's own
    reading), the new detail 0.50 and 0.56 (0.03 off): the own detail wins. Read from 0.5 instead,
    the new detail would (0.03 against 0.085). Fewer than four people: trial halves, one reading."""
    import kinegen.generators.fpca.generator as G
    from kinegen.generators.persons import people_halves

    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=12)
    per_part = len(G.INNER_SEEDS) * 2
    readings = [0.62] * per_part + [0.45] * per_part + [0.62] * per_part + [0.50] * per_part + [0.56] * per_part
    calls = iter(readings)
    monkeypatch.setattr(G, "classifier_auc", lambda a, b, seed: next(calls))
    model = FPCA(neighbours=5, smoothing=0.5, detail_judged_on="fitted_and_new_people").fit(real, scheme, seed=0)
    assert model.signs is False and model.signs_scores == {"own": 0.025, "drawn anew": 0.03}, model.signs_scores
    assert next(calls, None) is None
    mask = people_halves(np.asarray(real.meta["subject"]), np.random.default_rng(0))
    assert set(real.meta["subject"][mask]).isdisjoint(real.meta["subject"][~mask]) and mask.sum() == 24
    few = clustered_people(n_people=3, per_person=12)
    assert people_halves(np.asarray(few.meta["subject"]), np.random.default_rng(0)) is None
    calls = iter([0.45] * per_part + [0.50] * per_part)
    model = FPCA(neighbours=5, smoothing=0.5, detail_judged_on="fitted_and_new_people").fit(few, scheme, seed=0)
    assert model.signs is True and next(calls, None) is None


def test_fpca_save_and_load_draw_the_same_profiles(tmp_path):
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=15)
    cls = scheme.classes[0]
    for density in ("local", "mixture"):
        model = FPCA(density=density, **BASIS[density]).fit(real, scheme, seed=0)
        model.save(tmp_path)
        loaded = FPCA.load(tmp_path)
        assert loaded.chosen == model.chosen
        for person in (None, "P1", "new"):
            c = Condition(scheme.levels_of(cls), cls, person=person)
            a = model.sample(4, c, np.random.default_rng(3))
            b = loaded.sample(4, c, np.random.default_rng(3))
            assert all(np.allclose(u, v) for u, v in zip(a, b)), (density, person)
        model.signs = not model.signs  # the other choice of the fine detail's source is stored too
        model.save(tmp_path)
        c = Condition.of_class(scheme, cls)
        a, b = (m.sample(4, c, np.random.default_rng(3)) for m in (model, FPCA.load(tmp_path)))
        assert all(np.allclose(u, v) for u, v in zip(a, b)), density
    for way in ("rescaled", "matched", "native"):
        rescaled = FPCA(detail_signs=True, new_detail_by=way).fit(real, scheme, seed=0)
        assert len(rescaled.amplitudes) == len(rescaled.amplitude_keys) == len(real)  # every trial's detail RMS
        assert rescaled.noise is not None
        rescaled.save(tmp_path)
        c = Condition.of_class(scheme, cls)
        a, b = (m.sample(4, c, np.random.default_rng(3)) for m in (rescaled, FPCA.load(tmp_path)))
        assert all(np.allclose(u, v) for u, v in zip(a, b)), way


def test_detail_signs_auto_keeps_own_detail_where_half_the_trials_are_too_few():
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=2, per_person=6)  # 12 trials: a half of 6 cannot be fitted
    model = FPCA(neighbours=3, smoothing=0.5).fit(real, scheme, seed=0)
    assert model.signs is False and model.signs_scores == {}
    assert len(model.sample(4, Condition.of_class(scheme, scheme.classes[0]), np.random.default_rng(0))) == 4


def test_spread_sources_use_every_trial_once_before_any_twice():
    """`sources: spread`: a set of as many samples as trials has no repeated source (a bootstrap
    repeats about 37 %), and a larger set uses each trial a whole number of times, give or take one."""
    from kinegen.generators.fpca.densities import source_draws

    pool, rng = np.arange(10, 60), np.random.default_rng(0)
    once = source_draws(pool, len(pool), "spread", rng)
    assert sorted(once.tolist()) == pool.tolist()
    counts = np.bincount(source_draws(pool, 2 * len(pool) + 7, "spread", rng) - 10)
    assert counts.min() == 2 and counts.max() == 3
    boot = source_draws(pool, len(pool), "bootstrap", np.random.default_rng(0))
    assert len(set(boot.tolist())) < 0.8 * len(pool)
    assert np.array_equal(boot, np.random.default_rng(0).choice(pool, len(pool)))  # the first design's draws


def test_spread_sources_draw_a_persons_trials_each_once():
    """The density with `sources: spread`, unsmoothed, asked for one person's trial count as that
    person, returns each of that person's trials exactly once."""
    real = clustered_people(n_people=3, per_person=12)
    x = np.random.default_rng(1).standard_normal((len(real), 4))
    persons = real.meta["subject"]
    density = LocalDensity(neighbours=3, smoothing=0.0, sources="spread").fit(x, persons, seed=0)
    drawn = density.draw(12, "P1", np.random.default_rng(2))
    assert np.allclose(np.sort(drawn, axis=0), np.sort(x[persons == "P1"], axis=0))


def test_matched_amplitudes_come_from_the_trials_nearest_in_duration_and_peak():
    """`new_detail_by: matched`: a sample's detail RMS is one of the MATCHED_NEIGHBOURS training
    trials' nearest it in (log duration, log peak): trials whose RMS grows with their duration give
    a short sample a small amplitude and a long one a large one."""
    import kinegen.generators.fpca.generator as G

    model = FPCA(detail_signs=True, new_detail_by="matched")
    durations = np.linspace(-1, 1, 100)
    model.amplitude_keys = np.column_stack([durations, np.zeros(100)]).tolist()
    model.amplitudes = list(np.exp(durations))
    drawn = model._matched_amplitudes(np.array([[-1.0, 0.0]] * 50 + [[1.0, 0.0]] * 50), np.random.default_rng(0))
    assert drawn[:50].max() <= np.exp(durations[G.MATCHED_NEIGHBOURS - 1]) + 1e-12
    assert drawn[50:].min() >= np.exp(durations[-G.MATCHED_NEIGHBOURS]) - 1e-12
    assert len(set(np.round(drawn[:50], 9))) > 3  # drawn among the neighbours, not the nearest only
    rng = np.random.default_rng(1)
    detail = rng.normal(0, 0.1, (4, 64))
    out = new_detail(detail, rng, by="matched", amplitudes=np.array([0.1, 0.2, 0.3, 0.4]))
    assert np.allclose(np.sqrt(np.mean(out ** 2, axis=1)), [0.1, 0.2, 0.3, 0.4])
    with pytest.raises(Exception, match="one per curve"):
        new_detail(detail, rng, by="matched", amplitudes=np.array([0.1]))


def test_drawn_novelty_space_chooses_the_smoothing_again_only_where_detail_is_drawn_anew(tmp_path):
    """`drawn_novelty_space`: a class whose detail is drawn anew has its density's smoothing chosen
    among that space's rows (as `novelty_space` there would choose it); a class that keeps its own
    detail is untouched, sample for sample. The choice survives save and load."""
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=4, per_person=15)
    condition = Condition.of_class(scheme, scheme.classes[0])
    drawn = FPCA(detail_signs=True, drawn_novelty_space="shape_features").fit(real, scheme, seed=0)
    there = FPCA(detail_signs=True, novelty_space="shape_features").fit(real, scheme, seed=0)
    among_profiles = FPCA(detail_signs=True).fit(real, scheme, seed=0)
    assert drawn.novelty_in == "shape_features" and "novelty among shape_features" in drawn.chosen
    assert (drawn.density.k, drawn.density.h, drawn.density.ratios) == (there.density.k, there.density.h, there.density.ratios)
    assert drawn.density.ratios != among_profiles.density.ratios  # chosen again, elsewhere
    own = [FPCA(detail_signs=False, drawn_novelty_space=s).fit(real, scheme, seed=0) for s in ("shape_features", "same")]
    a, b = (m.sample(20, condition, np.random.default_rng(3)) for m in own)
    assert own[0].novelty_in == "profiles" and all(np.array_equal(x, y) for x, y in zip(a, b))
    drawn.save(tmp_path)
    loaded = FPCA.load(tmp_path)
    assert loaded.novelty_in == "shape_features" and loaded.chosen == drawn.chosen
    with pytest.raises(Exception, match="drawn_novelty_space"):
        FPCA(drawn_novelty_space="shapes")
