"""The evaluation's BiLSTM classifier: one stock nn.LSTM model vs banks of K models per step.

python benchmarks/classifier_speed.py [--repeats 5]
Shapes as the evaluation on the surrogate data: batch 32, 133 padded steps, lengths drawn from
the real length distribution (mean ~62). Reports ms per training step and per model-step, first
with glibc's default allocation, then (rows marked "retained") after
kinegen.nn.allocator.retain_freed_memory(), as the evaluation stage runs. Within each of the
two, all steps' repeats are interleaved.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

import torch
import torch.nn.functional as F
from torch import nn

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, paired_ms, table  # noqa: E402

from kinegen.evaluation.classifier import BankClassifier  # noqa: E402
from kinegen.nn.allocator import retain_freed_memory  # noqa: E402

B, T, UNITS = 32, 133, 64


class StockClassifier(nn.Module):
    """The paper's classifier with stock modules: BiLSTM(64) -> FC(64) ReLU -> FC(2)."""

    def __init__(self, packed: bool) -> None:
        super().__init__()
        self.lstm = nn.LSTM(1, UNITS, batch_first=True, bidirectional=True)
        self.fc1, self.fc2, self.packed = nn.Linear(2 * UNITS, 64), nn.Linear(64, 2), packed

    def forward(self, x, lengths):
        if self.packed:
            seq = nn.utils.rnn.pack_padded_sequence(x.unsqueeze(-1), lengths, batch_first=True, enforce_sorted=False)
            _, (h, _) = self.lstm(seq)
            feat = torch.cat([h[0], h[1]], -1)
        else:
            out = self.lstm(x.unsqueeze(-1))[0]
            fwd = out[torch.arange(len(x)), lengths - 1, :UNITS]
            feat = torch.cat([fwd, out[:, 0, UNITS:]], -1)  # (padded: the backward state reads padding too)
        return self.fc2(F.relu(self.fc1(feat)))


def lengths_like_data(n: int, gen: torch.Generator) -> torch.Tensor:
    short = torch.randint(25, 56, (n,), generator=gen)
    long = torch.randint(35, 134, (n,), generator=gen)
    return torch.where(torch.rand(n, generator=gen) < 0.5, short, long)


def stock_step(packed: bool, gen: torch.Generator) -> Callable[[], None]:
    torch.manual_seed(0)
    m = StockClassifier(packed)
    opt = torch.optim.Adam(m.parameters())
    x, lengths, y = torch.rand(B, T, generator=gen), lengths_like_data(B, gen), torch.randint(0, 2, (B,), generator=gen)

    def step():
        opt.zero_grad()
        F.cross_entropy(m(x, lengths), y).backward()
        opt.step()
    return step


def bank_step(k: int, impl: str, gen: torch.Generator) -> Callable[[], None]:
    torch.manual_seed(0)
    bank = BankClassifier(k, 2, UNITS, 64, impl=impl)
    opt = torch.optim.Adam(bank.parameters(), fused=True)
    x = torch.rand(k, B, T, generator=gen)
    lengths, y = lengths_like_data(k * B, gen).view(k, B), torch.randint(0, 2, (k, B), generator=gen)

    def step():
        opt.zero_grad()
        (F.cross_entropy(bank(x, lengths).flatten(0, 1), y.flatten()) * k).backward()
        opt.step()
    return step


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    gen = torch.Generator().manual_seed(0)
    # Each allocation phase's steps timed with their repeats interleaved (see paired_ms).
    steps = {"padded": stock_step(False, gen), "packed": stock_step(True, gen)}
    steps |= {(impl, k): bank_step(k, impl, gen) for impl in ("stock", "fused") for k in (10, 60)}
    ms = paired_ms(steps, args.repeats, warmup=1)
    base = ms["padded"]

    def row(name: str, step_ms: float, k: int = 1, same: float = base) -> tuple:
        """Per model-step time and its speed-up against stock at default allocation and at `same`."""
        return name, step_ms, step_ms / k, base / (step_ms / k), same / (step_ms / k)

    rows = [row("stock nn.LSTM, 1 model, padded", base), row("stock nn.LSTM, 1 model, packed", ms["packed"])]
    rows += [row(f"bank of {k}, {impl}", ms[(impl, k)], k) for impl in ("stock", "fused") for k in (10, 60)]
    retain_freed_memory()
    steps = {"padded": stock_step(False, gen)} | {k: bank_step(k, "fused", gen) for k in (10, 60)}
    ms = paired_ms(steps, args.repeats, warmup=1)
    base_r = ms["padded"]
    rows.append(row("stock nn.LSTM, 1 model, padded, retained", base_r, same=base_r))
    rows += [row(f"bank of {k}, fused, retained", ms[k], k, base_r) for k in (10, 60)]
    print(f"# BiLSTM {UNITS} units, batch {B}, {T} padded steps, mean length ~{lengths_like_data(10000, gen).float().mean():.0f}; "
          f"{machine()}; speed-up against stock padded at default allocation, and at the row's own allocation")
    print(table(rows, ("classifier training step", "ms per step", "ms per model-step", "speed-up vs stock padded",
                       "vs stock, same allocation")))


if __name__ == "__main__":
    main()
