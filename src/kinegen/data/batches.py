"""Mini-batches for TimeGAN's three phases, and the data module serving one class.

`train.unit` chooses the reading of the training length: `iterations` (the reference code:
each phase runs that many mini-batch iterations, each batch a fresh random draw) or `epochs`
(each phase runs epochs * ceil(N / batch) iterations, batches drawn as shuffled passes).
A joint iteration consumes generator_steps + 1 batches (generator/embedder steps, then the
discriminator's), as in the reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, IterableDataset

from kinegen.data.preprocessing import MinMaxScaler, pad_to_longest
from kinegen.errors import located


@dataclass
class Schedule:
    unit: str = "iterations"
    embedding: int = 2000
    supervised: int = 2000
    joint: int = 2000
    batch_size: int = 15
    generator_steps: int = 2
    checkpoint_every: int = 0  # iterations between crash-safety checkpoints (0: none)

    def __post_init__(self) -> None:
        if self.unit not in ("iterations", "epochs"):
            raise located(f"must be 'iterations' or 'epochs', got {self.unit!r}", field="train.unit")

    def iterations(self, n_trials: int) -> dict[str, int]:
        per = 1 if self.unit == "iterations" else math.ceil(n_trials / min(self.batch_size, n_trials))
        return {"embedding": self.embedding * per, "supervised": self.supervised * per, "joint": self.joint * per}


class PhaseBatches(IterableDataset):
    """Yields {"phase", "x": (k, B, T, 1), "lengths": (k, B)} for every training iteration."""

    def __init__(self, x: torch.Tensor, lengths: torch.Tensor, schedule: Schedule, seed: int, start: int = 0) -> None:
        """`start`: iterations already done (a resumed run): their draws are replayed, not yielded."""
        self.x, self.lengths, self.schedule, self.seed, self.start = x, lengths, schedule, seed, start
        self.plan = schedule.iterations(len(x))
        self.batch = min(schedule.batch_size, len(x))

    def __len__(self) -> int:
        return sum(self.plan.values()) - self.start

    def _indices(self, rng: np.random.Generator):
        n = len(self.x)
        if self.schedule.unit == "iterations":
            while True:
                yield rng.permutation(n)[: self.batch]
        while True:
            order = rng.permutation(n)
            for start in range(0, n, self.batch):
                yield order[start:start + self.batch]

    def __iter__(self):
        rng = np.random.default_rng(self.seed)
        draws = self._indices(rng)
        done = 0
        for phase in ("embedding", "supervised", "joint"):
            k = self.schedule.generator_steps + 1 if phase == "joint" else 1
            for _ in range(self.plan[phase]):
                idx = [next(draws) for _ in range(k)]
                done += 1
                if done <= self.start:
                    continue
                size = min(len(i) for i in idx)  # epochs: the last batch of a pass may be smaller
                idx = [i[:size] for i in idx]
                yield {"phase": phase, "x": torch.stack([self.x[i] for i in idx]),
                       "lengths": torch.stack([self.lengths[i] for i in idx])}


class ClassDataModule(L.LightningDataModule):
    """One class's profiles, zero-padded to its longest trial and min-max scaled (inverse kept)."""

    def __init__(self, profiles: list[np.ndarray], schedule: Schedule, seed: int = 0, start: int = 0) -> None:
        super().__init__()
        self.start = start
        padded, lengths = pad_to_longest(profiles)
        self.scaler = MinMaxScaler.fit(padded)
        self.padded_length = padded.shape[1]
        self.lengths = lengths
        self.x = torch.tensor(self.scaler.transform(padded), dtype=torch.float32).unsqueeze(-1)
        self.schedule, self.seed = schedule, seed

    def train_dataloader(self) -> DataLoader:
        ds = PhaseBatches(self.x, torch.as_tensor(self.lengths), self.schedule, self.seed, self.start)
        return DataLoader(ds, batch_size=None)
