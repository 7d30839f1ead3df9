"""The generator around a denoising shape model (flow, diffusion): fit on every class at once,
sample profiles in m/s for any property values.

A profile becomes (shape, duration). The shape is its speed over one global scale, on a phase grid
or at its own samples (`lengths`, kinegen.generators.shapes.representation); the network models it
given the properties and the log duration. The duration model (durations.py) draws the duration
given the properties. A sample is rendered at the data's rate at its drawn length.
Conditioning: every property of the scheme on [0, 1] (ordered levels by rank, continuous values
over their range); values between the levels are allowed, values outside are refused with the
property named.
Persons (`persons: embedding`): each trial's person (kinegen.generators.persons) is a learnt
embedding appended to the condition (kinegen.generators.shapes.module, with person dropout) and a
random intercept of the duration model; a sample is drawn as the training people's population (a
person per sample in proportion to their trials), as one training person, or as a new person (an
embedding drawn from a Gaussian fitted to the learnt ones, a duration effect from the fitted
spread). `persons: none` is the first design: properties only.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import ClassVar

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, TensorDataset

from kinegen.config_checks import require
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition, FitContext, Generator, load_scheme, save_scheme
from kinegen.generators.persons import drawn_persons, named_persons, person_halves, trial_persons
from kinegen.generators.shapes import representation as rep
from kinegen.generators.shapes.durations import SMOOTHINGS, DurationModel
from kinegen.generators.shapes.module import ShapeModule
from kinegen.generators.shapes.selection import AUTO, Choice, candidates, choose
from kinegen.kinematics import movement_duration
from kinegen.nn.lightning_bar import LightningBar
from kinegen.scheme import Scheme


def trial_properties(data: ProfileSet, scheme: Scheme) -> np.ndarray:
    """(n, properties) of every trial on [0, 1]: an ordered level's rank over (levels - 1), a continuous
    value over its range (kinegen.scheme.Property.scaled)."""
    cols = []
    for p in scheme.properties:
        if p.name not in data.meta:
            raise KinegenError(f"the training set has no {p.name!r} column (the scheme {scheme.name}'s property)")
        cols.append([p.scaled(v) for v in data.meta[p.name].tolist()])
    return np.array(cols, dtype=float).reshape(len(cols), len(data)).T


PERSON_MODES = ("none", "embedding")
DEFAULT_CHOICES = {"sample_steps": [4, 6, 8], "guidance": [1.0, 1.5], "tolerance": 0.02}


class ShapeGenerator(Generator):
    """One denoising model of every class; subclasses name their module and its sampler options."""

    scope = "joint"
    conditions = "properties"
    takes_duration = True
    module_class: ClassVar[type[ShapeModule]]
    inner_overrides: ClassVar[dict] = {}  # settings of the inner-split model that judges sampler candidates

    def __init__(self, grid: int = 64, channels: int = 24, embed_dim: int = 64, steps: int = 2000,
                 batch_size: int = 64, lr: float = 2e-3, p_uncond: float = 0.1, sample_steps: int = 8,
                 guidance: float = 1.0, lengths: str = "grid", durations: str = "shrunk", ema: float = 0.995,
                 persons: str = "none", person_dim: int = 8, p_person: float = 0.2, choices=None,
                 progress: bool = True) -> None:
        f = "generator.model."
        require(isinstance(grid, int) and grid >= 8 and grid % 4 == 0, f + "grid", grid,
                "a multiple of 4, at least 8 (the U-Net halves the grid twice)")
        require(isinstance(channels, int) and channels >= 1 and channels % min(8, channels) == 0, f + "channels",
                channels, "a positive integer divisible by 8 (or below 8)")
        require(isinstance(embed_dim, int) and embed_dim >= 2 and embed_dim % 2 == 0, f + "embed_dim", embed_dim,
                "an even integer, at least 2")
        for key, value in (("steps", steps), ("batch_size", batch_size)):
            require(isinstance(value, int) and value >= 1, f + key, value, "an integer >= 1")
        require(sample_steps == AUTO or (isinstance(sample_steps, int) and sample_steps >= 1), f + "sample_steps",
                sample_steps, "an integer >= 1, or auto (chosen on an inner split of the training trials)")
        require(lr > 0, f + "lr", lr, "a number > 0")
        require(0 <= p_uncond < 1, f + "p_uncond", p_uncond, "a number in [0, 1)")
        require(guidance == AUTO or (isinstance(guidance, (int, float)) and guidance >= 0), f + "guidance", guidance,
                "a number >= 0 (0: unconditional, 1: conditional, > 1: pushed towards the properties), or auto")
        require(lengths in rep.LENGTHS, f + "lengths", lengths,
                "grid (a phase grid of `grid` points, resampled to each length) | own (own samples, masked)")
        require(durations in SMOOTHINGS, f + "durations", durations,
                "kde (residual + kernel noise) | shrunk (the shrunk smoothed bootstrap: the residuals' spread kept)")
        require(0 <= ema < 1, f + "ema", ema, "a decay in [0, 1) (0: no averaging of the weights)")
        require(persons in PERSON_MODES, f + "persons", persons,
                "none (properties only, the first design) | embedding (a learnt embedding per training person)")
        require(isinstance(person_dim, int) and person_dim >= 1, f + "person_dim", person_dim, "an integer >= 1")
        require(0 <= p_person < 1, f + "p_person", p_person, "a share in [0, 1) (person dropout)")
        choices = {**DEFAULT_CHOICES, **(dict(choices) if choices else {})}
        require(set(choices) <= set(DEFAULT_CHOICES), f + "choices", sorted(choices),
                f"keys among {', '.join(DEFAULT_CHOICES)}")
        require(all(isinstance(k, int) and k >= 1 for k in choices["sample_steps"]) and len(choices["sample_steps"]),
                f + "choices.sample_steps", list(choices["sample_steps"]), "a list of integers >= 1")
        require(all(g >= 0 for g in choices["guidance"]) and len(choices["guidance"]), f + "choices.guidance",
                list(choices["guidance"]), "a list of numbers >= 0")
        require(choices["tolerance"] >= 0, f + "choices.tolerance", choices["tolerance"], "a number >= 0 (AUC)")
        choices = {"sample_steps": [int(k) for k in choices["sample_steps"]],
                   "guidance": [float(g) for g in choices["guidance"]], "tolerance": float(choices["tolerance"])}
        self.settings = dict(grid=grid, channels=channels, embed_dim=embed_dim, steps=steps, batch_size=batch_size,
                             lr=lr, p_uncond=p_uncond, sample_steps=sample_steps, guidance=guidance, lengths=lengths,
                             durations=durations, ema=ema, persons=persons, person_dim=person_dim, p_person=p_person,
                             choices=choices)
        self.sampler = Choice(sample_steps if sample_steps != AUTO else max(choices["sample_steps"]),
                              float(guidance) if guidance != AUTO else 1.0)  # a fixed setting, or what fit chose
        self.takes_person = persons == "embedding"
        self.person_names: list[str] = []  # the fitted persons ([]: none modelled)
        self.person_counts: list[int] = []
        self.progress = progress
        self.module: ShapeModule | None = None  # built by fit (its input size is the scheme's)
        self.durations = DurationModel(smoothing=durations)
        self.fs, self.scale, self.logd, self.size = 0.0, 1.0, (0.0, 1.0), grid

    def sampler_options(self) -> dict:
        """Keyword arguments of the module's sampler beyond steps and guidance."""
        return {}

    def module_options(self) -> dict:
        """Keyword arguments of the module beyond the shared ones (its training objective's own)."""
        return {}

    def _condition(self, props: np.ndarray, log_duration: np.ndarray) -> torch.Tensor:
        z = (log_duration - self.logd[0]) / self.logd[1]
        return torch.as_tensor(np.column_stack([props, np.ones(len(z)), z]), dtype=torch.float32)

    def _build(self, n_props: int) -> ShapeModule:
        st = self.settings
        return self.module_class(st["channels"], st["embed_dim"], st["lr"], st["p_uncond"], st["steps"], n_props,
                                 masked=st["lengths"] == "own", ema=st["ema"], n_persons=len(self.person_names),
                                 person_dim=st["person_dim"], p_person=st["p_person"], **self.module_options())

    def _person_vectors(self, persons: np.ndarray, rng: np.random.Generator) -> torch.Tensor | None:
        """Each row's person embedding: a training person's learnt one, or for -1 (a new person) one
        drawn from the Gaussian of the learnt embeddings (None: a model without persons)."""
        if not self.person_names:
            return None
        table = self.module.person_table().double().numpy()
        vectors = table[np.maximum(persons, 0)]
        new = persons < 0
        if new.any():
            cov = np.cov(table, rowvar=False) + 1e-6 * np.eye(table.shape[1])
            vectors[new] = rng.multivariate_normal(table.mean(0), cov, int(new.sum()))
        return torch.as_tensor(vectors, dtype=torch.float32)

    @property
    def chosen(self) -> str:
        """The sampler settings in use and how they were set: for summaries and tests."""
        return self.sampler.line()

    def sampling_settings(self) -> frozenset[str]:
        """Steps and guidance, where both are fixed (`auto` chooses them in the fit)."""
        st = self.settings
        return frozenset() if AUTO in (st["sample_steps"], st["guidance"]) else frozenset({"sample_steps", "guidance"})

    def resampled(self, settings) -> "ShapeGenerator":
        other = self._with_settings(settings)
        other.sampler = other._sampler_after(self.sampler)
        return other

    def _sampler_after(self, fitted: Choice) -> Choice:
        """The sampler of a copy whose sampling settings were changed (`fitted`: the fit's): the
        fixed steps and guidance now set. A family whose fit fixes part of its sampler keeps it."""
        return Choice(self.settings["sample_steps"], float(self.settings["guidance"]))

    def _choose_sampler(self, data: ProfileSet, scheme: Scheme, seed: int) -> Choice:
        """Sampler settings chosen on an inner split (kinegen.generators.shapes.selection): a model of
        the same settings fitted on half of every person's trials, judged on the other half."""
        st = self.settings
        options = candidates(st["sample_steps"], st["guidance"], st["choices"]["sample_steps"], st["choices"]["guidance"])
        if len(options) == 1:
            return Choice(options[0].sample_steps, options[0].guidance)
        fit = person_halves(trial_persons(data), np.random.default_rng(seed))
        inner = type(self)(**{**st, "sample_steps": options[0].sample_steps, "guidance": options[0].guidance,
                              **self.inner_overrides}, progress=False)
        inner.fit(data.select(fit), scheme, seed=seed)
        rng = np.random.default_rng([seed, 1])

        def draw(c, name: str, n: int) -> list[np.ndarray]:
            inner.sampler = Choice(c.sample_steps, c.guidance)
            return inner.sample(n, Condition.of_class(scheme, name), rng)

        return choose(options, draw, data.select(~fit), st["choices"]["tolerance"], seed)

    def fit(self, data: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "ShapeGenerator":
        """Fit on every class at once (meta: one column per property of the scheme)."""
        name = type(self).__name__
        if len(data) < 10:
            raise KinegenError(f"{name}: {len(data)} profiles are too few to train on")
        if AUTO in (self.settings["sample_steps"], self.settings["guidance"]):
            self.sampler = self._choose_sampler(data, scheme, seed)
        self._fitted_on(data, scheme)
        self.fs = float(data.fs)
        mode = self.settings["lengths"]
        lengths = np.array([len(p) for p in data.profiles])
        self.size = self.settings["grid"] if mode == "grid" else rep.padded_size(lengths)
        persons = trial_persons(data)
        self.person_names = named_persons(persons) if self.takes_person else []
        self.person_counts = [int(np.sum(persons == p)) for p in self.person_names]
        index = np.array([self.person_names.index(p) for p in persons]) if self.person_names else np.full(len(data), -1)
        L.seed_everything(seed, verbose=False)  # the initial weights too: a fit depends on its seed, not on what ran before
        self.module = self._build(len(scheme.properties))
        try:
            props = trial_properties(data, scheme)
        except KinegenError as exc:
            raise KinegenError(f"{name}: {exc}") from None
        log_d = np.log([movement_duration(p, data.fs) for p in data.profiles])
        self.durations.fit(log_d, props, index if self.person_names else None)
        values, mask = rep.encode(data.profiles, mode, self.size)
        self.scale = float(values[mask > 0].std())
        self.logd = (float(log_d.mean()), float(log_d.std()))
        x = torch.as_tensor(values / self.scale, dtype=torch.float32)[:, None, :]
        m = torch.as_tensor(mask, dtype=torch.float32)[:, None, :]
        person = torch.as_tensor(index + 1, dtype=torch.long)  # 0: no person given
        rows = TensorDataset(x, m, self._condition(props, log_d), person)
        progress = self.progress if context is None else context.progress
        self._train(self.module, rows, self.settings["steps"], seed, progress)
        self.module.cpu().eval()
        self._refine(rows, seed, progress)
        return self

    def _train(self, module: ShapeModule, rows: TensorDataset, steps: int, seed: int, progress: bool) -> None:
        """`steps` optimiser steps of `module` on shuffled batches of `rows`."""
        loader = DataLoader(rows, shuffle=True, drop_last=True, batch_size=min(self.settings["batch_size"], len(rows)),
                            generator=torch.Generator().manual_seed(seed))
        L.seed_everything(seed, verbose=False)
        trainer = L.Trainer(max_steps=steps, max_epochs=-1, accelerator="auto", devices=1, logger=False,
                            enable_checkpointing=False, enable_model_summary=False, enable_progress_bar=progress,
                            num_sanity_val_steps=0, callbacks=[LightningBar()] if progress else [])
        trainer.fit(module, loader)

    def _refine(self, rows: TensorDataset, seed: int, progress: bool) -> None:
        """After the fit, on its training rows (x, mask, condition, person): nothing here; the flow
        distils itself into a few-step sampler (kinegen.generators.flow.distil)."""

    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        """n profiles in m/s for one property setting (any value in each property's range)."""
        self.check_condition(condition)
        row = [self.scheme.prop(p).scaled_value(condition.values[p]) for p in self.scheme.names]
        props = np.repeat(np.array(row, dtype=float).reshape(1, len(row)), int(n), axis=0)
        persons = drawn_persons(int(n), condition.person, self.person_names, self.person_counts,
                                type(self).__name__, rng)
        durations = (self.durations.sample(props, rng, persons if self.person_names else None)
                     if condition.duration_s is None else np.full(len(props), float(condition.duration_s)))
        lengths = np.maximum(2, np.round(durations * self.fs)).astype(int)
        mode = self.settings["lengths"]
        if mode == "own":  # the network has seen no profile longer than its padded size
            lengths = np.minimum(lengths, self.size)
        cond = self.module.with_person(self._condition(props, np.log(durations)), self._person_vectors(persons, rng))
        mask = torch.as_tensor(rep.masks(lengths, mode, self.size), dtype=torch.float32)[:, None, :]
        g = torch.Generator().manual_seed(int(rng.integers(2 ** 31)))
        x = self.module.sample(cond, mask, self.sampler.sample_steps, self.sampler.guidance, g,
                               **self.sampler_options())
        return rep.decode(x[:, 0].double().numpy() * self.scale, lengths, mode)

    def save(self, folder: Path) -> None:
        torch.save(self.module.state_dict(), Path(folder) / "model.pt")
        (folder / "model.json").write_text(json.dumps({"settings": self.settings, "fs": self.fs, "scale": self.scale,
                                                       "logd": list(self.logd), "size": self.size,
                                                       "persons": self.person_names, "person_counts": self.person_counts,
                                                       "sampler": vars(self.sampler),
                                                       "durations": vars(self.durations), **save_scheme(self)}))

    @classmethod
    def load(cls, folder: Path, progress: bool = False) -> "ShapeGenerator":
        meta = json.loads((Path(folder) / "model.json").read_text())
        gen = cls(**meta["settings"], progress=progress)
        load_scheme(gen, meta)
        gen.person_names, gen.person_counts = list(meta.get("persons", [])), list(meta.get("person_counts", []))
        if "sampler" in meta:
            gen.sampler = Choice(**meta["sampler"])
        gen.module = gen._build(len(gen.scheme.properties))
        gen.module.load_state_dict(torch.load(Path(folder) / "model.pt", map_location="cpu"))
        gen.module.eval()
        gen.fs, gen.scale, gen.logd = meta["fs"], meta["scale"], tuple(meta["logd"])
        gen.size = int(meta.get("size", gen.settings["grid"]))
        gen.durations = DurationModel.from_state(meta["durations"])
        return gen
