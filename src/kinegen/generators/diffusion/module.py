"""Denoising diffusion (Ho et al. 2020) in continuous time with a cosine schedule (Nichol &
Dhariwal 2021) and v-prediction (Salimans & Ho 2022), sampled with deterministic DDIM steps (Song
et al. 2021).

Noise level t in [0, 1]: x_t = a x + s e with a = cos(pi/2 (t + c) / (1 + c)), s = sqrt(1 - a^2),
c = 0.008. The network predicts v = a e - s x over the valid samples; from it x^ = a x_t - s v and
e^ = s x_t + a v, stable at both ends of the schedule. The network's time input is 1 - t, so that
as for the flow it runs from noise (0) to data (1). Classifier-free guidance on v.
"""

from __future__ import annotations

import math

import torch

from kinegen.generators.shapes.module import ShapeModule, masked_mse

OFFSET = 0.008


def alpha_sigma(t: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Signal and noise scales at noise level t (t = 1: pure noise, up to a clamp)."""
    a = torch.cos(0.5 * math.pi * (t + OFFSET) / (1 + OFFSET)).clamp(1e-4, 1.0)
    return a, torch.sqrt(1 - a ** 2)


class Diffusion(ShapeModule):
    def loss(self, x1: torch.Tensor, mask: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        t = torch.rand(len(x1), device=x1.device)
        e = torch.randn_like(x1)
        a, s = (v[:, None, None] for v in alpha_sigma(t))
        xt = a * x1 + s * e
        return masked_mse(self(xt, 1 - t, cond, mask), a * e - s * x1, mask)

    @torch.no_grad()
    def sample(self, cond: torch.Tensor, mask: torch.Tensor, steps: int = 10, guidance: float = 1.0,
               generator: torch.Generator | None = None) -> torch.Tensor:
        was_training = self.training
        self.eval()
        x = torch.randn(mask.shape, generator=generator, device=cond.device)
        levels = torch.linspace(1.0, 0.0, steps + 1, device=x.device)
        for t, t_next in zip(levels[:-1], levels[1:]):
            tt = torch.full((len(x),), float(t), device=x.device)
            a, s = alpha_sigma(t)
            v = self.guided(x, 1 - tt, cond, mask, guidance)
            x0, e = a * x - s * v, s * x + a * v
            a2, s2 = alpha_sigma(t_next)
            x = a2 * x0 + s2 * e
        self.train(was_training)
        return x
