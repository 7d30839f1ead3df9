"""Sampler settings (steps, guidance) of a shape model chosen on an inner split of the training part.

The model is fitted once more on half of every person's trials (kinegen.generators.persons.
person_halves); each candidate samples as many profiles per class as the other half has and is
scored by the battery's own trial-level tests on those new trials of the same people: gradient
boosting AUC on the shape features and on the native-rate features (kinegen.evaluation.two_sample,
random folds), their mean. Of the candidates within `tolerance` of the best score the cheapest
(network passes per profile: steps, twice with guidance != 1) is taken, so fewer steps are used only
where the inner split cannot tell them from more. Held-out people are never read.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation.two_sample import classifier_auc, native_features, shape_features

AUTO = "auto"


@dataclass(frozen=True)
class Candidate:
    sample_steps: int
    guidance: float

    @property
    def passes(self) -> int:
        """Network evaluations per profile: the cost being minimised."""
        return self.sample_steps * (1 if self.guidance == 1.0 else 2)


@dataclass
class Choice:
    sample_steps: int
    guidance: float
    scores: dict = field(default_factory=dict)  # "<steps>x<guidance>" -> inner score ({}: a fixed setting)
    distilled: str = ""  # "<steps>x<guidance>": the teacher's sampler this one was distilled from ("": none)

    def line(self) -> str:
        if not self.scores:
            how = f"fixed: {self.sample_steps} steps, guidance {self.guidance:g}"
        else:
            listed = ", ".join(f"{k} {v:.3f}" for k, v in self.scores.items())
            how = f"chosen on an inner split: {self.sample_steps} steps, guidance {self.guidance:g} ({listed})"
        if not self.distilled:
            return how
        return f"{self.sample_steps} steps distilled from the teacher's {self.distilled} ({how.split(':')[0]})"


def candidates(steps, guidance, grid_steps: list[int], grid_guidance: list[float]) -> list[Candidate]:
    """Every (steps, guidance) to try: a fixed setting is its own single value, `auto` its grid."""
    ks = [int(s) for s in grid_steps] if steps == AUTO else [int(steps)]
    gs = [float(g) for g in grid_guidance] if guidance == AUTO else [float(guidance)]
    return sorted((Candidate(k, g) for k in ks for g in gs), key=lambda c: (c.passes, c.sample_steps))


def inner_score(drawn: list[np.ndarray], held: list[np.ndarray], fs: float, seed: int) -> float:
    """Mean trial-level AUC of the shape and native-rate classifiers: drawn against held."""
    return float(np.mean([classifier_auc(f(drawn, fs), f(held, fs), seed) for f in (shape_features, native_features)]))


def choose(options: list[Candidate], draw: Callable[[Candidate, str, int], list[np.ndarray]], held: ProfileSet,
           tolerance: float, seed: int) -> Choice:
    """The cheapest candidate within `tolerance` of the best inner score. `draw(candidate, class,
    n)`: n profiles of that class from the model fitted on the other half."""
    classes = held.meta["class_name"].astype(str)
    names = sorted(set(classes.tolist()))
    scores = {}
    for c in options:
        drawn = [p for name in names for p in draw(c, name, int(np.sum(classes == name)))]
        scores[c] = inner_score(drawn, held.profiles, held.fs, seed)
    best = min(scores.values())
    pick = next(c for c in options if scores[c] <= best + tolerance)
    return Choice(pick.sample_steps, pick.guidance, {f"{c.sample_steps}x{c.guidance:g}": s for c, s in scores.items()})
