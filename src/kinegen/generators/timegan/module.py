"""TimeGAN (Yoon, Jarrett, van der Schaar 2019) as a Lightning module with manual optimisation.

Faithful to the reference: five recurrent nets (supervisor one layer fewer), per-step sigmoid
outputs (logits for the discriminator), noise Z ~ U(0, 1) zeroed past each sequence's length,
the three phases (embedding, supervised, joint), loss weights 10*sqrt, 0.1, 100*sqrt and
100*moments, gamma = 1, two generator/embedder steps per discriminator step, the discriminator
updated only while its loss exceeds 0.15, and a separate Adam for each of the reference's solvers.
Deviation offered by option: `masked_losses=True` excludes padded steps from every loss.
Speed options that keep the mathematics: `rnn_impl` (fused CPU kernels) and `fused_adam`.
"""

from __future__ import annotations

import lightning as L
import torch

from kinegen.errors import KinegenError
from kinegen.generators.timegan import losses
from kinegen.nn.recurrent import RecurrentNet

PHASES = ("embedding", "supervised", "joint")


def length_mask(lengths: torch.Tensor, steps: int) -> torch.Tensor:
    """(B, T, 1) float mask, 1 on the first `length` steps of each sequence."""
    return (torch.arange(steps, device=lengths.device)[None, :] < lengths[:, None]).float().unsqueeze(-1)


class TimeGAN(L.LightningModule):
    def __init__(self, input_size: int = 1, hidden_size: int = 28, num_layers: int = 3, cell: str = "gru",
                 lr: float = 1e-3, gamma: float = 1.0, d_threshold: float = 0.15, generator_steps: int = 2,
                 supervised_weight: float = 100.0, moment_weight: float = 100.0,
                 embedder_supervised_weight: float = 0.1, masked_losses: bool = False,
                 rnn_impl: str = "auto", fused_adam: bool = True) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.automatic_optimization = False
        h, kw = hidden_size, {"cell": cell, "impl": rnn_impl}
        self.embedder = RecurrentNet(input_size, h, h, num_layers, **kw)
        self.recovery = RecurrentNet(h, h, input_size, num_layers, **kw)
        self.generator = RecurrentNet(input_size, h, h, num_layers, **kw)
        self.supervisor = RecurrentNet(h, h, h, num_layers - 1, **kw)
        self.discriminator = RecurrentNet(h, h, 1, num_layers, sigmoid=False, **kw)

    # -- helpers ----------------------------------------------------------------------------
    def noise(self, lengths: torch.Tensor, steps: int) -> torch.Tensor:
        """Z ~ U(0, 1) of the data's dimension, zero past each length (as the reference)."""
        z = torch.rand(len(lengths), steps, self.hparams.input_size, device=lengths.device)
        return z * length_mask(lengths, steps)

    def synthesize(self, z: torch.Tensor) -> torch.Tensor:
        """X^ = R(S(G(Z))), in the scaled [0, 1] space."""
        return self.recovery(self.supervisor(self.generator(z)))

    def _mask(self, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor | None:
        return length_mask(lengths, x.shape[1]) if self.hparams.masked_losses else None

    def _noise_for(self, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        """Unmasked (reference) training sees padded data, so every sequence is full length."""
        if not self.hparams.masked_losses:
            lengths = torch.full_like(lengths, x.shape[1])
        return self.noise(lengths, x.shape[1])

    def configure_optimizers(self):
        # fused=True: one kernel per step for all parameters (same update rule, far fewer ops).
        fused = self.hparams.fused_adam or None
        adam = lambda *nets: torch.optim.Adam([p for n in nets for p in n.parameters()], lr=self.hparams.lr,
                                              fused=fused)
        # The reference's five solvers: E0 (embedding), GS (supervised), G, E (joint), D.
        return [adam(self.embedder, self.recovery), adam(self.generator, self.supervisor),
                adam(self.generator, self.supervisor), adam(self.embedder, self.recovery),
                adam(self.discriminator)]

    def _step(self, optimizer, loss: torch.Tensor, phase: str) -> None:
        """One solver's update; a loss gone non-finite stops the run with what to change, instead of
        training on to a model whose every sample is empty (lr=1e30 did that without a word)."""
        if not torch.isfinite(loss.detach()).all():
            raise KinegenError(f"field 'model.lr': the {phase} loss became {float(loss.detach()):g} at step "
                               f"{self.global_step}: training diverged; lower model.lr (now {self.hparams.lr:g})")
        optimizer.zero_grad()
        self.manual_backward(loss)
        optimizer.step()

    # -- losses -----------------------------------------------------------------------------
    def embedder_losses(self, x, mask, supervised: bool = True):
        """E_loss_T0 and (unless `supervised=False`, as the embedding phase needs) G_loss_S."""
        h = self.embedder(x)
        e_loss0 = losses.embedding_loss(x, self.recovery(h), mask)
        g_loss_s = losses.supervised_loss(h, self.supervisor(h), mask) if supervised else None
        return e_loss0, g_loss_s

    def generator_loss(self, x, lengths, mask):
        p = self.hparams
        h = self.embedder(x)
        e_hat = self.generator(self._noise_for(x, lengths))
        h_hat = self.supervisor(e_hat)
        x_hat = self.recovery(h_hat)
        g_loss_u = losses.bce_with_logits(self.discriminator(h_hat), 1.0, mask)
        g_loss_u_e = losses.bce_with_logits(self.discriminator(e_hat), 1.0, mask)
        g_loss_s = losses.supervised_loss(h, self.supervisor(h), mask)
        g_loss_v = losses.moment_loss(x_hat, x, mask)
        total = (g_loss_u + p.gamma * g_loss_u_e + p.supervised_weight * torch.sqrt(g_loss_s)
                 + p.moment_weight * g_loss_v)
        return total, {"g_loss_u": g_loss_u, "g_loss_s": g_loss_s, "g_loss_v": g_loss_v}

    def discriminator_loss(self, x, lengths, mask):
        h = self.embedder(x)
        e_hat = self.generator(self._noise_for(x, lengths))
        h_hat = self.supervisor(e_hat)
        return losses.discriminator_loss(self.discriminator(h), self.discriminator(h_hat),
                                         self.discriminator(e_hat), self.hparams.gamma, mask)

    # -- training ---------------------------------------------------------------------------
    def training_step(self, batch: dict, batch_idx: int) -> None:
        opt_e0, opt_gs, opt_g, opt_e, opt_d = self.optimizers()
        phase, xs, ls = batch["phase"], batch["x"], batch["lengths"]
        p = self.hparams
        if phase == "embedding":
            x, lengths = xs[0], ls[0]
            # The reference runs only E0_solver here: no supervisor pass.
            e_loss0, _ = self.embedder_losses(x, self._mask(x, lengths), supervised=False)
            self._step(opt_e0, e_loss0, phase)
            self.log("embedding/e_loss_t0", (e_loss0 / 10) ** 2, prog_bar=True)
        elif phase == "supervised":
            x, lengths = xs[0], ls[0]
            mask = self._mask(x, lengths)
            with torch.no_grad():
                h = self.embedder(x)
            g_loss_s = losses.supervised_loss(h, self.supervisor(h), mask)
            self._step(opt_gs, g_loss_s, phase)
            self.log("supervised/g_loss_s", g_loss_s, prog_bar=True)
        else:
            for k in range(p.generator_steps):
                x, lengths = xs[k], ls[k]
                mask = self._mask(x, lengths)
                g_loss, parts = self.generator_loss(x, lengths, mask)
                self._step(opt_g, g_loss, phase)
                e_loss0, g_loss_s = self.embedder_losses(x, mask)
                self._step(opt_e, e_loss0 + p.embedder_supervised_weight * g_loss_s, phase)
            x, lengths = xs[-1], ls[-1]
            mask = self._mask(x, lengths)
            d_loss = self.discriminator_loss(x, lengths, mask)
            if d_loss.item() > p.d_threshold:
                self._step(opt_d, d_loss, phase)
            self.log_dict({"joint/d_loss": d_loss.detach(), "joint/g_loss_u": parts["g_loss_u"].detach()},
                          prog_bar=True)
            self.log_dict({"joint/g_loss_s": parts["g_loss_s"].detach(), "joint/g_loss_v": parts["g_loss_v"].detach(),
                           "joint/e_loss_t0": (e_loss0.detach() / 10) ** 2})

    @torch.no_grad()
    def generate(self, lengths: torch.Tensor, steps: int) -> torch.Tensor:
        """Scaled synthetic sequences (N, steps, input_size) for the given lengths; the train/eval mode is kept."""
        was_training = self.training
        self.eval()
        lengths = lengths.to(self.device)
        out = self.synthesize(self.noise(lengths, steps))
        self.train(was_training)
        return out
