"""The `flow` generator: conditional flow matching on profile shapes, one model for every class
(the shared fit / sample / save of kinegen.generators.shapes.generator), an Adams-Bashforth, Euler or Heun sampler,
noise paired with the data independently (the first design) or by minibatch optimal transport;
optionally distilled into a few-step sampler by reflow or progressive distillation
(kinegen.generators.flow.distil)."""

from __future__ import annotations

import torch
from torch.utils.data import TensorDataset

from kinegen.config_checks import require
from kinegen.errors import located
from kinegen.generators.flow.module import COUPLINGS, FlowMatching
from kinegen.generators.flow.distil import drawn_rows, halving_targets, student_of, teacher_pairs
from kinegen.generators.shapes.generator import ShapeGenerator
from kinegen.generators.shapes.selection import AUTO, Choice

DISTILS = ("none", "reflow", "progressive")


def check_halving(steps: int, target: int) -> None:
    """A located error unless halving the teacher's `steps` reaches `target` (progressive distillation)."""
    ratio = steps // target if target < steps and steps % target == 0 else 0
    if ratio < 2 or ratio & (ratio - 1):
        raise located(f"progressive distillation halves the teacher's {steps} steps; {target} is not {steps} over a "
                      "power of 2", field="generator.model.distil_sample_steps")


SAMPLERS = ("euler", "heun", "ab2", "ab3")  # the ODE's integration methods (FlowMatching.states)


class FlowGenerator(ShapeGenerator):
    module_class = FlowMatching
    inner_overrides = {"distil": "none"}  # the sampler candidates are the teacher's

    def __init__(self, *args, sampler: str = "euler", coupling: str = "independent", distil: str = "none",
                 distil_pairs: int = 8, distil_steps: int = 1000, distil_sample_steps: int = 8,
                 distil_lr: float | None = None, **kwargs) -> None:
        f = "generator.model."
        if sampler not in SAMPLERS:
            raise located(f"must be one of {', '.join(SAMPLERS)}, got {sampler!r}", field=f + "sampler")
        if coupling not in COUPLINGS:
            raise located(f"must be one of {', '.join(COUPLINGS)}, got {coupling!r}", field=f + "coupling")
        require(distil in DISTILS, f + "distil", distil, "none (sample the fitted flow) | reflow | progressive "
                "(distil it into a few-step sampler)")
        require(distil_lr is None or (isinstance(distil_lr, (int, float)) and distil_lr > 0), f + "distil_lr",
                distil_lr, "a learning rate > 0, or null (the fit's lr)")
        for key, value in (("distil_pairs", distil_pairs), ("distil_steps", distil_steps),
                           ("distil_sample_steps", distil_sample_steps)):
            require(isinstance(value, int) and value >= 1, f + key, value, "an integer >= 1")
        super().__init__(*args, **kwargs)
        self.settings.update(sampler=sampler, coupling=coupling, distil=distil, distil_pairs=distil_pairs,
                             distil_steps=distil_steps, distil_sample_steps=distil_sample_steps, distil_lr=distil_lr)
        if distil == "progressive" and self.settings["sample_steps"] != AUTO:
            check_halving(self.settings["sample_steps"], distil_sample_steps)

    def sampler_options(self) -> dict:
        """A progressive student learnt two of its teacher's Euler steps in one: it is sampled by Euler."""
        return {"method": "euler" if self.settings["distil"] == "progressive" else self.settings["sampler"]}

    def module_options(self) -> dict:
        return {"coupling": self.settings["coupling"]}

    def sampling_settings(self) -> frozenset[str]:
        """Distilled: the student's steps only (the teacher's steps and guidance made its pairs);
        else the base's, with the integration method."""
        if self.settings["distil"] == "reflow":
            return frozenset({"distil_sample_steps"})
        if self.settings["distil"] == "progressive":  # each halving is its own student
            return frozenset()
        base = super().sampling_settings()
        return base | {"sampler"} if base else base

    def _sampler_after(self, fitted: Choice) -> Choice:
        """A distilled flow's sampler is its student's: its steps, guidance 1 (in the pairs already)."""
        if self.settings["distil"] == "none":
            return super()._sampler_after(fitted)
        return Choice(self.settings["distil_sample_steps"], 1.0, fitted.scores, fitted.distilled)

    def _refine(self, rows: TensorDataset, seed: int, progress: bool) -> None:
        """With `distil`: the fitted flow (its sampler as set or chosen) teaches a copy of it to sample
        in `distil_sample_steps` Euler steps, by reflow (its pairs, one student) or progressively
        (halving the steps, one student per halving, `distil_steps` each); the last student becomes
        the model."""
        st = self.settings
        if st["distil"] == "none":
            return
        k, g, target = self.sampler.sample_steps, self.sampler.guidance, st["distil_sample_steps"]
        n, gen = st["distil_pairs"] * len(rows), torch.Generator().manual_seed(seed + 1)
        if st["distil"] == "reflow":
            pairs = teacher_pairs(self.module, rows, n, k, g, st["sampler"], gen, progress)
            self.module = self._student(pairs, seed, progress)
        else:
            check_halving(k, target)
            drawn, steps, guidance = drawn_rows(self.module, rows, n, gen), k, g
            while steps > target:
                self.module = self._student(halving_targets(self.module, drawn, steps, guidance, progress), seed,
                                            progress)
                steps, guidance = steps // 2, 1.0
        self.sampler = Choice(target, 1.0, self.sampler.scores, distilled=f"{k}x{g:g}")

    def _student(self, pairs: TensorDataset, seed: int, progress: bool):
        """A copy of the model trained `distil_steps` on distillation pairs."""
        st = self.settings
        student = student_of(self.module, self._build(len(self.scheme.properties)), st["distil_steps"], st["distil_lr"])
        self._train(student, pairs, st["distil_steps"], seed, progress)
        return student.cpu().eval()
