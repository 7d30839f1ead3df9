"""Stage `train`: one class's generator (`generator=...`), its synthetic set, tracked as one MLflow run.

Fits on the training part of the held-out split only (kinegen.evaluation.holdout): the held-out
subjects are what every later "test on real" uses.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import lightning as L
import numpy as np
import torch
from filelock import FileLock
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.data.batches import ClassDataModule, Schedule
from kinegen.data.prepare import class_profiles, config_hash, prepare_dataset
from kinegen.data.profiles import ProfileSet
from kinegen.classes import class_properties
from kinegen.errors import KinegenError, located
from kinegen.evaluation.holdout import holdout_split
from kinegen.kinematics import features
from kinegen.models.checkpointing import PhaseCheckpoint, load_checkpoint
from kinegen.models.generation import generate_profiles, sample_lengths
from kinegen.plots import profile_figure, save_figure
from kinegen.stages.common import apply_threads, atomic_folder, ensure_writable, sweep_parent
from kinegen.tracking.tracker import flatten

log = logging.getLogger(__name__)
FAMILIES = ("timegan", "baseline", "joint")
# Settings that change neither what a generator learns nor what it generates.
NOT_TRAINING = ("threads", "trainer", "force", "logger", "robot", "stage",
                "budget")  # budget: already resolved into the generator's own config
HOLDOUT_KEYS = ("holdout", "holdout_fraction", "holdout_min_subjects", "holdout_seed")


def generator_name(cfg: DictConfig) -> str:
    family = cfg.generator.get("family")
    if family not in FAMILIES:
        raise located(f"unknown generator family {family!r} (known: {', '.join(FAMILIES)})", field="generator.family")
    return str(cfg.generator.name)


def run_dir(cfg: DictConfig, name: str | None = None, generator: str | None = None) -> Path:
    """outputs/train/<profile>/<generator>/<class>/seed<seed>: the files one training run leaves."""
    name = name or cfg["class"].name
    return Path(cfg.paths.outputs) / "train" / cfg.profile_name / (generator or generator_name(cfg)) / name / \
        f"seed{cfg.seed}"


def training_config(cfg: DictConfig, with_seed: bool = True) -> dict:
    """The settings a training run depends on: its hash decides whether a finished run is reused."""
    resolved = OmegaConf.to_container(cfg, resolve=True)
    out = {k: v for k, v in resolved.items() if k not in NOT_TRAINING + ("evaluation",) and (with_seed or k != "seed")}
    out["holdout"] = {k: resolved["evaluation"][k] for k in HOLDOUT_KEYS}
    return out


def feature_summary(profiles: list[np.ndarray], fs: float) -> dict[str, float]:
    """Mean and sample std (ddof = 1) of MD, AD/MD and PA."""
    feats = [features(p, fs) for p in profiles if len(p)]
    return {f"{k}_{stat}": float(fn([f[k] for f in feats])) for k in ("MD", "AD/MD", "PA")
            for stat, fn in (("mean", np.mean), ("std", lambda v: np.std(v, ddof=1) if len(v) > 1 else 0.0))} \
        if feats else {}


def finished_summary(folder: Path, key: str) -> dict | None:
    """The summary of a finished run of the same config in `folder`, if there is one."""
    path = folder / "summary.json"
    if not (path.is_file() and (folder / "synthetic.npz").is_file()):
        return None
    try:
        summary = json.loads(path.read_text())
    except ValueError:
        return None
    return summary if summary.get("config_key") == key else None


def _fit_timegan(cfg: DictConfig, real: ProfileSet, run, out: Path, key: str, ckpt_path: Path, tracker) -> dict:
    """Lightning training of one TimeGAN (resumable from its crash-safety checkpoint), then generation."""
    state = load_checkpoint(ckpt_path, key)
    schedule = Schedule(**cfg.train)
    start = state["iteration"] if state else 0
    data = ClassDataModule(real.profiles, schedule, seed=cfg.seed, start=start)
    model = instantiate(cfg.model)
    if state:
        log.info("%s: resuming from the checkpoint at iteration %d (%s)", cfg["class"].name, start, ckpt_path)
        model.load_state_dict(state["model"])
        tracker.mark_killed(state.get("run_id"))
        run.set_tags({"kinegen.resumed_from_iteration": start, "kinegen.resumed_run": state.get("run_id")})
    checkpoint = PhaseCheckpoint(ckpt_path, key, schedule.checkpoint_every, start, state, run.run_id)
    trainer = instantiate(cfg.trainer, logger=run.lightning_logger(), default_root_dir=str(out), callbacks=[checkpoint])
    started = time.perf_counter()
    trainer.fit(model, datamodule=data)
    train_s = time.perf_counter() - started
    model.to("cpu")
    n = int(cfg.generation.n or len(real))
    lengths = sample_lengths(data.lengths, n, cfg.generation.lengths, np.random.default_rng(cfg.seed),
                             data.padded_length)
    started = time.perf_counter()
    synthetic = generate_profiles(model, data.scaler, lengths, data.padded_length, cfg.generation.threshold)
    generate_s = time.perf_counter() - started
    torch.save({"state_dict": model.state_dict(), "hparams": dict(model.hparams), "scaler": vars(data.scaler),
                "padded_length": int(data.padded_length), "real_lengths": data.lengths.tolist()}, out / "model.pt")
    return {"synthetic": synthetic, "train_s": train_s, "generate_s": generate_s,
            "padded_length": int(data.padded_length), "iterations": schedule.iterations(len(real))}


def _fit_baseline(cfg: DictConfig, real: ProfileSet, out: Path) -> dict:
    """A closed-form generator (kinegen.generators): fit, sample, state as JSON."""
    model = instantiate(cfg.generator.model)
    started = time.perf_counter()
    model.fit(real)
    train_s = time.perf_counter() - started
    n = int(cfg.generation.n or len(real))
    started = time.perf_counter()
    synthetic = model.sample(n, np.random.default_rng(cfg.seed))
    generate_s = time.perf_counter() - started
    (out / "model.json").write_text(json.dumps(model.state(), indent=1))
    return {"synthetic": synthetic, "train_s": train_s, "generate_s": generate_s,
            "padded_length": int(max(len(p) for p in synthetic)), "iterations": {}}


def joint_model_dir(cfg: DictConfig, generator: str | None = None) -> Path:
    """outputs/train/<profile>/<generator>/_model/seed<k>: the one model a joint generator fits for all classes."""
    return Path(cfg.paths.outputs) / "train" / cfg.profile_name / (generator or generator_name(cfg)) / "_model" / \
        f"seed{cfg.seed}"


def load_joint(folder: Path):
    """The joint model saved in folder (its class is recorded in fit.json)."""
    if not (folder / "fit.json").is_file():
        raise KinegenError(f"{folder}: no trained joint model here; train it first (python run.py generator=flow)")
    return get_class(json.loads((folder / "fit.json").read_text())["target"]).load(folder)


def _fit_joint(cfg: DictConfig, training_part: ProfileSet, real: ProfileSet) -> dict:
    """One model for every class (fitted once per config, under a lock, whichever class job comes first)."""
    folder = joint_model_dir(cfg)
    key = config_hash({k: v for k, v in training_config(cfg).items() if k != "class"})
    folder.parent.mkdir(parents=True, exist_ok=True)
    train_s = 0.0
    with FileLock(str(folder) + ".lock"):
        stamp = folder / "fit.json"
        if stamp.is_file() and json.loads(stamp.read_text()).get("key") == key:
            model = load_joint(folder)
            log.info("%s: reusing the joint model fitted on all classes (%s)", generator_name(cfg), folder)
        else:
            model = instantiate(cfg.generator.model, progress=bool(cfg.trainer.enable_progress_bar))
            started = time.perf_counter()
            model.fit(training_part, seed=int(cfg.seed))
            train_s = time.perf_counter() - started
            with atomic_folder(folder) as out:
                model.save(out)
                (out / "fit.json").write_text(json.dumps({"key": key, "train_s": train_s,
                                                         "target": cfg.generator.model._target_,
                                                         "n_train": len(training_part)}, indent=1))
            log.info("%s: fitted on %d profiles of every class in %.1f s -> %s", generator_name(cfg),
                     len(training_part), train_s, folder)
    weight, careful = class_properties(cfg["class"].name)
    n = int(cfg.generation.n or len(real))
    started = time.perf_counter()
    synthetic = model.sample(n, weight, careful, np.random.default_rng(cfg.seed))
    generate_s = time.perf_counter() - started
    return {"synthetic": synthetic, "train_s": train_s, "generate_s": generate_s,
            "padded_length": int(max(len(p) for p in synthetic)), "iterations": {}}


def train(cfg: DictConfig) -> dict:
    name, generator = cfg["class"].name, generator_name(cfg)
    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    dataset = prepare_dataset(cfg.data)
    holdout = holdout_split(cfg.data, cfg.evaluation, dataset)
    training_part = holdout.training_part(dataset)
    real = class_profiles(training_part, name, cfg.data.outliers, cfg.data.min_trials)
    tracker = instantiate(cfg.logger)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    tags = {"kinegen.class": name, "kinegen.seed": cfg.seed, "kinegen.profile": cfg.profile_name,
            "kinegen.stage": "train", "kinegen.generator": generator}
    run_name = f"{generator}-{name}-seed{cfg.seed}"
    ckpt_path = run_dir(cfg).with_name(f".seed{cfg.seed}.ckpt")
    key = config_hash(training_config(cfg))
    done = finished_summary(run_dir(cfg), key)
    if done and not cfg.force:
        log.info("%s %s seed %d: already trained with this config (%s); skipping it (force=true retrains)",
                 generator, name, cfg.seed, run_dir(cfg))
        with tracker.run(run_name, tags={**tags, "kinegen.skipped": "already trained"},
                         parent_run_id=sweep_parent()) as run:
            run.log_metrics({"train_s": done["train_s"], "n_synthetic": done["n_synthetic"]})
        return done
    with tracker.run(run_name, tags=tags, parent_run_id=sweep_parent()) as run:
        run.log_params(flatten(resolved))
        L.seed_everything(cfg.seed, workers=True, verbose=False)
        with atomic_folder(run_dir(cfg)) as out:
            family = cfg.generator.family
            if family == "timegan":
                fitted = _fit_timegan(cfg, real, run, out, key, ckpt_path, tracker)
            elif family == "joint":
                fitted = _fit_joint(cfg, class_profiles(training_part, None, cfg.data.outliers, 1), real)
            else:
                fitted = _fit_baseline(cfg, real, out)
            synthetic = fitted["synthetic"]
            kept = [p for p in synthetic if len(p) >= 2]
            summary = {"class": name, "generator": generator, "seed": int(cfg.seed), "config_key": key,
                       "family_key": config_hash(training_config(cfg, with_seed=False)),
                       "holdout": holdout.mode, "held_subjects": list(holdout.held_subjects),
                       "n_real": len(real), "n_synthetic": len(kept),
                       "n_empty": len(synthetic) - len(kept), "padded_length": fitted["padded_length"],
                       "iterations": fitted["iterations"], "train_s": fitted["train_s"],
                       "generate_ms_per_profile": 1000 * fitted["generate_s"] / max(1, len(synthetic)),
                       "real": feature_summary(real.profiles, real.fs),
                       "synthetic": feature_summary(kept, real.fs)}
            ProfileSet(kept, real.fs, {"class_name": np.array([name] * len(kept)),
                                       "seed": np.full(len(kept), int(cfg.seed))},
                       {"class": name, "seed": int(cfg.seed), "profile": cfg.profile_name, "generator": generator,
                        "n_empty": summary["n_empty"]}).save(out / "synthetic.npz")
            save_figure(profile_figure(real.profiles, kept, real.fs, f"{generator} {name}"), out / "profiles.png")
            (out / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
            (out / "summary.json").write_text(json.dumps(summary, indent=1))
        final = run_dir(cfg)
        ckpt_path.unlink(missing_ok=True)
        run.log_metrics({"train_s": summary["train_s"], "n_synthetic": len(kept), "n_empty": summary["n_empty"],
                         **{f"real.{k}".replace("/", "_"): v for k, v in summary["real"].items()},
                         **{f"synthetic.{k}".replace("/", "_"): v for k, v in summary["synthetic"].items()}})
        for fname in ("synthetic.npz", "profiles.png", "config.yaml", "summary.json"):
            run.log_artifact(final / fname)
    log.info("%s %s: %d synthetic profiles -> %s (%.1f s training)", generator, name, len(kept), final,
             summary["train_s"])
    return summary
