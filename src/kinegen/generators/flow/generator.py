"""The `flow` generator: conditional flow matching on profile shapes, one model for every class
(the shared fit / sample / save of kinegen.generators.shapes.generator), Euler or Heun sampler,
noise paired with the data independently (the first design) or by minibatch optimal transport."""

from __future__ import annotations

from kinegen.errors import located
from kinegen.generators.flow.module import COUPLINGS, FlowMatching
from kinegen.generators.shapes.generator import ShapeGenerator


class FlowGenerator(ShapeGenerator):
    module_class = FlowMatching

    def __init__(self, *args, sampler: str = "euler", coupling: str = "independent", **kwargs) -> None:
        if sampler not in ("euler", "heun"):
            raise located(f"must be 'euler' or 'heun', got {sampler!r}", field="generator.model.sampler")
        if coupling not in COUPLINGS:
            raise located(f"must be one of {', '.join(COUPLINGS)}, got {coupling!r}", field="generator.model.coupling")
        super().__init__(*args, **kwargs)
        self.settings["sampler"] = sampler
        self.settings["coupling"] = coupling

    def sampler_options(self) -> dict:
        return {"method": self.settings["sampler"]}

    def module_options(self) -> dict:
        return {"coupling": self.settings["coupling"]}
