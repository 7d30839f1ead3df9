"""Many independent recurrent classifiers/regressors trained as one batched computation.

Why: the evaluation trains dozens of small models (tasks x folds x schemes, repeats of the
TimeGAN scores). Stacking their parameters with a leading model dimension lets one fused kernel
call run all of them, instead of a Python loop over models. Adam is elementwise, so one Adam over
the stacked parameters is exactly K separate Adams; the models never share a gradient.

Each model: input -> (Bi)LSTM/GRU of `units` -> per-model head on the last valid state(s).
Variable lengths are handled by skipping steps past each length (fused path) or masking (stock
path); the backward direction reads each sequence reversed within its own length.
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.func import functional_call

from kinegen.nn.fused_rnn import gru_layer, last_states, lstm_layer, use_fused

GATES = {"lstm": 4, "gru": 3}


def reverse_within_lengths(seq: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
    """(T, N, X) -> each sequence's first `length` steps reversed, padding left in place."""
    T = seq.shape[0]
    t = torch.arange(T, device=seq.device)[:, None]
    idx = torch.where(t < lengths[None, :], lengths[None, :] - 1 - t, t)
    return seq.gather(0, idx[..., None].expand_as(seq))


def _uniform(shape, bound: float) -> nn.Parameter:
    return nn.Parameter(torch.empty(shape).uniform_(-bound, bound))


class RecurrentBank(nn.Module):
    """K recurrent encoders (one layer, optionally bidirectional) returning last valid states."""

    def __init__(self, models: int, input_size: int, units: int, cell: str = "lstm",
                 bidirectional: bool = True, impl: str = "auto") -> None:
        super().__init__()
        self.models, self.units, self.cell, self.impl = models, units, cell, impl
        self.directions = 2 if bidirectional else 1
        g, bound = GATES[cell] * units, 1 / math.sqrt(units)  # nn.LSTM/nn.GRU's initialisation
        for d in range(self.directions):
            self.register_parameter(f"w_ih_{d}", _uniform((models, g, input_size), bound))
            self.register_parameter(f"w_hh_{d}", _uniform((models, g, units), bound))
            self.register_parameter(f"b_ih_{d}", _uniform((models, g), bound))
            self.register_parameter(f"b_hh_{d}", _uniform((models, g), bound))
        template = (nn.LSTM if cell == "lstm" else nn.GRU)(input_size, units)
        self._template = [template]  # not a submodule: only its forward is borrowed

    def _params(self, d: int) -> list[torch.Tensor]:
        return [getattr(self, f"{n}_{d}") for n in ("w_ih", "w_hh", "b_ih", "b_hh")]

    def _direction(self, seq: torch.Tensor, lengths: torch.Tensor, d: int, fused: bool,
                   last: bool = False) -> torch.Tensor:
        """All states (T, K*Bg, units) of direction d, or with `last` each sequence's last valid one."""
        params = self._params(d)
        if fused:
            zeros = seq.new_zeros(seq.shape[1], self.units)
            if self.cell == "lstm":
                return lstm_layer(seq, zeros, zeros, *params, lengths, last)[0]
            return gru_layer(seq, zeros, *params, lengths, last)
        bg = seq.shape[1] // self.models
        outs = []
        for k in range(self.models):
            weights = dict(zip(("weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"), (p[k] for p in params)))
            outs.append(functional_call(self._template[0], weights, (seq[:, k * bg:(k + 1) * bg],))[0])
        states = torch.cat(outs, dim=1)
        return last_states(states, lengths) if last else states

    def forward(self, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        """x: (K, Bg, T[, I]), lengths: (K, Bg) -> last valid states (K, Bg, directions*units)."""
        if x.dim() == 3:
            x = x.unsqueeze(-1)
        K, Bg, T, I = x.shape
        seq = x.permute(2, 0, 1, 3).reshape(T, K * Bg, I)
        flat = lengths.reshape(-1).to(torch.long)
        fused = use_fused(self.impl, x, self.units)
        feats = [self._direction(seq, flat, 0, fused, last=True)]
        if self.directions == 2:
            feats.append(self._direction(reverse_within_lengths(seq, flat), flat, 1, fused, last=True))
        return torch.cat(feats, dim=-1).view(K, Bg, -1)

    def all_states(self, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        """Forward-direction states at every step (K, Bg, T, units), for per-step predictors."""
        if x.dim() == 3:
            x = x.unsqueeze(-1)
        K, Bg, T, I = x.shape
        seq = x.permute(2, 0, 1, 3).reshape(T, K * Bg, I)
        states = self._direction(seq, lengths.reshape(-1).to(torch.long), 0, use_fused(self.impl, x, self.units))
        return states.view(T, K, Bg, -1).permute(1, 2, 0, 3)


class LinearBank(nn.Module):
    """K independent linear layers: (K, N, I) -> (K, N, O)."""

    def __init__(self, models: int, in_features: int, out_features: int) -> None:
        super().__init__()
        bound = 1 / math.sqrt(in_features)  # nn.Linear's bias bound; weights likewise uniform
        self.weight = _uniform((models, out_features, in_features), bound)
        self.bias = _uniform((models, out_features), bound)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.dim() == 4:  # (K, Bg, T, I)
            K, Bg, T, I = x.shape
            return self.forward(x.reshape(K, Bg * T, I)).view(K, Bg, T, -1)
        return torch.baddbmm(self.bias.unsqueeze(1), x, self.weight.transpose(1, 2))
