"""The `flow` generator: conditional flow matching on profile shapes, one model for every class
(the shared fit / sample / save of kinegen.generators.shapes.generator), Euler or Heun sampler."""

from __future__ import annotations

from kinegen.errors import located
from kinegen.generators.flow.module import FlowMatching
from kinegen.generators.shapes.generator import ShapeGenerator


class FlowGenerator(ShapeGenerator):
    module_class = FlowMatching

    def __init__(self, *args, sampler: str = "euler", **kwargs) -> None:
        if sampler not in ("euler", "heun"):
            raise located(f"must be 'euler' or 'heun', got {sampler!r}", field="generator.model.sampler")
        super().__init__(*args, **kwargs)
        self.settings["sampler"] = sampler

    def sampler_options(self) -> dict:
        return {"method": self.settings["sampler"]}
