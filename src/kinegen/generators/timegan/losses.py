"""TimeGAN losses (Yoon et al. 2019, reference code) with an optional mask over padded steps.

With mask=None every time step counts, as in the reference; with a (B, T, 1) mask of valid steps
the padding is not learned as data (option `model.masked_losses`).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F


def masked_mean(values: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    if mask is None:
        return values.mean()
    mask = mask.expand_as(values)
    return (values * mask).sum() / mask.sum().clamp_min(1.0)


def mse(a: torch.Tensor, b: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    if mask is None:
        return F.mse_loss(a, b)  # the same mean, as one op each way instead of four
    return masked_mean((a - b) ** 2, mask)


def bce_with_logits(logits: torch.Tensor, target: float, mask: torch.Tensor | None = None) -> torch.Tensor:
    labels = torch.full_like(logits, target)
    return masked_mean(F.binary_cross_entropy_with_logits(logits, labels, reduction="none"), mask)


def supervised_loss(h: torch.Tensor, h_supervised: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    """MSE between H[:, 1:] and S(H)[:, :-1]: the supervisor predicts the next latent step."""
    step_mask = None if mask is None else mask[:, 1:]
    return mse(h[:, 1:], h_supervised[:, :-1], step_mask)


def moment_loss(x_hat: torch.Tensor, x: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    """|std gap| + |mean gap| of per-step moments over the batch, std = sqrt(var + 1e-6)."""
    if mask is None:
        std_gap = (torch.sqrt(x_hat.var(dim=0, unbiased=False) + 1e-6)
                   - torch.sqrt(x.var(dim=0, unbiased=False) + 1e-6)).abs().mean()
        mean_gap = (x_hat.mean(dim=0) - x.mean(dim=0)).abs().mean()
        return std_gap + mean_gap
    m = mask.expand_as(x)
    count = m.sum(dim=0)
    valid = count > 0
    denom = count.clamp_min(1.0)

    def moments(v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean = (v * m).sum(dim=0) / denom
        var = (((v - mean) ** 2) * m).sum(dim=0) / denom
        return mean, torch.sqrt(var + 1e-6)

    mean_hat, std_hat = moments(x_hat)
    mean, std = moments(x)
    return ((std_hat - std).abs()[valid].mean() + (mean_hat - mean).abs()[valid].mean())


def embedding_loss(x: torch.Tensor, x_tilde: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    """10 * sqrt(MSE(X, X~)): the autoencoder's reconstruction term."""
    return 10.0 * torch.sqrt(mse(x, x_tilde, mask))


def discriminator_loss(y_real: torch.Tensor, y_fake: torch.Tensor, y_fake_e: torch.Tensor, gamma: float,
                       mask: torch.Tensor | None = None) -> torch.Tensor:
    return (bce_with_logits(y_real, 1.0, mask) + bce_with_logits(y_fake, 0.0, mask)
            + gamma * bce_with_logits(y_fake_e, 0.0, mask))
