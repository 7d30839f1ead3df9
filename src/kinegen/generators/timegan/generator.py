"""The paper's TimeGAN behind the generator contract: one model per class, trained by Lightning.

Fit: the class's profiles zero-padded to the longest and min-max scaled (ClassDataModule), the
three phases of the reference (embedding, supervised, joint) as one Lightning epoch of phase
batches, crash-safety checkpoints every `schedule.checkpoint_every` iterations, resumed when the
context names a checkpoint of the same configuration. Sample: lengths copied from the real set
(reference) or drawn from its smoothed length distribution (masked models only), then each
profile restored to its own length by the paper's threshold.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

from kinegen.config_checks import require
from kinegen.data.batches import ClassDataModule, Schedule
from kinegen.data.preprocessing import MinMaxScaler
from kinegen.data.profiles import ProfileSet
from kinegen.generators.base import Condition, FitContext, Generator, load_scheme, save_scheme
from kinegen.generators.timegan.checkpointing import PhaseCheckpoint, load_checkpoint
from kinegen.generators.timegan.module import TimeGAN
from kinegen.generators.timegan.sampling import generate_profiles, sample_lengths
from kinegen.nn.lightning_bar import LightningBar
from kinegen.scheme import Scheme


def _plain(node: Any) -> dict:
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node or {})


class TimeGANGenerator(Generator):
    scope = "class"
    conditions = "class"

    def __init__(self, network: Mapping, schedule: Mapping, trainer: Mapping | None = None, lengths: str = "copy",
                 threshold: float = 0.005) -> None:
        self.network, self.schedule = _plain(network), _plain(schedule)
        self.trainer = _plain(trainer) or {"_target_": "lightning.Trainer", "max_epochs": 1, "logger": False,
                                           "enable_checkpointing": False, "enable_progress_bar": False}
        self.lengths, self.threshold = lengths, float(threshold)
        sample_lengths(np.array([2]), 0, lengths, np.random.default_rng(0), 2)  # a bad setting fails here, not after training
        net = self.network
        require(self.threshold >= 0, "generation.threshold", threshold, "a number >= 0")
        require(isinstance(net.get("hidden_size"), int) and net["hidden_size"] >= 1, "model.hidden_size",
                net.get("hidden_size"), "an integer >= 1")
        require(isinstance(net.get("num_layers"), int) and net["num_layers"] >= 2, "model.num_layers",
                net.get("num_layers"), "an integer >= 2 (the supervisor has one layer fewer)")
        require(net.get("cell") in ("gru", "lstm"), "model.cell", net.get("cell"), "gru | lstm")
        require(net.get("rnn_impl") in ("auto", "fused", "stock"), "model.rnn_impl", net.get("rnn_impl"),
                "auto | fused | stock")
        self.model: TimeGAN | None = None
        self.scaler: MinMaxScaler | None = None
        self.padded_length, self.real_lengths = 0, np.zeros(0, dtype=np.int64)
        self.fit_info: dict = {}

    def fit(self, data: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "TimeGANGenerator":
        context = context or FitContext()
        self._fitted_on(data, scheme)
        state = load_checkpoint(context.checkpoint, context.key) if context.checkpoint else None
        schedule = Schedule(**self.schedule)
        start = state["iteration"] if state else 0
        module = ClassDataModule(data.profiles, schedule, seed=seed, start=start)
        self.model = instantiate(self.network)
        if state:
            self.model.load_state_dict(state["model"])
            context.on_resume(state)
        callbacks = ([PhaseCheckpoint(context.checkpoint, context.key, schedule.checkpoint_every, start, state,
                                      context.run_id)] if context.checkpoint else [])
        if self.trainer.get("enable_progress_bar", True):
            callbacks.append(LightningBar())
        kwargs = {"logger": context.logger if context.logger is not None else False, "callbacks": callbacks}
        if context.checkpoint:
            kwargs["default_root_dir"] = str(context.checkpoint.parent)
        trainer = instantiate(self.trainer, **kwargs)
        started = time.perf_counter()
        trainer.fit(self.model, datamodule=module)
        self.model.to("cpu")
        self.scaler, self.padded_length, self.real_lengths = module.scaler, int(module.padded_length), module.lengths
        self.fit_info = {"train_s": time.perf_counter() - started, "padded_length": self.padded_length,
                         "iterations": schedule.iterations(len(data)), "resumed_from_iteration": start}
        return self

    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        self.check_condition(condition)
        lengths = sample_lengths(self.real_lengths, int(n), self.lengths, rng, self.padded_length)
        return generate_profiles(self.model, self.scaler, lengths, self.padded_length, self.threshold)

    def save(self, folder: Path) -> None:
        torch.save({"state_dict": self.model.state_dict(), "hparams": dict(self.model.hparams),
                    "scaler": vars(self.scaler), "padded_length": int(self.padded_length),
                    "real_lengths": self.real_lengths.tolist(),
                    "settings": {"network": self.network, "schedule": self.schedule, "trainer": self.trainer,
                                 "lengths": self.lengths, "threshold": self.threshold},
                    **save_scheme(self)}, Path(folder) / "model.pt")

    @classmethod
    def load(cls, folder: Path) -> "TimeGANGenerator":
        saved = torch.load(Path(folder) / "model.pt", map_location="cpu", weights_only=False)
        gen = cls(**saved["settings"])
        load_scheme(gen, saved)
        gen.model = TimeGAN(**saved["hparams"])
        gen.model.load_state_dict(saved["state_dict"])
        gen.model.eval()
        gen.scaler = MinMaxScaler(**saved["scaler"])
        gen.padded_length, gen.real_lengths = int(saved["padded_length"]), np.asarray(saved["real_lengths"])
        return gen
