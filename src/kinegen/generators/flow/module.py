"""Conditional flow matching (rectified flow) on profile shapes, as a LightningModule.

Training pairs noise x0 ~ N(0, I) with a data shape x1 on the straight path
x_t = (1 - t) x0 + t x1 and regresses the network's velocity onto x1 - x0 (Lipman et al. 2023;
Liu et al. 2023). The property part of the condition is replaced by a null condition with
probability `p_uncond`, so one network gives both the conditional and the unconditional field
for classifier-free guidance (Ho & Salimans 2022): v = v_null + guidance (v_cond - v_null).
Sampling integrates the ODE from t = 0 to 1 with Euler or Heun steps.
"""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F

from kinegen.generators.flow.unet import UNet1D

def null_condition(cond: torch.Tensor) -> torch.Tensor:
    """The same condition with the properties and their flag zeroed (duration kept).

    A condition row is (properties on [0, 1]..., "properties given" flag, standardised log duration).
    """
    out = cond.clone()
    out[:, :-1] = 0
    return out


class FlowMatching(L.LightningModule):
    def __init__(self, channels: int = 32, embed_dim: int = 64, lr: float = 2e-3, p_uncond: float = 0.1,
                 max_steps: int = 3000, n_props: int = 2) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.net = UNet1D(n_props + 2, channels, embed_dim)

    def forward(self, x: torch.Tensor, t: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        return self.net(x, t, cond)

    def training_step(self, batch, batch_idx: int) -> torch.Tensor:
        x1, cond = batch
        drop = torch.rand(len(cond), device=cond.device) < self.hparams.p_uncond
        cond = torch.where(drop[:, None], null_condition(cond), cond)
        t = torch.rand(len(x1), device=x1.device)
        x0 = torch.randn_like(x1)
        xt = (1 - t)[:, None, None] * x0 + t[:, None, None] * x1
        loss = F.mse_loss(self(xt, t, cond), x1 - x0)
        self.log("train/cfm_loss", loss, prog_bar=True)
        return loss

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr, weight_decay=1e-4)
        sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(1, self.hparams.max_steps))
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}

    @torch.no_grad()
    def velocity(self, x: torch.Tensor, t: float, cond: torch.Tensor, guidance: float) -> torch.Tensor:
        tt = torch.full((len(x),), float(t), device=x.device, dtype=x.dtype)
        v = self(x, tt, cond)
        if guidance == 1.0:
            return v
        v_null = self(x, tt, null_condition(cond))
        return v_null + guidance * (v - v_null)

    @torch.no_grad()
    def sample(self, cond: torch.Tensor, grid: int, steps: int = 16, method: str = "heun", guidance: float = 1.0,
               generator: torch.Generator | None = None) -> torch.Tensor:
        """(B, properties + 2) -> (B, 1, grid) shapes in the model's standardised units."""
        was_training = self.training
        self.eval()
        x = torch.randn(len(cond), 1, grid, generator=generator, device=cond.device)
        dt = 1.0 / steps
        for i in range(steps):
            t = i * dt
            v = self.velocity(x, t, cond, guidance)
            if method == "heun" and i < steps - 1:
                v = 0.5 * (v + self.velocity(x + dt * v, t + dt, cond, guidance))
            x = x + dt * v
        self.train(was_training)
        return x
