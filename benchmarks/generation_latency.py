"""Time to generate one synthetic profile (a robot asks for motions online).

python benchmarks/generation_latency.py [--repeats 50]
Uses the paper's W2-C shapes (3 layers x 28 units, 131 steps); untrained weights cost the same.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, median_ms, table  # noqa: E402

from kinegen.data.preprocessing import MinMaxScaler  # noqa: E402
from kinegen.generators.timegan.sampling import generate_profiles  # noqa: E402
from kinegen.generators.timegan.module import TimeGAN  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    rows = []
    scaler = MinMaxScaler(0.0, 0.5)
    for impl in ("stock", "fused"):
        model = TimeGAN(rnn_impl=impl)
        for n in (1, 248):
            ms = median_ms(lambda: generate_profiles(model, scaler, np.full(n, 131), 131), args.repeats)
            rows.append((f"{impl}, {n} profile(s)", ms, ms / n))
    print(f"# TimeGAN 3 x 28 GRU, 131 steps; {machine()}; median of {args.repeats}")
    print(table(rows, ("generation", "ms per call", "ms per profile")))


if __name__ == "__main__":
    main()
