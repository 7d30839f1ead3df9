"""The evaluation report: metrics.json, report.md and a self-contained report.html.

Both documents are written from the same metrics dict; figures are PNG files beside them and,
in the HTML, embedded as base64 so the file opens alone in a browser.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from kinegen.data.prepare import summary_table
from kinegen.evaluation.battery_report import battery_lines, battery_tables
from kinegen.evaluation.features import FEATURES
from kinegen.evaluation.fidelity import HEADLINE
from kinegen.paper import TABLES as PAPER


FLAG = "⚠ at majority rate"
SHAPE_FAMILY = ("its speed profiles are drawn from the baselines' own shape family (a skewed bell tau^a (1 - tau)^b "
                "scaled by distance / duration; a = b = 2 is minimum jerk, and promp's unit shape x distance / "
                "duration is its very factorisation)")
ENGINEERED = ("The embedded data is a surrogate, tuned to the paper: its trial counts, duration mean and std "
              "per class and its real-data separability were set to match the paper's, so TRTR, the TRTS "
              "validation column and the real feature statistics agree with the paper by construction. That "
              f"agreement is engineered, not evidence. So is the ranking of generators on it: {SHAPE_FAMILY}. "
              "The real sets are the evidence: see the cross-dataset benchmark.")
STYLE = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}table{border-collapse:collapse;"
         "margin-bottom:1em}td,th{border:1px solid #bbb;padding:3px 8px;font-size:14px}img{max-width:100%}"
         "figcaption{font-size:13px;color:#444}")


def html_table(title: str, header: list[str], rows: list[list[str]]) -> str:
    """One titled table of the HTML reports (this one and the benchmark's)."""
    return (f"<h2>{html.escape(title)}</h2><table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header)
            + "</tr>" + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
            + "</table>")


def html_document(title: str, parts: list[str]) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title><style>{STYLE}"
            "</style></head><body>" + "\n".join(parts) + "</body></html>\n")


def _pm(ms) -> str:
    return f"{ms[0]:.2f} ± {ms[1]:.2f}"


def _paper(row) -> tuple[str, str]:
    """The paper's validation and test cells of a task (— for a task the paper does not have)."""
    if row is None:
        return "—", "—"
    return f"{row[0]:.2f} ± {row[1]:.2f}", f"{row[2]:.2f} ± {row[3]:.2f}"


def _cell(c: dict) -> str:
    """A BiLSTM accuracy cell, flagged when it sits at the majority rate (it learnt nothing)."""
    return _pm(c["acc"]) + (f" {FLAG}" if c["at_majority"] else "")


def _num(v) -> str:
    return "n/a" if v is None or v != v else f"{v:.3f}"


# A floor's value that is set, not measured (new people against the training people are new by
# construction): shown as such, never as a measurement
BY_DEFINITION = {"memorisation": "1 (by definition)"}


def floor_cell(key: str, value, fmt=_num) -> str:
    return BY_DEFINITION.get(key) or fmt(value)


Table = tuple[str, list[str], list[list[str]]]


def leaderboard_table(board: dict) -> Table:
    """The one-draw metrics as details: no stars and no sentences of their own (the battery is the verdict)."""
    cols = board["columns"]
    rows = []
    for g, r in board["rows"].items():
        name = "real vs real (floor)" if g == "floor" else g
        rows.append([name] + [floor_cell(k, r[k]) if g == "floor" else _num(r[k]) for k, _ in cols])
    return ("Details: each generator against the held-out real set, the floor against the same set "
            "(worst class per column; one draw each, no intervals, no verdict: the battery above is the verdict; "
            "n/a: the task or number does not exist here)", ["generator"] + [label for _, label in cols], rows)


def generator_tables(g: str, m: dict, floor: dict, unit: str = "m/s") -> list[Table]:
    """(title, header, rows) of one generator's tables."""
    out = []
    d = m["discrimination"]
    out += discrimination_tables(g, d) if d else []
    out += fidelity_tables(g, m, floor, unit)
    if m.get("over_seeds"):
        out += seed_tables(g, m["over_seeds"])
    if m.get("seeds_left_out"):
        out.append((f"{g}: seed files left out of the over-seeds tables (made by another config, data or evaluation)",
                    ["file"], [[f] for f in m["seeds_left_out"]]))
    out += robot_tables(m.get("robot", {}), g)
    return out


def discrimination_tables(g: str, d: dict) -> list[Table]:
    """Tables I and II, TRTR, and the all-classes task of one generator."""
    out = []
    t = d["tables"]
    tested = "held-out real subjects" if d["held_out"] else "all real trials (the generators trained on them)"
    for scheme, numeral, test_what in (("TSTR", "I", tested), ("TRTS", "II", "synthetic")) if t else ():
        rows = []
        for task, row in t.items():
            pv, pt = _paper(PAPER[scheme].get(task))
            c = row[scheme]
            rows.append([task, _cell(c["val"]), _cell(c["test"]), _pm(c["test"]["majority"]),
                         _pm(c["test"]["features"]), pv, pt])
        out.append((f"{g}: Table {numeral}, {scheme} accuracy (%), mean ± std (ddof 1) over folds; test on {test_what}",
                    ["task", "validation (ours)", "test (ours)", "test: majority rate", "test: logistic reg. on MD, AD/MD, PA",
                     "validation (paper)", "test (paper)"], rows))
    trtr_what = "TRTS models on the held-out real subjects" if d["held_out"] else "5-fold CV on real"
    rows = [] if not t else [[task, _cell(row["TRTR"]), _cell(row["TSTR"]["test"]), _cell(row["TRTS"]["test"]),
             f"{row['TRTR']['acc'][0] - row['TSTR']['test']['acc'][0]:+.2f}", _pm(row["TRTR"]["majority"]),
             _pm(row["TRTR"]["features"])] for task, row in t.items()]
    if rows:
        out.append((f"{g}: TRTR ({trtr_what}) against TSTR and TRTS tests (%)",
                    ["task", "TRTR", "TSTR test", "TRTS test", "TRTR − TSTR", "TRTR: majority rate",
                     "TRTR: logistic reg."], rows))
    fc = d["all_classes"]
    out.append((f"{g}: all-classes task ({fc['task']}) accuracy (%)", ["scheme", "BiLSTM", "majority rate", "logistic reg."],
                [["TSTR (test on real)", _cell(fc["TSTR"]), _pm(fc["TSTR"]["majority"]), _pm(fc["TSTR"]["features"])],
                 [f"TRTR ({trtr_what})", _cell(fc["TRTR"]), _pm(fc["TRTR"]["majority"]), _pm(fc["TRTR"]["features"])]]))
    return out


def fidelity_tables(g: str, m: dict, floor: dict, unit: str = "m/s") -> list[Table]:
    """Fidelity per class beside its floor, the features and the TimeGAN post-hoc scores."""
    out = []
    fid = m["fidelity"]
    classes = list(fid)
    rows = [[label] + [x for c in classes for x in (_num(fid[c][key]), floor_cell(key, floor[c][key]))]
            for key, label, _ in HEADLINE]
    out.append((f"{g}: fidelity per class against the held-out real set, each beside its real-vs-real floor",
                ["metric"] + [x for c in classes for x in (c, f"{c} floor")], rows))
    rows = []
    for name, feats in m["features"].items():
        for f in FEATURES:
            v = feats[f]
            rows.append([name, f, _pm(v["real"]), _pm(v["synthetic"]), f"{v['ks_statistic']:.3f}",
                         f"{v['ks_pvalue']:.2g}", f"{v['wasserstein']:.4f}"])
    out.append((f"{g}: features, held-out real vs synthetic (MD s, AD/MD, PA {unit}; mean ± sample std)",
                ["class", "feature", "real", "synthetic", "KS", "KS p", "Wasserstein"], rows))
    s = m["scores"]
    out.append((f"{g}: TimeGAN post-hoc scores, mean ± std over {s['repeats']} repeats (lower is better); the "
                "predictive MAE is degenerate in one dimension (a smooth bell passes whatever its duration) and "
                "is shown only for comparison with the literature",
                ["class", "discriminative", "discriminative floor (real vs real)", "predictive MAE",
                 "synthetic profiles dropped as empty"],
                [[n, _pm(s["discriminative"][n]), _pm(floor["_scores"]["discriminative"][n]), _pm(s["predictive"][n]),
                  str(m["n_empty"][n])] for n in s["discriminative"]]))
    return out


def _legibility_columns(lg: dict) -> tuple[list[str], list[str]]:
    """Keys and headers of the legibility accuracies: all classes, then one per property."""
    keys = [k for k in lg["robot"] if k.startswith("accuracy_") and k not in ("accuracy_classes", "accuracy_per_class")]
    return ["accuracy_classes", *keys], ["all classes", *[k[len("accuracy_"):] for k in keys]]


def legibility_table(metrics: dict) -> list[Table]:
    """One row per generator whose legibility loop has run: can an observer read the robot's motion?"""
    rows, header = [], []
    for g, m in metrics["generators"].items():
        lg = m.get("robot", {}).get("legibility")
        if lg:
            keys, header = _legibility_columns(lg)
            for what, key in (("robot", "robot"), ("profiles, no robot", "synthetic_profiles_without_robot")):
                rows.append([g, what, str(lg[key]["n"]), *[f"{lg[key][k]:.1f}" for k in keys]])
    if not rows:
        return []
    return [("Legibility per generator: an observer trained on real people classifies the robot's motion (%)",
             ["generator", "input", "replays", *header], rows)]


def dataset_table(metrics: dict) -> list[Table]:
    """The dataset as stage=prepare summarised it: what was kept and dropped, per class."""
    data = metrics.get("dataset")
    if not data:
        return []
    header, rows = summary_table(data["summary"])
    where = data.get("summary_file", f"outputs/data/{metrics['data']}/summary.md")
    return [(f"Dataset: {sum(r['kept'] for r in data['summary'].values())} trials kept, {data['n_dropped']} dropped "
             f"({where}, per trial: trials.csv beside it)", header, rows)]


def tables(metrics: dict) -> list[Table]:
    """Every table of the report: the dataset, then the leaderboard, then each generator's."""
    floor = {**metrics["floor"]["fidelity"], "_scores": metrics["floor"]["scores"]}
    out = [*dataset_table(metrics), *(battery_tables(metrics["battery"], list(metrics["generators"]))
                                      if metrics.get("battery") else []),
           leaderboard_table(metrics["leaderboard"]), *legibility_table(metrics)]
    for g, m in metrics["generators"].items():
        out += generator_tables(g, m, floor, metrics.get("speed_unit", "m/s"))
    return out


def seed_tables(g: str, seeds: dict) -> list[Table]:
    n = len(seeds["seeds"])
    out: list[Table] = []
    rows = [[task, _pm(r["TSTR"]["val"]), _pm(r["TSTR"]["test"]), _pm(r["TRTS"]["val"]), _pm(r["TRTS"]["test"]),
             _pm(r["TRTR"])] for task, r in seeds["tables"].items()]
    if rows:
        out.append((f"{g}: Tables I and II over {n} seeds ({', '.join(map(str, seeds['seeds']))}): mean ± std of the "
                    f"seeds' fold means (%)", ["task", "TSTR val", "TSTR test", "TRTS val", "TRTS test", "TRTR"], rows))
    fc = seeds["all_classes"]
    if fc:
        out.append((f"{g}: all-classes accuracy over {n} seeds (%)", ["scheme", "accuracy"],
                    [["TSTR (test on real)", _pm(fc["TSTR"])], ["TRTR", _pm(fc["TRTR"])]]))
    fid = seeds["fidelity"]
    out.append((f"{g}: fidelity over {n} seeds", ["metric", *fid.keys()],
                [[label, *[_pm(fid[c][key]) for c in fid]] for key, label, _ in HEADLINE
                 if all(key in fid[c] for c in fid)]))
    return out


def robot_tables(robot: dict, g: str) -> list[Table]:
    """The robot replays (one per class) and the legibility loop of one generator, where they have run."""
    out = []
    if robot.get("replay"):
        rows = []
        for name, r in robot["replay"].items():
            for label in ("synthetic", "real"):
                x = r[label]
                hits = ", ".join(f"{j} {n}" for j, n in x["position_limit_hits"].items()) or "none"
                rows.append([name, label, f"{x['start']} → {x['goal']}", f"{x['duration_s']:.2f}",
                             f"{100 * x['speed_rel_rmse']:.2f}", f"{x['tracking_error_max_mm']:.2f}",
                             f"{x['speed_scale_k']:.3f}", hits, f"{x['wall_s']:.2f}"])
        out.append((f"{g}: robot replay, iCub carries the glass (speed error = relative RMSE of re-measured hand speed)",
                    ["class", "profile", "path", "duration s", "speed error %", "tracking max mm", "speed scale k",
                     "steps at a joint limit", "replay s"], rows))
        out.append((f"{g}: robot replay files, beside this report (open a recording with `rerun FILE`)",
                    ["class", "video", "rerun recording"],
                    [[name, r.get("video", "not rendered"), r.get("rerun", "")] for name, r in robot["replay"].items()]))
    if robot.get("legibility"):
        lg = robot["legibility"]
        keys, header = _legibility_columns(lg)
        rows = [[what, f"{lg[key]['n']}", *[f"{lg[key][k]:.1f}" for k in keys]]
                for what, key in (("robot motion, re-measured", "robot"),
                                  ("the same synthetic profiles, no robot", "synthetic_profiles_without_robot"),
                                  ("the same profiles through the data chain (low-pass, 22 Hz, 5 %), no robot",
                                   "synthetic_profiles_through_the_data_chain"))
                if key in lg]
        out.append((f"{g}: legibility, observer trained on real human data classifies the robot's motion (%)",
                    ["input", "replays", *header], rows))
    return out


def header_lines(metrics: dict) -> list[str]:
    """Plain sentences before any table: data, protocol, the verdicts, and what was engineered."""
    h = metrics["holdout"]
    protocol = (f"Held-out test set: subjects {', '.join(h['held_subjects'])} ({metrics['n_real_test']} real trials), "
                f"never seen by a generator or a real-trained classifier; {metrics['n_real_train']} training trials."
                if h["mode"] != "none" else
                f"evaluation.holdout=none (the paper's protocol): the generators saw the test set; every 'test on "
                f"real' uses the {metrics['n_real_test']} trials they trained on.")
    gens = metrics["generators"]
    n_cls = sum(m["discrimination"]["n_trained"] for m in gens.values() if m["discrimination"])
    lines = [f"Data: {metrics['data']}. {protocol} Generators: {', '.join(gens)}. {n_cls} classifiers; "
             f"wall time {metrics['wall_s']:.0f} s."]
    if metrics.get("battery"):
        lines += [f"Battery: {v}" for v in battery_lines(metrics["battery"])]
    if not metrics.get("tasks"):
        lines.append(f"The property scheme ({metrics.get('scheme', {}).get('name', '?')}) has one class: there is no "
                     "classification task, so this report has fidelity only (no TSTR / TRTS tables).")
    if any(c["at_majority"] for m in gens.values() if m["discrimination"]
           for row in m["discrimination"]["tables"].values()
           for c in (row["TSTR"]["test"], row["TRTS"]["test"], row["TRTR"])):
        lines.append(f"Cells marked '{FLAG}' are within 2 points of the majority-class rate: that BiLSTM did not "
                     "learn, and the number is not a result (compare the logistic-regression column).")
    if metrics.get("surrogate"):
        lines.append(ENGINEERED)
    if metrics.get("benchmark"):
        lines.append(metrics["benchmark"])
    return lines


def markdown_table(title: str, header: list[str], rows: list[list[str]], heading: str = "##") -> list[str]:
    """One titled table of the markdown reports (this one, the benchmark's, the ablation's)."""
    return [f"{heading} {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *["| " + " | ".join(r) + " |" for r in rows]]


def markdown(metrics: dict, figures: dict[str, str]) -> str:
    lines = [f"# kinegen evaluation report ({metrics['profile']}, seed {metrics['seed']})", "", "## Summary", ""]
    for text in header_lines(metrics):
        lines += [f"- {text}"]
    lines.append("")
    for title, header, rows in tables(metrics):
        lines += markdown_table(title, header, rows) + [""]
    lines.append("## Figures")
    for title, file in figures.items():
        lines += ["", f"### {title}", "", f"![{title}]({file})"]
    return "\n".join(lines) + "\n"


def _videos(metrics: dict) -> list[str]:
    parts = []
    for g, m in metrics["generators"].items():
        for name, r in m.get("robot", {}).get("replay", {}).items():
            if "video" in r:
                rrd = (f" Recording: <a href='{html.escape(r['rerun'])}'>{html.escape(r['rerun'])}</a> "
                       f"(<code>rerun {html.escape(r['rerun'])}</code>)") if r.get("rerun") else ""
                parts.append(f"<figure><video controls muted src='{html.escape(r['video'])}' width='480'></video>"
                             f"<figcaption>{html.escape(g)}: the iCub carries the glass with a synthetic {name} "
                             f"profile.{rrd}</figcaption></figure>")
    return parts


BATTERY_FIGURE = "battery_"  # the forest plots of the battery (stage evaluate): shown first, before the tables


def _figure(folder: Path, title: str, file: str) -> str:
    data = base64.b64encode((folder / file).read_bytes()).decode()
    return (f"<figure><img alt='{html.escape(title)}' src='data:image/png;base64,{data}'>"
            f"<figcaption>{html.escape(title)}</figcaption></figure>")


def html_page(metrics: dict, figures: dict[str, str], folder: Path) -> str:
    parts = [f"<h1>kinegen evaluation report ({html.escape(metrics['profile'])}, seed {metrics['seed']})</h1>",
             "<h2>Summary</h2><ul>" + "".join(f"<li>{html.escape(t)}</li>" for t in header_lines(metrics)) + "</ul>"]
    parts += [_figure(folder, t, f) for t, f in figures.items() if f.startswith(BATTERY_FIGURE)]
    parts += [html_table(*t) for t in tables(metrics)]
    videos = _videos(metrics)
    if videos:
        parts += ["<h2>Robot videos</h2>", *videos]
    parts.append("<h2>Figures</h2>")
    parts += [_figure(folder, t, f) for t, f in figures.items() if not f.startswith(BATTERY_FIGURE)]
    return html_document("kinegen report", parts)


def write_report(metrics: dict, figures: dict[str, str], folder: Path) -> None:
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=1, default=_jsonable))
    (folder / "report.md").write_text(markdown(metrics, figures))
    (folder / "report.html").write_text(html_page(metrics, figures, folder))


def _jsonable(value):
    return value.tolist() if hasattr(value, "tolist") else str(value)
