"""Tables over seeds: each seed's fold means combined into mean ± std across seeds."""

import json

import numpy as np
import pytest

from kinegen.evaluation.seeds import load_and_combine, over_seeds

TASKS = ["all, heavy/light", "careful, heavy/light"]


def fake_metrics(seed: int, base: float) -> dict:
    row = lambda v: {"TSTR": {"val": [v, 1.0], "test": [v - 10, 2.0]}, "TRTS": {"val": [v + 1, 1.0], "test": [v + 2, 3.0]},
                     "TRTR": [v + 3, 0.5]}
    return {"profile": "p", "seed": seed,
            "discrimination": {"tables": {t: row(base + i) for i, t in enumerate(TASKS)},
                               "four_class": {"TSTR_test_acc": [base, 1.0], "TRTR_acc": [base + 5, 1.0]}},
            "scores": {"discriminative": {"W1-NC": [0.1 * seed, 0.0]}, "predictive": {"W1-NC": [0.05, 0.0]}}}


def test_over_seeds_takes_the_spread_of_fold_means(tmp_path):
    per_seed = [fake_metrics(s, b) for s, b in ((0, 60.0), (1, 70.0), (2, 80.0))]
    out = over_seeds(per_seed)
    assert out["seeds"] == [0, 1, 2]
    mean, std = out["tables"]["all, heavy/light"]["TSTR"]["test"]
    assert mean == pytest.approx(60.0) and std == pytest.approx(np.std([50, 60, 70]))
    assert out["tables"]["careful, heavy/light"]["TRTR"][0] == pytest.approx(74.0)
    assert out["scores"]["discriminative"]["W1-NC"] == pytest.approx([0.1, np.std([0, 0.1, 0.2])])
    folder = tmp_path / "evaluations" / "p"
    folder.mkdir(parents=True)
    (folder / "seed0.json").write_text(json.dumps(per_seed[0]))
    assert load_and_combine(tmp_path, "p") is None  # one seed: nothing to combine
    (folder / "seed10.json").write_text(json.dumps(per_seed[1]))
    assert load_and_combine(tmp_path, "p")["seeds"] == [0, 1]


def test_the_report_shows_the_seed_tables():
    from kinegen.evaluation.report import seed_tables

    tables = seed_tables(over_seeds([fake_metrics(0, 60.0), fake_metrics(1, 70.0)]))
    title, header, rows = tables[0]
    assert "over 2 seeds (0, 1)" in title and rows[0][2] == "55.00 ± 5.00"
