"""Conditional flow matching (rectified flow) on profile shapes.

Training pairs noise x0 ~ N(0, I) with a data shape x1 on the straight path
x_t = (1 - t) x0 + t x1 and regresses the network's velocity onto x1 - x0 (Lipman et al. 2023;
Liu et al. 2023), over the valid samples. Classifier-free guidance (Ho & Salimans 2022):
v = v_null + guidance (v_cond - v_null). Sampling integrates the ODE from t = 0 to 1 with Euler
or Heun steps.

`coupling`: "independent" (each data shape with its own noise draw: the first design), "ot"
(minibatch optimal transport, Tong et al. 2024; Pooladian et al. 2023: the batch's noise draws
assigned to its shapes by the least total squared distance over the valid samples, an exact
assignment), which straightens the paths the ODE follows so that fewer sampler steps stray less,
or "ot_within" (the same assignment within each group of rows of one property setting, so the
noise a class is trained from stays N(0, I) given the class). Measured (conf/ablation/sampler.yaml,
one seed): "ot" across the surrogate's four classes made the flow told apart on 24 of 28 cells
against 13 for independent noise, since pairing ignores the condition.
"""

from __future__ import annotations

from collections.abc import Iterator

import torch
from scipy.optimize import linear_sum_assignment

from kinegen.generators.shapes.module import ShapeModule, masked_mse

COUPLINGS = ("independent", "ot", "ot_within")
# rows integrated together when sampling: on two CPU cores, 1000 rows in chunks of 250 sampled about
# a quarter faster than in one batch (their activations fit the cache; benchmarks/RESULTS.md)
SAMPLE_CHUNK = 250
ADAMS_BASHFORTH = {1: (1.0,), 2: (1.5, -0.5), 3: (23 / 12, -16 / 12, 5 / 12)}  # weights of the latest velocities, newest first


def ot_paired(x0: torch.Tensor, x1: torch.Tensor, mask: torch.Tensor, groups: torch.Tensor | None = None) -> torch.Tensor:
    """x0's rows reordered so that row i is the noise draw assigned to x1's row i by the exact
    minimum-cost assignment of squared distances over the valid samples; with `groups` (a key row
    per data row) a data row takes only a noise draw of its own group's rows."""
    a, b, m = (v.flatten(1).detach().double().cpu() for v in (x0, x1, mask))
    cost = ((b * m) ** 2).sum(1)[:, None] + m @ (a ** 2).T - 2 * (b * m) @ a.T  # data i vs noise j
    if groups is not None:
        g = groups.detach().double().cpu()
        other = (g[:, None, :] != g[None, :, :]).any(-1)
        cost = torch.where(other, cost.abs().max() * 10 + 1e6, cost)
    _, noise = linear_sum_assignment(cost.numpy())
    return x0[torch.as_tensor(noise, device=x0.device)]


class FlowMatching(ShapeModule):
    def __init__(self, *args, coupling: str = "independent", **kwargs) -> None:
        super().__init__(*args, **kwargs)

    def loss(self, x1: torch.Tensor, mask: torch.Tensor, cond: torch.Tensor, x0: torch.Tensor | None = None,
             t: torch.Tensor | None = None) -> torch.Tensor:
        """Flow matching on one batch; `x0`: each shape's own noise (a distillation pair, kinegen.
        generators.flow.distil), else drawn here and paired by `coupling`; `t`: each row's time (a
        progressive-distillation target), else uniform."""
        if t is None:
            t = torch.rand(len(x1), device=x1.device)
        coupling = self.hparams.get("coupling", "independent")
        if x0 is None:
            x0 = torch.randn_like(x1)
            if coupling != "independent":
                x0 = ot_paired(x0, x1, mask, cond[:, : self.hparams.n_props + 1] if coupling == "ot_within" else None)
        xt = (1 - t)[:, None, None] * x0 + t[:, None, None] * x1
        return masked_mse(self(xt, t, cond, mask), x1 - x0, mask)

    @torch.no_grad()
    def sample(self, cond: torch.Tensor, mask: torch.Tensor, steps: int = 8, guidance: float = 1.0,
               generator: torch.Generator | None = None, method: str = "euler") -> torch.Tensor:
        return self.integrate(torch.randn(mask.shape, generator=generator, device=cond.device), cond, mask, steps,
                              guidance, method)

    @torch.no_grad()
    def states(self, x: torch.Tensor, cond: torch.Tensor, mask: torch.Tensor, steps: int = 8,
               guidance: float = 1.0, method: str = "euler") -> Iterator[torch.Tensor]:
        """The ODE's states from the noise x at t = 0, one per step (t = 1/steps, ..., 1), yielded so
        that sampling keeps only the last and progressive distillation every one. `method`: euler
        (one network pass a step, first order), heun (two, second order), ab2 / ab3 (Adams-Bashforth:
        one pass a step, second / third order from the steps before's velocities; ab2's first step
        Euler's, ab3's first Heun's and its second ab2's: ab3 takes one pass more)."""
        was_training = self.training
        self.eval()
        dt = 1.0 / steps
        order = {"ab2": 2, "ab3": 3}.get(method, 1)
        before: list[torch.Tensor] = []  # the latest velocities, newest first
        try:
            for i in range(steps):
                t = torch.full((len(x),), i * dt, device=x.device)
                v = self.guided(x, t, cond, mask, guidance)
                before = [v, *before][:order]
                if (method == "heun" and i < steps - 1) or (method == "ab3" and i == 0 and steps > 1):
                    # ab3's first step Heun's: an Euler start's error would leave it second order
                    step = 0.5 * (v + self.guided(x + dt * v, t + dt, cond, mask, guidance))
                elif len(before) == 1:  # Euler (and the multistep methods' first step)
                    step = v
                else:
                    step = sum(c * u for c, u in zip(ADAMS_BASHFORTH[len(before)], before))
                x = x + dt * step
                yield x
        finally:
            self.train(was_training)

    def integrate(self, x: torch.Tensor, cond: torch.Tensor, mask: torch.Tensor, steps: int = 8,
                  guidance: float = 1.0, method: str = "euler", chunk: int | None = None) -> torch.Tensor:
        """The ODE from the noise x at t = 0 to a shape at t = 1, `chunk` rows at a time (default
        SAMPLE_CHUNK on a CPU, all at once on a GPU): each row's path is its own, so the result is the
        same, and a chunk's activations stay in the cache."""
        if chunk is None:
            chunk = SAMPLE_CHUNK if x.device.type == "cpu" else max(1, len(x))
        out = []
        for i in range(0, len(x), chunk):
            for last in self.states(x[i:i + chunk], cond[i:i + chunk], mask[i:i + chunk], steps, guidance, method):
                pass
            out.append(last)
        return torch.cat(out) if out else x
