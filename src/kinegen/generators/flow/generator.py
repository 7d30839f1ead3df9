"""The `flow` generator: fit on every class at once, sample profiles in m/s for any property values.

A profile becomes (shape, duration): its speed at `grid` sample-centred phases of its own duration
(m/s over one global scale) and its movement duration. The flow models the shape given the
properties and the log duration; the duration model (durations.py) draws the duration given the
properties. A sample is rendered at the data's rate at its drawn length.
Properties: weight in [1, 2] (the study's glasses W1 and W2) and careful in [0, 1]; values between
the classes are allowed, values outside are refused with the setting named.
"""

from __future__ import annotations

import json
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, TensorDataset

from kinegen.classes import class_properties
from kinegen.data.preprocessing import to_phase_grid
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError, located
from kinegen.generators.flow.durations import DurationModel
from kinegen.generators.flow.module import FlowMatching
from kinegen.kinematics import movement_duration

WEIGHT_RANGE = (1.0, 2.0)


def scaled_properties(weight, careful) -> np.ndarray:
    """(n, 2) rows of (weight - 1, careful) with a located error outside what the model knows."""
    w, c = np.atleast_1d(np.asarray(weight, float)), np.atleast_1d(np.asarray(careful, float))
    if np.any((w < WEIGHT_RANGE[0]) | (w > WEIGHT_RANGE[1])):
        raise located(f"weight {w[(w < 1) | (w > 2)][0]:g} is outside [1, 2], the glasses the flow was trained on",
                      field="weight")
    if np.any((c < 0) | (c > 1)):
        raise located(f"careful {c[(c < 0) | (c > 1)][0]:g} is outside [0, 1]", field="careful")
    w, c = np.broadcast_arrays(w, c)
    return np.column_stack([w - WEIGHT_RANGE[0], c])


class FlowGenerator:
    def __init__(self, grid: int = 64, channels: int = 24, embed_dim: int = 64, steps: int = 2000,
                 batch_size: int = 64, lr: float = 2e-3, p_uncond: float = 0.1, sampler: str = "euler",
                 sample_steps: int = 8, guidance: float = 1.0, progress: bool = True) -> None:
        if sampler not in ("euler", "heun"):
            raise located(f"must be 'euler' or 'heun', got {sampler!r}", field="generator.model.sampler")
        self.settings = dict(grid=grid, channels=channels, embed_dim=embed_dim, steps=steps, batch_size=batch_size,
                             lr=lr, p_uncond=p_uncond, sampler=sampler, sample_steps=sample_steps, guidance=guidance)
        self.progress = progress
        self.module = FlowMatching(channels, embed_dim, lr, p_uncond, steps)
        self.durations = DurationModel()
        self.fs, self.scale, self.logd = 0.0, 1.0, (0.0, 1.0)

    def _condition(self, props: np.ndarray, log_duration: np.ndarray) -> torch.Tensor:
        z = (log_duration - self.logd[0]) / self.logd[1]
        return torch.as_tensor(np.column_stack([props, np.ones(len(props)), z]), dtype=torch.float32)

    def fit(self, data: ProfileSet, seed: int = 0) -> "FlowGenerator":
        """Fit on a class-labelled set (meta class_name): all classes in one model."""
        if len(data) < 10:
            raise KinegenError(f"flow: {len(data)} profiles are too few to train on")
        self.fs = float(data.fs)
        props = scaled_properties(*zip(*[class_properties(str(c)) for c in data.meta["class_name"]]))
        log_d = np.log([movement_duration(p, data.fs) for p in data.profiles])
        self.durations.fit(log_d, props)
        shapes = np.array([to_phase_grid(p, self.settings["grid"]) for p in data.profiles])
        self.scale = float(shapes.std())
        self.logd = (float(log_d.mean()), float(log_d.std()))
        x = torch.as_tensor(shapes / self.scale, dtype=torch.float32)[:, None, :]
        loader = DataLoader(TensorDataset(x, self._condition(props, log_d)), shuffle=True, drop_last=True,
                            batch_size=min(self.settings["batch_size"], len(x)),
                            generator=torch.Generator().manual_seed(seed))
        L.seed_everything(seed, verbose=False)
        trainer = L.Trainer(max_steps=self.settings["steps"], max_epochs=-1, accelerator="auto", devices=1, logger=False,
                            enable_checkpointing=False, enable_model_summary=False, enable_progress_bar=self.progress,
                            num_sanity_val_steps=0)
        trainer.fit(self.module, loader)
        self.module.cpu().eval()
        return self

    def sample(self, n: int, weight, careful, rng: np.random.Generator) -> list[np.ndarray]:
        """n profiles in m/s for one property setting (weight in [1, 2], careful in [0, 1])."""
        props = np.repeat(scaled_properties(weight, careful)[:1], int(n), axis=0)
        durations = self.durations.sample(props, rng)
        cond = self._condition(props, np.log(durations))
        g = torch.Generator().manual_seed(int(rng.integers(2 ** 31)))
        shapes = self.module.sample(cond, self.settings["grid"], self.settings["sample_steps"], self.settings["sampler"],
                                    self.settings["guidance"], g)[:, 0].double().numpy() * self.scale
        lengths = np.maximum(2, np.round(durations * self.fs)).astype(int)
        return [np.clip(to_phase_grid(s, L_), 0, None) for s, L_ in zip(shapes, lengths)]

    def save(self, folder: Path) -> None:
        torch.save(self.module.state_dict(), folder / "model.pt")
        (folder / "model.json").write_text(json.dumps({"settings": self.settings, "fs": self.fs, "scale": self.scale,
                                                       "logd": list(self.logd), "durations": vars(self.durations)}))

    @classmethod
    def load(cls, folder: Path, progress: bool = False) -> "FlowGenerator":
        meta = json.loads((folder / "model.json").read_text())
        gen = cls(**meta["settings"], progress=progress)
        gen.module.load_state_dict(torch.load(folder / "model.pt", map_location="cpu"))
        gen.module.eval()
        gen.fs, gen.scale, gen.logd = meta["fs"], meta["scale"], tuple(meta["logd"])
        gen.durations = DurationModel(**meta["durations"])
        return gen
