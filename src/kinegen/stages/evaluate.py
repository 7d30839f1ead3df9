"""Stage `evaluate`: every generator's synthetic sets against the held-out real set, one report.

Reads outputs/train/<profile>/<generator>/<class>/seed<seed>/synthetic.npz for every generator
found (evaluation.generators=all) and writes outputs/report/ (report.html, report.md,
metrics.json, figures) atomically: the leaderboard with the real-vs-real floor first, then each
generator's sections. MLflow: one `evaluate` run per generator under one `report` run.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import time
from pathlib import Path

import lightning as L
import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.data.prepare import class_profiles, config_hash
from kinegen.data.profiles import ProfileSet
from kinegen.evaluation import distribution, figures, leaderboard
from kinegen.data.fresh import fresh_trials
from kinegen.evaluation.battery import MODE_LABEL, SHORT_LABEL, evaluate_battery, samples, sets_read, tracked
from kinegen.evaluation.forest import forest_plot
from kinegen.evaluation.discrimination import discriminating_power
from kinegen.evaluation.features import compare_features, feature_arrays
from kinegen.evaluation.fidelity import fidelity, fidelity_floor
from kinegen.data.split import load_parts
from kinegen.evaluation.interpolation import interpolate
from kinegen.evaluation.protocol import build_pool
from kinegen.evaluation.battery_report import ordered, state
from kinegen.evaluation.report import BATTERY_FIGURE, write_report
from kinegen.evaluation.scores import timegan_scores
from kinegen.evaluation.seeds import load_and_combine
from kinegen.nn.allocator import retain_freed_memory
from kinegen.plots import save_figure
from kinegen.scheme import Scheme, scheme_of
from kinegen.files import atomic_write, relative_to_root
from kinegen.stages.common import (apply_threads, atomic_folder, battery_workers, crossfit_sets, ensure_writable, sweep_parent,
                                   topped_up)
from kinegen.layout import Layout
from kinegen.tracking.tracker import flatten, numeric_metrics

log = logging.getLogger(__name__)


def generators_to_evaluate(cfg: DictConfig, scheme: Scheme) -> list[str]:
    """Every generator with a synthetic set of each class for this seed (or the listed ones)."""
    wanted = cfg.evaluation.generators
    if wanted != "all":
        return [str(g) for g in (wanted if not isinstance(wanted, str) else [wanted])]
    found = Layout.of(cfg).trained_generators(scheme)
    return ordered(found, cfg.evaluation.get("order")) or [str(cfg.generator.name)]


def seed_hashes(cfg: DictConfig, generator: str, dataset: ProfileSet, holdout) -> dict[str, str]:
    """What made one generator's evaluation: its training config (seed left out), the data, the evaluation."""
    keys = []
    for name in scheme_of(dataset).classes:
        summary = Layout.of(cfg).train_summary(generator, name)
        keys.append(summary.get("family_key", summary.get("config_key", "")))
    ev = {k: v for k, v in OmegaConf.to_container(cfg.evaluation, resolve=True).items() if k not in ("generators", "order")}
    return {"train": config_hash({"classes": keys}), "data": f"{dataset.info.get('config_hash', '')}-{holdout.key}",
            "evaluation": config_hash(ev)}


def benchmark_pointer(folder: Path, report: Path) -> str:
    """One sentence pointing at the cross-dataset benchmark: its best generators where it ran, else how to run it."""
    board = folder / "metrics.json"
    where = os.path.relpath(folder / "report.html", report)
    if not board.is_file():
        return (f"Across datasets (the surrogate and two sets of real people): `make benchmark` writes {where}, "
                "every generator against new people (cross-fitted over people folds) and its training people.")
    datasets = json.loads(board.read_text()).get("datasets", {})
    best = "; ".join(f"{n}: {d['best']} ({_ways(d)})" for n, d in datasets.items() if d.get("best") and d.get("battery"))
    return f"Across datasets ({where}, `make benchmark`), the generator replayed per dataset: {best}."


def _ways(d: dict) -> str:
    verdicts = d["battery"]["generators"][d["best"]]["verdicts"]
    return ", ".join(f"{SHORT_LABEL.get(m, m)}: {'within the floor' if state(v) == 'within' else state(v)}"
                     for m, v in verdicts.items())


def _plain(value):
    """numpy values in the metrics -> JSON."""
    return value.tolist() if isinstance(value, np.ndarray) else float(value)


def write_dvc_summaries(metrics: dict, outputs: Path) -> None:
    """outputs/metrics.json (for `dvc metrics show`) and outputs/plots/accuracy.csv (`dvc plots show`)."""
    summary = {"wall_s": metrics["wall_s"], "leaderboard": metrics["leaderboard"]["rows"]}
    for g, m in metrics["generators"].items():
        if not m["discrimination"]:
            summary[g] = {}
            continue
        summary[g] = {"all_classes": {k: m["discrimination"]["all_classes"][k]["acc"][0] for k in ("TSTR", "TRTR")},
                      "tables": {t: {s: row[s]["test"]["acc"][0] for s in ("TSTR", "TRTS")} | {"TRTR": row["TRTR"]["acc"][0]}
                                 for t, row in m["discrimination"]["tables"].items()}}
    atomic_write(outputs / "metrics.json", json.dumps(summary, indent=1, default=_plain))
    rows = ["generator,task,scheme,validation,test"]
    for g, m in metrics["generators"].items():
        for task, row in (m["discrimination"] or {}).get("tables", {}).items():
            for scheme in ("TSTR", "TRTS"):
                rows.append(f"{g},\"{task}\",{scheme},{row[scheme]['val']['acc'][0]:.2f},{row[scheme]['test']['acc'][0]:.2f}")
            rows.append(f"{g},\"{task}\",TRTR,{row['TRTR']['acc'][0]:.2f},{row['TRTR']['acc'][0]:.2f}")
    atomic_write(outputs / "plots" / "accuracy.csv", "\n".join(rows) + "\n")


def collect_robot_results(cfg: DictConfig, generator: str, report: Path, figure_file: dict[str, str],
                          classes: tuple[str, ...]) -> dict:
    """Replay summaries, keyframes and the legibility result of this generator's synthetic sets, where run."""
    robot: dict = {}
    for name in classes:
        folder = Layout.of(cfg).robot_dir("replay", generator) / name
        if not (folder / "summary.json").is_file():
            continue
        robot.setdefault("replay", {})[name] = json.loads((folder / "summary.json").read_text())
        for file, title in (("keyframes.png", f"{generator}: robot replay {name}, synthetic profile: keyframes"),
                            ("speed.png", f"{generator}: robot replay {name}: target vs re-measured hand speed")):
            if (folder / file).is_file():
                shutil.copy2(folder / file, report / f"{generator}_replay_{name}_{file}")
                figure_file[title] = f"{generator}_replay_{name}_{file}"
        for file in ("replay.mp4", "replay.rrd"):
            if (folder / file).is_file():
                shutil.copy2(folder / file, report / f"{generator}_replay_{name}_{file}")
                robot["replay"][name]["video" if file.endswith("mp4") else "rerun"] = f"{generator}_replay_{name}_{file}"
    legibility = Layout.of(cfg).robot_dir("legibility", generator) / "legibility.json"
    if legibility.is_file():
        robot["legibility"] = {k: v for k, v in json.loads(legibility.read_text()).items() if k != "trials"}
        if (legibility.parent / "confusion.png").is_file():
            shutil.copy2(legibility.parent / "confusion.png", report / f"{generator}_legibility_confusion.png")
            figure_file[f"{generator}: legibility, all-classes confusion of the observer trained on real data (%)"] = \
                f"{generator}_legibility_confusion.png"
    return robot


def evaluate_generator(cfg: DictConfig, generator: str, synthetic: dict[str, ProfileSet], train_p: dict, test_p: dict,
                       fs: float, held_out: bool, figure, scheme: Scheme, real_banks: dict | None = None) -> dict:
    """Sections A-E for one generator's synthetic sets; figures through `figure(title, file, fig)`."""
    ev = cfg.evaluation
    classes = scheme.classes
    unit = train_p.unit
    synth_p = {n: synthetic[n].profiles for n in classes}
    tag = lambda t: f"{generator}: {t}"
    log.info("%s A. data distribution: PCA and t-SNE", generator)
    figure(tag("mean ± std velocity profile per class, held-out real vs synthetic (paper Figure 2)"),
           f"{generator}_mean_profiles.png", figures.mean_profiles(test_p, synth_p, fs, unit))
    figure(tag("movement duration per class, held-out real vs synthetic (empty profiles dropped: n_empty)"),
           f"{generator}_durations.png", figures.duration_cdfs(test_p, synth_p, fs, {
               n: int(synthetic[n].info.get("n_empty", 0)) for n in classes}))
    per_class, joint_all = {}, {}
    for n in classes:
        r, s = distribution.flatten_pair(test_p[n], synth_p[n])
        per_class[n] = {"PCA (fit on real)": distribution.pca_pair(r, s),
                        "t-SNE (joint)": distribution.tsne_joint(r, s, cfg.seed, ev.tsne.perplexity, ev.tsne.iterations)}
    figure(tag("PCA and t-SNE per class"), f"{generator}_embeddings.png", figures.embeddings(per_class))
    r_all, s_all = distribution.flatten_pair(sum(test_p.values(), []), sum(synth_p.values(), []))
    emb_r, emb_s = distribution.tsne_joint(r_all, s_all, cfg.seed, ev.tsne.perplexity, ev.tsne.iterations)
    offsets = np.cumsum([0] + [len(test_p[n]) for n in classes])
    soffsets = np.cumsum([0] + [len(synth_p[n]) for n in classes])
    for i, n in enumerate(classes):
        joint_all[n] = (emb_r[offsets[i]:offsets[i + 1]], emb_s[soffsets[i]:soffsets[i + 1]])
    figure(tag("t-SNE of all classes, held-out real and synthetic (the scheme's colours)"), f"{generator}_tsne_all.png",
           figures.all_classes_tsne(joint_all, {n: scheme.color(n) for n in classes}))

    log.info("%s B. discriminating power: TSTR / TRTS / TRTR", generator)
    as_set = lambda d: ProfileSet([p for n in classes for p in d[n]], fs, {
        "class_name": np.array([n for n in classes for _ in d[n]]),
        "subject": np.concatenate([d.subjects[n] for n in classes])})
    pool = build_pool(as_set(train_p), as_set(test_p) if held_out else None, synthetic, scheme)
    disc = discriminating_power(pool, ev.classifier, cfg.seed, cfg.trainer.enable_progress_bar, real_banks)
    if disc:
        fc = disc["all_classes"]
        figure(tag(f"{fc['task']}: confusion matrices (rows: true class, %)"), f"{generator}_confusion.png",
               figures.confusion_matrices({"TSTR (test on held-out real)": fc["TSTR_confusion"],
                                           "TRTR (real-trained, held-out real)": fc["TRTR_confusion"]}, fc["labels"]))
    else:
        log.info("%s B. skipped: the scheme %s has one class, no classification task", generator, scheme.name)

    log.info("%s C. features and two-sample tests", generator)
    feats = compare_features(test_p, synth_p, fs)
    figure(tag("feature histograms: MD, AD/MD, PA, held-out real vs synthetic (paper Figure 4)"),
           f"{generator}_features.png",
           figures.feature_histograms({n: feature_arrays(test_p[n], fs) for n in classes},
                                      {n: feature_arrays(synth_p[n], fs) for n in classes}))
    fid = fidelity(synth_p, train_p, test_p, fs, ev.two_sample, cfg.seed, held_out, test_p.subjects)

    log.info("%s D. TimeGAN scores", generator)
    scores = timegan_scores(test_p, synth_p, ev.scores, cfg.seed, cfg.trainer.enable_progress_bar)
    extra = {}
    if Layout.of(cfg).train_summary(generator, classes[0]).get("conditions") == "properties" and scheme.properties:
        model = Layout.of(cfg).load_generator(generator, classes[0])
        log.info("%s E. interpolation between the levels of each property", generator)
        extra["interpolation"] = interpolate(model, scheme, fs, seed=cfg.seed)
        for result in extra["interpolation"]:
            figure(tag(f"interpolation: mean profile and duration as {result['property']} moves from "
                       f"{result['labels'][0]} to {result['labels'][-1]}"),
                   f"{generator}_interpolation_{result['property']}.png", figures.interpolation(result, unit))
    return {**extra, "discrimination": disc, "features": feats, "fidelity": fid, "scores": scores,
            "n_synthetic": int(sum(len(v) for v in synth_p.values())),
            "n_empty": {n: int(synthetic[n].info.get("n_empty", 0)) for n in classes}}


class _Parts(dict):
    """Profiles per class with the subjects beside them (dict of lists, plus .subjects)."""

    def __init__(self, sets: dict[str, ProfileSet]) -> None:
        super().__init__({n: s.profiles for n, s in sets.items()})
        self.unit = next(iter(sets.values())).speed_unit if sets else "m/s"
        self.subjects = {n: s.meta["subject"].astype(str) if "subject" in s.meta else
                         np.array([f"trial{i}" for i in range(len(s))]) for n, s in sets.items()}


def evaluate(cfg: DictConfig) -> dict:
    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    retain_freed_memory()  # the classifier banks re-allocate large buffers every step
    L.seed_everything(cfg.seed, verbose=False)  # classifier and post-hoc network initialisation
    ev = cfg.evaluation
    parts = load_parts(cfg.data, ev)
    dataset, holdout, scheme = parts.dataset, parts.holdout, parts.scheme
    training_part, test_part = parts.training, parts.test
    train_p = _Parts({n: class_profiles(training_part, n, cfg.data.outliers, 1) for n in scheme.classes})
    test_p = _Parts({n: class_profiles(test_part, n, cfg.data.outliers, 1) for n in scheme.classes})
    generators = generators_to_evaluate(cfg, scheme)
    layout = Layout.of(cfg)
    synthetic = {g: layout.load_synthetic(g, scheme, 2 * ev.classifier.folds if scheme.tasks else 2,
                                          parts.provenance(), ev.stale)
                 for g in generators}  # every missing set named before any work starts
    crossfit, people = crossfit_sets(cfg, parts, generators)
    fs = dataset.fs
    outputs = Path(cfg.paths.outputs)
    tracker = instantiate(cfg.logger)
    tags = {"kinegen.stage": "report", "kinegen.profile": cfg.profile_name, "kinegen.seed": cfg.seed}
    started = time.perf_counter()
    log.info("evaluating %s on %d held-out real trials (%s) against %d training trials", ", ".join(generators),
             sum(len(v) for v in test_p.values()), f"subjects {', '.join(holdout.held_subjects)}" if holdout.enabled
             else "holdout=none: the trials the generators trained on", sum(len(v) for v in train_p.values()))
    with tracker.run(f"report-{cfg.profile_name}-seed{cfg.seed}", tags=tags, parent_run_id=sweep_parent()) as report_run:
        report_run.log_params(flatten({"evaluation": OmegaConf.to_container(ev, resolve=True),
                                       "profile_name": cfg.profile_name, "seed": cfg.seed}))
        final = layout.report_dir()
        with atomic_folder(final) as out:
            figs: dict[str, str] = {}

            def figure(title: str, file: str, fig) -> None:
                save_figure(fig, out / file)
                figs[title] = file

            log.info("real-vs-real floors (training part against held-out part)")
            floor = fidelity_floor(train_p, test_p, fs, ev.two_sample, cfg.seed, holdout.enabled, test_p.subjects)
            floor_scores = timegan_scores(test_p, train_p if holdout.enabled else test_p, ev.scores, cfg.seed,
                                          cfg.trainer.enable_progress_bar)
            log.info("two-sample battery: floors from real people, the power check, every generator, both ways")
            # each repeat on rows of its own (synthetic_draws: disjoint): the trained sets topped up from the models
            reads = topped_up(layout, synthetic, {n: len(train_p[n]) for n in scheme.classes}, scheme,
                              sets_read(ev.battery), int(ev.battery.max_per_side), int(cfg.seed))
            battery = evaluate_battery(samples(train_p, train_p.subjects), samples(test_p, test_p.subjects), reads,
                                       fs, ev.battery, cfg.seed, cfg.trainer.enable_progress_bar, holdout.enabled,
                                       crossfit, people, battery_workers(cfg),
                                       fresh_trials(cfg, training_part, scheme.classes))
            for mode in battery["modes"]:
                figure(f"The battery {MODE_LABEL[mode]}: each test's interval beside its floor's range",
                       f"{BATTERY_FIGURE}{mode}.png", forest_plot(battery, mode, str(cfg.data.name), generators))
            per_gen, rows = {}, {"floor": leaderboard.row(floor, None, None, floor_scores["discriminative"])}
            real_banks: dict = {}  # the real-trained TRTS classifiers, trained once for every generator
            for g in generators:
                g_started = time.perf_counter()
                with tracker.run(f"evaluate-{g}-{cfg.profile_name}-seed{cfg.seed}",
                                 tags={"kinegen.stage": "evaluate", "kinegen.profile": cfg.profile_name,
                                       "kinegen.seed": cfg.seed, "kinegen.generator": g},
                                 parent_run_id=report_run.run_id) as run:
                    m = evaluate_generator(cfg, g, synthetic[g], train_p, test_p, fs, holdout.enabled, figure, scheme,
                                           real_banks)
                    m["robot"] = collect_robot_results(cfg, g, out, figs, scheme.classes)
                    m["wall_s"] = time.perf_counter() - g_started
                    hashes = seed_hashes(cfg, g, dataset, holdout)
                    atomic_write(layout.seed_file(g), json.dumps(
                        {"profile": cfg.profile_name, "seed": int(cfg.seed), "generator": g, "hashes": hashes,
                         **{k: m[k] for k in ("discrimination", "scores", "fidelity")}}, default=_plain))
                    combined, left_out = load_and_combine(layout.seed_files(g), hashes)
                    if combined:
                        m["over_seeds"] = combined
                    if left_out:
                        log.warning("%s: seed files left out of the over-seeds tables: %s", g, "; ".join(left_out))
                    m["seeds_left_out"] = left_out
                    disc = m["discrimination"]
                    rows[g] = leaderboard.row(m["fidelity"], disc["tables"] if disc else None,
                                              disc["all_classes"] if disc else None, m["scores"]["discriminative"])
                    run.log_params({"generator": g, "profile_name": cfg.profile_name, "seed": cfg.seed})
                    run.log_metrics({**numeric_metrics({"leaderboard": rows[g]}), **tracked(battery, g),
                                     **numeric_metrics({k: m[k] for k in ("discrimination", "fidelity", "scores")
                                                        if m[k]})})
                    per_gen[g] = m
            board = {"rows": rows, "columns": [[k, label] for k, label, _, _ in leaderboard.COLUMNS]}
            metrics = {"profile": cfg.profile_name, "seed": int(cfg.seed), "data": cfg.data.name,
                       "speed_unit": dataset.speed_unit, "fs": float(fs),
                       "scheme": scheme.to_dict(), "tasks": [t.name for t in scheme.tasks],
                       "surrogate": cfg.data.get("surrogate") is not None,
                       "holdout": {"mode": holdout.mode, "held_subjects": list(holdout.held_subjects)},
                       "dataset": {"summary": dataset.info.get("summary", {}),
                                   "summary_file": relative_to_root(Path(cfg.data.processed).parent / "summary.md",
                                                                    Path(cfg.paths.root)),
                                   "n_dropped": int(dataset.info.get("n_dropped", 0))},
                       "n_real_train": int(sum(len(v) for v in train_p.values())),
                       "n_real_test": int(sum(len(v) for v in test_p.values())),
                       "battery": battery, "leaderboard": board, "floor": {"fidelity": floor, "scores": floor_scores},
                       "benchmark": benchmark_pointer(Path(cfg.paths.benchmark), final),
                       "generators": per_gen, "wall_s": time.perf_counter() - started}
            write_report(metrics, figs, out)
        write_dvc_summaries(metrics, outputs)
        report_run.log_metrics({"wall_s": metrics["wall_s"], **numeric_metrics({"floor": rows["floor"]})})
        for file in ["report.html", "report.md", "metrics.json", *figs.values()]:
            report_run.log_artifact(final / file, "report")
    log.info("report: %s (%.0f s)", final / "report.html", metrics["wall_s"])
    return metrics
