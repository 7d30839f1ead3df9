"""Stage `benchmark`: one dataset's generators against its held-out people, added to the cross-dataset board.

    python run.py stage=benchmark data=handovers     (after training every generator on it)

Writes outputs/benchmark/<data>/ (scores.json, profiles.png, robot/ with the best generator's
replay on iCub) and rebuilds outputs/benchmark/report.html, report.md and metrics.json from every
dataset scored so far. MLflow: one `benchmark-<data>-<generator>` run per generator. `make
benchmark` trains and scores every embedded dataset.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

from filelock import FileLock
from hydra.utils import instantiate
from omegaconf import DictConfig

from kinegen.errors import KinegenError
from kinegen.data.fresh import fresh_trials
from kinegen.evaluation import figures
from kinegen.evaluation.battery import Rule, rejudged, sets_read, tracked
from kinegen.data.prepare import class_profiles
from kinegen.evaluation.effects import property_effects
from kinegen.evaluation.forest import forest_plot
from kinegen.evaluation.benchmark import per_class, score_dataset, write_board
from kinegen.files import atomic_write, relative_to_root
from kinegen.layout import Layout
from kinegen.nn.allocator import retain_freed_memory
from kinegen.plots import save_figure
from kinegen.stages.common import (atomic_folder, battery_workers, crossfit_sets, data_kind, scored_sets, sweep_parent,
                                   topped_up)
from kinegen.tracking.tracker import numeric_metrics

log = logging.getLogger(__name__)
SCORES = "scores.json"


def battery_sets(cfg: DictConfig, layout: Layout, synthetic: dict, training, scheme) -> dict[str, dict[str, list]]:
    """What the battery reads of each generator's trained sets: with `synthetic_draws: disjoint`
    (each repeat its own rows) the training-people way reads repeats x n rows (n: half the class's
    training trials, at most max_per_side), more than a trained set holds, so the saved model
    draws the rest (`topped_up`). The other rows of the board read the trained sets only."""
    trials = {c: len(training.of_class(c)) for c in scheme.classes}
    return topped_up(layout, synthetic, trials, scheme, sets_read(cfg.evaluation.battery),
                     int(cfg.evaluation.battery.max_per_side), int(cfg.seed))


def benchmark_stage(cfg: DictConfig) -> dict:
    retain_freed_memory()
    started = time.perf_counter()
    parts, training, test = scored_sets(cfg)
    if not parts.holdout.enabled:
        raise KinegenError("field 'evaluation.holdout': the benchmark scores generators against people they never "
                           "saw; set evaluation.holdout=subject")
    scheme, name = parts.scheme, str(cfg.data.name)
    layout = Layout.of(cfg)
    generators = [str(g) for g in cfg.benchmark.generators]
    synthetic = {g: layout.load_synthetic(g, scheme, 2 * cfg.evaluation.classifier.folds if scheme.tasks else 2,
                                          parts.provenance(), cfg.evaluation.stale)
                 for g in generators}  # every missing set named before any work
    crossfit, people = crossfit_sets(cfg, parts, generators)
    log.info("benchmark %s: %s against %d held-out trials of %s; cross-fitted over %d people folds: %s", name,
             ", ".join(generators), len(test), ", ".join(parts.holdout.held_subjects), len(people or [1]),
             ", ".join(crossfit) or "none (stage=crossfit)")
    scores = score_dataset(training, test, synthetic, scheme, cfg.evaluation, int(cfg.seed), crossfit=crossfit,
                           people=people, jobs=battery_workers(cfg),
                           fresh=fresh_trials(cfg, training, scheme.classes),
                           battery_sets=battery_sets(cfg, layout, synthetic, training, scheme))
    dataset = parts.dataset
    root = Path(cfg.paths.benchmark)
    entry = {"kind": data_kind(cfg), "profile": cfg.profile_name,
             "seed": int(cfg.seed), "scheme": scheme.name, "classes": list(scheme.classes), "task": scores["task"],
             "rows": scores["rows"], "battery": scores["battery"], "best": scores["best"], "n_train": len(training), "n_test": len(test),
             "held_subjects": list(parts.holdout.held_subjects), "speed_unit": dataset.speed_unit, "fs": dataset.fs,
             "segment": dataset.info.get("segment", "main"),
             "summary": {c: {k: s[k] for k in ("kept", "dropped", "duration_mean_s", "duration_std_s")}
                         for c, s in dataset.info.get("summary", {}).items()},
             "summary_file": relative_to_root(Path(cfg.data.processed).parent / "summary.md", Path(cfg.paths.root)),
             "n_dropped": int(dataset.info.get("n_dropped", 0)),
             "effects": property_effects(class_profiles(dataset, None, cfg.data.outliers, 1), scheme, seed=int(cfg.seed)),
             "second_test": relative_to_root(layout.independent_file(), Path(cfg.paths.root)),
             "sets": {g: layout.fingerprint(g, scheme) for g in generators}}
    with atomic_folder(root / name) as out:
        best = scores["best"]
        first = scheme.classes[0]
        fig = figures.mean_profiles(per_class(test, scheme), {n: synthetic[best][n].profiles for n in scheme.classes},
                                    dataset.fs, dataset.speed_unit)
        fig.suptitle(f"{name}: held-out people (real) vs {best} (synthetic)")
        fig.tight_layout(rect=(0, 0, 1, 0.93))
        save_figure(fig, out / "profiles.png")
        entry["figure"] = f"{name}/profiles.png"
        entry["forest"] = {}
        for mode in scores["battery"]["modes"]:
            save_figure(forest_plot(scores["battery"], mode, name, list(cfg.evaluation.order or [])),
                        out / f"forest_{mode}.png")
            entry["forest"][mode] = f"{name}/forest_{mode}.png"
        if cfg.benchmark.robot:
            from kinegen.robot.clip import replay_clip

            profile = synthetic[best][first].profiles[int(cfg.robot.replay.index)]
            clip = replay_clip(cfg.robot, profile, dataset.fs, scheme.levels_of(first), out / "robot",
                               f"{name} {best} {first}")
            entry["robot"] = {"class": first, "generator": best, "duration_s": clip["duration_s"],
                              "speed_rel_rmse": clip["speed_rel_rmse"],
                              **({"video": f"{name}/robot/replay.mp4"} if (out / "robot" / "replay.mp4").is_file() else {})}
        entry["wall_s"] = time.perf_counter() - started
        atomic_write(out / SCORES, json.dumps(entry, indent=1, default=float))
    _track(cfg, name, entry)
    rebuild_board(cfg)
    log.info("benchmark: %s (%s best: %s, %.0f s)", root / "report.html", name, entry["best"], entry["wall_s"])
    return entry


def second_test(scored: dict, name: str, root: Path, rule: Rule) -> dict | None:
    """The second battery (stage=independent) of a dataset on the board, judged by today's rule:
    from the file its scores.json names, where it read the very sets the benchmark scored (their
    fingerprints agree; a set retrained since is not judged by an older second test)."""
    path = root / scored.get("second_test", "")
    if not scored.get("second_test") or not path.is_file():
        return None
    stored = json.loads(path.read_text())
    battery, sets = stored.get("battery"), stored.get("sets", {})
    if not battery:
        return None
    if any(sets.get(g) != scored.get("sets", {}).get(g) for g in battery["generators"]):
        log.warning("%s: read other synthetic sets than the benchmark scored; left off the board (python run.py "
                    "stage=independent data=%s)", path, name)
        return None
    return rejudged(battery, rule)


def rebuild_board(cfg: DictConfig) -> None:
    """outputs/benchmark/report.* from every dataset scored so far, each judged by today's rule,
    with stage=independent's second test where it ran."""
    root = Path(cfg.paths.benchmark)
    rule = Rule.of(cfg.evaluation.battery)
    with FileLock(str(root / ".board.lock")):
        board = {}
        for p in sorted(root.glob(f"*/{SCORES}")):
            scored = json.loads(p.read_text())
            if "battery" not in scored:  # scored before the battery: its cells cannot be read alike
                log.warning("%s: scored by an older kinegen (no two-sample battery), left off the board; rescore it "
                            "(python run.py stage=benchmark data=%s)", p, p.parent.name)
                continue
            scored["battery"] = rejudged(scored["battery"], rule)  # stored by an earlier run: judged by today's rule
            second = second_test(scored, p.parent.name, Path(cfg.paths.root), rule)
            if second is not None:
                scored["second"] = second
            board[p.parent.name] = scored
        order = [str(d) for d in cfg.benchmark.datasets]
        board = dict(sorted(board.items(), key=lambda kv: (order.index(kv[0]) if kv[0] in order else len(order), kv[0])))
        write_board(board, root, list(cfg.evaluation.order or []))


def _track(cfg: DictConfig, name: str, entry: dict) -> None:
    """One MLflow run per dataset × generator: its details row beside the dataset's floor, its
    battery metrics and the dataset's forest plots."""
    tracker = instantiate(cfg.logger)
    for g, row in entry["rows"].items():
        if g == "floor":
            continue
        tags = {"kinegen.stage": "benchmark", "kinegen.data": name, "kinegen.generator": g,
                "kinegen.profile": cfg.profile_name, "kinegen.seed": cfg.seed}
        with tracker.run(f"benchmark-{name}-{g}", tags=tags, parent_run_id=sweep_parent()) as run:
            run.log_params({"data": name, "generator": g, "profile_name": cfg.profile_name, "seed": cfg.seed,
                            "best": entry["best"] == g})
            run.log_metrics({**numeric_metrics({"benchmark": row}), **numeric_metrics({"floor": entry["rows"]["floor"]}),
                             **tracked(entry["battery"], g)})
            for file in entry.get("forest", {}).values():
                run.log_artifact(Path(cfg.paths.benchmark) / file)
