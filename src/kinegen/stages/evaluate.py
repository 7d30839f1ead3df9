"""Stage `evaluate`: the study's analyses on the latest synthetic set of each class, one report.

Reads outputs/train/<profile>/<class>/seed<seed>/synthetic.npz for the four classes and writes
outputs/report/ (report.html, report.md, metrics.json, figures) atomically, logged to MLflow.
"""

from __future__ import annotations

import json
import logging
import shutil
import time
from pathlib import Path

import lightning as L
import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.classes import CLASS_NAMES
from kinegen.data.prepare import class_profiles, prepare_dataset
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.evaluation import distribution, figures
from kinegen.evaluation.discrimination import discriminating_power
from kinegen.evaluation.features import compare_features, feature_arrays
from kinegen.evaluation.protocol import build_pool
from kinegen.evaluation.report import write_report
from kinegen.evaluation.scores import timegan_scores
from kinegen.evaluation.seeds import load_and_combine
from kinegen.models.allocator import retain_freed_memory
from kinegen.plots import save_figure
from kinegen.stages.common import apply_threads, atomic_folder, atomic_write, ensure_writable, sweep_parent
from kinegen.stages.train import run_dir
from kinegen.tracking.tracker import flatten

log = logging.getLogger(__name__)


def load_synthetic(cfg: DictConfig) -> dict[str, ProfileSet]:
    out = {}
    for name in CLASS_NAMES:
        path = run_dir(cfg, name) / "synthetic.npz"
        if not path.is_file():
            raise KinegenError(f"{path}: no synthetic set for class {name}; train it first "
                               f"(python run.py -m class={','.join(CLASS_NAMES)} profile={cfg.profile_name})")
        out[name] = ProfileSet.load(path)
        if len(out[name]) < 2 * cfg.evaluation.classifier.folds:
            raise KinegenError(f"{path}: only {len(out[name])} usable synthetic profiles for class {name}, "
                               f"too few for {cfg.evaluation.classifier.folds}-fold cross-validation")
    return out


def _plain(value):
    """numpy values in the metrics -> JSON."""
    return value.tolist() if isinstance(value, np.ndarray) else float(value)


def numeric_metrics(node, prefix: str = "") -> dict[str, float]:
    """Scalar leaves of the metrics for MLflow: [mean, std] pairs as .mean/.std, matrices by index."""
    out: dict[str, float] = {}
    safe = lambda k: str(k).replace("/", "_").replace(",", "").replace(" ", "_")
    if isinstance(node, dict):
        for k, v in node.items():
            out.update(numeric_metrics(v, f"{prefix}{safe(k)}."))
    elif isinstance(node, (list, tuple)):
        if len(node) == 2 and all(isinstance(v, (int, float)) for v in node):
            out.update({f"{prefix}mean": float(node[0]), f"{prefix}std": float(node[1])})
        elif len(node) <= 16:
            for i, v in enumerate(node):
                out.update(numeric_metrics(v, f"{prefix}{i}."))
    elif isinstance(node, (int, float, np.integer, np.floating)) and np.isfinite(node):
        out[prefix.rstrip(".")[:250]] = float(node)
    return out


def write_dvc_summaries(metrics: dict, outputs: Path) -> None:
    """outputs/metrics.json (for `dvc metrics show`) and outputs/plots/accuracy.csv (`dvc plots show`)."""
    def scalars(node):  # DVC shows scalar leaves only: [mean, std] -> {"mean", "std"}
        if isinstance(node, dict):
            return {k: scalars(v) for k, v in node.items()}
        if isinstance(node, list) and len(node) == 2:
            return {"mean": node[0], "std": node[1]}
        return node

    summary = {"wall_s": metrics["wall_s"], "four_class": {k: metrics["discrimination"]["four_class"][k]
                                                          for k in ("TSTR_test_acc", "TRTR_acc")},
               "tables": metrics["discrimination"]["tables"], "scores": metrics["scores"]}
    atomic_write(outputs / "metrics.json", json.dumps(scalars(summary), indent=1))
    rows = ["task,scheme,validation,test"]
    for task, row in metrics["discrimination"]["tables"].items():
        for scheme in ("TSTR", "TRTS"):
            rows.append(f"\"{task}\",{scheme},{row[scheme]['val'][0]:.2f},{row[scheme]['test'][0]:.2f}")
        rows.append(f"\"{task}\",TRTR,{row['TRTR'][0]:.2f},{row['TRTR'][0]:.2f}")
    atomic_write(outputs / "plots" / "accuracy.csv", "\n".join(rows) + "\n")


def collect_robot_results(outputs: Path, report: Path, figure_file: dict[str, str]) -> dict:
    """Replay summaries, keyframes and the legibility result, where the robot stages have run."""
    robot: dict = {}
    for name in CLASS_NAMES:
        folder = outputs / "replay" / name
        if not (folder / "summary.json").is_file():
            continue
        robot.setdefault("replay", {})[name] = json.loads((folder / "summary.json").read_text())
        for file, title in (("keyframes.png", f"Robot replay {name}, synthetic profile: keyframes"),
                            ("speed.png", f"Robot replay {name}: target vs re-measured hand speed")):
            if (folder / file).is_file():
                shutil.copy2(folder / file, report / f"replay_{name}_{file}")
                figure_file[title] = f"replay_{name}_{file}"
        if (folder / "replay.mp4").is_file():
            robot["replay"][name]["video"] = str((folder / "replay.mp4").resolve())
    legibility = outputs / "legibility" / "legibility.json"
    if legibility.is_file():
        robot["legibility"] = {k: v for k, v in json.loads(legibility.read_text()).items() if k != "trials"}
        if (legibility.parent / "confusion.png").is_file():
            shutil.copy2(legibility.parent / "confusion.png", report / "legibility_confusion.png")
            figure_file["Legibility: 4-class confusion of the observer trained on real data (%)"] = \
                "legibility_confusion.png"
    return robot


def evaluate(cfg: DictConfig) -> dict:
    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    retain_freed_memory()  # the classifier banks re-allocate large buffers every step
    L.seed_everything(cfg.seed, verbose=False)  # classifier and post-hoc network initialisation
    ev = cfg.evaluation
    dataset = prepare_dataset(cfg.data)
    real = {n: class_profiles(dataset, n, cfg.data.outliers, 1) for n in CLASS_NAMES}
    synthetic = load_synthetic(cfg)
    fs = dataset.fs
    tracker = instantiate(cfg.logger)
    tags = {"kinegen.stage": "evaluate", "kinegen.profile": cfg.profile_name, "kinegen.seed": cfg.seed}
    started = time.perf_counter()
    with tracker.run(f"evaluate-{cfg.profile_name}-seed{cfg.seed}", tags=tags, parent_run_id=sweep_parent()) as run:
        run.log_params(flatten({"evaluation": OmegaConf.to_container(ev, resolve=True),
                                "profile_name": cfg.profile_name, "seed": cfg.seed}))
        final = Path(cfg.paths.outputs) / "report"
        with atomic_folder(final) as out:
            real_p = {n: real[n].profiles for n in CLASS_NAMES}
            synth_p = {n: synthetic[n].profiles for n in CLASS_NAMES}
            figs = {}

            def figure(title: str, file: str, fig) -> None:
                save_figure(fig, out / file)
                figs[title] = file

            log.info("A. data distribution: PCA and t-SNE")
            figure("Mean ± std velocity profile per class, real vs synthetic (paper Figure 2)", "mean_profiles.png",
                   figures.mean_profiles(real_p, synth_p, fs))
            per_class, joint_all = {}, {}
            for n in CLASS_NAMES:
                r, s = distribution.flatten_pair(real_p[n], synth_p[n])
                per_class[n] = {"PCA (fit on real)": distribution.pca_pair(r, s),
                                "t-SNE (joint)": distribution.tsne_joint(r, s, cfg.seed, ev.tsne.perplexity),
                                "t-SNE (fit on real, synthetic transformed)":
                                    distribution.tsne_transform(r, s, cfg.seed, ev.tsne.perplexity)}
            figure("PCA and t-SNE per class", "embeddings.png", figures.embeddings(per_class))
            r_all, s_all = distribution.flatten_pair(sum(real_p.values(), []), sum(synth_p.values(), []))
            emb_r, emb_s = distribution.tsne_joint(r_all, s_all, cfg.seed, ev.tsne.perplexity)
            offsets = np.cumsum([0] + [len(real_p[n]) for n in CLASS_NAMES])
            soffsets = np.cumsum([0] + [len(synth_p[n]) for n in CLASS_NAMES])
            for i, n in enumerate(CLASS_NAMES):
                joint_all[n] = (emb_r[offsets[i]:offsets[i + 1]], emb_s[soffsets[i]:soffsets[i + 1]])
            figure("t-SNE of all four classes, real and synthetic (paper colours)", "tsne_all.png",
                   figures.all_classes_tsne(joint_all))

            log.info("B. discriminating power: TSTR / TRTS / TRTR")
            pool = build_pool(ProfileSet([p for n in CLASS_NAMES for p in real_p[n]], fs,
                                         {"class_name": np.array([n for n in CLASS_NAMES for _ in real_p[n]])}),
                              synthetic)
            disc = discriminating_power(pool, ev.classifier, cfg.seed, cfg.trainer.enable_progress_bar)
            fc = disc["four_class"]
            figure("4-class confusion matrices (rows: true class, %)", "confusion.png",
                   figures.confusion_matrices({"TSTR (test on real)": fc["TSTR_confusion"],
                                               "TRTR (5-fold CV on real)": fc["TRTR_confusion"]}, fc["labels"]))

            log.info("C. feature preservation")
            feats = compare_features(real_p, synth_p, fs)
            figure("Feature histograms: MD, AD/MD, PA (paper Figure 4)", "features.png",
                   figures.feature_histograms({n: feature_arrays(real_p[n], fs) for n in CLASS_NAMES},
                                              {n: feature_arrays(synth_p[n], fs) for n in CLASS_NAMES}))

            log.info("D. TimeGAN scores")
            scores = timegan_scores(real_p, synth_p, ev.scores, cfg.seed, cfg.trainer.enable_progress_bar)
            robot = collect_robot_results(Path(cfg.paths.outputs), out, figure_file=figs)
            metrics = {"profile": cfg.profile_name, "seed": int(cfg.seed), "data": cfg.data.name,
                       "n_real": int(sum(len(v) for v in real_p.values())),
                       "n_synthetic": int(sum(len(v) for v in synth_p.values())),
                       "discrimination": disc, "features": feats, "scores": scores,
                       "wall_s": time.perf_counter() - started}
            if robot:
                metrics["robot"] = robot
            seed_file = Path(cfg.paths.outputs) / "evaluations" / cfg.profile_name / f"seed{cfg.seed}.json"
            atomic_write(seed_file, json.dumps({k: metrics[k] for k in ("profile", "seed", "discrimination",
                                                                       "scores")}, default=_plain))
            combined = load_and_combine(Path(cfg.paths.outputs), cfg.profile_name)
            if combined:
                metrics["over_seeds"] = combined
            write_report(metrics, figs, out)
        write_dvc_summaries(metrics, Path(cfg.paths.outputs))
        run.log_metrics(numeric_metrics({k: metrics[k] for k in ("discrimination", "features", "scores", "wall_s")}))
        for file in ["report.html", "report.md", "metrics.json", *figs.values()]:
            run.log_artifact(final / file, "report")
    log.info("report: %s (%.0f s)", final / "report.html", metrics["wall_s"])
    return metrics
