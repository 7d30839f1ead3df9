"""fpca's native-rate noise: fitted on the training residuals' band above `noise_from_hz`, drawn
anew with the level growing with the speed, everything below the band kept."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition
from kinegen.generators.fpca import FPCA
from kinegen.generators.fpca.noise import NativeNoise, frequencies, high_band
from kinegen.scheme import Scheme

FS = 22.0
FROM_HZ = 2.0


def bell(n: int) -> np.ndarray:
    tau = (np.arange(n) + 0.5) / n
    return 0.7 * (tau * (1 - tau)) ** 2 / 0.0625


def noisy_trials(a: float, b: float, count: int = 120, seed: int = 0) -> tuple[list, list]:
    """Bells of 25-49 samples with noise sigma(t)^2 = a + b v(t)^2 above FROM_HZ: (noisy, smooth)."""
    rng = np.random.default_rng(seed)
    noisy, smooth = [], []
    for _ in range(count):
        v = bell(int(rng.integers(25, 50)))
        g = high_band(rng.standard_normal(len(v)), FS, FROM_HZ)
        noisy.append(v + np.sqrt(a + b * v ** 2) * g / g.std())
        smooth.append(v)
    return noisy, smooth


def test_the_noise_model_recovers_a_level_that_grows_with_the_speed():
    noisy, smooth = noisy_trials(a=4e-6, b=1e-4)
    model = NativeNoise.fit(noisy, smooth, FS, FROM_HZ)
    a, b = model.level
    assert a == pytest.approx(4e-6, rel=0.5) and b == pytest.approx(1e-4, rel=0.25)
    constant = NativeNoise.fit(*noisy_trials(a=4e-5, b=0.0), FS, FROM_HZ)
    assert constant.level[1] < 0.1 * 1e-4  # no speed term where the noise does not grow with speed
    assert all(p == 0 for p in model.power[: int(FROM_HZ / 0.5)])  # nothing fitted below the band


def test_a_redrawn_profile_keeps_its_band_below_the_noise_and_takes_a_fresh_draw_above():
    noisy, smooth = noisy_trials(a=4e-6, b=1e-4)
    model = NativeNoise.fit(noisy, smooth, FS, FROM_HZ)
    p, s = noisy[0], smooth[0]
    one, two = (model.redrawn(p, s, np.random.default_rng(k)) for k in (1, 2))
    low = frequencies(len(p), FS) < FROM_HZ
    from scipy.fft import dct
    for out in (one, two):  # the band below FROM_HZ is the input's (no speed near 0 here, so no clipping)
        assert np.allclose(dct(out - s, norm="ortho")[low], dct(p - s, norm="ortho")[low], atol=2e-3)
    h1, h2, h0 = (high_band(x - s, FS, FROM_HZ) for x in (one, two, p))
    assert abs(np.corrcoef(h1, h0)[0, 1]) < 0.5 and abs(np.corrcoef(h1, h2)[0, 1]) < 0.5  # a new draw each time
    rms = [np.sqrt(np.mean(high_band(model.redrawn(p, s, np.random.default_rng(k)) - s, FS, FROM_HZ) ** 2)) for k in range(200)]
    assert np.mean(rms) == pytest.approx(np.sqrt(np.mean(h0 ** 2)), rel=0.3)  # the fitted level, not a made-up one
    assert NativeNoise.from_state(model.state()) == model


def test_fpca_native_noise_keeps_a_samples_shape_and_redraws_only_its_noise():
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    noisy, _ = noisy_trials(a=4e-6, b=1e-4, count=60)
    real = ProfileSet(noisy, FS, {"class_name": np.full(60, "all"), "subject": np.repeat([f"P{k}" for k in range(4)], 15)})
    model = FPCA(detail_signs=True, new_detail_by="native").fit(real, scheme, seed=0)
    condition = Condition.of_class(scheme, scheme.classes[0])
    native = model.sample(30, condition, np.random.default_rng(5))
    own = model.resampled({"detail_signs": False}).sample(30, condition, np.random.default_rng(5))
    for x, y in zip(native, own):  # the same density draws: the same lengths, the same band below FROM_HZ
        assert len(x) == len(y)
        assert np.allclose(x - high_band(x, FS, FROM_HZ), y - high_band(y, FS, FROM_HZ), atol=0.02)
    # a fresh draw, not the source's noise: the two differ by about sqrt(2) times the noise's RMS
    a, b = model.noise.level
    ratio = [np.std(x - y) / np.sqrt(np.mean(a + b * y ** 2)) for x, y in zip(native, own)]
    assert 1.0 < np.median(ratio) < 2.0


def test_noise_from_hz_must_be_a_frequency():
    with pytest.raises(KinegenError, match="noise_from_hz"):
        FPCA(noise_from_hz=0)
    model = FPCA(detail_signs=True, new_detail_by="native")
    with pytest.raises(KinegenError, match="noise model"):
        model._renoised(np.zeros((1, 3)), np.array([10]), np.ones(1), np.random.default_rng(0))


def test_a_fit_with_fixed_detail_is_resampled_under_every_way_of_new_detail():
    """The ablation samples rows that differ only in `sampling_settings` from one fit: the noise
    model and the amplitudes are fitted whatever `new_detail_by` the fit had."""
    from kinegen.generators.fpca.generator import NEW_DETAIL
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    noisy, _ = noisy_trials(a=4e-6, b=1e-4, count=40)
    real = ProfileSet(noisy, FS, {"class_name": np.full(40, "all"), "subject": np.repeat(["P0", "P1"], 20)})
    model = FPCA(detail_signs=True, new_detail_by="cosine", neighbours=5, smoothing=0.5).fit(real, scheme, seed=0)
    assert "noise_from_hz" not in model.sampling_settings()  # the noise model is fitted with it
    condition = Condition.of_class(scheme, scheme.classes[0])
    drawn = {way: model.resampled({"new_detail_by": way}).sample(5, condition, np.random.default_rng(0)) for way in NEW_DETAIL}
    assert not np.allclose(drawn["native"][0], drawn["cosine"][0])


def test_coarse_auto_keeps_the_share_whose_best_detail_the_inner_split_reads_nearest_one_half(monkeypatch, tmp_path):
    """`coarse: auto` fits one model per share in `coarse_choices` and keeps the one whose best inner
    score is lowest; the choice and its scores are stored and reloaded."""
    from kinegen.generators.fpca import generator as G
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    noisy, _ = noisy_trials(a=4e-6, b=1e-4, count=40)
    real = ProfileSet(noisy, FS, {"class_name": np.full(40, "all"), "subject": np.repeat(["P0", "P1"], 20)})
    for better, other in ((0.99, 0.9), (0.9, 0.99)):
        def scored(self, real, scheme, seed, better=better):
            return True, "native", {"own": 0.2, "drawn anew": 0.05 if self.settings["coarse"] == better else 0.1}
        monkeypatch.setattr(G.FPCA, "choose_signs", scored)
        model = FPCA(coarse="auto", neighbours=5, smoothing=0.5).fit(real, scheme, seed=0)
        assert model.coarse_chosen == better and model.settings["coarse"] == "auto"
        assert model.coarse_scores == {str(better): 0.05, str(other): 0.1}
        k = len(model.basis.components)
        reference = FPCA(coarse=better, neighbours=5, smoothing=0.5).fit(real, scheme, seed=0)
        assert model.fine == reference.fine and sum(model.fine) < k  # the chosen share's split of the components
        assert f"coarse {better:g}" in model.chosen
    model.save(tmp_path)
    loaded = FPCA.load(tmp_path)
    assert loaded.coarse_chosen == model.coarse_chosen and loaded.chosen == model.chosen
    with pytest.raises(KinegenError, match="coarse"):
        FPCA(coarse="auto", detail_signs=True)


def test_new_detail_refuses_a_way_it_does_not_make_on_the_grid():
    """`native` is made after rendering (`FPCA._renoised`); asked of the grid, it is located, not
    silently made as sign windows."""
    from kinegen.generators.fpca.generator import new_detail
    with pytest.raises(KinegenError, match="native"):
        new_detail(np.ones((2, 16)), np.random.default_rng(0), by="native")
