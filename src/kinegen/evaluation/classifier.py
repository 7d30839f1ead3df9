"""The paper's classifier as a bank of K independent models in one LightningModule.

Each model: input -> bidirectional LSTM (64 units) -> fully connected (64, ReLU) -> fully
connected (classes) -> softmax (inside the cross-entropy). Sequences keep their own lengths.
"""

from __future__ import annotations

import math

import lightning as L
import numpy as np
import torch
import torch.nn.functional as F
from torch.utils.data import DataLoader, IterableDataset

from kinegen.evaluation.bank import LinearBank, RecurrentBank
from kinegen.nn.lightning_bar import LightningBar


class BankClassifier(L.LightningModule):
    """K sequence classifiers; defaults are the paper's (BiLSTM 64, FC 64 + ReLU, FC classes).

    `fc_units=None` leaves a single linear read-out (the post-hoc discriminator of the TimeGAN
    scores uses a small unidirectional GRU that way).
    """

    def __init__(self, models: int, classes: int, units: int = 64, fc_units: int | None = 64, lr: float = 1e-3,
                 impl: str = "auto", cell: str = "lstm", bidirectional: bool = True) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.encoder = RecurrentBank(models, 1, units, cell, bidirectional=bidirectional, impl=impl)
        width = units * (2 if bidirectional else 1)
        self.fc1 = LinearBank(models, width, fc_units) if fc_units else None
        self.fc2 = LinearBank(models, fc_units or width, classes)
        # Per-model input scale (1 / std of its training values): raw m/s profiles (std ~0.2)
        # leave many LSTMs stuck at chance for the first epochs.
        self.register_buffer("input_scale", torch.ones(models))

    def set_input_scale(self, x: np.ndarray, lengths: np.ndarray, train: list[np.ndarray]) -> None:
        """Standardise each model's inputs by the spread of the valid samples it trains on."""
        scales = []
        for idx in train:
            valid = np.arange(x.shape[1])[None, :] < lengths[idx][:, None]
            scales.append(1.0 / max(float(x[idx][valid].std()), 1e-6))
        self.input_scale = torch.tensor(scales, dtype=torch.float32)

    def forward(self, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        """(K, Bg, T), (K, Bg) -> logits (K, Bg, classes)."""
        h = self.encoder(x * self.input_scale.to(x.dtype).view(-1, *([1] * (x.dim() - 1))), lengths)
        return self.fc2(F.relu(self.fc1(h)) if self.fc1 is not None else h)

    def training_step(self, batch: dict, batch_idx: int) -> torch.Tensor:
        logits = self(batch["x"], batch["lengths"])
        # sum of the K models' mean losses: each model's gradient is its own loss's
        loss = F.cross_entropy(logits.flatten(0, 1), batch["y"].flatten()) * self.hparams.models
        self.log("train/loss", loss / self.hparams.models, prog_bar=True)
        return loss

    def configure_optimizers(self):
        return torch.optim.Adam(self.parameters(), lr=self.hparams.lr, fused=True)

    @torch.no_grad()
    def predict_pool(self, x: np.ndarray, lengths: np.ndarray, chunk: int = 256,
                     row_steps: int = 1 << 18) -> np.ndarray:
        """Class probabilities of every model on every pool sequence: (K, N, classes).

        Chunks hold at most `row_steps` model x sequence x step rows: every model's states of a
        chunk exist at once (60 models x 256 sequences x 133 steps of 64 units would be 0.5 GB each).
        """
        self.eval()
        K, out = self.hparams.models, []
        chunk = max(1, min(chunk, row_steps // (K * max(1, x.shape[1]))))
        for start in range(0, len(x), chunk):
            lx = torch.as_tensor(lengths[start:start + chunk])
            xs = torch.as_tensor(x[start:start + chunk, : int(lx.max())], dtype=torch.float32)
            logits = self(xs.expand(K, *xs.shape), lx.expand(K, *lx.shape))
            out.append(torch.softmax(logits, -1).numpy())
        return np.concatenate(out, axis=1)


class BankBatches(IterableDataset):
    """Per step, one mini-batch for each model from its own training indices (shuffled passes)."""

    def __init__(self, x: np.ndarray, lengths: np.ndarray, labels: np.ndarray, train: list[np.ndarray],
                 batch_size: int, epochs: int, seed: int, steps: int | None = None) -> None:
        """Runs `epochs` passes over the largest training set, or exactly `steps` steps if given."""
        self.x, self.lengths, self.labels, self.train = x, lengths, labels, train
        self.batch = min(batch_size, min(len(t) for t in train))
        self.steps = steps or epochs * math.ceil(max(len(t) for t in train) / self.batch)
        self.seed = seed

    def __len__(self) -> int:
        return self.steps

    def __iter__(self):
        rng = np.random.default_rng(self.seed)
        orders = [rng.permutation(t) for t in self.train]
        cursors = [0] * len(self.train)
        for _ in range(self.steps):
            idx = []
            for k, t in enumerate(self.train):
                if cursors[k] + self.batch > len(t):
                    orders[k], cursors[k] = rng.permutation(t), 0
                idx.append(orders[k][cursors[k]:cursors[k] + self.batch])
                cursors[k] += self.batch
            idx = np.stack(idx)
            lengths = self.lengths[idx]
            yield {"x": torch.as_tensor(self.x[idx][..., : int(lengths.max())], dtype=torch.float32),
                   "lengths": torch.as_tensor(lengths), "y": torch.as_tensor(self.labels[np.arange(len(idx))[:, None], idx])}


def fit_bank(module: L.LightningModule, batches: "BankBatches", description: str, progress: bool = True,
             accelerator: str = "cpu") -> L.LightningModule:
    """Train a bank for one pass over its scheduled steps, with a described progress bar."""
    if hasattr(module, "set_input_scale"):
        module.set_input_scale(batches.x, batches.lengths, batches.train)
    trainer = L.Trainer(max_epochs=1, accelerator=accelerator, devices=1, logger=False, enable_checkpointing=False,
                        enable_model_summary=False, num_sanity_val_steps=0, enable_progress_bar=progress,
                        callbacks=[LightningBar(description)] if progress else [])
    trainer.fit(module, DataLoader(batches, batch_size=None))
    return module.cpu()
