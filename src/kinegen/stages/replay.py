"""Stages `replay` (one class or every class, real and synthetic side by side) and `legibility` (all classes).

replay:     outputs/replay/<profile>/<generator>/seed<k>/<class>/ trajectory_{synthetic,real}.{csv,npz},
            replay.rrd, replay.mp4, keyframes.png, speed.png, summary.json
legibility: outputs/legibility/<profile>/<generator>/seed<k>/ legibility.json, confusion.png, observed.npz;
            outputs/legibility_metrics/<profile>-<generator>-seed<k>.json (headline accuracies, `dvc metrics show`)
Both read the synthetic sets written by the train stage (`generator=`, `seed=`) and log to MLflow.
The real profile replayed beside the synthetic one comes from the held-out subjects; the
legibility observer trains on the real training part.
"""

from __future__ import annotations

import json
import logging
import time

import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.data.prepare import class_profiles
from kinegen.data.profiles import ProfileSet
from kinegen.data.split import Parts, load_parts
from kinegen.errors import KinegenError
from kinegen.files import atomic_write
from kinegen.layout import Layout
from kinegen.plots import save_figure
from kinegen.stages.common import apply_threads, atomic_folder, ensure_writable, sweep_parent
from kinegen.tracking.tracker import flatten, numeric_metrics
from kinegen.progress import bar

log = logging.getLogger(__name__)


def _synthetic(cfg: DictConfig, parts: Parts, name: str) -> ProfileSet:
    layout, generator = Layout.of(cfg), str(cfg.generator.name)
    path = layout.synthetic(generator, name)
    if not path.is_file():
        raise KinegenError(f"{path}: no synthetic set for class {name}; train it first "
                           f"(python run.py class={name} generator={generator} profile={cfg.profile_name})")
    layout.check_provenance(generator, name, parts.provenance(), cfg.evaluation.stale)
    return ProfileSet.load(path)


def _pick(profiles: ProfileSet, index: int, what: str) -> np.ndarray:
    if not 0 <= index < len(profiles):
        raise KinegenError(f"field 'robot.replay.index': {index} is outside the {len(profiles)} {what} profiles")
    return profiles.profiles[index]


def replay_stage(cfg: DictConfig) -> dict:
    """Every class asked for (`class=`, or all of the scheme), one after another."""
    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    parts = load_parts(cfg.data, cfg.evaluation)
    done = [replay_class(cfg, parts, name) for name in parts.scheme.chosen(cfg.get("class"))]
    return done[-1] if len(done) == 1 else {"classes": done}


def replay_class(cfg: DictConfig, parts: Parts, name: str) -> dict:
    from kinegen.robot import recording, render
    from kinegen.robot.export import write_csv, write_npz
    from kinegen.robot.figures import speed_figure
    from kinegen.robot.replay import replay
    from kinegen.robot.scene import build_scene, glass_filled

    rc, dataset = cfg.robot, parts.dataset
    real = class_profiles(parts.test, name, cfg.data.outliers, 1)
    synthetic = _synthetic(cfg, parts, name)
    scene = build_scene(rc, filled=glass_filled(rc, parts.scheme.levels_of(name)))
    sources = {"synthetic": _pick(synthetic, rc.replay.index, "synthetic"), "real": _pick(real, rc.replay.index, "real")}
    tracker = instantiate(cfg.logger)
    generator = str(cfg.generator.name)
    tags = {"kinegen.stage": "replay", "kinegen.class": name, "kinegen.profile": cfg.profile_name,
            "kinegen.generator": generator, "kinegen.seed": cfg.seed}
    final = Layout.of(cfg).robot_dir("replay", generator) / name
    with tracker.run(f"replay-{generator}-{name}", tags=tags, parent_run_id=sweep_parent()) as run:
        run.log_params(flatten({"robot": OmegaConf.to_container(rc, resolve=True), "class": name}))
        with atomic_folder(final) as out:
            replays, summary = {}, {"class": name, "reach_scale": scene.reach_scale,
                                    "lateral_scale": float(rc.setup.lateral_scale),
                                    "floor_offset_m": scene.floor_offset, "joints": scene.joints}
            for label, profile in sources.items():
                rp = replay(scene, rc, profile, dataset.fs, rc.replay.start, rc.replay.goal)
                replays[label] = rp
                summary[label] = rp.summary
                write_csv(out / f"trajectory_{label}.csv", rp.t, rp.joints, rp.positions)
                write_npz(out / f"trajectory_{label}.npz", rp.t, rp.joints, rp.positions,
                          glass=rp.glass, target=rp.target, speed=rp.speed, target_speed=rp.target_speed)
                log.info("%s %s: speed error %.2f %%, tracking max %.2f mm, limit hits %s, %.2f s", name, label,
                         100 * rp.summary["speed_rel_rmse"], rp.summary["tracking_error_max_mm"],
                         rp.summary["position_limit_hits"] or "none", rp.summary["wall_s"])
            rec = recording.open_recording(out / "replay.rrd" if rc.rerun.mode == "save" else None,
                                           rc.rerun.mode, rc.rerun.url)
            for i, (label, rp) in enumerate(replays.items()):
                recording.log_replay(rec, scene, rp, label, i * np.asarray(rc.rerun.offset, float), label,
                                     int(rc.rerun.every))
            rec.flush()
            rec.disconnect()
            save_figure(speed_figure(replays, name), out / "speed.png")
            if rc.render.enabled:
                began = time.perf_counter()
                images = render.frames(scene, replays["synthetic"].qpos, rc.render)
                render.write_video(out / "replay.mp4", images, rc.render.fps)
                render.write_png(out / "keyframes.png", render.keyframe_strip(images, int(rc.render.keyframes)))
                summary["render_s"] = time.perf_counter() - began
            atomic_write(out / "summary.json", json.dumps(summary, indent=1))
        run.log_metrics(numeric_metrics({k: {m: v for m, v in summary[k].items() if not isinstance(v, (str, dict))}
                                         for k in sources}))
        for file in sorted(final.iterdir()):
            run.log_artifact(file, "replay")
    log.info("replay: %s", final)
    return summary


def legibility_stage(cfg: DictConfig) -> dict:
    from kinegen.evaluation import figures
    from kinegen.robot.ik import GlassIK
    from kinegen.robot.legibility import (chain_only_profile, classify, legibility_summary, observed_profile,
                                          train_observer)
    from kinegen.robot.replay import replay
    from kinegen.robot.scene import build_scene, glass_filled

    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    rc, lc = cfg.robot, cfg.robot.legibility
    parts = load_parts(cfg.data, cfg.evaluation)
    dataset, scheme, layout = parts.dataset, parts.scheme, Layout.of(cfg)
    classes = scheme.classes
    if len(classes) < 2:
        raise KinegenError(f"field 'stage': the legibility loop classifies classes; the scheme {scheme.name} has one")
    real = {n: class_profiles(parts.training, n, cfg.data.outliers, 1).profiles for n in classes}
    generator = str(cfg.generator.name)
    synthetic = layout.load_synthetic(generator, scheme, 0, parts.provenance(), cfg.evaluation.stale)
    rng = np.random.default_rng(lc.seed)
    preprocessing = instantiate(cfg.data.preprocessing)
    tracker = instantiate(cfg.logger)
    final = layout.robot_dir("legibility", generator)
    started = time.perf_counter()
    with tracker.run(f"legibility-{generator}", tags={"kinegen.stage": "legibility", "kinegen.profile": cfg.profile_name,
                                                      "kinegen.generator": generator, "kinegen.seed": cfg.seed},
                     parent_run_id=sweep_parent()) as run:
        run.log_params(flatten({"legibility": OmegaConf.to_container(lc, resolve=True),
                                "classifier": OmegaConf.to_container(cfg.evaluation.classifier, resolve=True)}))
        observer = train_observer(real, cfg.evaluation.classifier, cfg.seed, cfg.trainer.enable_progress_bar)
        observed, chained, true, source, errors, hits, walls, trials = [], [], [], [], [], [], [], []
        for ci, name in enumerate(classes):
            scene = build_scene(rc, filled=glass_filled(rc, scheme.levels_of(name)))
            ik = GlassIK(scene, rc.ik)
            shelves = [p for p in scene.places if p != "scale"]
            pick = rng.choice(len(synthetic[name]), size=min(int(lc.per_class), len(synthetic[name])), replace=False)
            for i in bar(pick, desc=f"replays {name}", disable=not cfg.trainer.enable_progress_bar):
                shelf, to_scale = shelves[rng.integers(len(shelves))], bool(rng.integers(2))
                start, goal = (shelf, "scale") if to_scale else ("scale", shelf)
                rp = replay(scene, rc, synthetic[name].profiles[i], dataset.fs, start, goal, ik=ik)
                observed.append(observed_profile(rp, float(rc.control_rate), preprocessing))
                source.append(synthetic[name].profiles[i])
                chained.append(chain_only_profile(synthetic[name].profiles[i], dataset.fs, float(rc.control_rate),
                                                  preprocessing))
                true.append(ci)
                errors.append(rp.summary["speed_rel_rmse"])
                hits.append(sum(rp.summary["position_limit_hits"].values()))
                walls.append(rp.summary["wall_s"])
                trials.append({"class": name, "profile": int(i), "start": start, "goal": goal,
                               **{k: rp.summary[k] for k in ("speed_rel_rmse", "tracking_error_max_mm",
                                                            "position_limit_hits", "speed_scale_k")}})
        true = np.array(true)
        robot = legibility_summary(true, classify(observer, observed), scheme)
        profile_only = legibility_summary(true, classify(observer, source), scheme)
        chain_only = legibility_summary(true, classify(observer, chained), scheme)
        errors, hits = np.array(errors), np.array(hits)
        result = {"robot": robot, "synthetic_profiles_without_robot": profile_only,
                  "synthetic_profiles_through_the_data_chain": chain_only,
                  "speed_rel_rmse": {n: [float(errors[true == i].mean()), float(errors[true == i].max())]
                                     for i, n in enumerate(classes)},
                  "replays_with_limit_hits": {n: int((hits[true == i] > 0).sum()) for i, n in enumerate(classes)},
                  "replay_wall_s_mean": float(np.mean(walls)), "trials": trials,
                  "wall_s": time.perf_counter() - started}
        with atomic_folder(final) as out:
            save_figure(figures.confusion_matrices({"robot motion (re-measured)": robot["confusion"],
                                                    "the same synthetic profiles": profile_only["confusion"]},
                                                   list(classes)), out / "confusion.png")
            atomic_write(out / "legibility.json", json.dumps(result, indent=1))
            ProfileSet(observed, dataset.fs, {"class_name": np.array([classes[t] for t in true])}).save(
                out / "observed.npz")
        headline = ["accuracy_classes", *[f"accuracy_{p}" for p in reversed(scheme.names)]]
        atomic_write(layout.legibility_metrics(generator), json.dumps(
            {"robot": {k: robot[k] for k in headline},
             "profiles_without_robot": {k: profile_only[k] for k in headline},
             "speed_rel_rmse_max": float(errors.max())}, indent=1))
        run.log_metrics(numeric_metrics({k: result[k] for k in ("robot", "synthetic_profiles_without_robot",
                                                               "speed_rel_rmse", "wall_s")}))
        for file in ("legibility.json", "confusion.png"):
            run.log_artifact(final / file, "legibility")
    log.info("legibility: %s (%s)", ", ".join(f"{k[len('accuracy_'):]} {robot[k]:.1f} %" for k in headline), final)
    return result
