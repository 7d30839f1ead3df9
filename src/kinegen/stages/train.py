"""Stage `train`: one class's TimeGAN, its synthetic set, tracked as one MLflow run."""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import lightning as L
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.data.batches import ClassDataModule, Schedule
from kinegen.data.prepare import class_profiles, config_hash, prepare_dataset
from kinegen.data.profiles import ProfileSet
from kinegen.kinematics import features
from kinegen.models.checkpointing import PhaseCheckpoint, load_checkpoint
from kinegen.models.generation import generate_profiles, sample_lengths
from kinegen.plots import profile_figure, save_figure
from kinegen.stages.common import apply_threads, atomic_folder, ensure_writable, sweep_parent
from kinegen.tracking.tracker import flatten

log = logging.getLogger(__name__)


def run_dir(cfg: DictConfig, name: str | None = None) -> Path:
    """outputs/train/<profile>/<class>/seed<seed>: the files one training run leaves."""
    name = name or cfg["class"].name
    return Path(cfg.paths.outputs) / "train" / cfg.profile_name / name / f"seed{cfg.seed}"


def feature_summary(profiles: list[np.ndarray], fs: float) -> dict[str, float]:
    feats = [features(p, fs) for p in profiles if len(p)]
    return {f"{k}_{stat}": float(fn([f[k] for f in feats])) for k in ("MD", "AD/MD", "PA")
            for stat, fn in (("mean", np.mean), ("std", np.std))} if feats else {}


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


def train(cfg: DictConfig) -> dict:
    name = cfg["class"].name
    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    dataset = prepare_dataset(cfg.data)
    real = class_profiles(dataset, name, cfg.data.outliers, cfg.data.min_trials)
    tracker = instantiate(cfg.logger)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    tags = {"kinegen.class": name, "kinegen.seed": cfg.seed, "kinegen.profile": cfg.profile_name,
            "kinegen.stage": "train"}
    ckpt_path = run_dir(cfg).with_name(f".seed{cfg.seed}.ckpt")
    key = config_hash({k: v for k, v in resolved.items() if k not in ("threads", "trainer", "force")})
    done = finished_summary(run_dir(cfg), key)
    if done and not cfg.force:
        log.info("%s seed %d: already trained with this config (%s); skipping it (force=true retrains)",
                 name, cfg.seed, run_dir(cfg))
        with tracker.run(f"{name}-seed{cfg.seed}", tags={**tags, "kinegen.skipped": "already trained"},
                         parent_run_id=sweep_parent()) as run:
            run.log_metrics({"train_s": done["train_s"], "n_synthetic": done["n_synthetic"]})
        return done
    state = load_checkpoint(ckpt_path, key)
    with tracker.run(f"{name}-seed{cfg.seed}", tags=tags, parent_run_id=sweep_parent()) as run:
        run.log_params(flatten(resolved))
        L.seed_everything(cfg.seed, workers=True, verbose=False)
        schedule = Schedule(**cfg.train)
        start = state["iteration"] if state else 0
        data = ClassDataModule(real.profiles, schedule, seed=cfg.seed, start=start)
        model = instantiate(cfg.model)
        if state:
            log.info("%s: resuming from the checkpoint at iteration %d (%s)", name, start, ckpt_path)
            model.load_state_dict(state["model"])
            tracker.mark_killed(state.get("run_id"))
            run.set_tags({"kinegen.resumed_from_iteration": start, "kinegen.resumed_run": state.get("run_id")})
        checkpoint = PhaseCheckpoint(ckpt_path, key, schedule.checkpoint_every, start, state, run.run_id)
        with atomic_folder(run_dir(cfg)) as out:
            trainer = instantiate(cfg.trainer, logger=run.lightning_logger(), default_root_dir=str(out),
                                  callbacks=[checkpoint])
            started = time.perf_counter()
            trainer.fit(model, datamodule=data)
            train_s = time.perf_counter() - started
            model.to("cpu")
            n = int(cfg.generation.n or len(real))
            rng = np.random.default_rng(cfg.seed)
            lengths = sample_lengths(data.lengths, n, cfg.generation.lengths, rng, data.padded_length)
            started = time.perf_counter()
            synthetic = generate_profiles(model, data.scaler, lengths, data.padded_length, cfg.generation.threshold)
            generate_s = time.perf_counter() - started
            kept = [p for p in synthetic if len(p) >= 2]
            summary = {"class": name, "seed": int(cfg.seed), "config_key": key, "n_real": len(real), "n_synthetic": len(kept),
                       "n_empty": len(synthetic) - len(kept), "padded_length": int(data.padded_length),
                       "iterations": schedule.iterations(len(real)), "train_s": train_s,
                       "generate_ms_per_profile": 1000 * generate_s / max(1, n),
                       "real": feature_summary(real.profiles, real.fs),
                       "synthetic": feature_summary(kept, real.fs)}
            ProfileSet(kept, real.fs, {"class_name": np.array([name] * len(kept)),
                                       "seed": np.full(len(kept), int(cfg.seed))},
                       {"class": name, "seed": int(cfg.seed), "profile": cfg.profile_name,
                        "n_empty": summary["n_empty"]}).save(out / "synthetic.npz")
            torch.save({"state_dict": model.state_dict(), "hparams": dict(model.hparams),
                        "scaler": vars(data.scaler), "padded_length": int(data.padded_length),
                        "real_lengths": data.lengths.tolist()}, out / "model.pt")
            save_figure(profile_figure(real.profiles, kept, real.fs, name), out / "profiles.png")
            (out / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
            (out / "summary.json").write_text(json.dumps(summary, indent=1))
        final = run_dir(cfg)
        ckpt_path.unlink(missing_ok=True)
        run.log_metrics({"train_s": train_s, "n_synthetic": len(kept), "n_empty": summary["n_empty"],
                         **{f"real.{k}".replace("/", "_"): v for k, v in summary["real"].items()},
                         **{f"synthetic.{k}".replace("/", "_"): v for k, v in summary["synthetic"].items()}})
        for fname in ("synthetic.npz", "profiles.png", "config.yaml", "summary.json"):
            run.log_artifact(final / fname)
    log.info("%s: %d synthetic profiles -> %s (%.1f s training)", name, len(kept), final, train_s)
    return summary
