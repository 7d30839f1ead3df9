"""What the two-sample battery costs: one draw of each test at the sizes the datasets use.

python benchmarks/battery_cost.py [--repeats 5]
Sizes per side: 25 (a small third-party set), 46 (a surrogate class's held-out people), 100 (its
training-people way), 150 (the cap: handovers). One evaluation runs, per class and way,
floor_draws + repeats x generators draws of every test; the quick profile's 10 + 5 x 4 = 30 draws.
Target (issue 22): the battery adds at most as much to `make run`'s report as the rest of it takes
(~250 s at 58 GFLOP/s). Prints ms per draw of each test and the projected battery seconds.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, median_ms  # noqa: E402

from omegaconf import OmegaConf  # noqa: E402

from kinegen.evaluation import battery as B  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf" / "evaluation" / "default.yaml"


def people(n: int, rng: np.random.Generator, fs: float = 22.0) -> B.Sample:
    profiles, subjects = [], []
    for i in range(n):
        length = int(rng.normal(1.8, 0.3) * fs)
        tau = (np.arange(length) + 0.5) / length
        profiles.append(tau ** 2 * (1 - tau) ** 2 * rng.normal(8, 1))
        subjects.append(f"P{i % 8}")
    return B.Sample(profiles, np.array(subjects))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    cfg = OmegaConf.load(CONF).battery
    cfg.grid = 32
    rng = np.random.default_rng(0)
    a = people(150, rng)
    b = people(150, rng)
    print(f"battery_cost ({machine()}): ms per draw of each test, both sides of n profiles")
    print("| n per side | " + " | ".join(B.TESTS) + " | all |")
    print("|---|" + "---|" * (len(B.TESTS) + 1))
    per_draw = {}
    for n in (25, 46, 100, 150):
        x, y = a.take(np.arange(n)), b.take(np.arange(n))
        ms = {t: median_ms(lambda t=t: B.TESTS[t][0](x, y, 22.0, cfg, 0), args.repeats, 1) for t in B.TESTS}
        per_draw[n] = sum(ms.values())
        print(f"| {n} | " + " | ".join(f"{v:.0f}" for v in ms.values()) + f" | {per_draw[n]:.0f} |")
    draws = int(cfg.floor_draws) + int(cfg.repeats) * 4
    surrogate = 4 * draws * (per_draw[46] + per_draw[100]) / 1000
    print(f"projected battery of make run (surrogate: 4 classes, 46 + 100 per side, {draws} draws each way, "
          f"4 generators): {surrogate:.0f} s on this machine; torch threads {torch.get_num_threads()}")
    folds = int(OmegaConf.load(CONF).people_folds)
    bench = int(cfg.floor_draws) + int(cfg.repeats) * 5 + int(cfg.power.draws) * 2
    one, crossed = bench * per_draw[150] / 1000, folds * bench * per_draw[150] / 1000
    print(f"new-people way of one benchmark class at 150 per side (5 generators, {bench} draws with the power check): "
          f"held-out split only {one:.0f} s; cross-fitted over {folds} people folds {crossed:.0f} s "
          f"({folds} x: each fold is one more set of draws)")


if __name__ == "__main__":
    main()
