"""The evaluation report: metrics.json, report.md and a self-contained report.html.

Both documents are written from the same metrics dict; figures are PNG files beside them and,
in the HTML, embedded as base64 so the file opens alone in a browser.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from kinegen.evaluation.features import FEATURES
from kinegen.paper import TABLES as PAPER


def _pm(ms) -> str:
    return f"{ms[0]:.2f} ± {ms[1]:.2f}"


def _paper(row) -> tuple[str, str]:
    return f"{row[0]:.2f} ± {row[1]:.2f}", f"{row[2]:.2f} ± {row[3]:.2f}"


def tables(metrics: dict) -> list[tuple[str, list[str], list[list[str]]]]:
    """(title, header, rows) of every table in the report."""
    out = []
    t = metrics["discrimination"]["tables"]
    for scheme, numeral in (("TSTR", "I"), ("TRTS", "II")):
        rows = []
        for task, row in t.items():
            pv, pt = _paper(PAPER[scheme][task])
            rows.append([task, _pm(row[scheme]["val"]), _pm(row[scheme]["test"]), pv, pt])
        out.append((f"Table {numeral}: {scheme} accuracy (%), mean ± std over folds",
                    ["task", "validation (ours)", "test (ours)", "validation (paper)", "test (paper)"], rows))
    rows = [[task, _pm(row["TRTR"]), _pm(row["TSTR"]["test"]), _pm(row["TRTS"]["test"]),
             f"{row['TRTR'][0] - row['TSTR']['test'][0]:+.2f}"] for task, row in t.items()]
    out.append(("Baseline: TRTR (train and test on real, 5-fold CV) against TSTR and TRTS tests (%)",
                ["task", "TRTR", "TSTR test", "TRTS test", "TRTR − TSTR"], rows))
    fc = metrics["discrimination"]["four_class"]
    out.append(("4-class accuracy (%)", ["scheme", "accuracy"],
                [["TSTR (test on real)", _pm(fc["TSTR_test_acc"])], ["TRTR (5-fold CV on real)", _pm(fc["TRTR_acc"])]]))
    rows = []
    for name, feats in metrics["features"].items():
        for f in FEATURES:
            v = feats[f]
            rows.append([name, f, _pm(v["real"]), _pm(v["synthetic"]), f"{v['ks_statistic']:.3f}",
                         f"{v['ks_pvalue']:.2g}", f"{v['wasserstein']:.4f}"])
    out.append(("Features: real vs synthetic (MD s, AD/MD, PA m/s)",
                ["class", "feature", "real", "synthetic", "KS", "KS p", "Wasserstein"], rows))
    s = metrics["scores"]
    out.append((f"TimeGAN scores, mean ± std over {s['repeats']} repeats (lower is better)",
                ["class", "discriminative", "predictive (MAE)"],
                [[n, _pm(s["discriminative"][n]), _pm(s["predictive"][n])] for n in s["discriminative"]]))
    if metrics.get("over_seeds"):
        out += seed_tables(metrics["over_seeds"])
    out += robot_tables(metrics.get("robot", {}))
    return out


def seed_tables(seeds: dict) -> list[tuple[str, list[str], list[list[str]]]]:
    n = len(seeds["seeds"])
    rows = [[task, _pm(r["TSTR"]["val"]), _pm(r["TSTR"]["test"]), _pm(r["TRTS"]["val"]), _pm(r["TRTS"]["test"]),
             _pm(r["TRTR"])] for task, r in seeds["tables"].items()]
    out = [(f"Tables I and II over {n} seeds ({', '.join(map(str, seeds['seeds']))}): mean ± std of the seeds' "
            f"fold means (%)", ["task", "TSTR val", "TSTR test", "TRTS val", "TRTS test", "TRTR"], rows)]
    fc, sc = seeds["four_class"], seeds["scores"]
    out.append((f"4-class accuracy over {n} seeds (%)", ["scheme", "accuracy"],
                [["TSTR (test on real)", _pm(fc["TSTR_test_acc"])], ["TRTR (5-fold CV on real)", _pm(fc["TRTR_acc"])]]))
    out.append((f"TimeGAN scores over {n} seeds", ["quantity", *sc["discriminative"].keys()],
                [["discriminative score", *[_pm(v) for v in sc["discriminative"].values()]],
                 ["predictive MAE", *[_pm(v) for v in sc["predictive"].values()]]]))
    return out


def robot_tables(robot: dict) -> list[tuple[str, list[str], list[list[str]]]]:
    """The robot replays (one per class) and the legibility loop, where they have run."""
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
        out.append(("Robot replay: iCub carries the glass (speed error = relative RMSE of re-measured hand speed)",
                    ["class", "profile", "path", "duration s", "speed error %", "tracking max mm", "speed scale k",
                     "steps at a joint limit", "replay s"], rows))
        out.append(("Robot replay files (video of the synthetic profile; rerun recording of both)", ["class", "video", "rerun"],
                    [[name, r.get("video", "not rendered"), str(Path(r["video"]).with_name("replay.rrd"))
                      if "video" in r else ""] for name, r in robot["replay"].items()]))
    if robot.get("legibility"):
        lg = robot["legibility"]
        rows = [[what, f"{lg[key]['n']}", f"{lg[key]['accuracy_4class']:.1f}", f"{lg[key]['accuracy_careful']:.1f}",
                 f"{lg[key]['accuracy_weight']:.1f}"]
                for what, key in (("robot motion, re-measured", "robot"),
                                  ("the same synthetic profiles, no robot", "synthetic_profiles_without_robot"),
                                  ("the same profiles through the data chain (low-pass, 22 Hz, 5 %), no robot",
                                   "synthetic_profiles_through_the_data_chain"))
                if key in lg]
        out.append(("Legibility: observer trained on real human data classifies the robot's motion (%)",
                    ["input", "replays", "4-class", "careful / not careful", "heavy / light"], rows))
    return out


def markdown(metrics: dict, figures: dict[str, str]) -> str:
    lines = [f"# kinegen evaluation report ({metrics['profile']}, seed {metrics['seed']})", "",
             f"Data: {metrics['data']}. Real trials: {metrics['n_real']}; synthetic: {metrics['n_synthetic']}. "
             f"{metrics['discrimination']['n_classifiers']} classifiers; wall time {metrics['wall_s']:.0f} s.", ""]
    for title, header, rows in tables(metrics):
        lines += [f"## {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        lines.append("")
    lines.append("## Figures")
    for title, file in figures.items():
        lines += ["", f"### {title}", "", f"![{title}]({file})"]
    return "\n".join(lines) + "\n"


def html_page(metrics: dict, figures: dict[str, str], folder: Path) -> str:
    parts = [f"<h1>kinegen evaluation report ({html.escape(metrics['profile'])}, seed {metrics['seed']})</h1>",
             f"<p>Data: {html.escape(str(metrics['data']))}. Real trials: {metrics['n_real']}; synthetic: "
             f"{metrics['n_synthetic']}. {metrics['discrimination']['n_classifiers']} classifiers; wall time "
             f"{metrics['wall_s']:.0f} s.</p>"]
    for title, header, rows in tables(metrics):
        parts.append(f"<h2>{html.escape(title)}</h2><table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header)
                     + "</tr>" + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
                     + "</table>")
    parts.append("<h2>Figures</h2>")
    for title, file in figures.items():
        data = base64.b64encode((folder / file).read_bytes()).decode()
        parts.append(f"<h3>{html.escape(title)}</h3><img alt='{html.escape(title)}' src='data:image/png;base64,{data}'>")
    style = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}table{border-collapse:collapse;"
             "margin-bottom:1em}td,th{border:1px solid #bbb;padding:3px 8px;font-size:14px}img{max-width:100%}")
    return f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>kinegen report</title><style>{style}</style></head><body>" \
           + "\n".join(parts) + "</body></html>\n"


def write_report(metrics: dict, figures: dict[str, str], folder: Path) -> None:
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=1))
    (folder / "report.md").write_text(markdown(metrics, figures))
    (folder / "report.html").write_text(html_page(metrics, figures, folder))
