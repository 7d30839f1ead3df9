"""Stage `train`: a generator (`generator=...`) for one class (`class=...`) or every class of the
scheme, its synthetic set per class, each class tracked as one MLflow run.

The generator's contract (kinegen.generators.base) says its scope: a per-class generator is fitted
on the class's trials in the class's own run; a joint one is fitted once on every class (under a
lock, by whichever class job comes first) and sampled for each class. Fits use the training part
of the held-out split only (kinegen.data.split): the held-out subjects are what every later
"test on real" uses.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import lightning as L
import numpy as np
from filelock import FileLock
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.data.prepare import class_profiles, config_hash
from kinegen.data.profiles import ProfileSet
from kinegen.data.split import Parts, load_parts
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition, FitContext, Generator, build_generator, check_class_attributes
from kinegen.kinematics import features
from kinegen.layout import Layout
from kinegen.plots import profile_figure, save_figure
from kinegen.stages.common import apply_threads, atomic_folder, ensure_writable, sweep_parent
from kinegen.tracking.tracker import flatten

log = logging.getLogger(__name__)
# Settings that change neither what a generator learns nor what it generates (`threads` does: it
# enters the key as the effective thread count, see compute()).
NOT_TRAINING = ("threads", "trainer", "force", "logger", "robot", "stage", "sample", "benchmark",
                "budget", "ablation", "generalise")  # budget: already resolved into the generator's own config
# Config groups of other stages that a training run neither depends on nor logs as parameters
# (the ablation's rows are free text, and MLflow refuses some characters in parameter names).
NOT_LOGGED = ("ablation", "generalise")
OTHER_STAGES_OUTPUTS = ("benchmark", "ablation", "generalise")  # paths.* where later stages write, not training
HOLDOUT_KEYS = ("holdout", "holdout_fraction", "holdout_min_subjects", "holdout_seed")


def generator_class(cfg: DictConfig) -> type[Generator]:
    """The generator class a config names (its contract: scope, conditions)."""
    cls = get_class(cfg.generator.model._target_)
    if not (isinstance(cls, type) and issubclass(cls, Generator)):
        raise KinegenError(f"field 'generator.model._target_': {cfg.generator.model._target_} does not implement "
                           "kinegen.generators.base.Generator")
    check_class_attributes(cls)
    return cls


def compute(cfg: DictConfig) -> dict:
    """The machine side of a result: torch's thread count (its CPU kernels may sum in another order
    on another count; the fused RNN kernels do not) and the fused kernels' build signature."""
    import torch

    from kinegen.nn.fused_rnn import build_signature

    return {"threads": int(cfg.threads) if cfg.get("threads") else torch.get_num_threads(), **build_signature()}


def training_config(cfg: DictConfig, with_seed: bool = True) -> dict:
    """The settings a training run depends on: its hash decides whether a finished run is reused.
    Same key, same machine: the same bytes (tests/test_determinism.py)."""
    resolved = OmegaConf.to_container(cfg, resolve=True)
    out = {k: v for k, v in resolved.items() if k not in NOT_TRAINING + ("evaluation",) and (with_seed or k != "seed")}
    out["holdout"] = {k: resolved["evaluation"][k] for k in HOLDOUT_KEYS}
    out["paths"] = {k: v for k, v in out.get("paths", {}).items() if k not in OTHER_STAGES_OUTPUTS}
    out["compute"] = compute(cfg)
    out["generator"] = {**out["generator"], "model": {k: v for k, v in out["generator"]["model"].items()
                                                      if k != "trainer"}}  # Lightning's display settings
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


def _fit_joint(cfg: DictConfig, layout: Layout, parts: Parts) -> tuple[Generator, float]:
    """The one model of a joint generator, fitted on every class once per config (under a lock)."""
    cls, name = generator_class(cfg), str(cfg.generator.name)
    folder = layout.joint_dir(name)
    key = config_hash({k: v for k, v in training_config(cfg).items() if k != "class"})
    folder.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(str(folder) + ".lock"):
        stamp = folder / "fit.json"
        if stamp.is_file() and json.loads(stamp.read_text()).get("key") == key:
            log.info("%s: reusing the joint model fitted on all classes (%s)", name, folder)
            return cls.load(folder), 0.0
        data = class_profiles(parts.training, None, cfg.data.outliers, 1)
        model = build_generator(cfg.generator.model)
        started = time.perf_counter()
        model.fit(data, parts.scheme, seed=int(cfg.seed), context=FitContext(progress=bool(cfg.trainer.enable_progress_bar)))
        train_s = time.perf_counter() - started
        with atomic_folder(folder) as out:
            model.save(out)
            (out / "fit.json").write_text(json.dumps({"key": key, "train_s": train_s, "target": cfg.generator.model._target_,
                                                     "n_train": len(data)}, indent=1))
        log.info("%s: fitted on %d profiles of every class in %.1f s -> %s", name, len(data), train_s, folder)
        return model, train_s


def train(cfg: DictConfig) -> dict:
    """Every class asked for (one, or all of the scheme), one after another; the last summary."""
    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    parts = load_parts(cfg.data, cfg.evaluation)
    summaries = [train_class(cfg, parts, name) for name in parts.scheme.chosen(cfg.get("class"))]
    return summaries[-1] if len(summaries) == 1 else {"classes": summaries}


def train_class(cfg: DictConfig, parts: Parts, name: str) -> dict:
    layout, generator, cls = Layout.of(cfg), str(cfg.generator.name), generator_class(cfg)
    real = class_profiles(parts.training, name, cfg.data.outliers, cfg.data.min_trials)
    tracker = instantiate(cfg.logger)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    tags = {"kinegen.class": name, "kinegen.seed": cfg.seed, "kinegen.profile": cfg.profile_name,
            "kinegen.stage": "train", "kinegen.generator": generator}
    run_name = f"{generator}-{name}-seed{cfg.seed}"
    folder, ckpt_path = layout.train_dir(generator, name), layout.checkpoint(generator, name)
    key = config_hash({**training_config(cfg), "class": name})
    done = finished_summary(folder, key)
    if done and not cfg.force:
        log.info("%s %s seed %d: already trained with this config (%s); skipping it (force=true retrains)",
                 generator, name, cfg.seed, folder)
        with tracker.run(run_name, tags={**tags, "kinegen.skipped": "already trained"},
                         parent_run_id=sweep_parent()) as run:
            run.log_metrics({"train_s": done["train_s"], "n_synthetic": done["n_synthetic"]})
        return done
    with tracker.run(run_name, tags=tags, parent_run_id=sweep_parent()) as run:
        run.log_params(flatten({k: v for k, v in resolved.items() if k not in NOT_LOGGED}))
        L.seed_everything(cfg.seed, workers=True, verbose=False)
        with atomic_folder(folder) as out:
            if cls.scope == "joint":
                model, train_s = _fit_joint(cfg, layout, parts)
            else:
                def resumed(state: dict) -> None:
                    log.info("%s: resuming from the checkpoint at iteration %d (%s)", name, state["iteration"], ckpt_path)
                    tracker.mark_killed(state.get("run_id"))
                    run.set_tags({"kinegen.resumed_from_iteration": state["iteration"],
                                  "kinegen.resumed_run": state.get("run_id")})

                context = FitContext(progress=bool(cfg.trainer.enable_progress_bar), logger=run.lightning_logger(),
                                     checkpoint=ckpt_path, key=key, run_id=run.run_id, on_resume=resumed)
                model = build_generator(cfg.generator.model)
                started = time.perf_counter()
                model.fit(real, parts.scheme, seed=int(cfg.seed), context=context)
                train_s = time.perf_counter() - started
                model.save(out)
            n = int(cfg.generation.n or len(real))
            started = time.perf_counter()
            synthetic = model.sample(n, Condition.of_class(parts.scheme, name), np.random.default_rng(cfg.seed))
            generate_s = time.perf_counter() - started
            info = getattr(model, "fit_info", {}) or {}
            kept = [p for p in synthetic if len(p) >= 2]
            summary = {"class": name, "generator": generator, "seed": int(cfg.seed), "config_key": key,
                       "family_key": config_hash({**training_config(cfg, with_seed=False), "class": name}),
                       "target": cfg.generator.model._target_, "scope": cls.scope, "conditions": cls.conditions,
                       **parts.provenance(), "compute": compute(cfg),
                       "n_real": len(real), "n_synthetic": len(kept),
                       "n_empty": len(synthetic) - len(kept),
                       "padded_length": int(info.get("padded_length", max(len(p) for p in synthetic))),
                       "iterations": info.get("iterations", {}), "train_s": float(info.get("train_s", train_s)),
                       "generate_ms_per_profile": 1000 * generate_s / max(1, len(synthetic)),
                       "chosen": model.chosen,  # what the fit chose for its auto settings
                       "real": feature_summary(real.profiles, real.fs),
                       "synthetic": feature_summary(kept, real.fs)}
            ProfileSet(kept, real.fs, {"class_name": np.array([name] * len(kept)),
                                       "seed": np.full(len(kept), int(cfg.seed))},
                       {"class": name, "seed": int(cfg.seed), "profile": cfg.profile_name, "generator": generator,
                        "speed_unit": real.speed_unit,
                        "n_empty": summary["n_empty"]}).save(out / "synthetic.npz")
            save_figure(profile_figure(real.profiles, kept, real.fs, f"{generator} {name}",
                                                   unit=real.speed_unit), out / "profiles.png")
            (out / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
            (out / "summary.json").write_text(json.dumps(summary, indent=1))
        ckpt_path.unlink(missing_ok=True)
        run.log_metrics({"train_s": summary["train_s"], "n_synthetic": len(kept), "n_empty": summary["n_empty"],
                         **{f"real.{k}".replace("/", "_"): v for k, v in summary["real"].items()},
                         **{f"synthetic.{k}".replace("/", "_"): v for k, v in summary["synthetic"].items()}})
        for fname in ("synthetic.npz", "profiles.png", "config.yaml", "summary.json"):
            run.log_artifact(folder / fname)
    log.info("%s %s: %d synthetic profiles -> %s (%.1f s training)", generator, name, len(kept), folder,
             summary["train_s"])
    return summary
