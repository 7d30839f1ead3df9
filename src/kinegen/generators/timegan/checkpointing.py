"""Crash-safe training: periodic checkpoints of everything a run needs to continue.

Saved every `train.checkpoint_every` iterations (atomically, so a kill during a save leaves the
previous one): model and optimiser states, the global iteration, and the torch / numpy / Python
RNG states. A re-run of the same command with the same config resumes there; the batch plan is
replayed deterministically from its seed. A resumed run is NOT bit-exact with an uninterrupted
one: its first step after the restore differs by about 1e-9 relative (measured; the optimiser's
restored state is not the in-memory one to the last bit), and a GAN amplifies that, so it gives
a set of the same quality, not the same bytes (tests/test_resume.py checks exactly that).
"""

from __future__ import annotations

import os
import random
from pathlib import Path

import lightning as L
import numpy as np
import torch


def load_checkpoint(path: Path, key: str) -> dict | None:
    """The checkpoint at path if it was written by a run of the same configuration."""
    if not path.is_file():
        return None
    state = torch.load(path, map_location="cpu", weights_only=False)
    return state if state.get("config_hash") == key else None


def restore_rng(state: dict) -> None:
    torch.set_rng_state(state["torch_rng"])
    np.random.set_state(state["numpy_rng"])
    random.setstate(state["python_rng"])


class PhaseCheckpoint(L.Callback):
    """Writes the checkpoint every `every` iterations; restores optimisers when resuming."""

    def __init__(self, path: Path, key: str, every: int, start: int = 0, state: dict | None = None,
                 run_id: str | None = None) -> None:
        self.path, self.key, self.every, self.start, self.state, self.run_id = path, key, every, start, state, run_id

    def on_train_start(self, trainer: L.Trainer, module: L.LightningModule) -> None:
        if self.state is not None:
            for opt, saved in zip(trainer.optimizers, self.state["optimizers"]):
                opt.load_state_dict(saved)

    def on_train_batch_start(self, trainer: L.Trainer, module: L.LightningModule, batch, batch_idx: int) -> None:
        # Restored here, after the data loader drew its own seed, so the resumed run continues
        # from exactly the random state the saving run had after that iteration.
        if self.state is not None and batch_idx == 0:
            restore_rng(self.state)

    def on_train_batch_end(self, trainer: L.Trainer, module: L.LightningModule, outputs, batch, batch_idx: int) -> None:
        done = self.start + batch_idx + 1
        if self.every and done % self.every == 0:
            self.save(trainer, module, done)

    def save(self, trainer: L.Trainer, module: L.LightningModule, iteration: int) -> None:
        state = {"config_hash": self.key, "iteration": iteration, "model": module.state_dict(),
                 "optimizers": [o.state_dict() for o in trainer.optimizers], "run_id": self.run_id,
                 "torch_rng": torch.get_rng_state(), "numpy_rng": np.random.get_state(),
                 "python_rng": random.getstate()}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".tmp")
        torch.save(state, tmp)
        os.replace(tmp, self.path)
