"""The cross-dataset benchmark: each dataset's generators against its held-out people, one board.

Per dataset (computed by `score_dataset`): the worst-class two-sample AUC of every generator beside
that dataset's real-vs-real floor (the training people against the held-out people), the other
headline metrics of the leaderboard, and, where the scheme has a classification task, TRTR − TSTR
on the all-classes task (TSTR: trained on synthetic, tested on the held-out people; TRTR: trained
on the real training part, tested on the same people). The board (`board_tables`, `write_board`)
puts every dataset side by side; the first table is generator × dataset.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np
from tqdm import tqdm

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation import leaderboard
from kinegen.evaluation.discrimination import discriminating_power
from kinegen.evaluation.fidelity import fidelity, fidelity_floor
from kinegen.evaluation.protocol import build_pool
from kinegen.evaluation.report import SHAPE_FAMILY, html_document, html_table
from kinegen.files import atomic_write
from kinegen.scheme import Scheme

WEAK_FLOOR = 0.8  # a floor this high: new people are told apart from the training people by themselves
SURROGATE_CAVEAT = (f"On the surrogate, {SHAPE_FAMILY}: a ranking of generators on it is not evidence. The real "
                    "sets (handovers, reach_size) are.")


def per_class(sets: ProfileSet, scheme: Scheme) -> dict[str, list[np.ndarray]]:
    return {n: sets.of_class(n).profiles for n in scheme.classes}


def best_generator(rows: dict[str, dict]) -> str | None:
    """Lowest worst-class two-sample AUC (under 0.5 counts as 0.5); ties: the smaller TRTR − TSTR."""
    gens = [g for g in rows if g != "floor"]
    if not gens:
        return None
    gap = lambda g: rows[g]["tstr_gap"] if not math.isnan(rows[g]["tstr_gap"]) else 0.0
    return min(gens, key=lambda g: (round(max(rows[g]["auc_shape"], 0.5), 3), gap(g), g))


def score_dataset(training: ProfileSet, test: ProfileSet, synthetic: dict[str, dict[str, ProfileSet]],
                  scheme: Scheme, ev_cfg, seed: int, progress: bool = False) -> dict:
    """Leaderboard rows of every generator and of the floor on one dataset (held-out people)."""
    train_p, test_p = per_class(training, scheme), per_class(test, scheme)
    subjects = {n: test.of_class(n).meta["subject"].astype(str) for n in scheme.classes}
    floor = fidelity_floor(train_p, test_p, test.fs, ev_cfg.two_sample, seed, True, subjects)
    rows = {"floor": leaderboard.row(floor, None, None, None)}
    real_banks: dict = {}
    for g, sets in tqdm(synthetic.items(), desc="benchmark generators", unit="generator", leave=False):
        synth_p = {n: sets[n].profiles for n in scheme.classes}
        fid = fidelity(synth_p, train_p, test_p, test.fs, ev_cfg.two_sample, seed, True, subjects)
        row = leaderboard.row(fid, None, None, None)
        if scheme.class_task is not None:
            pool = build_pool(training, test, sets, scheme)
            disc = discriminating_power(pool, ev_cfg.classifier, seed, progress, real_banks, tasks="classes")
            task = disc["all_classes"]
            row["classes_tstr"] = task["TSTR"]["acc"][0]
            row["classes_trtr"] = task["TRTR"]["acc"][0]
            row["classes_majority"] = task["TRTR"]["majority"][0]
            row["tstr_gap"] = task["TRTR"]["acc"][0] - task["TSTR"]["acc"][0]
        rows[g] = row
    return {"rows": rows, "best": best_generator(rows),
            "task": scheme.class_task.name if scheme.class_task is not None else None}


def _num(v, digits: int = 2) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def _cell(row: dict | None, floor: dict) -> str:
    if row is None:
        return "—"
    text = f"{_num(row['auc_shape'])} (floor {_num(floor['auc_shape'])})"
    if not math.isnan(row.get("tstr_gap", float("nan"))):
        text += (f"; TRTR − TSTR {row['tstr_gap']:+.1f} pts (TRTR {row['classes_trtr']:.0f} %, "
                 f"majority {row['classes_majority']:.0f} %)")
    return text


Table = tuple[str, list[str], list[list[str]]]


def board_tables(datasets: dict[str, dict], order: list[str] | tuple = ()) -> list[Table]:
    """The generator × dataset table first, then one leaderboard per dataset; generators in `order`
    (evaluation.order, the study report's rows), the others after, by name."""
    names = list(datasets)
    rank = {g: i for i, g in enumerate(order)}
    gens = sorted({g for d in datasets.values() for g in d["rows"] if g != "floor"},
                  key=lambda g: (rank.get(g, len(rank)), g))
    head = [["generator", *[f"{n} ({datasets[n]['kind']})" for n in names]]]
    rows = []
    for g in gens:
        cells = []
        for n in names:
            d = datasets[n]
            cell = _cell(d["rows"].get(g), d["rows"]["floor"])
            cells.append(cell + (" ★" if d.get("best") == g else ""))
        rows.append([g, *cells])
    rows.append(["floor (training people vs held-out people)",
                 *[_num(datasets[n]["rows"]["floor"]["auc_shape"]) for n in names]])
    out: list[Table] = [("Benchmark: worst-class two-sample AUC (shape + duration; 0.5 = cannot be told apart) of each "
                         "generator against the held-out people, beside the dataset's floor; TRTR − TSTR on the "
                         "all-classes task where the scheme has one. ★ the dataset's best generator (lowest AUC), "
                         "replayed on iCub below", head[0], rows)]
    cols = [(k, label) for k, label, _, how in leaderboard.COLUMNS if how is not None or k in ("tstr_gap", "classes_tstr")]
    for n in names:
        d = datasets[n]
        table = [[g, *[_num(d["rows"][g].get(k, float("nan")), 3) for k, _ in cols]]
                 for g in ["floor", *[g for g in gens if g in d["rows"]]]]
        out.append((f"{n}: every headline metric (worst class), {d['n_train']} training trials, {d['n_test']} "
                    f"held-out trials of {', '.join(d['held_subjects'])}; speeds in {d['speed_unit']} at {d['fs']:g} Hz",
                    ["generator", *[label for _, label in cols]], table))
        out.append((f"{n}: the data (outputs: {d['summary_file']})",
                    ["class", "kept", "dropped", "duration s (mean ± std)"],
                    [[c, str(s["kept"]), str(sum(s["dropped"].values())),
                      f"{s['duration_mean_s']:.3f} ± {s['duration_std_s']:.3f}"] for c, s in d["summary"].items()]))
    return out


def board_lines(datasets: dict[str, dict]) -> list[str]:
    lines = []
    for n, d in datasets.items():
        best = d.get("best")
        if best is None:
            continue
        r, f = d["rows"][best], d["rows"]["floor"]
        text = (f"{n}: best {best}, worst-class AUC {r['auc_shape']:.2f} against a floor of {f['auc_shape']:.2f}"
                + (" (within 0.05 of the floor)" if r["auc_shape"] <= f["auc_shape"] + 0.05 else
                   f" ({r['auc_shape'] - f['auc_shape']:+.2f} above the floor: told apart from real people)"))
        if f["auc_shape"] >= WEAK_FLOOR:
            text += (f". But the floor itself is {f['auc_shape']:.2f}: the held-out people are told apart from the "
                     "training people almost as easily, so this test cannot rank generators on new people here")
        lines.append(text + ".")
    if any(d["kind"] == "surrogate" for d in datasets.values()):
        lines.append(SURROGATE_CAVEAT)
    return lines


def write_board(datasets: dict[str, dict], folder: Path, order: list[str] | tuple = ()) -> None:
    """report.html (first screen: the generator × dataset table), report.md and metrics.json."""
    tables = board_tables(datasets, order)
    lines = board_lines(datasets)
    parts = ["<h1>kinegen benchmark: every generator on every dataset, held-out people</h1>",
             html_table(*tables[0]), "<ul>" + "".join(f"<li>{html.escape(t)}</li>" for t in lines) + "</ul>"]
    for t in tables[1:]:
        parts.append(html_table(*t))
    parts.append("<h2>Robot: one profile per dataset by its best generator</h2>")
    for n, d in datasets.items():
        clip = d.get("robot")
        if clip and clip.get("video"):
            parts.append(f"<figure><video controls muted src='{html.escape(clip['video'])}' width='480'></video>"
                         f"<figcaption>{html.escape(n)}: iCub carries the glass with a {html.escape(d['best'])} profile "
                         f"of class {html.escape(clip['class'])} ({clip['duration_s']:.2f} s, speed error "
                         f"{100 * clip['speed_rel_rmse']:.1f} %)</figcaption></figure>")
        if d.get("figure"):
            parts.append(f"<figure><img alt='{html.escape(n)} profiles' src='{html.escape(d['figure'])}'>"
                         f"<figcaption>{html.escape(n)}: mean ± std speed profile, held-out people (grey) beside each "
                         f"generator</figcaption></figure>")
    page = html_document("kinegen benchmark", parts)
    md = ["# kinegen benchmark: every generator on every dataset, held-out people", ""]
    for i, (title, header, rows) in enumerate(tables):
        md += [f"## {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        md += ["| " + " | ".join(r) + " |" for r in rows] + [""]
        if i == 0:
            md += [f"- {t}" for t in lines] + [""]
    atomic_write(folder / "report.html", page)
    atomic_write(folder / "report.md", "\n".join(md))
    atomic_write(folder / "metrics.json", json.dumps({"datasets": datasets}, indent=1, default=_plain))


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return str(value)
