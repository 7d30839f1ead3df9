"""TimeGAN on the reference's Sines benchmark, scored the reference's way: is the implementation sound?

python benchmarks/timegan_sines.py [--iterations 1000 1000 500] [--n 2000]
Data as the reference generates it: 5 features, length 24, feature k of a sample is
sin(f_k t + p_k) with f_k, p_k ~ U(0, 0.1), rescaled to [0, 1]. Model as the reference's Sines
run: 3-layer GRU, 24 hidden units, batch 128. Discriminative score as the reference: a post-hoc
GRU (dim/2 = 2 units, linear read-out of the last state) trained on 80 % of real (1) and synthetic
(0) for 2000 iterations of batch 128, |accuracy - 0.5| on the other 20 %; lower is better.
Printed beside it: the same score for two independent real samples (the floor), and for pure
noise U(0, 1) (what an untrained generator is told apart as). Published: 0.011 at 50 000 iterations.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch import nn
from torch.utils.data import DataLoader

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, table  # noqa: E402

from kinegen.data.batches import PhaseBatches, Schedule  # noqa: E402
from kinegen.generators.timegan.module import TimeGAN  # noqa: E402


def sines(n: int, length: int = 24, dim: int = 5, seed: int = 0) -> torch.Tensor:
    rng = np.random.default_rng(seed)
    t = np.arange(length)[None, :, None]
    freq, phase = rng.uniform(0, 0.1, (n, 1, dim)), rng.uniform(0, 0.1, (n, 1, dim))
    return torch.tensor((np.sin(freq * t + phase) + 1) / 2, dtype=torch.float32)


def discriminative_score(real: torch.Tensor, fake: torch.Tensor, seed: int = 0, iterations: int = 2000) -> float:
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    x = torch.cat([real, fake])
    y = torch.cat([torch.ones(len(real)), torch.zeros(len(fake))])
    order = rng.permutation(len(x))
    cut = int(0.8 * len(x))
    train, test = order[:cut], order[cut:]
    gru, head = nn.GRU(x.shape[-1], max(1, x.shape[-1] // 2), batch_first=True), nn.Linear(max(1, x.shape[-1] // 2), 1)
    opt = torch.optim.Adam([*gru.parameters(), *head.parameters()])
    for _ in range(iterations):
        idx = rng.choice(train, 128)
        logit = head(gru(x[idx])[1][-1]).squeeze(-1)
        loss = nn.functional.binary_cross_entropy_with_logits(logit, y[idx])
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        acc = ((head(gru(x[test])[1][-1]).squeeze(-1) > 0).float() == y[test]).float().mean().item()
    return abs(acc - 0.5)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--iterations", type=int, nargs=3, default=[1000, 1000, 500],
                        help="embedding, supervised, joint iterations")
    parser.add_argument("--n", type=int, default=2000, help="real sequences (the reference: 10000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--score-iterations", type=int, default=2000, help="the post-hoc classifier's (reference: 2000)")
    args = parser.parse_args()
    real = sines(args.n, seed=args.seed)
    L.seed_everything(args.seed, verbose=False)
    model = TimeGAN(input_size=5, hidden_size=24, num_layers=3)
    schedule = Schedule("iterations", *args.iterations, batch_size=128)
    batches = PhaseBatches(real, torch.full((len(real),), real.shape[1]), schedule, args.seed)
    trainer = L.Trainer(max_epochs=1, accelerator="cpu", logger=False, enable_checkpointing=False,
                        enable_model_summary=False, enable_progress_bar=False)
    started = time.perf_counter()
    trainer.fit(model, DataLoader(batches, batch_size=None))
    train_s = time.perf_counter() - started
    fake = model.generate(torch.full((args.n,), real.shape[1]), real.shape[1]).float()
    rows = [("TimeGAN synthetic vs real", discriminative_score(real, fake, args.seed, args.score_iterations)),
            ("real vs another real sample (floor)", discriminative_score(real, sines(args.n, seed=args.seed + 1), args.seed, args.score_iterations)),
            ("U(0, 1) noise vs real (untrained)", discriminative_score(real, torch.rand_like(real), args.seed, args.score_iterations))]
    print(f"# Sines (5 x 24, n = {args.n}); TimeGAN 3 x 24 GRU, batch 128, iterations "
          f"{'/'.join(map(str, args.iterations))} ({train_s:.0f} s training); {machine()}")
    print(table(rows, ("discriminative score (|acc - 0.5|, lower is better)", "score")))


if __name__ == "__main__":
    main()
