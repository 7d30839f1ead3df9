"""Is the property in the motion: the real trials' effect per level, with intervals over people."""

from __future__ import annotations

import numpy as np
import pytest

from kinegen.evaluation.effects import effect_cells, property_effects
from kinegen.scheme import scheme_of


@pytest.mark.slow  # the whole surrogate written and read (~30 s): make test-slow
def test_careful_transports_are_longer_and_a_shuffled_label_shows_no_effect(surrogate_dataset):
    scheme = scheme_of(surrogate_dataset)
    effects = {r["property"]: r for r in property_effects(surrogate_dataset, scheme, resamples=200)}
    careful = effects["careful"]
    assert careful["duration"]["lo"] > 1.05 and careful["visible"]  # the surrogate is built so: careful is slower
    assert careful["duration"]["lo"] <= careful["duration"]["ratio"] <= careful["duration"]["hi"]
    # the weight label drawn at random, carefulness kept: weight shows nothing, carefulness still shows
    shuffled = surrogate_dataset.select(np.ones(len(surrogate_dataset), bool))
    rng = np.random.default_rng(0)
    shuffled.meta["class_name"] = np.array([f"{rng.choice(['W1', 'W2'])}-{c.split('-')[1]}"
                                            for c in shuffled.meta["class_name"].astype(str)])
    null = {r["property"]: r for r in property_effects(shuffled, scheme, resamples=200)}
    assert not null["weight"]["visible"] and null["careful"]["visible"], null
    assert effect_cells(null["weight"])[-1].startswith("no") and effect_cells(careful)[-1] == "yes"
