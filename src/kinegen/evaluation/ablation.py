"""The ablation table: a generator's settings switched one at a time, each row judged by the battery
both ways against one set of floors per dataset (computed by kinegen.stages.ablation)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from kinegen.evaluation.battery import SHORT_LABEL, generator_floor
from kinegen.evaluation.battery_report import battery_lines, battery_tables, state, worst_cell
from kinegen.evaluation.benchmark import way_cell
from kinegen.evaluation.report import markdown_table
from kinegen.files import atomic_write

Table = tuple[str, list[str], list[list[str]]]


def _spread(battery: dict, row: str, mode: str) -> str:
    """The duration-spread test's worst class beside its floor, where the battery has it."""
    if "spread" not in battery["tests"]:
        return "—"
    return worst_cell(battery["generators"][row]["scores"], generator_floor(battery, row), mode, "spread")


def seeded(d: dict, row: str) -> list[tuple[int, str]]:
    """(seed, the battery's generator name) of each training seed of a row (kinegen.stages.ablation)."""
    seeds = d.get("seeds") or [d.get("seed", 0)]
    return [(s, row if len(seeds) == 1 else f"{row} · seed {s}") for s in seeds]


def seed_spread(b: dict, keys: list[str], mode: str) -> str:
    """A row's worst margin over its floor (floor spreads) across its training seeds: mean ± SD [min,
    max], and in how many seeds it is told apart (and, against the training people, flagged as
    copies or nearer, and within: neither). A difference between rows smaller than this spread is
    not a result."""
    verdicts = [b["generators"][k]["verdicts"][mode] for k in keys]
    m = np.array([v["worst_excess"] for v in verdicts])
    apart = sum(bool(v["told_apart"]) for v in verdicts)
    sd = f" ± {m.std(ddof=1):.1f} [{m.min():+.1f}, {m.max():+.1f}]" if len(m) > 1 else ""
    flags = ""
    if mode == "fitted":  # the copying ratio, and classifiers below their floor (kinegen.evaluation.battery.nearer)
        copies = sum(bool(b["generators"][k].get("copies")) for k in keys)
        near = sum(bool(b["generators"][k].get("nearer")) for k in keys)
        within = sum(state({**v, "copies": b["generators"][k].get("copies"), "nearer": b["generators"][k].get("nearer")})
                     == "within" for v, k in zip(verdicts, keys))
        flags = f" · copies in {copies}, nearer in {near} · within in {within}"
    return f"{m.mean():+.1f}{sd} sd · told apart in {apart} of {len(m)}{flags}"


def _fit_cell(cost: dict) -> str:
    """Fit seconds, and the row whose fit this one samples (rows differing only in sampling settings)."""
    return f"{cost['fit_s']:.0f}" + (f" (the fit of {cost['fit_of']})" if cost.get("fit_of") else "")


def ablation_tables(datasets: dict[str, dict]) -> list[Table]:
    """Per dataset: setting × (each way's verdict cell, the duration spread, fit and sampling cost);
    with several training seeds, one line per seed and a table of the spread across them."""
    out: list[Table] = []
    for name, d in datasets.items():
        b = d["battery"]
        rows, spread_rows = [], []
        for row in d["rows"]:
            keys = seeded(d, row)
            for s, key in keys:
                cost = d["cost"][key]
                label = row if len(keys) == 1 else f"{row} (seed {s})"
                rows.append([label, d["rows"][row]["describe"], *[way_cell(b, key, m, labelled=False) for m in b["modes"]],
                             _spread(b, key, "fitted"), _fit_cell(cost), f"{cost['sample_1000_ms']:.0f}",
                             cost.get("chosen", "")])
            if len(keys) > 1:
                spread_rows.append([row, *[seed_spread(b, [k for _, k in keys], m) for m in b["modes"]]])
        if spread_rows:
            out.append((f"{name}: each setting's worst margin over its floor across {len(seeded(d, row))} training "
                        "seeds (mean ± SD [min, max], floor spreads) and the seeds in which it is told apart (training "
                        "people: and flagged by the copying ratio or by a classifier below its floor, ▽)",
                        ["setting", *[SHORT_LABEL.get(m, m) for m in b["modes"]]], spread_rows))
        out.append((f"{name} ({d['kind']}; {d['n_train']} training, {d['n_test']} held-out trials"
                    + (f"; {d['note']}" if d.get("note") else "") + "): each setting's "
                    "most separated (test, class) per way beside its floor; ✗ told apart",
                    ["setting", "settings", *[f"{SHORT_LABEL.get(m, m)}"
                                              for m in b["modes"]],
                     "duration spread (abs log SD ratio) vs training floor", "fit s", "sample 1000 ms",
                     "chosen by the fit (settings set to auto)"], rows))
    return out


def forest_table(name: str, d: dict) -> Table | None:
    """`ablation.forest_draws`: per row, class and feature set, the second test's forest AUC against
    the training trials (the mean of its draws; with several seeds, their mean and [min, max])
    beside the floor's mean [min, max] over its draws. None where the forests did not run."""
    per_class = d.get("forests")
    if not per_class:
        return None
    classes = list(per_class)
    spaces = list(next(iter(per_class.values())))
    cols = [f"{s} {c}" for c in classes for s in spaces]

    def cell(values: list[float]) -> str:
        v = np.asarray(values, float)
        return f"{v.mean():.3f}" + (f" [{v.min():.3f}, {v.max():.3f}]" if len(v) > 1 else "")

    rows = [["floor (two real halves)", *[f"{per_class[c][s]['floor']['mean']:.3f} [{per_class[c][s]['floor']['min']:.3f}, "
                                          f"{per_class[c][s]['floor']['max']:.3f}]" for c in classes for s in spaces]]]
    for row in d["rows"]:
        keys = [k for _, k in seeded(d, row)]
        rows.append([row, *[cell([per_class[c][s][k]["mean"] for k in keys]) for c in classes for s in spaces]])
    n = next(iter(next(iter(per_class.values())).values()))["n"]
    return (f"{name}: the second test, random forests with random folds against the training trials ({n} a side, "
            "each draw its own synthetic rows; mean of the draws, over seeds [min, max]; floor: over its draws). "
            "Below the floor: nearer the trials fitted than new trials; above: told apart",
            ["setting", *cols], rows)


ABLATION_TITLE = "kinegen ablation: settings switched one at a time, every row beside the same floors"


def write_ablation(datasets: dict[str, dict], folder: Path, title: str = ABLATION_TITLE) -> None:
    """report.md (the compact tables, then each dataset's full battery) and metrics.json."""
    md = [f"# {title}", ""]
    for table in ablation_tables(datasets):
        md += markdown_table(*table) + [""]
    for name, d in datasets.items():
        if (table := forest_table(name, d)) is not None:
            md += markdown_table(*table) + [""]
    for name, d in datasets.items():
        md += [f"## {name}: the battery in full", ""] + [f"- {t}" for t in battery_lines(d["battery"])] + [""]
        for table in battery_tables(d["battery"], list(d["rows"])):
            md += markdown_table(*table, heading="###") + [""]
    atomic_write(folder / "report.md", "\n".join(md))
    atomic_write(folder / "metrics.json", json.dumps({"datasets": datasets}, indent=1, default=float))
