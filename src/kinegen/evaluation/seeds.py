"""Every table also as mean ± std over seeds: how much of a difference is training noise.

One evaluation per seed (a seed fixes the TimeGANs' training and the classifiers' folds and
initialisation) leaves outputs/evaluations/<profile>/seed<k>.json; this combines them. Each
seed contributes its fold mean; the spread shown is the (population) std across seeds.
"""

from __future__ import annotations

import json
from pathlib import Path

from kinegen.evaluation.discrimination import mean_std as _ms


def seed_files(outputs: Path, profile: str) -> list[Path]:
    return sorted((outputs / "evaluations" / profile).glob("seed*.json"), key=lambda p: int(p.stem[4:]))


def over_seeds(per_seed: list[dict]) -> dict:
    """Fold means of each seed -> [mean, std] over seeds, same layout as one evaluation's tables."""
    tasks = per_seed[0]["discrimination"]["tables"]
    tables = {}
    for task in tasks:
        rows = [m["discrimination"]["tables"][task] for m in per_seed]
        tables[task] = {s: {split: _ms([r[s][split][0] for r in rows]) for split in ("val", "test")}
                        for s in ("TSTR", "TRTS")}
        tables[task]["TRTR"] = _ms([r["TRTR"][0] for r in rows])
    fc = [m["discrimination"]["four_class"] for m in per_seed]
    scores = {kind: {n: _ms([m["scores"][kind][n][0] for m in per_seed]) for n in per_seed[0]["scores"][kind]}
              for kind in ("discriminative", "predictive")}
    return {"seeds": [int(m["seed"]) for m in per_seed], "tables": tables,
            "four_class": {k: _ms([f[k][0] for f in fc]) for k in ("TSTR_test_acc", "TRTR_acc")},
            "scores": scores}


def load_and_combine(outputs: Path, profile: str) -> dict | None:
    files = seed_files(outputs, profile)
    if len(files) < 2:
        return None
    return over_seeds([json.loads(f.read_text()) for f in files])
