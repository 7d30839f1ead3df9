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

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation import leaderboard
from kinegen.evaluation.battery import MODE_LABEL, SHORT_LABEL, evaluate_battery, samples
from kinegen.evaluation.battery_report import STATE_HEAD, battery_lines, battery_tables, flagged, folds_note, ordered, state
from kinegen.evaluation.discrimination import discriminating_power
from kinegen.evaluation.effects import effect_cells
from kinegen.evaluation.fidelity import fidelity, fidelity_floor
from kinegen.evaluation.protocol import build_pool
from kinegen.evaluation.report import SHAPE_FAMILY, floor_cell, html_document, html_table, markdown_table
from kinegen.files import atomic_write
from kinegen.scheme import Scheme
from kinegen.progress import bar

SURROGATE_CAVEAT = (f"On the surrogate, {SHAPE_FAMILY}: a ranking of generators on it is not evidence. The real "
                    "sets (handovers, reach_size) are.")


def per_class(sets: ProfileSet, scheme: Scheme) -> dict[str, list[np.ndarray]]:
    return {n: sets.of_class(n).profiles for n in scheme.classes}


def best_generator(battery: dict) -> str | None:
    """The generator whose worst test sits least above its floor, in the worse of the two ways
    (ties by name), of those with no cell flagged as near-copies where any has none: the one
    replayed on iCub. It is starred only where the battery separates it."""
    gens = battery["generators"]
    if not gens:
        return None
    worst = lambda g: max(v["worst_excess"] for v in gens[g]["verdicts"].values())
    return min(gens, key=lambda g: (any(flagged(v) for v in gens[g]["verdicts"].values()), round(worst(g), 3), g))


def score_dataset(training: ProfileSet, test: ProfileSet, synthetic: dict[str, dict[str, ProfileSet]],
                  scheme: Scheme, ev_cfg, seed: int, progress: bool = False, crossfit: dict | None = None,
                  people: list[list[str]] | None = None, jobs: int = 1, fresh: dict | None = None,
                  battery_sets: dict[str, dict[str, list]] | None = None) -> dict:
    """The battery (its new-people way cross-fitted where `crossfit` has a generator's folds; its
    training-people floor from `fresh` trials where given; `battery_sets`: generator -> class ->
    the profiles it reads, the trained sets where not given) and the details rows of every generator
    and of the floor on one dataset."""
    train_p, test_p = per_class(training, scheme), per_class(test, scheme)
    subjects = {n: test.of_class(n).meta["subject"].astype(str) for n in scheme.classes}
    train_subjects = {n: training.of_class(n).meta["subject"].astype(str) for n in scheme.classes}
    battery = evaluate_battery(samples(train_p, train_subjects), samples(test_p, subjects),
                               battery_sets or {g: {n: sets[n].profiles for n in scheme.classes}
                                                for g, sets in synthetic.items()},
                               test.fs, ev_cfg.battery, seed, progress, crossfit=crossfit, people=people, jobs=jobs,
                               fresh=fresh)
    floor = fidelity_floor(train_p, test_p, test.fs, ev_cfg.two_sample, seed, True, subjects)
    rows = {"floor": leaderboard.row(floor, None, None, None)}
    real_banks: dict = {}
    for g, sets in bar(synthetic.items(), desc="benchmark generators", unit="generator", leave=False):
        synth_p = {n: sets[n].profiles for n in scheme.classes}
        fid = fidelity(synth_p, train_p, test_p, test.fs, ev_cfg.two_sample, seed, True, subjects)
        task = None
        if scheme.class_task is not None:
            pool = build_pool(training, test, sets, scheme)
            task = discriminating_power(pool, ev_cfg.classifier, seed, progress, real_banks, tasks="classes")["all_classes"]
        row = leaderboard.row(fid, None, task, None)  # its TSTR and gap from the all-classes task
        if task is not None:
            row["classes_trtr"] = task["TRTR"]["acc"][0]
            row["classes_majority"] = task["TRTR"]["majority"][0]
        rows[g] = row
    return {"rows": rows, "battery": battery, "best": best_generator(battery),
            "task": scheme.class_task.name if scheme.class_task is not None else None}


def _num(v, digits: int = 2) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def way_cell(battery: dict, g: str, mode: str, labelled: bool = False) -> str:
    """One way of one generator, compactly: within / ✗ told apart, cells told apart of cells judged,
    its worst margin over the floor in floor spreads with that (test, class), its people folds where
    fewer than the dataset's, and against the training people the copying flags (the copying ratio's
    classes; ▽ cells a classifier reads below its floor); `labelled`: led by the way's name."""
    r = battery["generators"][g]
    v = r["verdicts"][mode]
    n = v.get("tested") or len(r["scores"]) * len(battery["tests"])
    head = STATE_HEAD[state(v)]
    worst = f"{v['worst'][0]} {v['worst'][1]}" if v.get("worst") else "?"
    text = f"{head} · {len(v['told_apart'])}/{n} · worst {v['worst_excess']:+.1f} sd ({worst})"
    if mode == "new_people" and folds_note(battery, g):
        text += f" · {folds_note(battery, g)}"
    if mode == "fitted" and r.get("copies"):
        text += f" · copies ({', '.join(r['copies'])})"
    if mode == "fitted" and r.get("nearer"):  # classifiers below their floor: near-copies (battery.nearer)
        text += f" · ▽ nearer {len(r['nearer'])}/{n} ({r['nearer'][0]}{', …' if len(r['nearer']) > 1 else ''})"
    if labelled:
        text = f"{SHORT_LABEL[mode]}: {text}"
    return text + (" ★" if battery["best"].get(mode) == g else "")


def _power(battery: dict, mode: str) -> str:
    p = battery["power"].get(mode)
    if p is None:
        return "—"
    missed = [label for label, d in p["differences"].items() if not d["detected"]]
    pooled = f", {p['folds']} people folds" if p.get("folds") else ""
    return (f"enough ({p['n']} a side{pooled})" if not missed
            else f"too small to judge ({p['n']} a side{pooled}; missed: {'; '.join(missed)})")


Table = tuple[str, list[str], list[list[str]]]


def _gens(datasets: dict[str, dict], order) -> list[str]:
    return ordered({g for d in datasets.values() for g in d["rows"] if g != "floor"}, order)


SECOND = "second"  # a board dataset's key for stage=independent's battery (kinegen.stages.benchmark.second_test)


def _columns(datasets: dict[str, dict]) -> list[tuple[str, str, str]]:
    """(dataset, battery key, way) per column: each dataset's ways, then its second test's where it ran."""
    return [(n, key, m) for n, d in datasets.items() for key in ("battery", SECOND) if key in d
            for m in d[key]["modes"]]


def _column_head(n: str, d: dict, key: str, mode: str) -> str:
    head = f"{n} ({d['kind']}): {SHORT_LABEL[mode]}"
    return head if key == "battery" else f"{head}, second test ({', '.join(d[key]['tests'])}; stage=independent)"


def verdict_table(datasets: dict[str, dict], order: list[str] | tuple = ()) -> Table:
    """The board's first table: per generator and (dataset, way) one short cell, then each way's power;
    beside a dataset's ways, the same ways judged by the second test (stage=independent) where it ran."""
    cols = _columns(datasets)
    rows = [[g, *[way_cell(datasets[n][key], g, m) if g in datasets[n][key]["generators"] else "—"
                  for n, key, m in cols]] for g in _gens(datasets, order)]
    rows.append(["power (a known 10 % stretch and added jerk)", *[_power(datasets[n][key], m) for n, key, m in cols]])
    return ("Verdict: within / ✗ told apart (an interval wholly above its floor's range) / ▽ near-copies (none above, "
            "but against the training people a classifier's interval wholly below its floor's range, or the copying "
            "ratio's), (test, class) cells told apart / judged, the worst cell's margin over its floor in floor "
            "spreads (one scale for every test); ★ best of that way, only where separated from every other generator "
            "not flagged as near-copies; a second test's column: the battery again with other learners "
            "(python run.py stage=independent data=<name>), a ✗ there is not undone by a within in the first",
            ["generator", *[_column_head(n, datasets[n], key, m) for n, key, m in cols]], rows)


def _task_line(d: dict) -> str:
    """TRTR against the majority rate for new people (the real-trained classifier; one draw)."""
    row = next((r for g, r in d["rows"].items() if g != "floor" and "classes_trtr" in r), None)
    if row is None or d.get("task") is None:
        return "no classification task (one class)"
    gap = row["classes_trtr"] - row["classes_majority"]
    return (f"TRTR {row['classes_trtr']:.0f} % against a majority of {row['classes_majority']:.0f} % on the "
            f"{d['task']} task for new people ({gap:+.0f} points" + ("; at chance: the classes barely differ)" if gap < 5
                                                                     else ")"))


def effects_table(n: str, d: dict) -> Table:
    """Is the property in the motion at all: the real trials' effect per property level."""
    rows = [effect_cells(r) for r in d.get("effects", [])]
    if not rows:
        rows = [["—", "no ordered property with two levels", "—", "—", "—"]]
    return (f"{n}: is the property in the people's motion? Median duration and median peak of each level over the "
            f"first level's (95 % interval, bootstrap over people); {_task_line(d)}",
            ["property", "levels (trials)", "duration ratio", "peak ratio", "visible in the motion"], rows)


def board_tables(datasets: dict[str, dict], order: list[str] | tuple = ()) -> list[Table]:
    """The verdict table first, then per dataset the battery's tables, its details (one draw each, no
    verdict of their own) and its data."""
    names = list(datasets)
    gens = _gens(datasets, order)
    out: list[Table] = [verdict_table(datasets, order)]
    cols = [(k, label) for k, label, _, how in leaderboard.COLUMNS if how is not None or k in ("tstr_gap", "classes_tstr")]
    for n in names:
        d = datasets[n]
        for title, header, rows_ in battery_tables(d["battery"], order):
            out.append((f"{n}: {title}", header, rows_))
        cell = lambda g, k: (floor_cell(k, d["rows"][g].get(k), lambda v: _num(v, 3)) if g == "floor"
                             else _num(d["rows"][g].get(k, float("nan")), 3))
        table = [[g, *[cell(g, k) for k, _ in cols]]
                 for g in ["floor", *[g for g in gens if g in d["rows"]]]]
        out.append((f"{n}: details (worst class, one draw each, no intervals: the battery is the verdict), "
                    f"{d['n_train']} training trials, {d['n_test']} held-out trials of {', '.join(d['held_subjects'])}; "
                    f"speeds in {d['speed_unit']} at {d['fs']:g} Hz; n/a: the task or number does not exist here",
                    ["generator", *[label for _, label in cols]], table))
        out.append(effects_table(n, d))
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
        now = best_generator(d["battery"])
        lines.append(f"{n}: replayed on iCub: {d['best']} (its worst margin over its floor, in floor spreads, is the "
                     "smallest in the worse of its ways, of the generators not flagged as near-copies)"
                     + (f"; chosen when it was scored, by an earlier rule: today's would replay {now} "
                        f"(python run.py stage=benchmark data={n})." if now != d["best"] else "."))
        hidden = sorted({r["property"] for r in d.get("effects", [])} -
                        {r["property"] for r in d.get("effects", []) if r["visible"]})
        if hidden:
            lines.append(f"{n}: {', '.join(hidden)}: no level's median duration or peak differs from the first "
                         "level's beyond its interval (bootstrap over people); a property-aware generator has little "
                         "of it to reproduce here.")
    if any(d["kind"] == "surrogate" for d in datasets.values()):
        lines.append(SURROGATE_CAVEAT)
    return lines


def write_board(datasets: dict[str, dict], folder: Path, order: list[str] | tuple = ()) -> None:
    """report.html (first screen: the generator × dataset table), report.md and metrics.json."""
    tables = board_tables(datasets, order)
    lines = board_lines(datasets)
    parts = ["<h1>kinegen benchmark: every generator on every dataset, new people and training people</h1>",
             html_table(*tables[0])]
    for n, d in datasets.items():
        for mode, file in d.get("forest", {}).items():
            parts.append(f"<figure><img alt='{html.escape(n)} {html.escape(mode)} forest plot' src='{html.escape(file)}' "
                         f"width='900'><figcaption>{html.escape(n)}: the battery {html.escape(MODE_LABEL[mode])}"
                         "</figcaption></figure>")
    parts.append("<ul>" + "".join(f"<li>{html.escape(t)}</li>" for t in lines) + "</ul>")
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
    md = ["# kinegen benchmark: every generator on every dataset, new people and training people", ""]
    for i, (title, header, rows) in enumerate(tables):
        md += markdown_table(title, header, rows) + [""]
        if i == 0:
            md += [f"![{n} {m}]({f})" for n, d in datasets.items() for m, f in d.get("forest", {}).items()] + [""]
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
