"""Stage `independent`: a second, independent test of the battery's verdicts on one dataset's
trained generators: of "within against the training people" (kinegen.evaluation.independent), and
of both ways, "against new people" included, by the battery run again with other learners.

    python run.py stage=independent data=handovers profile=quick    (after make benchmark)

Writes outputs/<data outputs>/independent/<profile>/seed<k>.json (per class: random-forest AUCs on
two feature sets beside their floor, the energy test's readings on three, the strict copying ratio
of fpca beside its floor; and `battery`: the battery of `independent.battery.tests`, random forests
on the DCT and native-rate features, in `independent.battery.modes`, its new-people way
cross-fitted where stage=crossfit ran) and logs one line per class and one per generator and way.
Where the dataset is on the benchmark board, the board is rebuilt with the second test's cells
(the benchmark records where this file lies).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from kinegen.data.fresh import fresh_trials
from kinegen.data.profiles import ProfileSet
from kinegen.evaluation.battery import class_samples, evaluate_battery, sets_read
from kinegen.evaluation.battery_report import battery_lines
from kinegen.evaluation.benchmark import way_cell
from kinegen.evaluation.independent import FOREST_CAP, energy_tests, forests, strict_copying
from kinegen.files import atomic_write
from kinegen.layout import Layout
from kinegen.progress import bar
from kinegen.stages.benchmark import SCORES, rebuild_board
from kinegen.stages.common import battery_workers, crossfit_sets, scored_sets, topped_up

log = logging.getLogger(__name__)


def independent_stage(cfg: DictConfig) -> dict:
    parts, training, test = scored_sets(cfg)
    layout = Layout.of(cfg)
    generators = [str(g) for g in cfg.independent.generators]
    # as the benchmark reads them: every set named before any work, one trained on other data refused
    trained = {g: layout.load_synthetic(g, parts.scheme, 2, parts.provenance(), cfg.evaluation.stale) for g in generators}
    # topped up from the saved models so that every forest draw (and battery repeat) reads rows of its own
    reads = max(int(cfg.independent.draws) if cfg.independent.trial_tests else 1, sets_read(cfg.evaluation.battery))
    trials = {c: len(training.of_class(c)) for c in parts.scheme.classes}
    synthetic = topped_up(layout, trained, trials, parts.scheme, reads, FOREST_CAP, int(cfg.seed))
    out = {}
    classes = parts.scheme.classes if cfg.independent.trial_tests else []
    for c in bar(classes, desc="independent trial-level tests", unit="class", disable=not cfg.trainer.enable_progress_bar):
        train = training.of_class(c)  # the training part as every judging stage reads it (data.outliers)
        mine = {g: synthetic[g][c] for g in generators}
        out[c] = {"forests": forests(train.profiles, mine, train.fs, int(cfg.independent.draws), seed=int(cfg.seed)),
                  "energy": energy_tests(train.profiles, mine, train.fs, int(cfg.independent.energy_resamples),
                                         seed=int(cfg.seed)),
                  "strict_copying": strict_copying(train, parts.scheme, c)}
        f, e = out[c]["forests"], out[c]["energy"]
        log.info("independent %s %s: forest shape AUC floor %.2f, %s; energy p %s; strict copying fpca "
                 "%.2f (floor %.2f)", cfg.data.name, c, f["shape"]["floor"]["mean"],
                 ", ".join(f"{g} {f['shape'][g]['mean']:.2f}" for g in generators),
                 "; ".join(f"{g} " + " ".join(f"{s} {e[s][g]['above']:.3f}" for s in e)
                           for g in ["halves", *generators]),
                 out[c]["strict_copying"]["fpca"]["mean"], out[c]["strict_copying"]["floor"]["mean"])
    if list(cfg.independent.battery.modes):
        out["battery"] = second_battery(cfg, parts, training, test, synthetic)
        out["sets"] = {g: layout.fingerprint(g, parts.scheme) for g in generators}
    path = layout.independent_file()
    atomic_write(path, json.dumps(out, indent=1))
    if "battery" in out:
        atomic_write(path.with_suffix(".md"), "\n".join(summary_lines(str(cfg.data.name), out["battery"])) + "\n")
        if (Path(cfg.paths.benchmark) / str(cfg.data.name) / SCORES).is_file():  # the board shows its cells
            rebuild_board(cfg)
    log.info("independent: %s", path)
    return out


def second_battery(cfg: DictConfig, parts, training: ProfileSet, test: ProfileSet, synthetic: dict) -> dict:
    """The battery (kinegen.evaluation.battery: the same folds, floors, sizes and rule) with the
    tests and ways of `independent.battery` in place of its own: another learner on features its
    classifiers do not all use, so that a "within" that held only because of the gradient boosting
    is broken here. Its new-people way reads the cross-fitted sets the benchmark read."""
    bcfg = OmegaConf.merge(cfg.evaluation.battery, cfg.independent.battery)
    classes = parts.scheme.classes
    crossfit, people = crossfit_sets(cfg, parts, list(synthetic))
    fresh = fresh_trials(cfg, training, classes) if "fitted" in bcfg.modes else None
    result = evaluate_battery(class_samples(training, classes), class_samples(test, classes), synthetic, test.fs, bcfg,
                              int(cfg.seed), bool(cfg.trainer.enable_progress_bar), crossfit=crossfit, people=people,
                              jobs=battery_workers(cfg), fresh=fresh)
    for line in summary_lines(str(cfg.data.name), result)[2:]:
        log.info("independent %s: %s", cfg.data.name, line.removeprefix("- "))
    return result


def summary_lines(data: str, result: dict) -> list[str]:
    """The second battery in a few lines (seed<k>.md beside the JSON, and the log): each generator's
    way cells as the board writes them, then the battery's sentences (power first)."""
    tests = ", ".join(result["tests"])
    lines = [f"# {data}: the battery again with {tests} (stage=independent)", ""]
    lines += [f"- {g}: {way_cell(result, g, mode, labelled=True)}" for g in result["generators"] for mode in result["modes"]]
    return lines + [f"- {line}" for line in battery_lines(result)]
