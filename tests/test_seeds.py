"""Tables over seeds: each seed's fold means combined into mean ± std across seeds, matching seeds only."""

import json

import numpy as np
import pytest

from kinegen.evaluation.seeds import load_and_combine, over_seeds
from kinegen.layout import Layout

TASKS = ["all, heavy/light", "careful, heavy/light"]
HASHES = {"train": "t", "data": "d", "evaluation": "e"}


def fake_metrics(seed: int, base: float, hashes: dict = HASHES) -> dict:
    c = lambda v, s: {"acc": [v, s], "majority": [50.0, 0.0], "features": [v, 0.0], "at_majority": False}
    row = lambda v: {"TSTR": {"val": c(v, 1.0), "test": c(v - 10, 2.0)}, "TRTS": {"val": c(v + 1, 1.0),
                     "test": c(v + 2, 3.0)}, "TRTR": c(v + 3, 0.5)}
    return {"profile": "p", "seed": seed, "generator": "g", "hashes": hashes,
            "discrimination": {"tables": {t: row(base + i) for i, t in enumerate(TASKS)},
                               "all_classes": {"TSTR": c(base, 1.0), "TRTR": c(base + 5, 1.0)}},
            "scores": {"discriminative": {"W1-NC": [0.1 * seed, 0.0]}, "predictive": {"W1-NC": [0.05, 0.0]}},
            "fidelity": {"W1-NC": {"auc_shape": 0.9 + 0.01 * seed}}}


def test_over_seeds_takes_the_spread_of_fold_means(tmp_path):
    per_seed = [fake_metrics(s, b) for s, b in ((0, 60.0), (1, 70.0), (2, 80.0))]
    out = over_seeds(per_seed)
    assert out["seeds"] == [0, 1, 2]
    mean, std = out["tables"]["all, heavy/light"]["TSTR"]["test"]
    assert mean == pytest.approx(60.0) and std == pytest.approx(np.std([50, 60, 70], ddof=1))
    assert out["tables"]["careful, heavy/light"]["TRTR"][0] == pytest.approx(74.0)
    assert out["scores"]["discriminative"]["W1-NC"] == pytest.approx([0.1, np.std([0, 0.1, 0.2], ddof=1)])
    assert out["fidelity"]["W1-NC"]["auc_shape"][0] == pytest.approx(0.91)


def test_only_seeds_made_by_the_same_config_data_and_evaluation_are_combined(tmp_path):
    seed_file = lambda seed: Layout(tmp_path, "p", seed).seed_file("g")
    write = lambda seed, m: seed_file(seed).parent.mkdir(parents=True, exist_ok=True) or \
        seed_file(seed).write_text(json.dumps(m))
    files = lambda: Layout(tmp_path, "p", 0).seed_files("g")
    write(0, fake_metrics(0, 60.0))
    assert load_and_combine(files(), HASHES) == (None, [])  # one seed: nothing to combine
    write(10, fake_metrics(10, 70.0))
    write(2, fake_metrics(2, 80.0, {**HASHES, "train": "older"}))  # a stale seed of another config
    combined, left_out = load_and_combine(files(), HASHES)
    assert combined["seeds"] == [0, 10]
    assert len(left_out) == 1 and "seed2.json" in left_out[0] and "train" in left_out[0]


def test_the_report_shows_the_seed_tables():
    from kinegen.evaluation.report import seed_tables

    tables = seed_tables("g", over_seeds([fake_metrics(0, 60.0), fake_metrics(1, 70.0)]))
    title, header, rows = tables[0]
    assert "over 2 seeds (0, 1)" in title and rows[0][2] == f"55.00 ± {np.std([50, 60], ddof=1):.2f}"
