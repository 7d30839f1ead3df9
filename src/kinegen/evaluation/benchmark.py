"""The cross-dataset benchmark: each dataset's generators against its real people, one board.

Per dataset (computed by `score_dataset`): the two-sample battery of every generator both ways
(against the held-out people and against the training people, each test beside floors drawn from
that dataset's real people, with intervals; kinegen.evaluation.battery), the other headline metrics
of the leaderboard (one draw each), and, where the scheme has a classification task, TRTR − TSTR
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
from kinegen.evaluation.battery import evaluate_battery, samples
from kinegen.evaluation.battery_report import battery_lines, battery_tables, cell_text, shown_cell
from kinegen.evaluation.discrimination import discriminating_power
from kinegen.evaluation.fidelity import fidelity, fidelity_floor
from kinegen.evaluation.protocol import build_pool
from kinegen.evaluation.report import SHAPE_FAMILY, floor_cell, html_document, html_table, markdown_table
from kinegen.files import atomic_write
from kinegen.scheme import Scheme

SURROGATE_CAVEAT = (f"On the surrogate, {SHAPE_FAMILY}: a ranking of generators on it is not evidence. The real "
                    "sets (handovers, reach_size) are.")


def per_class(sets: ProfileSet, scheme: Scheme) -> dict[str, list[np.ndarray]]:
    return {n: sets.of_class(n).profiles for n in scheme.classes}


def best_generator(battery: dict) -> str | None:
    """The generator whose worst test sits least above its floor, in the worse of the two ways
    (ties by name): the one replayed on iCub. It is starred only where the battery separates it."""
    gens = battery["generators"]
    if not gens:
        return None
    worst = lambda g: max(v["worst_excess"] for v in gens[g]["verdicts"].values())
    return min(gens, key=lambda g: (round(worst(g), 3), g))


def score_dataset(training: ProfileSet, test: ProfileSet, synthetic: dict[str, dict[str, ProfileSet]],
                  scheme: Scheme, ev_cfg, seed: int, progress: bool = False) -> dict:
    """The battery and the leaderboard rows of every generator and of the floor on one dataset."""
    train_p, test_p = per_class(training, scheme), per_class(test, scheme)
    subjects = {n: test.of_class(n).meta["subject"].astype(str) for n in scheme.classes}
    train_subjects = {n: training.of_class(n).meta["subject"].astype(str) for n in scheme.classes}
    battery = evaluate_battery(samples(train_p, train_subjects), samples(test_p, subjects),
                               {g: {n: sets[n].profiles for n in scheme.classes} for g, sets in synthetic.items()},
                               test.fs, ev_cfg.battery, seed, progress)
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
    return {"rows": rows, "battery": battery, "best": best_generator(battery),
            "task": scheme.class_task.name if scheme.class_task is not None else None}


def _num(v, digits: int = 2) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def way_cell(battery: dict, g: str, mode: str, labelled: bool = True) -> str:
    """One way of one generator: its cell most clearly told apart (else its worst), ✗ where told apart;
    `labelled`: led by the way's name (False where a column names it)."""
    v = battery["generators"][g]["verdicts"][mode]
    scores = battery["generators"][g]["scores"]
    test, c = shown_cell(scores, battery["floor"], mode, list(battery["tests"]))
    text = ((f"{'held-out' if mode == 'new_people' else 'training'} people: " if labelled else "")
            + cell_text(scores, battery["floor"], mode, test, c, name_test=True))
    if v["within"]:
        text += " (within)"
    else:
        text += f" (told apart on {len(v['told_apart'])} of {len(scores) * len(battery['tests'])})"
    return text + (" ★" if battery["best"].get(mode) == g else "")


def _power(battery: dict, mode: str) -> str:
    p = battery["power"].get(mode)
    if p is None:
        return "—"
    missed = [label for label, d in p["differences"].items() if not d["detected"]]
    return f"enough ({p['n']} a side)" if not missed else f"too small to judge ({p['n']} a side; missed: {'; '.join(missed)})"


def _cell(d: dict, g: str) -> str:
    row = d["rows"].get(g)
    if row is None:
        return "—"
    text = "; ".join(way_cell(d["battery"], g, m) for m in d["battery"]["modes"])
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
        rows.append([g, *[_cell(datasets[n], g) for n in names]])
    for mode, label in (("new_people", "held-out"), ("fitted", "training")):
        rows.append([f"power, {label} people", *[_power(datasets[n]["battery"], mode) for n in names]])
    out: list[Table] = [("Benchmark: each generator's worst test of the two-sample battery (classifiers: 0.5 = cannot be "
                         "told apart; spread: abs log ratio of the duration SDs, 0 = same; mean [bootstrap 95 %]) against the held-out people and against the training people, beside "
                         "that test's floor from the dataset's real people (mean [central 95 % of its draws]); ✗ told "
                         "apart (interval wholly above the floor's range); ★ best of that way, only where separated "
                         "from every other generator; TRTR − TSTR on the all-classes task where the scheme has one",
                         head[0], rows)]
    cols = [(k, label) for k, label, _, how in leaderboard.COLUMNS if how is not None or k in ("tstr_gap", "classes_tstr")]
    for n in names:
        d = datasets[n]
        for title, header, rows_ in battery_tables(d["battery"], order):
            out.append((f"{n}: {title}", header, rows_))
        cell = lambda g, k: (floor_cell(k, d["rows"][g].get(k), lambda v: _num(v, 3)) if g == "floor"
                             else _num(d["rows"][g].get(k, float("nan")), 3))
        table = [[g, *[cell(g, k) for k, _ in cols]]
                 for g in ["floor", *[g for g in gens if g in d["rows"]]]]
        out.append((f"{n}: every headline metric (worst class, one draw each), {d['n_train']} training trials, {d['n_test']} "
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
        if d.get("best") is None:
            continue
        lines += [f"{n}: {t}" for t in battery_lines(d["battery"])]
        lines.append(f"{n}: replayed on iCub: {d['best']} (its worst test sits least above its floor).")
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
        md += markdown_table(title, header, rows) + [""]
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
