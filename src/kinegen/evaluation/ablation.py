"""The ablation table: a generator's settings switched one at a time, each row judged by the battery
both ways against one set of floors per dataset (computed by kinegen.stages.ablation)."""

from __future__ import annotations

import json
from pathlib import Path

from kinegen.evaluation.battery import SHORT_LABEL, generator_floor
from kinegen.evaluation.battery_report import battery_lines, battery_tables, worst_cell
from kinegen.evaluation.benchmark import way_cell
from kinegen.evaluation.report import markdown_table
from kinegen.files import atomic_write

Table = tuple[str, list[str], list[list[str]]]


def _spread(battery: dict, row: str, mode: str) -> str:
    """The duration-spread test's worst class beside its floor, where the battery has it."""
    if "spread" not in battery["tests"]:
        return "—"
    return worst_cell(battery["generators"][row]["scores"], generator_floor(battery, row), mode, "spread")


def ablation_tables(datasets: dict[str, dict]) -> list[Table]:
    """Per dataset: setting × (each way's verdict cell, the duration spread, fit and sampling cost)."""
    out: list[Table] = []
    for name, d in datasets.items():
        b = d["battery"]
        rows = []
        for row in d["rows"]:
            cost = d["cost"][row]
            rows.append([row, d["rows"][row]["describe"], *[way_cell(b, row, m, labelled=False) for m in b["modes"]],
                         _spread(b, row, "fitted"), f"{cost['fit_s']:.0f}", f"{cost['sample_1000_ms']:.0f}"])
        out.append((f"{name} ({d['kind']}; {d['n_train']} training, {d['n_test']} held-out trials"
                    + (f"; {d['note']}" if d.get("note") else "") + "): each setting's "
                    "most separated (test, class) per way beside its floor; ✗ told apart",
                    ["setting", "settings", *[f"{SHORT_LABEL.get(m, m)}"
                                              for m in b["modes"]],
                     "duration spread (abs log SD ratio) vs training floor", "fit s", "sample 1000 ms"], rows))
    return out


ABLATION_TITLE = "kinegen ablation: settings switched one at a time, every row beside the same floors"


def write_ablation(datasets: dict[str, dict], folder: Path, title: str = ABLATION_TITLE) -> None:
    """report.md (the compact tables, then each dataset's full battery) and metrics.json."""
    md = [f"# {title}", ""]
    for table in ablation_tables(datasets):
        md += markdown_table(*table) + [""]
    for name, d in datasets.items():
        md += [f"## {name}: the battery in full", ""] + [f"- {t}" for t in battery_lines(d["battery"])] + [""]
        for table in battery_tables(d["battery"], list(d["rows"])):
            md += markdown_table(*table, heading="###") + [""]
    atomic_write(folder / "report.md", "\n".join(md))
    atomic_write(folder / "metrics.json", json.dumps({"datasets": datasets}, indent=1, default=float))
