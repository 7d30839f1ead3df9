"""Run a manual-optimisation LightningModule's training_step without a Trainer.

For benchmarks and unit tests that time or inspect single steps: plain torch optimisers stand in
for Lightning's wrappers, backward is plain autograd, logging is dropped.
"""

from __future__ import annotations

import lightning as L


class PlainOptimizer:
    """The two methods training_step calls on Lightning's optimizer wrapper."""

    def __init__(self, optimizer) -> None:
        self.optimizer = optimizer

    def zero_grad(self) -> None:
        self.optimizer.zero_grad()

    def step(self) -> None:
        self.optimizer.step()


def standalone(module: L.LightningModule) -> L.LightningModule:
    optimizers = module.configure_optimizers()
    wrapped = [PlainOptimizer(o) for o in (optimizers if isinstance(optimizers, (list, tuple)) else [optimizers])]
    module.optimizers = lambda: wrapped
    module.manual_backward = lambda loss: loss.backward()
    module.log = module.log_dict = lambda *args, **kwargs: None
    return module
