"""The one contract every generator implements: fit, sample, save, load.

A generator fits on a `ProfileSet` (m/s, own lengths) labelled by a property scheme
(kinegen.scheme) and samples profiles in m/s at the data's rate for a `Condition`. Two class
attributes say what it can do, so that the train stage, the evaluation and `stage=sample` ask the
contract and never a generator's name:
- `scope`: "class" (one model per class: it is fitted on one class's trials) or "joint" (one model
  fitted on every class at once);
- `conditions`: "class" (it can only be asked for the class it was fitted on, or any class of the
  scheme for a joint model) or "properties" (any property values in their ranges, between the
  levels and continuous properties included).
Tracking, checkpoints and progress reach a generator through a `FitContext`, so generators import
neither tracking nor stages.
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, ClassVar, Mapping

import numpy as np

from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError, located
from kinegen.scheme import Scheme

SCOPES = ("class", "joint")
CONDITIONS = ("class", "properties")


@dataclass(frozen=True)
class Condition:
    """What to generate: a class of the scheme, or property values (then `class_name` may be None)."""

    values: Mapping[str, Any]
    class_name: str | None = None
    duration_s: float | None = None  # a fixed movement duration, for generators with takes_duration
    person: str | None = None  # None: the training people's population | "new": a new person | a training person's id

    @classmethod
    def of_class(cls, scheme: Scheme, name: str) -> "Condition":
        return cls(scheme.levels_of(name), scheme.check_class(name))

    @classmethod
    def of_values(cls, scheme: Scheme, values: Mapping[str, Any]) -> "Condition":
        """Property values as a user gives them: every property named, each checked against the scheme;
        the class too where the values are exactly one class's levels."""
        missing = [p for p in scheme.names if p not in values]
        unknown = [k for k in values if k not in scheme.names]
        if unknown:
            raise located(f"the scheme {scheme.name} has no property {unknown[0]!r} "
                          f"(properties: {', '.join(scheme.names) or 'none'})", field=f"condition.{unknown[0]}")
        if missing:
            raise located(f"no value for property {missing[0]!r} (give every property of {scheme.name})",
                          field=f"condition.{missing[0]}")
        for name, value in values.items():
            scheme.prop(name).scaled_value(value, field=f"condition.{name}")
        try:
            name = scheme.class_name(values)
        except KinegenError:
            name = None
        return cls(dict(values), name if name in scheme.classes else None)


@dataclass
class FitContext:
    """What the stage running a fit lends the generator: progress, tracking, crash safety."""

    progress: bool = False
    logger: Any = None  # a Lightning logger for per-step metrics, or None
    checkpoint: Path | None = None  # crash-safety checkpoint file (generators that train long)
    key: str = ""  # hash of the training config: a checkpoint of another config is not resumed
    run_id: str | None = None  # the tracking run, recorded in checkpoints
    on_resume: Callable[[dict], None] = field(default=lambda state: None)  # told when a fit resumes


class Generator(ABC):
    """Fit on real profiles labelled by a scheme, then sample profiles in m/s for a condition."""

    scope: ClassVar[str] = "class"
    conditions: ClassVar[str] = "class"
    takes_duration: ClassVar[bool] = False  # whether a Condition's duration_s can be honoured
    takes_person: ClassVar[bool] = False  # whether a Condition's person (an id or "new") can be honoured

    scheme: Scheme | None = None
    fitted_class: str | None = None  # scope "class": the class it was fitted on

    @abstractmethod
    def fit(self, data: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "Generator":
        """Fit on `data` (scope "class": one class's trials; "joint": every class, meta class_name and
        one column per property). Returns self."""

    @abstractmethod
    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        """n profiles in m/s at the fitted rate, each with its own length."""

    @property
    def chosen(self) -> str:
        """One line on what the fit chose for settings it sets itself (`auto`), for summaries; "" where
        a generator chooses nothing."""
        return ""

    def sampling_settings(self) -> frozenset[str]:
        """Its settings (generator.model keys) that change only how a fitted model samples, not the
        fit: configurations differing only in them share one fit (the ablation stage). None here."""
        return frozenset()

    def resampled(self, settings: Mapping[str, Any]) -> "Generator":
        """This fitted generator sampling with `settings` (keys of `sampling_settings`) instead: the
        same fitted model, not refitted."""
        raise KinegenError(f"{type(self).__name__} has no settings that change only its sampling")

    def _with_settings(self, settings: Mapping[str, Any]) -> "Generator":
        """A shallow copy (the same fitted model) whose `settings` dict is updated by `settings`, each
        of them one of `sampling_settings` (anything else would need a refit): `resampled`'s helper."""
        unknown = set(settings) - self.sampling_settings()
        if unknown:
            raise KinegenError(f"{type(self).__name__}: {', '.join(sorted(unknown))} change the fit, not only sampling")
        other = copy.copy(self)
        other.settings = {**self.settings, **dict(settings)}
        return other

    @abstractmethod
    def save(self, folder: Path) -> None:
        """Write everything `load` needs into folder (which exists)."""

    @classmethod
    @abstractmethod
    def load(cls, folder: Path) -> "Generator":
        """The generator `save` wrote into folder."""

    # ---- shared checks
    def check_condition(self, condition: Condition) -> None:
        """A located error for a condition this generator cannot take."""
        if self.scheme is None:
            raise KinegenError(f"{type(self).__name__}: not fitted")
        if condition.duration_s is not None and not self.takes_duration:
            raise located(f"{type(self).__name__} draws each profile's duration itself and cannot be given one",
                          field="sample.duration_s")
        if condition.person is not None and not self.takes_person:
            raise located(f"{type(self).__name__} does not model the person; it samples the training people's "
                          "population only (leave sample.person unset, or use a generator that models the person: fpca, "
                          "or flow / diffusion with generator.model.persons=embedding)",
                          field="sample.person")
        if condition.duration_s is not None and not condition.duration_s > 0:
            raise located(f"must be a positive number of seconds, got {condition.duration_s!r}", field="sample.duration_s")
        if self.conditions == "class":
            if condition.class_name is None:
                raise located(f"{type(self).__name__} generates whole classes only; {dict(condition.values)} is not "
                              f"a class of {self.scheme.name} (classes: {', '.join(self.scheme.classes)})",
                              field="condition")
            if self.scope == "class" and self.fitted_class is not None and condition.class_name != self.fitted_class:
                raise located(f"this model was fitted on class {self.fitted_class}, not {condition.class_name}",
                              field="condition")

    def _fitted_on(self, data: ProfileSet, scheme: Scheme) -> None:
        """Record the scheme (and for a per-class model its class) of a fit."""
        self.scheme = scheme
        if self.scope == "class":
            names = sorted(set(data.meta["class_name"].astype(str))) if "class_name" in data.meta else []
            if len(names) > 1:
                raise KinegenError(f"{type(self).__name__} fits one class at a time, got {', '.join(names)}")
            self.fitted_class = names[0] if names else None


def build_generator(node) -> Generator:
    """The generator a `generator.model` config describes; a bad setting is its located error, not
    Hydra's wrapping of it."""
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    try:
        gen = instantiate(node)
    except InstantiationException as exc:
        cause = exc.__cause__
        if isinstance(cause, KinegenError):
            raise cause from None
        raise
    if not isinstance(gen, Generator):
        raise located(f"{node._target_} does not implement kinegen.generators.base.Generator",
                      field="generator.model._target_")
    return gen


def save_scheme(gen: Generator) -> dict:
    return {"scheme": gen.scheme.to_dict() if gen.scheme else None, "fitted_class": gen.fitted_class}


def load_scheme(gen: Generator, stored: Mapping) -> None:
    gen.scheme = Scheme.from_config(stored["scheme"]) if stored.get("scheme") else None
    gen.fitted_class = stored.get("fitted_class")


def check_class_attributes(cls: type) -> None:
    """A generator class whose scope or conditions is not one of the known values is a bug: say which."""
    if cls.scope not in SCOPES:
        raise KinegenError(f"{cls.__name__}.scope is {cls.scope!r}; one of {', '.join(SCOPES)}")
    if cls.conditions not in CONDITIONS:
        raise KinegenError(f"{cls.__name__}.conditions is {cls.conditions!r}; one of {', '.join(CONDITIONS)}")
