"""The `flow` generator: conditional flow matching on profile shapes, one model for every class
(the shared fit / sample / save of kinegen.generators.shapes.generator), Euler or Heun sampler,
noise paired with the data independently (the first design) or by minibatch optimal transport;
optionally distilled into a few-step sampler by reflow (kinegen.generators.flow.reflow)."""

from __future__ import annotations

import torch
from torch.utils.data import TensorDataset

from kinegen.config_checks import require
from kinegen.errors import located
from kinegen.generators.flow.module import COUPLINGS, FlowMatching
from kinegen.generators.flow.reflow import student_of, teacher_pairs
from kinegen.generators.shapes.generator import ShapeGenerator
from kinegen.generators.shapes.selection import Choice

DISTILS = ("none", "reflow")


class FlowGenerator(ShapeGenerator):
    module_class = FlowMatching
    inner_overrides = {"distil": "none"}  # the sampler candidates are the teacher's

    def __init__(self, *args, sampler: str = "euler", coupling: str = "independent", distil: str = "none",
                 distil_pairs: int = 8, distil_steps: int = 1000, distil_sample_steps: int = 8, **kwargs) -> None:
        f = "generator.model."
        if sampler not in ("euler", "heun"):
            raise located(f"must be 'euler' or 'heun', got {sampler!r}", field=f + "sampler")
        if coupling not in COUPLINGS:
            raise located(f"must be one of {', '.join(COUPLINGS)}, got {coupling!r}", field=f + "coupling")
        require(distil in DISTILS, f + "distil", distil,
                "none (sample the fitted flow) | reflow (distil it into a few-step sampler)")
        for key, value in (("distil_pairs", distil_pairs), ("distil_steps", distil_steps),
                           ("distil_sample_steps", distil_sample_steps)):
            require(isinstance(value, int) and value >= 1, f + key, value, "an integer >= 1")
        super().__init__(*args, **kwargs)
        self.settings.update(sampler=sampler, coupling=coupling, distil=distil, distil_pairs=distil_pairs,
                             distil_steps=distil_steps, distil_sample_steps=distil_sample_steps)

    def sampler_options(self) -> dict:
        return {"method": self.settings["sampler"]}

    def module_options(self) -> dict:
        return {"coupling": self.settings["coupling"]}

    def sampling_settings(self) -> frozenset[str]:
        """Distilled: the student's steps only (the teacher's steps and guidance made its pairs);
        else the base's, with the integration method."""
        if self.settings["distil"] == "reflow":
            return frozenset({"distil_sample_steps"})
        base = super().sampling_settings()
        return base | {"sampler"} if base else base

    def resampled(self, settings) -> "FlowGenerator":
        if self.settings["distil"] == "none":
            return super().resampled(settings)
        other = self._with_settings(settings)
        other.sampler = Choice(other.settings["distil_sample_steps"], 1.0, self.sampler.scores, self.sampler.distilled)
        return other

    def _refine(self, rows: TensorDataset, seed: int, progress: bool) -> None:
        """With `distil: reflow`: the fitted flow's pairs (its sampler as chosen) teach a copy of it
        to sample in `distil_sample_steps` Euler steps; the copy becomes the model."""
        st = self.settings
        if st["distil"] == "none":
            return
        teacher, k, g = self.module, self.sampler.sample_steps, self.sampler.guidance
        pairs = teacher_pairs(teacher, rows, st["distil_pairs"] * len(rows), k, g, st["sampler"],
                              torch.Generator().manual_seed(seed + 1), progress)
        student = student_of(teacher, self._build(len(self.scheme.properties)), st["distil_steps"])
        self._train(student, pairs, st["distil_steps"], seed, progress)
        self.module = student.cpu().eval()
        self.sampler = Choice(st["distil_sample_steps"], 1.0, self.sampler.scores, distilled=f"{k}x{g:g}")
