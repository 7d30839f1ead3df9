"""Every headline number also as mean ± std over seeds: how much of a difference is training noise.

One evaluation per generator and seed leaves outputs/evaluations/<profile>/<generator>/seed<k>.json
(kinegen.layout)
with the hashes of what made it: the generator's training config (seed left out), the data and
its held-out split, and the evaluation config. Only seeds whose hashes all match the current
evaluation's are combined; the others are named, never mixed in. Each seed contributes its fold
mean; the spread is the sample std (ddof = 1) across seeds.
"""

from __future__ import annotations

import json
from pathlib import Path

from kinegen.evaluation.discrimination import mean_std as _ms


def over_seeds(per_seed: list[dict]) -> dict:
    """Fold means of each seed -> [mean, std] over seeds, in the layout of one evaluation's tables."""
    first = per_seed[0]
    tables = {}
    for task in (first["discrimination"] or {}).get("tables", {}):
        rows = [m["discrimination"]["tables"][task] for m in per_seed]
        tables[task] = {s: {split: _ms([r[s][split]["acc"][0] for r in rows]) for split in ("val", "test")}
                        for s in ("TSTR", "TRTS")}
        tables[task]["TRTR"] = _ms([r["TRTR"]["acc"][0] for r in rows])
    fc = [m["discrimination"]["all_classes"] for m in per_seed if m["discrimination"]]
    scores = {kind: {n: _ms([m["scores"][kind][n][0] for m in per_seed]) for n in first["scores"][kind]}
              for kind in ("discriminative", "predictive")}
    fidelity = {c: {k: _ms([m["fidelity"][c][k] for m in per_seed]) for k in first["fidelity"][c]}
                for c in first["fidelity"]}
    return {"seeds": [int(m["seed"]) for m in per_seed], "tables": tables,
            "all_classes": {k: _ms([f[k]["acc"][0] for f in fc]) for k in ("TSTR", "TRTR")} if fc else None,
            "scores": scores, "fidelity": fidelity}


def load_and_combine(files: list[Path], hashes: dict) -> tuple[dict | None, list[str]]:
    """(over-seeds tables of the matching seed files (kinegen.layout: Layout.seed_files) or None if fewer
    than 2, names of the files left out)."""
    matching, left_out = [], []
    for f in files:
        data = json.loads(f.read_text())
        (matching if data.get("hashes") == hashes else left_out).append((f, data))
    combined = over_seeds([d for _, d in matching]) if len(matching) >= 2 else None
    return combined, [f"{f} (made by another {', '.join(k for k in hashes if d.get('hashes', {}).get(k) != hashes[k])})"
                      for f, d in left_out]
