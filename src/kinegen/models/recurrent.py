"""A recurrent stack with a per-step linear read-out: the building block of all five TimeGAN nets."""

from __future__ import annotations

import torch
from torch import nn

CELLS = {"gru": nn.GRU, "lstm": nn.LSTM}


class RecurrentNet(nn.Module):
    """`num_layers` GRU/LSTM layers of `hidden_size` units, then Linear(+sigmoid) at every step."""

    def __init__(self, input_size: int, hidden_size: int, output_size: int, num_layers: int,
                 cell: str = "gru", sigmoid: bool = True) -> None:
        super().__init__()
        if cell not in CELLS:
            raise ValueError(f"cell must be one of {sorted(CELLS)}, got {cell!r}")
        self.rnn = CELLS[cell](input_size, hidden_size, num_layers=max(1, num_layers), batch_first=True)
        self.head = nn.Linear(hidden_size, output_size)
        self.sigmoid = sigmoid

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = self.head(self.rnn(x)[0])
        return torch.sigmoid(out) if self.sigmoid else out
