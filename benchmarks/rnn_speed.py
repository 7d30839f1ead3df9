"""Stock vs fused recurrent layers and TimeGAN iterations on this CPU (the paper's W2-C shapes).

python benchmarks/rnn_speed.py [--repeats 20]
Prints, per operation, the median time of stock and fused paths after warm-up (their repeats
interleaved), and the ratio.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch
from torch import nn

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, paired_ms, table  # noqa: E402

from kinegen.nn.fused_rnn import fused_forward  # noqa: E402
from kinegen.nn.standalone import standalone  # noqa: E402
from kinegen.generators.timegan.module import TimeGAN  # noqa: E402

B, T, LAYERS, UNITS = 15, 131, 3, 28


def rnn_ops(repeats: int, warmup: int = 3) -> list[tuple]:
    rows = []
    torch.manual_seed(0)
    for cls, label in ((nn.GRU, "GRU 3x28"), (nn.LSTM, "LSTM 3x28")):
        m = cls(1, UNITS, LAYERS, batch_first=True)
        x = torch.rand(B, T, 1)
        ms = paired_ms({("fwd", "stock"): lambda: m(x)[0], ("fwd", "fused"): lambda: fused_forward(m, x),
                        ("fwd+bwd", "stock"): lambda: m(x)[0].sum().backward(),
                        ("fwd+bwd", "fused"): lambda: fused_forward(m, x).sum().backward()}, repeats, warmup)
        rows += [(f"{label} {op}", ms[(op, "stock")], ms[(op, "fused")], ms[(op, "stock")] / ms[(op, "fused")])
                 for op in ("fwd", "fwd+bwd")]
    return rows


def timegan_phases(repeats: int, warmup: int = 3) -> list[tuple]:
    rows = []
    x = torch.rand(3, B, T, 1)
    lengths = torch.full((3, B), T)
    models = {}
    for impl, fused_adam in (("stock", False), ("fused", True)):
        torch.manual_seed(0)
        models[impl] = standalone(TimeGAN(hidden_size=UNITS, num_layers=LAYERS, rnn_impl=impl, fused_adam=fused_adam))
    for phase, k in (("embedding", 1), ("supervised", 1), ("joint", 3)):
        batch = {"phase": phase, "x": x[:k], "lengths": lengths[:k]}
        # Stock and fused steps interleaved (see paired_ms).
        ms = paired_ms({impl: (lambda m=m: m.training_step(batch, 0)) for impl, m in models.items()},
                       repeats if phase != "joint" else min(repeats, max(5, repeats // 3)), warmup)
        rows.append((f"TimeGAN {phase} iteration", ms["stock"], ms["fused"], ms["stock"] / ms["fused"]))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--warmup", type=int, default=3, help="untimed calls first (0: that the script runs)")
    args = parser.parse_args()
    rows = rnn_ops(args.repeats, args.warmup) + timegan_phases(args.repeats, args.warmup)
    print(f"# batch {B}, length {T}, {LAYERS} layers x {UNITS} units; {machine()}; median of {args.repeats}")
    print(table(rows, ("operation", "stock ms", "fused ms", "speed-up")))


if __name__ == "__main__":
    main()
