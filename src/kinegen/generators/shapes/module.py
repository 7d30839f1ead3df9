"""What every denoising shape model shares, as a LightningModule: the U-Net, the condition dropped
for classifier-free guidance, the optimiser, an optional EMA of the weights, masked losses.

A condition row is (properties on [0, 1]..., "properties given" flag, standardised log duration),
and for a person-aware model (`n_persons` > 0) the person's embedding after them: a learnt vector
per training person, row 0 the "no person given" vector that a trial's person is replaced by with
probability `p_person` in training (person dropout), so the model also learns the population.
A batch is (x, mask, cond, person[, given...]): x (B, 1, G) in standardised units, mask (B, 1, G) of the valid
samples, person (B,) each trial's person index + 1 (0: none); a masked model reads the mask and
each sample's phase as two more input channels.
Subclasses give the objective (`loss`) and the sampler (`sample`).
"""

from __future__ import annotations

from abc import abstractmethod

import lightning as L
import torch
from torch import nn

from kinegen.generators.shapes.unet import UNet1D


def null_condition(cond: torch.Tensor, n_props: int) -> torch.Tensor:
    """The same condition with the properties and their flag zeroed (duration and person kept)."""
    out = cond.clone()
    out[:, : n_props + 1] = 0
    return out


def masked_mse(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean squared error over the valid samples only (all of them on a phase grid)."""
    return ((pred - target) ** 2 * mask).sum() / mask.sum().clamp_min(1)


def phase_channel(mask: torch.Tensor) -> torch.Tensor:
    """Each valid sample's sample-centred phase of its own profile, (i + 0.5) / n (0 past the end):
    a convolution sees where in the movement it is without a receptive field spanning the profile."""
    n = mask.sum(-1, keepdim=True).clamp_min(1)
    return (torch.cumsum(mask, -1) - 0.5) / n * mask


class ShapeModule(L.LightningModule):
    def __init__(self, channels: int = 32, embed_dim: int = 64, lr: float = 2e-3, p_uncond: float = 0.1,
                 max_steps: int = 3000, n_props: int = 2, masked: bool = False, ema: float = 0.0,
                 n_persons: int = 0, person_dim: int = 8, p_person: float = 0.2) -> None:
        super().__init__()
        self.save_hyperparameters()
        extra = person_dim if n_persons else 0
        self.persons = nn.Embedding(n_persons + 1, person_dim) if n_persons else None
        if self.persons is not None:
            nn.init.normal_(self.persons.weight, std=0.1)
        self.net = UNet1D(n_props + 2 + extra, channels, embed_dim, in_channels=3 if masked else 1)
        self._ema: dict[str, torch.Tensor] = {}  # not a registered buffer: the saved weights are the averaged ones

    def forward(self, x: torch.Tensor, t: torch.Tensor, cond: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        if not self.hparams.masked:
            return self.net(x, t, cond)
        return self.net(torch.cat([x, mask, phase_channel(mask)], dim=1), t, cond)

    def dropped(self, cond: torch.Tensor) -> torch.Tensor:
        """The batch's conditions with each row's properties dropped with probability p_uncond."""
        drop = torch.rand(len(cond), device=cond.device) < self.hparams.p_uncond
        return torch.where(drop[:, None], null_condition(cond, self.hparams.n_props), cond)

    def with_person(self, cond: torch.Tensor, vectors: torch.Tensor | None) -> torch.Tensor:
        """(B, properties + 2) conditions with each row's person embedding appended (a model without
        persons: unchanged)."""
        return cond if self.persons is None else torch.cat([cond, vectors], dim=-1)

    def person_condition(self, cond: torch.Tensor, person: torch.Tensor) -> torch.Tensor:
        """Conditions with the embedding of each row's person index appended (0: none); unchanged
        for a model without persons."""
        return cond if self.persons is None else self.with_person(cond, self.persons(person))

    def person_table(self) -> torch.Tensor:
        """(persons, person_dim) the learnt embeddings of the training persons (row 0, "none", left out)."""
        return self.persons.weight[1:].detach()

    @abstractmethod
    def loss(self, x1: torch.Tensor, mask: torch.Tensor, cond: torch.Tensor, *given: torch.Tensor) -> torch.Tensor:
        """The objective on one batch (conditions already dropped); `given`: a batch's further
        tensors (a distillation pair's noise)."""

    @abstractmethod
    def sample(self, cond: torch.Tensor, mask: torch.Tensor, steps: int, guidance: float,
               generator: torch.Generator | None = None, **options) -> torch.Tensor:
        """(B, properties + 2 [+ person_dim]) conditions and (B, 1, G) masks -> (B, 1, G) in standardised units."""

    def training_step(self, batch, batch_idx: int) -> torch.Tensor:
        x1, mask, cond, person, *given = batch
        if self.persons is not None:  # a p_person share of the rows as "no person given" (index 0)
            keep = torch.rand(len(person), device=person.device) >= self.hparams.p_person
            person = torch.where(keep, person, torch.zeros_like(person))
        loss = self.loss(x1, mask, self.person_condition(self.dropped(cond), person), *given)
        self.log("train/loss", loss, prog_bar=True)
        return loss

    def guided(self, x: torch.Tensor, t: torch.Tensor, cond: torch.Tensor, mask: torch.Tensor,
               guidance: float) -> torch.Tensor:
        """The network's output with classifier-free guidance: null + guidance (cond - null)."""
        out = self(x, t, cond, mask)
        if guidance == 1.0:
            return out
        null = self(x, t, null_condition(cond, self.hparams.n_props), mask)
        return null + guidance * (out - null)

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr, weight_decay=1e-4)
        sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(1, self.hparams.max_steps))
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}

    # ---- EMA of the weights (decay `ema`; 0: off), warmed up as min(decay, (1 + k) / (10 + k))
    @torch.no_grad()
    def on_train_batch_end(self, outputs, batch, batch_idx: int) -> None:
        decay = float(self.hparams.ema)
        if decay <= 0:
            return
        k = self.global_step
        d = min(decay, (1 + k) / (10 + k))
        for name, p in self.named_parameters():
            if name not in self._ema:
                self._ema[name] = p.detach().clone()
            else:
                self._ema[name].lerp_(p.detach(), 1 - d)

    @torch.no_grad()
    def on_train_end(self) -> None:
        """The averaged weights become the model's (what is sampled and saved)."""
        for name, p in self.named_parameters():
            if name in self._ema:
                p.copy_(self._ema[name])
        self._ema.clear()
