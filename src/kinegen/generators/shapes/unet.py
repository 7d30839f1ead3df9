"""A small 1-D temporal convolutional U-Net with FiLM conditioning (the velocity field of the flow).

Input: (B, C, G) profile shapes on a fixed normalised time grid, or profiles at their own samples
padded to G with a mask channel (C = 2); conditioning: the flow time t
and a vector of (object properties, log duration). Every residual block is modulated by a
per-channel scale and shift computed from the conditioning (FiLM, Perez et al. 2018).
"""

from __future__ import annotations

import math

import torch
from torch import nn


def time_embedding(t: torch.Tensor, dim: int) -> torch.Tensor:
    """Sinusoidal embedding of flow times in [0, 1]: (B,) -> (B, dim); periods from 2 pi / 100 to 20 pi."""
    half = dim // 2
    freqs = 100.0 * torch.exp(-math.log(1000.0) * torch.arange(half, device=t.device, dtype=t.dtype) / half)
    angles = t[:, None] * freqs[None, :]
    return torch.cat([torch.sin(angles), torch.cos(angles)], dim=-1)


class FiLMBlock(nn.Module):
    """conv -> norm -> FiLM(scale, shift) -> SiLU -> conv, with a residual path."""

    def __init__(self, c_in: int, c_out: int, cond_dim: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv1d(c_in, c_out, 3, padding=1)
        self.norm1 = nn.GroupNorm(min(8, c_out), c_out)
        self.film = nn.Linear(cond_dim, 2 * c_out)
        self.conv2 = nn.Conv1d(c_out, c_out, 3, padding=1)
        self.norm2 = nn.GroupNorm(min(8, c_out), c_out)
        self.skip = nn.Conv1d(c_in, c_out, 1) if c_in != c_out else nn.Identity()

    def forward(self, x: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        scale, shift = self.film(cond).unsqueeze(-1).chunk(2, dim=1)
        h = self.norm1(self.conv1(x)) * (1 + scale) + shift
        h = self.conv2(nn.functional.silu(h))
        return nn.functional.silu(self.norm2(h) + self.skip(x))


def halve(x: torch.Tensor) -> torch.Tensor:
    """Average pooling by 2 along time: avg_pool1d's values, without its slow 2-D path on CPU (a
    tenth of the flow's sampling time went to it) or a reduction over pairs (another 6 %): the
    mean of the even and odd samples, bit for bit the pairs' mean."""
    if x.shape[-1] % 2:
        return nn.functional.avg_pool1d(x, 2)
    return (x[..., 0::2] + x[..., 1::2]) * 0.5


class UNet1D(nn.Module):
    """Two resolutions down and up (G, G/2, G/4), skip connections, FiLM in every block."""

    def __init__(self, cond_dim: int, channels: int = 32, embed_dim: int = 64, in_channels: int = 1) -> None:
        super().__init__()
        c = channels
        self.embed_dim = embed_dim
        self.cond = nn.Sequential(nn.Linear(embed_dim + cond_dim, embed_dim), nn.SiLU(), nn.Linear(embed_dim, embed_dim))
        self.inp = nn.Conv1d(in_channels, c, 3, padding=1)
        self.down1, self.down2 = FiLMBlock(c, c, embed_dim), FiLMBlock(c, 2 * c, embed_dim)
        self.mid = FiLMBlock(2 * c, 2 * c, embed_dim)
        self.up2, self.up1 = FiLMBlock(4 * c, c, embed_dim), FiLMBlock(2 * c, c, embed_dim)
        self.out = nn.Conv1d(c, 1, 3, padding=1)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def forward(self, x: torch.Tensor, t: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        e = self.cond(torch.cat([time_embedding(t, self.embed_dim), cond], dim=-1))
        h0 = self.down1(self.inp(x), e)                                   # G
        h1 = self.down2(halve(h0), e)               # G/2
        m = self.mid(halve(h1), e)                  # G/4
        u1 = self.up2(torch.cat([nn.functional.interpolate(m, scale_factor=2), h1], dim=1), e)
        u0 = self.up1(torch.cat([nn.functional.interpolate(u1, scale_factor=2), h0], dim=1), e)
        return self.out(u0)
