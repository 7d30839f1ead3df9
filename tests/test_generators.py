"""The generators beside TimeGAN: the flow learns and interpolates, refuses what it cannot condition on;
ProMP fits shape and duration; every generator trains through the CLI on a small data set."""

import numpy as np
import pytest

from kinegen.data.preprocessing import to_phase_grid
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition
from kinegen.generators.diffusion.generator import DiffusionGenerator
from kinegen.generators.flow.generator import FlowGenerator
from kinegen.generators.minjerk import minimum_jerk_profile
from kinegen.generators.promp import ProMP, basis, fit_weights
from kinegen.generators.shapes import representation as rep
from kinegen.generators.shapes.durations import DurationModel
from kinegen.kinematics import acceleration_fraction
from tests.conftest import CLASS_NAMES, STUDY, run_cli, write_manifest_dataset

FS = 22.0
DURATION = {"W1-NC": 1.4, "W2-NC": 1.6, "W1-C": 2.6, "W2-C": 3.0}


def labelled_bells(n_per_class: int = 60, seed: int = 0) -> ProfileSet:
    """Min-jerk bells per class: careful ones last longer and peak earlier."""
    rng = np.random.default_rng(seed)
    profiles, names = [], []
    for name in CLASS_NAMES:
        careful = STUDY.levels_of(name)["careful"]
        for d in rng.normal(DURATION[name], 0.1 * DURATION[name], n_per_class):
            profiles.append(minimum_jerk_profile(int(round(d * FS)), 0.5, 0.42 if careful else 0.5, FS))
            names.append(name)
    levels = [STUDY.levels_of(n) for n in names]
    return ProfileSet(profiles, FS, {"class_name": np.array(names), **{p: np.array([lv[p] for lv in levels])
                                                                       for p in STUDY.names}})


def at(**values) -> Condition:
    return Condition.of_values(STUDY, values)


def mean_shape(profiles):
    return np.mean([to_phase_grid(p, 32) for p in profiles], axis=0)


@pytest.fixture(scope="module")
def trained_flow():
    data = labelled_bells()
    untrained = FlowGenerator(channels=8, embed_dim=16, steps=1, batch_size=64, progress=False).fit(data, STUDY)
    flow = FlowGenerator(channels=8, embed_dim=16, steps=400, batch_size=64, lr=3e-3, sample_steps=8,
                         progress=False).fit(data, STUDY)
    return data, untrained, flow


def assert_learns_mean_profile_and_duration(data, untrained, model) -> None:
    """The trained model's mean shape and duration are the class's; the untrained one's shape is not."""
    for name in ("W1-NC", "W2-C"):
        real = data.of_class(name).profiles
        target, peak = mean_shape(real), max(p.max() for p in real)
        learnt = model.sample(200, Condition.of_class(STUDY, name), np.random.default_rng(0))
        blank = untrained.sample(200, Condition.of_class(STUDY, name), np.random.default_rng(0))
        assert np.abs(mean_shape(learnt) - target).max() < 0.2 * peak
        assert np.abs(mean_shape(blank) - target).max() > 0.3 * peak
        assert np.mean([len(p) / FS for p in learnt]) == pytest.approx(DURATION[name], rel=0.08)


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_flow_learns_the_mean_profile_and_duration_an_untrained_one_misses(trained_flow):
    assert_learns_mean_profile_and_duration(*trained_flow)


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_guidance_above_one_pushes_the_classes_apart(trained_flow):
    """Classifier-free guidance (v_null + w (v_cond - v_null)): above 1 the careful and not-careful
    shapes (peak-normalised, durations fixed so only the flow network answers) move further apart."""
    from kinegen.generators.shapes.selection import Choice

    _, _, flow = trained_flow
    shipped = flow.sampler

    def gap(guidance: float) -> float:
        flow.sampler = Choice(shipped.sample_steps, guidance)
        shapes = []
        for name in ("W1-NC", "W1-C"):
            cond = Condition(STUDY.levels_of(name), name, duration_s=2.0)
            mean = mean_shape(flow.sample(300, cond, np.random.default_rng(0)))
            shapes.append(mean / mean.max())
        return float(np.abs(shapes[0] - shapes[1]).sum())

    try:
        plain, guided = gap(1.0), gap(2.5)
    finally:
        flow.sampler = shipped
    assert guided > 1.1 * plain, (plain, guided)


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_flow_interpolates_between_classes_and_refuses_values_outside(trained_flow, tmp_path):
    from kinegen.evaluation.interpolation import interpolate

    _, _, flow = trained_flow
    results = {r["property"]: r for r in interpolate(flow, STUDY, FS, steps=3, n=150)}
    weight, careful = results["weight"], results["careful"]
    for key in ("careful", "not careful"):  # the duration model's part: heavier is slower
        d = weight["curves"][key]["mean_duration_s"]
        assert d[0] < d[1] < d[2] and weight["curves"][key]["monotone"]
    for key, curve in careful["curves"].items():  # the flow network's part: the shape moves between levels
        far = curve["shape_distance"]
        assert far[0] == 0 and 0 < far[1] < far[2] and curve["shape_steady"], (key, far)
    with pytest.raises(KinegenError, match="field 'condition.weight'.*outside"):
        flow.sample(3, at(weight=3.0, careful=0), np.random.default_rng(0))
    with pytest.raises(KinegenError, match="field 'condition.careful'"):
        flow.sample(3, at(weight=1.0, careful=1.5), np.random.default_rng(0))
    flow.save(tmp_path)
    again = FlowGenerator.load(tmp_path)
    a = flow.sample(4, at(weight=1.5, careful=1), np.random.default_rng(3))
    b = again.sample(4, at(weight=1.5, careful=1), np.random.default_rng(3))
    assert all(np.allclose(x, y) for x, y in zip(a, b))


def test_promp_fits_the_shape_duration_and_distance():
    data = labelled_bells(200).of_class("W1-C")
    out = ProMP().fit(data, STUDY).sample(300, Condition.of_class(STUDY, "W1-C"), np.random.default_rng(0))
    dur = lambda ps: np.array([len(p) / FS for p in ps])
    assert dur(out).mean() == pytest.approx(dur(data.profiles).mean(), rel=0.05)
    assert np.mean([acceleration_fraction(p) for p in out]) == pytest.approx(0.42, abs=0.04)
    assert np.abs(mean_shape(out) - mean_shape(data.profiles)).max() < 0.05
    with pytest.raises(KinegenError, match="too few"):
        ProMP().fit(ProfileSet(data.profiles[:5], FS), STUDY)


@pytest.mark.slow  # end to end: make test-all
def test_every_generator_trains_from_the_cli_and_unknown_ones_are_named(tmp_path):
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=12)
    common = ["profile=smoke", "data=manifest", f"data.manifest={manifest}", "data.min_trials=2", "logger=none"]
    for gen, extra in (("minjerk", []), ("promp", ["generator.model.n_basis=4"]),
                       ("flow", ["generator.model.steps=5"])):  # each setting belongs to one generator
        res = run_cli("-m", "class=W1-NC,W2-C", f"generator={gen}", *extra, *common, root=tmp_path)
        assert res.returncode == 0, res.stderr[-2000:]
    for gen in ("minjerk", "promp", "flow"):
        for name in ("W1-NC", "W2-C"):
            s = ProfileSet.load(tmp_path / "outputs" / "train" / "smoke" / gen / name / "seed0" / "synthetic.npz")
            assert len(s) == 10 and all(len(p) >= 2 and np.all(p >= 0) for p in s.profiles)  # 10 training trials
    assert (tmp_path / "outputs" / "train" / "smoke" / "flow" / "_model" / "seed0" / "fit.json").is_file()
    res = run_cli("generator=nonesuch", *common, root=tmp_path)
    assert res.returncode != 0 and "generator/nonesuch" in res.stderr and "Traceback" not in res.stderr


@pytest.fixture(scope="module")
def trained_diffusion():
    """The diffusion family at its own samples (masks), trained as long as the flow fixture."""
    data = labelled_bells()
    model = DiffusionGenerator(channels=8, embed_dim=16, steps=400, batch_size=64, lr=3e-3, sample_steps=10,
                               lengths="own", durations="shrunk", ema=0.99, progress=False).fit(data, STUDY)
    untrained = DiffusionGenerator(channels=8, embed_dim=16, steps=1, batch_size=64, lengths="own",
                                   progress=False).fit(data, STUDY)
    return data, untrained, model


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_diffusion_at_own_lengths_learns_the_mean_profile_an_untrained_one_misses(trained_diffusion, tmp_path):
    data, untrained, model = trained_diffusion
    assert_learns_mean_profile_and_duration(data, untrained, model)
    given = model.sample(3, Condition(STUDY.levels_of("W1-C"), "W1-C", duration_s=2.0), np.random.default_rng(1))
    assert [len(p) for p in given] == [44, 44, 44]  # a given duration is the profile's own length
    model.save(tmp_path)
    again = DiffusionGenerator.load(tmp_path)
    cond = Condition.of_class(STUDY, "W1-NC")
    assert all(np.array_equal(a, b) for a, b in zip(model.sample(4, cond, np.random.default_rng(3)),
                                                    again.sample(4, cond, np.random.default_rng(3))))


def test_own_length_profiles_survive_the_network_representation_exactly():
    profiles = [np.linspace(0, 1, n) ** 2 for n in (9, 23, 17)]
    size = rep.padded_size(np.array([len(p) for p in profiles]))
    assert size == 24
    x, mask = rep.encode(profiles, "own", size)
    assert mask.sum(1).tolist() == [9, 23, 17]
    assert np.array_equal(mask, rep.masks(np.array([9, 23, 17]), "own", size))
    back = rep.decode(x, np.array([9, 23, 17]), "own")
    assert all(np.array_equal(a, b) for a, b in zip(back, profiles))
    grid, full = rep.encode(profiles, "grid", 16)
    assert full.min() == 1 and [len(p) for p in rep.decode(grid, np.array([9, 23, 17]), "grid")] == [9, 23, 17]


def test_the_shrunk_smoothed_bootstrap_keeps_the_duration_spread_the_kde_widens():
    rng = np.random.default_rng(0)
    log_d = rng.normal(0.3, 0.15, 60)
    props = np.zeros((60, 1))
    sds = {}
    for smoothing in ("kde", "shrunk"):
        model = DurationModel(smoothing=smoothing).fit(log_d, props)
        draws = np.log(model.sample(np.zeros((200_000, 1)), np.random.default_rng(1)))
        sds[smoothing] = draws.std() / log_d.std()
        assert draws.mean() == pytest.approx(log_d.mean(), abs=0.003)
    widen = np.sqrt(1 + (model.bandwidth / np.std(model.residuals)) ** 2)
    assert widen > 1.04  # the kernel's own width at 60 trials
    assert sds["kde"] == pytest.approx(widen, abs=0.01)
    assert sds["shrunk"] == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("a", [0.3, 0.45, 0.62])
def test_minimum_jerk_smooth_warp_places_the_peak_without_a_jerk_jump(a):
    """Both warps put the peak at `a` of the segmented window; only the piecewise one has a jump of the
    jerk (a spike of the third difference) at the peak."""
    spike = {}
    for warp in ("smooth", "piecewise"):
        v = minimum_jerk_profile(201, 0.3, a, 100.0, 0.05, warp)
        k = int(np.argmax(v))
        assert k / 200 == pytest.approx(a, abs=0.01)
        assert v[0] / v.max() == pytest.approx(0.05, abs=0.005) and v[-1] / v.max() == pytest.approx(0.05, abs=0.005)
        d3 = np.abs(np.diff(v, 3))
        spike[warp] = d3[k - 6:k + 4].max() / np.median(d3)
    assert spike["smooth"] < 3
    if a != 0.5:
        assert spike["piecewise"] > 5


def test_promp_basis_and_weights_match_movement_primitives():
    """Our normalised basis and ridge weights are the reference ProMP's (Fabisch et al.'s
    movement_primitives) when its width rule (overlap 0.7) and phases are used."""
    from movement_primitives.promp import ProMP as ReferenceProMP

    n, steps = 12, 64
    phase = np.linspace(0, 1, steps)
    ref = ReferenceProMP(n_dims=1, n_weights_per_dim=n)
    width = np.sqrt(-1.0 / (8.0 * n ** 2 * np.log(0.7)))
    assert np.allclose(basis(phase, n, width), ref._rbfs_1d_sequence(phase.copy()).T, atol=1e-12)
    shapes = np.array([minimum_jerk_profile(steps, 1.0, a, 64.0) for a in (0.35, 0.5, 0.6)])
    ours = fit_weights(shapes, phase, n, width, 1e-6)
    theirs = np.array([ref.weights(phase.copy(), s[:, None], lmbda=1e-6) for s in shapes])
    assert np.allclose(ours, theirs, rtol=1e-6, atol=1e-9)
    assert np.allclose(ours @ basis(phase, n, width).T, [ref.trajectory_from_weights(phase.copy(), w)[:, 0]
                                                         for w in theirs], atol=1e-9)


def test_a_duration_model_fitted_on_one_weight_gives_an_unseen_weight_the_seen_durations():
    """Trained on W2 only (both careful levels), asked for W1: no information on the weight, so no
    effect of it (not the minimum-norm extrapolation that halved the log duration); at the fitted
    classes nothing changes."""
    rng = np.random.default_rng(0)
    careful = np.repeat([0.0, 1.0], 80)
    log_d = np.where(careful == 1, np.log(2.6), np.log(1.6)) + rng.normal(0, 0.1, 160)
    props = np.column_stack([np.ones(160), careful])  # weight rank 1 (W2) for every trial
    model = DurationModel().fit(log_d, props)
    for c in (0.0, 1.0):
        seen, unseen = np.array([[1.0, c]]), np.array([[0.0, c]])
        assert model.mean(unseen)[0] == pytest.approx(model.mean(seen)[0], abs=1e-9)
        assert model.sigma(unseen)[0] == pytest.approx(model.sigma(seen)[0], rel=1e-9)
        assert model.mean(seen)[0] == pytest.approx(log_d[careful == c].mean(), abs=1e-9)


def test_the_sampler_chosen_on_an_inner_split_is_the_cheapest_within_tolerance_of_the_best():
    """Candidates drawn as a 40 % stretch (4 steps; every guidance != 1) are told from the held trials;
    6 and 8 steps draw other trials of the same people: 6 steps at guidance 1 is taken (the fewest
    network passes among the good ones), and the line says so with every candidate's score."""
    from kinegen.generators.shapes.selection import candidates, choose
    from tests.test_fpca import clustered_people

    held = clustered_people(n_people=6, per_person=20, seed=1)
    others = clustered_people(n_people=6, per_person=20, seed=1)  # same people, same draws: as good as it gets
    options = candidates("auto", "auto", [4, 6, 8], [1.0, 1.5])
    assert [(c.sample_steps, c.guidance) for c in options][:3] == [(4, 1.0), (6, 1.0), (4, 1.5)]

    def draw(c, name, n):
        bad = c.sample_steps == 4 or c.guidance != 1.0
        return [np.interp(np.linspace(0, len(p) - 1, int(len(p) * 1.4)), np.arange(len(p)), p) if bad else p
                for p in others.profiles[:n]]

    choice = choose(options, draw, held, tolerance=0.05, seed=0)
    assert (choice.sample_steps, choice.guidance) == (6, 1.0), choice.scores
    assert choice.scores["4x1"] > 0.9 and choice.scores["6x1"] < 0.6
    assert "chosen on an inner split: 6 steps" in choice.line()
    fixed = candidates(8, 1.0, [4, 6, 8], [1.0, 1.5])
    assert [(c.sample_steps, c.guidance) for c in fixed] == [(8, 1.0)]  # nothing to choose


def test_minibatch_ot_pairs_noise_with_data_by_the_least_total_distance_over_valid_samples():
    import itertools

    import torch

    from kinegen.generators.flow.module import ot_paired

    g = torch.Generator().manual_seed(0)
    x0, x1 = torch.randn(6, 1, 10, generator=g), torch.randn(6, 1, 10, generator=g)
    mask = torch.ones(6, 1, 10)
    mask[:, :, 7:] = 0  # padded positions do not count
    x1[:, :, 7:] = 100.0
    cost = lambda perm: sum(float((((x1[i] - x0[j]) * mask[i]) ** 2).sum()) for i, j in enumerate(perm))
    best = min(itertools.permutations(range(6)), key=cost)
    assert torch.equal(ot_paired(x0, x1, mask), x0[list(best)])
    assert cost(best) < cost(range(6))  # the pairing changed something


def test_ot_within_groups_pairs_each_row_only_with_noise_of_its_own_group():
    import torch

    from kinegen.generators.flow.module import ot_paired

    g = torch.Generator().manual_seed(1)
    x0, x1 = torch.randn(8, 1, 6, generator=g), torch.randn(8, 1, 6, generator=g)
    groups = torch.tensor([[0.0, 1.0]] * 4 + [[1.0, 1.0]] * 4)
    x1[4:] += 50.0  # across groups, every noise draw would rather go to the far group's rows
    which = lambda paired: [int(torch.nonzero((x0 == row).all(-1).all(-1))[0]) for row in paired]
    index = which(ot_paired(x0, x1, torch.ones(8, 1, 6), groups))
    assert sorted(index[:4]) == [0, 1, 2, 3] and sorted(index[4:]) == [4, 5, 6, 7]
    assert sorted(which(ot_paired(x0, x1, torch.ones(8, 1, 6)))[4:]) != [4, 5, 6, 7]  # ungrouped, it crosses
