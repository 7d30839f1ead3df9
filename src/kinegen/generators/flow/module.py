"""Conditional flow matching (rectified flow) on profile shapes.

Training pairs noise x0 ~ N(0, I) with a data shape x1 on the straight path
x_t = (1 - t) x0 + t x1 and regresses the network's velocity onto x1 - x0 (Lipman et al. 2023;
Liu et al. 2023), over the valid samples. Classifier-free guidance (Ho & Salimans 2022):
v = v_null + guidance (v_cond - v_null). Sampling integrates the ODE from t = 0 to 1 with Euler
or Heun steps.
"""

from __future__ import annotations

import torch

from kinegen.generators.shapes.module import ShapeModule, masked_mse


class FlowMatching(ShapeModule):
    def loss(self, x1: torch.Tensor, mask: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        t = torch.rand(len(x1), device=x1.device)
        x0 = torch.randn_like(x1)
        xt = (1 - t)[:, None, None] * x0 + t[:, None, None] * x1
        return masked_mse(self(xt, t, cond, mask), x1 - x0, mask)

    @torch.no_grad()
    def sample(self, cond: torch.Tensor, mask: torch.Tensor, steps: int = 8, guidance: float = 1.0,
               generator: torch.Generator | None = None, method: str = "euler") -> torch.Tensor:
        was_training = self.training
        self.eval()
        x = torch.randn(mask.shape, generator=generator, device=cond.device)
        dt = 1.0 / steps
        for i in range(steps):
            t = torch.full((len(x),), i * dt, device=x.device)
            v = self.guided(x, t, cond, mask, guidance)
            if method == "heun" and i < steps - 1:
                v = 0.5 * (v + self.guided(x + dt * v, t + dt, cond, mask, guidance))
            x = x + dt * v
        self.train(was_training)
        return x
