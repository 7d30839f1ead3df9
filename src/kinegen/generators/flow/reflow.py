"""Distillation of a fitted flow into a few-step sampler by reflow (Liu et al. 2023, "Flow straight
and fast": the 2-rectified flow).

The fitted flow (the teacher) integrates noise z to a shape x1 with its own sampler (many Euler
steps: few average the small reversals within a movement away, docs/evaluation.md round 6), for
training rows drawn with replacement, each with its properties, duration and person (a share
`p_person` of them as "no person given", as in training). A copy of the teacher (the student) is
trained on those pairs' straight paths (1 - t) z + t x1 towards x1 - z: the coupling is now the
teacher's deterministic map, so the paths are nearly straight and a few Euler steps of the student
land where the teacher's many do. The student samples with guidance 1: the teacher's guidance is in
its pairs already.
"""

from __future__ import annotations

import torch
from torch.utils.data import TensorDataset

from kinegen.generators.shapes.module import ShapeModule
from kinegen.progress import bar

CHUNK = 1000  # teacher rows integrated at once (memory of the U-Net's activations)


def teacher_pairs(teacher: ShapeModule, rows: TensorDataset, n: int, steps: int, guidance: float, method: str,
                  generator: torch.Generator, progress: bool = False) -> TensorDataset:
    """n pairs (x1, mask, condition, person, z): z the noise, x1 where the teacher's sampler takes it,
    for training rows (x, mask, condition, person) drawn with replacement."""
    _, masks, conds, persons = rows.tensors
    pick = torch.randint(len(masks), (n,), generator=generator)
    mask, cond, who = masks[pick], conds[pick], persons[pick].clone()
    if teacher.persons is not None:  # the population is distilled too
        who[torch.rand(n, generator=generator) < teacher.hparams.p_person] = 0
    z = torch.randn(mask.shape, generator=generator)
    out = []
    teacher.eval()
    with torch.no_grad():
        for i in bar(range(0, n, CHUNK), desc=f"reflow pairs ({steps} steps)", unit="chunk", disable=not progress):
            part = slice(i, i + CHUNK)
            vectors = None if teacher.persons is None else teacher.persons(who[part])
            out.append(teacher.integrate(z[part], teacher.with_person(cond[part], vectors), mask[part], steps,
                                         guidance, method))
    return TensorDataset(torch.cat(out), mask, cond, who, z)


def student_of(teacher: ShapeModule, blank: ShapeModule, steps: int) -> ShapeModule:
    """`blank` (a module of the teacher's settings) with the teacher's weights, to be trained for
    `steps` on given pairs: no condition or person dropout (the pairs carry them)."""
    blank.load_state_dict(teacher.state_dict())
    blank.hparams.max_steps = steps
    blank.hparams.p_uncond = 0.0
    blank.hparams.p_person = 0.0
    return blank
