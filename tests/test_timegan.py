import math

import numpy as np
import pytest
import torch

from kinegen.data.batches import ClassDataModule, PhaseBatches, Schedule
from kinegen.generators.timegan import losses
from kinegen.generators.timegan.sampling import generate_profiles, sample_lengths
from kinegen.nn.standalone import standalone
from kinegen.generators.timegan.module import TimeGAN, length_mask


def test_mse_and_embedding_loss_on_tiny_tensors():
    x = torch.zeros(2, 3, 1)
    x_tilde = torch.full((2, 3, 1), 0.5)
    assert losses.mse(x, x_tilde).item() == pytest.approx(0.25)
    assert losses.embedding_loss(x, x_tilde).item() == pytest.approx(10 * 0.5)


def test_masked_losses_ignore_padding():
    x = torch.tensor([[[1.0], [1.0], [0.0]]])
    y = torch.tensor([[[1.0], [1.0], [9.0]]])
    mask = length_mask(torch.tensor([2]), 3)
    assert losses.mse(x, y, mask).item() == 0.0
    assert losses.mse(x, y).item() == pytest.approx(81 / 3)


def test_supervised_loss_compares_next_step():
    h = torch.arange(4.0).view(1, 4, 1)
    assert losses.supervised_loss(h, h - 1 + 1).item() == pytest.approx(1.0)  # S(H)[t] vs H[t+1]
    shifted = torch.roll(h, -1, dims=1)
    assert losses.supervised_loss(h, shifted).item() == pytest.approx(0.0)


def test_moment_loss_is_zero_for_identical_batches_and_sees_mean_and_std_gaps():
    x = torch.rand(16, 5, 1)
    assert losses.moment_loss(x, x).item() == pytest.approx(0.0, abs=1e-6)
    assert losses.moment_loss(x + 0.3, x).item() == pytest.approx(0.3, abs=1e-5)
    spread = losses.moment_loss(2 * (x - x.mean(0)) + x.mean(0), x).item()
    assert spread == pytest.approx(torch.sqrt(x.var(0, unbiased=False) + 1e-6).mean().item(), rel=0.05)


def test_discriminator_loss_at_zero_logits_is_three_log_two():
    z = torch.zeros(4, 6, 1)
    assert losses.discriminator_loss(z, z, z, gamma=1.0).item() == pytest.approx(3 * math.log(2))


def test_schedule_readings():
    s = Schedule(unit="iterations", embedding=10, supervised=20, joint=30, batch_size=15)
    assert s.iterations(248) == {"embedding": 10, "supervised": 20, "joint": 30}
    e = Schedule(unit="epochs", embedding=2, supervised=2, joint=1, batch_size=15)
    assert e.iterations(248) == {"embedding": 34, "supervised": 34, "joint": 17}
    with pytest.raises(Exception, match="train.unit"):
        Schedule(unit="weeks")


def test_phase_batches_follow_the_reference_schedule():
    x = torch.rand(20, 7, 1)
    ds = PhaseBatches(x, torch.full((20,), 7), Schedule("iterations", 2, 3, 4, batch_size=5), seed=0)
    items = list(ds)
    assert len(items) == len(ds) == 9
    assert [i["phase"] for i in items] == ["embedding"] * 2 + ["supervised"] * 3 + ["joint"] * 4
    assert items[0]["x"].shape == (1, 5, 7, 1) and items[-1]["x"].shape == (3, 5, 7, 1)


def _tiny_model(**kw):
    torch.manual_seed(0)
    return TimeGAN(hidden_size=6, num_layers=2, **kw)


def _step(model, phase, k=1):
    x = torch.rand(k, 4, 5, 1)
    model.training_step({"phase": phase, "x": x, "lengths": torch.full((k, 4), 5)}, 0)


@pytest.fixture
def bare():
    return lambda **kw: standalone(_tiny_model(**kw))


def _snapshot(net):
    return [p.detach().clone() for p in net.parameters()]


def _changed(before, net):
    return any(not torch.equal(a, b) for a, b in zip(before, net.parameters()))


def test_each_phase_updates_only_its_networks(bare):
    model = bare()
    nets = ("embedder", "recovery", "generator", "supervisor", "discriminator")
    for phase, k, expected in (("embedding", 1, {"embedder", "recovery"}),
                               ("supervised", 1, {"supervisor"}),
                               ("joint", 3, set(nets))):
        before = {n: _snapshot(getattr(model, n)) for n in nets}
        model.hparams.d_threshold = 0.0  # force the discriminator step in the joint phase
        _step(model, phase, k)
        changed = {n for n in nets if _changed(before[n], getattr(model, n))}
        assert changed == expected, phase


def test_discriminator_skipped_below_threshold(bare):
    model = bare(d_threshold=1e9)
    before = _snapshot(model.discriminator)
    _step(model, "joint", 3)
    assert not _changed(before, model.discriminator)


def test_supervisor_has_one_layer_fewer():
    model = TimeGAN(hidden_size=4, num_layers=3)
    assert model.embedder.rnn.num_layers == 3 and model.supervisor.rnn.num_layers == 2
    assert TimeGAN(cell="lstm").generator.rnn.__class__.__name__ == "LSTM"


def test_noise_is_uniform_and_zero_past_length():
    model = _tiny_model()
    z = model.noise(torch.tensor([2, 5]), 5)
    assert z.shape == (2, 5, 1) and torch.all(z[0, 2:] == 0) and torch.all((z[1] >= 0) & (z[1] <= 1))


def test_generation_restores_lengths_and_units():
    model = _tiny_model(masked_losses=True)
    profiles = [np.sin(np.linspace(0.1, 3.0, n)) * 0.8 for n in (10, 14, 12)]
    data = ClassDataModule(profiles, Schedule(batch_size=2))
    lengths = sample_lengths(data.lengths, 7, "empirical", np.random.default_rng(0), data.padded_length)
    assert len(lengths) == 7 and lengths.max() <= 14 and lengths.min() >= 2
    out = generate_profiles(model, data.scaler, lengths, data.padded_length, threshold=0.005)
    assert len(out) == 7
    for p, n in zip(out, lengths):
        assert len(p) <= n and np.all(p >= 0.005) and np.all(p <= data.scaler.maximum + 1e-6)
    np.testing.assert_array_equal(sample_lengths(data.lengths, 5, "copy", None, 14), [10, 14, 12, 10, 14])


def test_joint_phase_each_solver_changes_only_its_networks(bare):
    """The reference's joint phase: G and E solvers per generator step, then D; each moves only its nets."""
    model = bare(d_threshold=0.0)
    nets = ("embedder", "recovery", "generator", "supervisor", "discriminator")
    names = ("E0", "GS", "G", "E", "D")
    seen = []
    for name, opt in zip(names, model.optimizers()):
        step = opt.step

        def spy(step=step, name=name):
            before = {n: _snapshot(getattr(model, n)) for n in nets}
            step()
            seen.append((name, {n for n in nets if _changed(before[n], getattr(model, n))}))
        opt.step = spy
    _step(model, "joint", 3)
    assert [n for n, _ in seen] == ["G", "E", "G", "E", "D"]  # generator_steps = 2, then the discriminator
    expected = {"G": {"generator", "supervisor"}, "E": {"embedder", "recovery"}, "D": {"discriminator"}}
    for name, changed in seen:
        assert changed == expected[name], name


def test_generation_restores_lengths_and_units_on_the_default_path():
    """Faithful model (unmasked, lengths copied): generated at the padded length, cut by the threshold."""
    model = _tiny_model()
    assert not model.hparams.masked_losses
    profiles = [np.sin(np.linspace(0.1, 3.0, n)) * 0.8 for n in (10, 14, 12)]
    data = ClassDataModule(profiles, Schedule(batch_size=2))
    lengths = sample_lengths(data.lengths, 6, "copy", None, data.padded_length)
    model.train()
    torch.manual_seed(5)
    scaled = model.generate(torch.as_tensor(np.full(6, data.padded_length)), data.padded_length)
    assert model.training  # generation leaves the mode as it found it
    torch.manual_seed(5)  # the same noise
    out = generate_profiles(model, data.scaler, lengths, data.padded_length, threshold=0.005)
    for p, row in zip(out, scaled.squeeze(-1).double().numpy()):
        physical = data.scaler.inverse(row)
        np.testing.assert_allclose(p, physical[physical >= 0.005], rtol=1e-5)  # m/s, only the values kept
        assert len(p) <= data.padded_length
