"""Reflow distillation of the flow (kinegen.generators.flow.distil): the pairs are the teacher's own
samples of training rows, and the student lands in few steps nearer where the teacher's many steps
land than the teacher's own few steps do; the distilled model saves, loads and says what it is."""

import numpy as np
import pytest
import torch
from torch.utils.data import TensorDataset

from kinegen.errors import KinegenError
from kinegen.generators.base import Condition
from kinegen.generators.flow.generator import FlowGenerator
from kinegen.generators.flow.module import FlowMatching
from kinegen.generators.flow.distil import drawn_rows, halving_targets, teacher_pairs
from kinegen.data.profiles import ProfileSet
from kinegen.generators.minjerk import minimum_jerk_profile
from tests.conftest import CLASS_NAMES, STUDY

FS = 22.0
COMMON = dict(channels=8, embed_dim=16, steps=150, batch_size=64, lr=3e-3, sample_steps=16, progress=False)


def two_peaked_bells(n_per_class: int = 40, seed: int = 0) -> ProfileSet:
    """Bells of about one duration whose peak comes early in half the trials and late in the
    others: what a sampler of few steps averages into one middling bell."""
    rng = np.random.default_rng(seed)
    profiles, names = [], []
    for name in CLASS_NAMES:
        for _ in range(n_per_class):
            profiles.append(minimum_jerk_profile(int(round(rng.normal(1.5, 0.1) * FS)), 0.5, rng.choice([0.3, 0.7]), FS))
            names.append(name)
    levels = [STUDY.levels_of(n) for n in names]
    return ProfileSet(profiles, FS, {"class_name": np.array(names), **{p: np.array([lv[p] for lv in levels])
                                                                       for p in STUDY.names}})


@pytest.fixture(scope="module")
def teacher_and_student():
    data = two_peaked_bells(30)
    teacher = FlowGenerator(**COMMON).fit(data, STUDY, seed=0)
    student = FlowGenerator(**COMMON, distil="reflow", distil_pairs=4, distil_steps=300,
                            distil_sample_steps=1).fit(data, STUDY, seed=0)  # the same teacher inside (same seed)
    return data, teacher, student


def conditions(model: FlowGenerator, n: int) -> torch.Tensor:
    """n condition rows of W1-NC and W2-C at the bells' duration."""
    props = np.repeat([[0.0, 0.0], [1.0, 1.0]], n // 2, axis=0)
    return model._condition(props, np.log(np.full(n, 1.5)))


def errors_at_one_step(teacher: FlowGenerator, student: FlowGenerator) -> tuple[torch.Tensor, torch.Tensor]:
    """From the same noise: the squared error of the teacher's one Euler step and of the student's
    one step, each from the teacher's 16 steps."""
    cond = conditions(teacher, 200)
    mask = torch.ones(len(cond), 1, teacher.size)
    z = torch.randn(mask.shape, generator=torch.Generator().manual_seed(5))
    target = teacher.module.integrate(z, cond, mask, 16)
    return tuple(((m.module.integrate(z, cond, mask, 1) - target) ** 2).mean() for m in (teacher, student))


def test_the_students_one_step_lands_nearer_the_teachers_many_than_the_teachers_own_one(teacher_and_student):
    """From the same noise: the teacher's one Euler step gives about the middle of the two peaks
    (squared error 0.17 from its 16 steps, whose samples spread 0.6 sd a point), the student's about half
    that (0.09); an untrained copy of the teacher would sit at 1x."""
    _, teacher, student = teacher_and_student
    few, distilled = errors_at_one_step(teacher, student)
    assert distilled < 0.7 * few


def test_the_pairs_are_the_teachers_samples_of_training_rows_with_the_population_kept():
    torch.manual_seed(0)
    teacher = FlowMatching(8, 16, n_props=2, n_persons=3, p_person=0.5)
    person = torch.arange(30) % 3 + 1
    cond = torch.column_stack([torch.rand(30, 3), person.float()])  # the last column names the row's person
    rows = TensorDataset(torch.randn(30, 1, 16), torch.ones(30, 1, 16), cond, person)
    x1, mask, c, who, z = teacher_pairs(teacher, rows, 400, 3, 1.0, "euler", torch.Generator().manual_seed(1)).tensors
    assert len(x1) == 400 and z.shape == x1.shape
    assert ((who == 0) | (who == c[:, -1].long())).all()  # a row's own person, or "none"
    assert 0.4 < (who == 0).float().mean() < 0.6  # p_person of them: the population is distilled too
    with torch.no_grad():
        again = teacher.integrate(z[:5], teacher.with_person(c[:5], teacher.persons(who[:5])), mask[:5], 3)
    torch.testing.assert_close(x1[:5], again)


def test_a_distilled_flow_saves_loads_and_says_it_was_distilled(teacher_and_student, tmp_path):
    _, _, student = teacher_and_student
    assert student.chosen == "1 steps distilled from the teacher's 16x1 (fixed)"
    two = student.resampled({"distil_sample_steps": 2})  # the same student, sampled in 2 steps
    assert two.module is student.module and two.chosen.startswith("2 steps distilled") and student.sampler.sample_steps == 1
    with pytest.raises(KinegenError, match="sample_steps change the fit"):
        student.resampled({"sample_steps": 8})  # the teacher's steps made its pairs
    student.save(tmp_path)
    again = FlowGenerator.load(tmp_path)
    assert again.chosen == student.chosen
    a = student.sample(20, Condition.of_class(STUDY, "W2-C"), np.random.default_rng(3))
    b = again.sample(20, Condition.of_class(STUDY, "W2-C"), np.random.default_rng(3))
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_the_halving_targets_follow_the_teachers_own_trajectory_two_steps_at_a_time():
    torch.manual_seed(0)
    teacher = FlowMatching(8, 16, n_props=2)
    rows = TensorDataset(torch.randn(10, 1, 16), torch.ones(10, 1, 16), torch.rand(10, 4), torch.zeros(10, dtype=torch.long))
    drawn = drawn_rows(teacher, rows, 12, torch.Generator().manual_seed(1))
    x1, mask, cond, who, x0, t = halving_targets(teacher, drawn, 4, 1.0).tensors
    assert len(x1) == 24 and torch.equal(t[:12], torch.zeros(12)) and torch.equal(t[12:], torch.full((12,), 0.5))
    torch.testing.assert_close(x0[:12], drawn[3])  # at t = 0 the state is the noise itself
    last = (1 - t[12:, None, None]) * x0[12:] + t[12:, None, None] * x1[12:] + 0.5 * (x1[12:] - x0[12:])
    torch.testing.assert_close(last, teacher.integrate(drawn[3], cond[:12], mask[:12], 4))  # two steps of 1/4 from t = 1/2


def test_progressive_students_land_nearer_the_teachers_many_steps_than_its_own_few(teacher_and_student):
    data, teacher, _ = teacher_and_student
    """Four halvings, 16 -> 1 step, each student trained 150 steps on the last one's trajectories."""
    student = FlowGenerator(**COMMON, distil="progressive", distil_pairs=4, distil_steps=150,
                            distil_sample_steps=1).fit(data, STUDY, seed=0)
    assert student.chosen == "1 steps distilled from the teacher's 16x1 (fixed)"
    few, distilled = errors_at_one_step(teacher, student)
    assert distilled < 0.7 * few, (float(distilled), float(few))


@pytest.mark.parametrize("settings, field", [({"distil": "consistency"}, "distil"), ({"distil_pairs": 0}, "distil_pairs"),
                                             ({"distil_sample_steps": 1.5}, "distil_sample_steps"),
                                             ({"distil_lr": 0}, "distil_lr"),
                                             ({"distil": "progressive", "sample_steps": 32, "distil_sample_steps": 6},
                                              "distil_sample_steps")])
def test_a_wrong_distillation_setting_is_named(settings, field):
    with pytest.raises(KinegenError, match=f"generator.model.{field}"):
        FlowGenerator(**settings)


def test_sampling_in_chunks_integrates_each_row_as_one_batch_does(teacher_and_student):
    """The sampler integrates SAMPLE_CHUNK rows at a time (for the CPU cache): every row's path is
    its own, so chunks of 7 give what one batch gives, in the same order."""
    _, teacher, _ = teacher_and_student
    cond = conditions(teacher, 40)
    mask = torch.ones(len(cond), 1, teacher.size)
    z = torch.randn(mask.shape, generator=torch.Generator().manual_seed(6))
    whole = teacher.module.integrate(z, cond, mask, 4, chunk=len(z))
    chunked = teacher.module.integrate(z, cond, mask, 4, chunk=7)
    assert chunked.shape == whole.shape
    assert torch.allclose(chunked, whole, atol=1e-5)
    assert not torch.allclose(chunked[:20], chunked[20:], atol=1e-3)  # the two conditions' rows differ


@pytest.mark.parametrize("method, order", [("euler", 1), ("heun", 2), ("ab2", 2), ("ab3", 3)])
def test_each_integration_method_converges_at_its_order(method, order):
    """dx/dt = x from x0 at t = 0 has x(1) = x0 e: doubling the steps halves
    Euler's error, quarters the second-order methods' (Heun's two passes a step, Adams-Bashforth's
    one, its first step Euler's) and divides the third-order Adams-Bashforth's by eight."""
    from kinegen.generators.flow.module import FlowMatching

    class Field:
        training = False

        def eval(self):
            return self

        def train(self, mode):
            return self

        def guided(self, x, t, cond, mask, guidance):
            return x

    x0 = torch.ones(3, 1, 4, dtype=torch.float64)
    exact = float(np.e)
    errors = [abs(float(list(FlowMatching.states(Field(), x0, None, None, n, method=method))[-1][0, 0, 0]) - exact)
              for n in (16, 32, 64)]
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(2 ** order * 0.8 < r < 2 ** order * 1.25 for r in ratios), (method, errors, ratios)


def test_a_progressive_student_is_sampled_by_euler_whatever_the_sampler():
    """It learnt two of its teacher's Euler steps in one; a reflow student or an undistilled flow
    takes the sampler set."""
    progressive = FlowGenerator(sampler="ab2", sample_steps=32, distil="progressive", distil_sample_steps=8)
    assert progressive.sampler_options() == {"method": "euler"}
    for distil in ("none", "reflow"):
        assert FlowGenerator(sampler="ab2", distil=distil).sampler_options() == {"method": "ab2"}
    with pytest.raises(KinegenError, match="generator.model.sampler"):
        FlowGenerator(sampler="rk4")
