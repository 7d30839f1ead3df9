"""The `diffusion` generator: a v-prediction diffusion model of profile shapes with DDIM sampling,
in the flow's contract and representation (kinegen.generators.shapes.generator), so the flow is
compared with its own kind."""

from __future__ import annotations

from kinegen.generators.diffusion.module import Diffusion
from kinegen.generators.shapes.generator import ShapeGenerator


class DiffusionGenerator(ShapeGenerator):
    module_class = Diffusion
