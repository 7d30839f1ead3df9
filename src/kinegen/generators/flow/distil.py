"""Distillation of a fitted flow (the teacher) into a few-step sampler (the student), two ways.

`reflow` (Liu et al. 2023, "Flow straight and fast": the 2-rectified flow):

The fitted flow (the teacher) integrates noise z to a shape x1 with its own sampler (many Euler
steps: few average the small reversals within a movement away, docs/evaluation.md round 6), for
training rows drawn with replacement, each with its properties, duration and person (a share
`p_person` of them as "no person given", as in training). A copy of the teacher (the student) is
trained on those pairs' straight paths (1 - t) z + t x1 towards x1 - z: the coupling is now the
teacher's deterministic map, so the paths are nearly straight and a few Euler steps of the student
land where the teacher's many do.

`progressive` (Salimans & Ho 2022, for an ODE): the student, a copy of the teacher, learns to take
in one Euler step of 2h what the teacher's two steps of h do from the same state, on the teacher's
own trajectories from the same kind of rows; it then teaches the next halving, until the steps
asked for. Each target is written as a flow-matching pair (x0, x1) at a given time t, with the
state (1 - t) x0 + t x1 and the velocity x1 - x0 the two steps' mean: the same loss as reflow.

Either student samples with guidance 1: the teacher's guidance is in its pairs already.
"""

from __future__ import annotations

import torch
from torch.utils.data import TensorDataset

from kinegen.generators.shapes.module import ShapeModule
from kinegen.progress import bar

CHUNK = 1000  # teacher rows integrated at once (memory of the U-Net's activations)


def drawn_rows(teacher: ShapeModule, rows: TensorDataset, n: int,
               generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """n training rows drawn with replacement, as (mask, condition, person, noise): a `p_person`
    share of them as "no person given" (the population is distilled too)."""
    _, masks, conds, persons = rows.tensors
    pick = torch.randint(len(masks), (n,), generator=generator)
    mask, cond, who = masks[pick], conds[pick], persons[pick].clone()
    if teacher.persons is not None:
        who[torch.rand(n, generator=generator) < teacher.hparams.p_person] = 0
    return mask, cond, who, torch.randn(mask.shape, generator=generator)


def teacher_pairs(teacher: ShapeModule, rows: TensorDataset, n: int, steps: int, guidance: float, method: str,
                  generator: torch.Generator, progress: bool = False) -> TensorDataset:
    """reflow: n pairs (x1, mask, condition, person, z), z the noise and x1 where the teacher's
    sampler takes it, for training rows (x, mask, condition, person) drawn with replacement."""
    mask, cond, who, z = drawn_rows(teacher, rows, n, generator)
    out = []
    with torch.no_grad():
        for i in bar(range(0, n, CHUNK), desc=f"reflow pairs ({steps} steps)", unit="chunk", disable=not progress):
            part = slice(i, i + CHUNK)
            out.append(teacher.integrate(z[part], teacher.person_condition(cond[part], who[part]), mask[part], steps,
                                         guidance, method))
    return TensorDataset(torch.cat(out), mask, cond, who, z)


def halving_targets(teacher: ShapeModule, drawn: tuple, steps: int, guidance: float,
                    progress: bool = False) -> TensorDataset:
    """progressive: from each drawn row's noise, the teacher's `steps` Euler steps; at every even
    step i, the pair (x0, x1) at t_i whose state is the trajectory's x_i and whose velocity is
    (x_{i+2} - x_i) / 2h, as (x1, mask, condition, person, x0, t)."""
    mask, cond, who, z = drawn
    h = 1.0 / steps
    chunks = []
    with torch.no_grad():
        full = teacher.person_condition(cond, who)
        for j in bar(range(0, len(z), CHUNK), desc=f"teacher trajectories ({steps} steps)", unit="chunk",
                     disable=not progress):
            part = slice(j, j + CHUNK)
            chunks.append([z[part], *teacher.states(z[part], full[part], mask[part], steps, guidance)])
    states = [torch.cat(at) for at in zip(*chunks)]
    x1s, x0s, ts = [], [], []
    for i in range(0, steps - 1, 2):
        t, v = i * h, (states[i + 2] - states[i]) / (2 * h)
        x0s.append(states[i] - t * v)
        x1s.append(states[i] + (1 - t) * v)
        ts.append(torch.full((len(z),), t))
    k = steps // 2
    return TensorDataset(torch.cat(x1s), mask.repeat(k, 1, 1), cond.repeat(k, 1), who.repeat(k), torch.cat(x0s),
                         torch.cat(ts))


def student_of(teacher: ShapeModule, blank: ShapeModule, steps: int, lr: float | None = None) -> ShapeModule:
    """`blank` (a module of the teacher's settings) with the teacher's weights, to be trained for
    `steps` (at `lr`, None: the teacher's) on given pairs: no condition or person dropout (the
    pairs carry them)."""
    blank.load_state_dict(teacher.state_dict())
    blank.hparams.max_steps = steps
    if lr is not None:
        blank.hparams.lr = float(lr)
    blank.hparams.p_uncond = 0.0
    blank.hparams.p_person = 0.0
    return blank
