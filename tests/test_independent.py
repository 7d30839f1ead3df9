"""The second, independent test (kinegen.evaluation.independent): random forests find a known
difference and not a real-vs-real one; the strict copying ratio tells copies from new trials."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from kinegen.evaluation import independent as I
from kinegen.evaluation.battery import stretched
from kinegen.scheme import Scheme
from tests.test_fpca import FS, clustered_people


pytestmark = pytest.mark.slow  # forests and fpca refits, tens of seconds: make test-slow


def test_forests_find_a_stretch_and_not_other_trials_of_the_same_people():
    real = clustered_people(n_people=8, per_person=30, seed=1)
    order = np.random.default_rng(0).permutation(len(real))
    train, other = [real.profiles[i] for i in order[:120]], [real.profiles[i] for i in order[120:]]
    got = I.forests(train, {"same": other, "stretched": [stretched(p, 1.3) for p in other]}, FS, draws=3, cap=60)
    for feats in ("shape", "dct"):
        floor = got[feats]["floor"]
        assert got[feats]["stretched"]["min"] > floor["max"], got[feats]
        assert got[feats]["same"]["mean"] < floor["max"] + 0.1, got[feats]
    assert got["shape"]["same"]["disjoint"] is False  # 3 draws of 60 need 180 rows: subsamples of the 120
    two = I.forests(train, {"same": other}, FS, draws=2, cap=60)  # 2 x 60 rows: each draw its own
    assert two["shape"]["same"]["disjoint"] is True


def test_forests_read_every_generator_against_the_same_real_rows():
    """Paired: a set read under two names, beside another generator or alone, reads the same AUCs
    wherever its name's stream picks the same rows (draw d meets the same real rows for all)."""
    real = clustered_people(n_people=6, per_person=20, seed=3)
    train, other = real.profiles[:80], real.profiles[80:]
    both = I.forests(train, {"b": [stretched(p, 1.2) for p in other], "a": other}, FS, draws=2, cap=20)  # b read first
    alone = I.forests(train, {"a": other}, FS, draws=2, cap=20)
    assert both["shape"]["a"] == alone["shape"]["a"] and both["dct"]["a"] == alone["dct"]["a"]


def test_strict_copying_reads_about_one_for_new_trials_and_low_for_copies(monkeypatch):
    scheme = Scheme.from_config(OmegaConf.load("conf/scheme/none.yaml"))
    real = clustered_people(n_people=6, per_person=30, seed=2)
    got = I.strict_copying(real, scheme, scheme.classes[0], splits=2)
    assert 0.7 < got["floor"]["mean"] < 1.4, got
    assert got["fpca"]["mean"] > 0.7, got  # fpca's auto smoothing: samples about as new as new trials
    import kinegen.generators.fpca as package

    monkeypatch.setattr(package, "FPCA", lambda cls=package.FPCA: cls(smoothing=0.0))  # no noise: copies
    copies = I.strict_copying(real, scheme, scheme.classes[0], splits=2)
    assert copies["fpca"]["max"] < 0.2, copies  # every sample a fitted trial


def test_the_energy_test_tells_a_stretch_apart_and_not_new_trials_or_copies():
    """Exact at the trial level: new trials of the same people (and two halves of the training
    trials) are not told apart, durations stretched by a third are; copies of the training trials are
    not either: it tests reproduction of the distribution, not copying."""
    real = clustered_people(n_people=8, per_person=30, seed=1)
    order = np.random.default_rng(0).permutation(len(real))
    train, other = [real.profiles[i] for i in order[:120]], [real.profiles[i] for i in order[120:]]
    got = I.energy_tests(train, {"same": other, "stretched": [stretched(p, 1.3) for p in other],
                                 "copies": [p.copy() for p in train[:100]]}, FS, resamples=199)
    for feats in I.ENERGY_SPACES:
        cell = got[feats]
        assert cell["stretched"]["above"] < 0.01 and cell["stretched"]["z"] > 3, cell
        for g in ("same", "halves", "copies"):
            assert cell[g]["above"] > 0.01, (g, cell)
