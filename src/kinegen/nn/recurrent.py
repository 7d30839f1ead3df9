"""A recurrent stack with a per-step linear read-out: the building block of all five TimeGAN nets."""

from __future__ import annotations

import torch
from torch import nn

from kinegen.nn.fused_rnn import LinearHead, fused_time_major, use_fused

CELLS = {"gru": nn.GRU, "lstm": nn.LSTM}
IMPLS = ("auto", "fused", "stock")


class RecurrentNet(nn.Module):
    """`num_layers` GRU/LSTM layers of `hidden_size` units, then Linear(+sigmoid) at every step.

    `impl` picks how the recurrence runs: `stock` (nn.GRU/nn.LSTM, cuDNN on a GPU), `fused` (the
    CPU kernels of fused_rnn, same mathematics), or `auto` (fused on CPU, stock on GPU). The
    parameters are always the stock module's, so checkpoints do not depend on the choice.
    """

    def __init__(self, input_size: int, hidden_size: int, output_size: int, num_layers: int,
                 cell: str = "gru", sigmoid: bool = True, impl: str = "auto") -> None:
        super().__init__()
        if cell not in CELLS:
            raise ValueError(f"cell must be one of {sorted(CELLS)}, got {cell!r}")
        if impl not in IMPLS:
            raise ValueError(f"rnn impl must be one of {IMPLS}, got {impl!r}")
        self.rnn = CELLS[cell](input_size, hidden_size, num_layers=max(1, num_layers), batch_first=True)
        self.head = nn.Linear(hidden_size, output_size)
        self.sigmoid, self.impl = sigmoid, impl

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if use_fused(self.impl, x, self.rnn.hidden_size):
            # Time-major inside, a transposed view outside: nets fed by nets then copy nothing.
            states = fused_time_major(self.rnn, x.transpose(0, 1))
            return LinearHead.apply(states, self.head.weight, self.head.bias, self.sigmoid).transpose(0, 1)
        out = self.head(self.rnn(x)[0])
        return torch.sigmoid(out) if self.sigmoid else out
