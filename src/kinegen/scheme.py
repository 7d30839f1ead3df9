"""The property scheme: which object properties a dataset's trials are labelled with, as data.

A scheme (`conf/scheme/<name>.yaml`) lists properties. Each is either *ordered* (categorical
levels in order, each with a short label, a word for sentences and the spellings readers accept)
or *continuous* (a number with a unit and a range). Classes are the combinations of levels, named
by a pattern (`{weight}-{careful}` -> `W2-C`); a scheme with no property has one class. The
classification tasks are generated from the properties in the paper's pattern: "all, P" for every
property, then "<level of Q>, P" for every level of every other property Q (highest level first),
then the all-classes task. For the study (`garello2021`) this gives the paper's six task names in
its order and "4 classes".

Levels may also come from the data's own labels (`levels: from_data`, and always for a
continuous property): the reader collects what it finds and `Scheme.bind` fixes the levels, so
every later stage reads the bound scheme stored with the processed dataset (`scheme_of`).

Every module that needs classes, properties or tasks asks a `Scheme`; nothing else knows them.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, replace
from typing import Any, Iterable, Mapping

import numpy as np

from kinegen.errors import KinegenError, located

KINDS = ("ordered", "continuous")
BAD_MAP = "bad label map"  # the reason of an error in data.properties.<name>.map (located at the setting, not a file)
PALETTE = ("tab:red", "tab:green", "tab:blue", "gold", "tab:purple", "tab:orange", "tab:cyan", "tab:brown",
           "tab:pink", "tab:olive", "tab:gray")
_NUMBER = re.compile(r"^\s*([-+]?\d+(?:[.,]\d*)?(?:[eE][-+]?\d+)?)\s*([^\d\s].*)?$")


def spelling_key(value: Any) -> str:
    """How a label is compared: trimmed, lower case, a float's trailing `.0` dropped."""
    text = str(value).strip().lower()
    return text[:-2] if text.endswith(".0") else text


@dataclass(frozen=True)
class Level:
    """One level of an ordered property: the value stored per trial, its label in class names,
    the word used in task names and sentences, the spellings a reader accepts for it."""

    value: Any
    label: str
    word: str
    spellings: tuple[str, ...] = ()

    def accepts(self) -> set[str]:
        return {spelling_key(s) for s in (self.value, self.label, self.word, *self.spellings)}


@dataclass(frozen=True)
class Property:
    name: str
    kind: str = "ordered"
    column: str = ""  # the manifest / trial-sheet column it is read from (default: its name)
    title: str = ""  # how messages name it (default: its name)
    levels: tuple[Level, ...] | None = None  # None: taken from the data (Scheme.bind)
    unit: str = ""  # continuous: the unit of its values (e.g. g)
    range: tuple[float, float] | None = None  # continuous: the values a reader accepts

    @property
    def source_column(self) -> str:
        return self.column or self.name

    @property
    def what(self) -> str:
        return self.title or self.name

    @property
    def bound(self) -> bool:
        return self.levels is not None

    def level(self, value: Any) -> Level:
        for lv in self._levels():
            if lv.value == value or (self.kind == "continuous" and _close(lv.value, value)):
                return lv
        raise KinegenError(f"property {self.name!r}: no level with value {value!r} "
                           f"(levels: {', '.join(str(lv.value) for lv in self._levels())})")

    def index(self, value: Any) -> int:
        """Rank of a level, 0 = lowest: the label of every classification task on this property."""
        return self._levels().index(self.level(value))

    def scaled(self, value: Any) -> float:
        """The value on [0, 1]: a level's rank over (levels - 1), or a number over its range."""
        if self.kind == "continuous":
            lo, hi = self.span()
            return (float(value) - lo) / (hi - lo) if hi > lo else 0.0
        n = len(self._levels())
        return self.index(value) / (n - 1) if n > 1 else 0.0

    def scaled_value(self, value: Any, field: str | None = None) -> float:
        """A value a user asks a conditional generator for, on [0, 1]: a level (its value or label),
        a number between numeric levels (e.g. weight 1.5 between W1 = 1 and W2 = 2), or a continuous
        value in the property's range. A located error for anything else."""
        where = field or self.name
        for lv in self._levels():
            if value == lv.value or (isinstance(value, str) and spelling_key(value) in lv.accepts()):
                return self.scaled(lv.value)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise located(f"{value!r} is not a level of {self.name} ({self.expected()})", field=where) from None
        if self.kind == "continuous":
            lo, hi = self.span()
            if not lo <= number <= hi:
                raise located(f"{self.name} {number:g} is outside [{lo:g}, {hi:g}]{' ' + self.unit if self.unit else ''}, "
                              "the range the generator knows", field=where)
            return self.scaled(number)
        try:
            points = [float(lv.value) for lv in self._levels()]
        except (TypeError, ValueError):
            raise located(f"{value!r} is not a level of {self.name} ({self.expected()}); its levels are not "
                          "numbers, so values between them mean nothing", field=where) from None
        if not min(points) <= number <= max(points):
            raise located(f"{self.name} {number:g} is outside [{min(points):g}, {max(points):g}], the levels the "
                          "generator was trained on", field=where)
        n = len(points)
        return float(np.interp(number, points, np.arange(n))) / (n - 1) if n > 1 else 0.0

    def span(self) -> tuple[float, float]:
        """Continuous: the range a generator conditioned on it can be asked for."""
        if self.range is not None:
            return float(self.range[0]), float(self.range[1])
        values = [float(lv.value) for lv in self._levels()]
        return min(values), max(values)

    def parse(self, text: Any, extra: Mapping | None = None) -> Any:
        """The level value of a label as written, the user's map first; KinegenError if unknown."""
        mine = {spelling_key(k): v for k, v in (extra or {}).items()}
        key = spelling_key(text)
        if key in mine:
            return self._mapped(text, mine[key])
        if self.kind == "continuous":
            return self._number(text)
        if self.levels is None:  # from the data: the label itself is the level
            return str(text).strip()
        for lv in self.levels:
            if key in lv.accepts():
                return lv.value
        listed = f"; data.properties.{self.name}.map has: {', '.join(map(str, extra))}" if extra else ""
        raise KinegenError(f"unknown {self.what} label {text!r} (expected {self.expected()}{listed}; map other "
                           f"spellings with data.properties.{self.name}.map)")

    def expected(self) -> str:
        if self.kind == "continuous":
            lo, hi = self.span() if self.range is not None else (-math.inf, math.inf)
            return f"a number in {self.unit or 'its unit'}" + (f" in [{lo:g}, {hi:g}]" if self.range else "")
        if self.levels is None:
            return "any label"
        return " / ".join(f"{lv.label} ({lv.word})" if lv.word != lv.label else lv.label for lv in self.levels)

    def _mapped(self, text: Any, target: Any) -> Any:
        if self.kind == "continuous":
            return self._number(target)
        if self.levels is None:
            return str(target)
        for lv in self.levels:
            if lv.value == target or spelling_key(target) in {spelling_key(lv.label), spelling_key(lv.value)}:
                return lv.value
        raise located(f"maps {text!r} to {target!r}; {self.name} levels are "
                      f"{', '.join(f'{lv.value!r} ({lv.label})' for lv in self.levels)}",
                      field=f"data.properties.{self.name}.map", reason=BAD_MAP)

    def _number(self, text: Any) -> float:
        if isinstance(text, (int, float, np.integer, np.floating)) and not isinstance(text, bool):
            value = float(text)
        else:
            m = _NUMBER.match(str(text))
            unit = (m.group(2) or "").strip() if m else ""
            if not m or (unit and self.unit and spelling_key(unit) != spelling_key(self.unit)):
                raise KinegenError(f"{self.what} label {text!r} is not a number"
                                   + (f" in {self.unit}" if self.unit else ""))
            value = float(m.group(1).replace(",", "."))
        if not math.isfinite(value):
            raise KinegenError(f"{self.what} value {text!r} is not a finite number")
        if self.range is not None and not (self.range[0] <= value <= self.range[1]):
            raise KinegenError(f"{self.what} {value:g} {self.unit} is outside the scheme's range "
                               f"[{self.range[0]:g}, {self.range[1]:g}] {self.unit}".replace("  ", " "))
        return value

    def _levels(self) -> tuple[Level, ...]:
        if self.levels is None:
            raise KinegenError(f"property {self.name!r} takes its levels from the data; bind the scheme first")
        return self.levels


def _close(a: Any, b: Any) -> bool:
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    except (TypeError, ValueError):
        return False


@dataclass(frozen=True)
class Task:
    """A classification task: which trials take part (levels of other properties fixed) and the
    property whose level (its rank) is the label; `prop` None is the all-classes task."""

    name: str
    prop: str | None
    fixed: tuple[tuple[str, Any], ...] = ()
    n_labels: int = 2


@dataclass(frozen=True)
class Scheme:
    name: str
    properties: tuple[Property, ...] = ()
    class_pattern: str = ""  # e.g. "{weight}-{careful}"; with no property: the one class's name
    colors: tuple[tuple[str, str], ...] = ()  # class -> matplotlib colour; others from PALETTE
    order: tuple[str, ...] = ()  # class order; default: the first property varies fastest

    # ---- building
    @classmethod
    def from_config(cls, cfg: Mapping) -> "Scheme":
        """From a `conf/scheme/*.yaml` node (or the dict `to_dict` wrote); located errors on bad fields."""
        cfg = _plain(cfg)
        name = str(cfg.get("name") or "scheme")
        props = []
        for i, p in enumerate(cfg.get("properties") or []):
            where = f"scheme.properties[{i}]"
            if not isinstance(p, Mapping) or not p.get("name"):
                raise located("every property needs a name", field=where)
            kind = str(p.get("kind", "ordered"))
            if kind not in KINDS:
                raise located(f"kind must be one of {', '.join(KINDS)}, got {kind!r}", field=f"{where}.kind")
            levels = p.get("levels", "from_data" if kind == "continuous" else None)
            if levels is None:
                raise located("an ordered property needs levels (a list, or from_data)", field=f"{where}.levels")
            rng = p.get("range")
            if rng is not None and (len(rng) != 2 or float(rng[0]) >= float(rng[1])):
                raise located(f"range must be [low, high] with low < high, got {rng!r}", field=f"{where}.range")
            prop = Property(str(p["name"]), kind, str(p.get("column") or ""), str(p.get("title") or ""),
                            None, str(p.get("unit") or ""), None if rng is None else (float(rng[0]), float(rng[1])))
            if levels != "from_data":
                prop = replace(prop, levels=tuple(_level(lv, prop, f"{where}.levels[{j}]")
                                                  for j, lv in enumerate(levels)))
                if len({lv.label for lv in prop.levels}) != len(prop.levels) or not prop.levels:
                    raise located("levels need distinct labels (and at least one)", field=f"{where}.levels")
            props.append(prop)
        if len({p.name for p in props}) != len(props):
            raise located("property names must be distinct", field="scheme.properties")
        pattern = str(cfg.get("class_name") or ("-".join(f"{{{p.name}}}" for p in props) if props else "all"))
        for ref in re.findall(r"{(\w+)}", pattern):
            if ref not in {p.name for p in props}:
                raise located(f"refers to {ref!r}, which is not a property of the scheme", field="scheme.class_name")
        scheme = cls(name, tuple(props), pattern, tuple((str(k), str(v)) for k, v in (cfg.get("colors") or {}).items()),
                     tuple(str(c) for c in (cfg.get("class_order") or ())))
        if scheme.is_bound:
            scheme.check_order()
        return scheme

    def to_dict(self) -> dict:
        """Plain data (JSON): what the processed dataset stores, `from_config` reads back."""
        def prop(p: Property) -> dict:
            out = {"name": p.name, "kind": p.kind, "column": p.column, "title": p.title, "unit": p.unit,
                   "range": list(p.range) if p.range else None,
                   "levels": "from_data" if p.levels is None else
                   [{"value": _jsonable(lv.value), "label": lv.label, "word": lv.word, "spellings": list(lv.spellings)}
                    for lv in p.levels]}
            return out
        return {"name": self.name, "class_name": self.class_pattern, "properties": [prop(p) for p in self.properties],
                "colors": dict(self.colors), "class_order": list(self.order)}

    def bind(self, found: Mapping[str, Iterable[Any]]) -> "Scheme":
        """Levels of the properties that take them from the data: the distinct values found."""
        props = []
        for p in self.properties:
            if p.bound:
                props.append(p)
                continue
            values = sorted(set(found.get(p.name, ())), key=_order_key)
            if not values:
                raise KinegenError(f"property {p.name!r}: no trial has a level to take")
            props.append(replace(p, levels=tuple(
                Level(v, _label(v, p.unit), _label(v, p.unit)) for v in values)))
        bound = replace(self, properties=tuple(props))
        bound.check_order()
        return bound

    def check_order(self) -> None:
        if self.order and sorted(self.order) != sorted(self.generated_order()):
            raise located(f"class_order {list(self.order)} is not a permutation of the classes "
                          f"{self.generated_order()}", field="scheme.class_order")

    # ---- classes
    @property
    def is_bound(self) -> bool:
        return all(p.bound for p in self.properties)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.properties)

    def prop(self, name: str) -> Property:
        for p in self.properties:
            if p.name == name:
                return p
        raise KinegenError(f"scheme {self.name}: no property {name!r} (properties: {', '.join(self.names) or 'none'})")

    def class_name(self, levels: Mapping[str, Any]) -> str:
        return self.class_pattern.format(**{p.name: p.level(levels[p.name]).label for p in self.properties})

    def generated_order(self) -> list[str]:
        combos = itertools.product(*[p._levels() for p in reversed(self.properties)])
        return [self.class_pattern.format(**{p.name: lv.label for p, lv in zip(reversed(self.properties), combo)})
                for combo in combos]

    @property
    def classes(self) -> tuple[str, ...]:
        return tuple(self.order) if self.order else tuple(self.generated_order())

    def levels_of(self, name: str) -> dict[str, Any]:
        """Property values of a class: the inverse of class_name."""
        self.check_class(name)
        for combo in itertools.product(*[p._levels() for p in self.properties]):
            levels = {p.name: lv.value for p, lv in zip(self.properties, combo)}
            if self.class_name(levels) == name:
                return levels
        raise AssertionError(name)  # check_class saw it

    def chosen(self, wanted: str | None) -> list[str]:
        """The classes a run asks for: `class=` (checked), or every class of the scheme when it is null."""
        return [self.check_class(str(wanted))] if wanted is not None else list(self.classes)

    def check_class(self, name: str, field_name: str = "class") -> str:
        if name not in self.classes:
            raise located(f"unknown class {name!r} for scheme {self.name} (known: {', '.join(self.classes)})",
                          field=field_name)
        return name

    def color(self, name: str) -> str:
        colors = dict(self.colors)
        return colors.get(name) or PALETTE[self.classes.index(name) % len(PALETTE)]

    # ---- tasks
    @property
    def class_task(self) -> Task | None:
        n = len(self.classes)
        return Task(f"{n} classes", None, (), n) if n > 1 else None

    def property_tasks(self) -> list[Task]:
        """The paper's pattern: "all, P" per property, then "<level of Q>, P" for every other P.

        With one property "all, P" is the all-classes task itself, so only the latter is kept.
        """
        tasks = []
        many = len(self.properties) > 1
        if many:
            tasks += [Task(f"all, {self._vs(p)}", p.name, (), len(p._levels())) for p in self.properties
                      if len(p._levels()) > 1]
        for q in self.properties:
            for lv in reversed(q._levels()):
                tasks += [Task(f"{lv.word}, {self._vs(p)}", p.name, ((q.name, lv.value),), len(p._levels()))
                          for p in self.properties if p is not q and len(p._levels()) > 1]
        return tasks

    @property
    def tasks(self) -> list[Task]:
        """Every classification task: the property tasks, then the all-classes task (if 2+ classes)."""
        return self.property_tasks() + ([self.class_task] if self.class_task else [])

    def task(self, name: str) -> Task:
        for t in self.tasks:
            if t.name == name:
                return t
        raise KinegenError(f"scheme {self.name}: no task {name!r} (tasks: {', '.join(t.name for t in self.tasks)})")

    def task_labels(self, task: Task, levels: Mapping[str, np.ndarray], class_names: np.ndarray) -> np.ndarray:
        """Per trial: its label for the task (a level's rank, or the class index), -1 where it takes no part."""
        if task.prop is None:
            index = {c: i for i, c in enumerate(self.classes)}
            return np.array([index.get(str(c), -1) for c in class_names], dtype=int)
        member = np.ones(len(class_names), dtype=bool)
        for name, value in task.fixed:
            member &= np.array([v == value for v in levels[name]], dtype=bool)
        p = self.prop(task.prop)
        ranks = np.array([p.index(v) for v in levels[task.prop]], dtype=int)
        return np.where(member, ranks, -1)

    def _vs(self, p: Property) -> str:
        return "/".join(lv.word for lv in reversed(p._levels()))

    def describe(self) -> str:
        if not self.properties:
            return f"scheme {self.name}: no property (one condition, class {self.classes[0]!r})"
        parts = []
        for p in self.properties:
            levels = "from the data" if not p.bound else " < ".join(lv.label for lv in p.levels)
            parts.append(f"{p.name} ({p.kind}{', ' + p.unit if p.unit else ''}: {levels})")
        return f"scheme {self.name}: " + "; ".join(parts)


def scheme_of(dataset) -> Scheme:
    """The bound scheme a processed dataset was read with (stored in its info by the data stage)."""
    stored = dataset.info.get("scheme")
    if stored is None:
        raise KinegenError("this processed dataset has no property scheme; rebuild it (python run.py stage=prepare)")
    return Scheme.from_config(stored)


def _level(lv: Any, prop: Property, where: str) -> Level:
    if not isinstance(lv, Mapping):
        lv = {"value": lv}
    if "value" not in lv:
        raise located("a level needs a value", field=where)
    value = lv["value"]
    label = str(lv.get("label", _label(value, prop.unit)))
    return Level(value, label, str(lv.get("word", label)), tuple(str(s) for s in lv.get("spellings") or ()))


def _label(value: Any, unit: str) -> str:
    if isinstance(value, (float, np.floating)):
        return f"{float(value):g}{unit}"
    return f"{value}{unit}" if isinstance(value, (int, np.integer)) and not isinstance(value, bool) else str(value)


def _order_key(value: Any):
    try:
        return (0, float(value), "")
    except (TypeError, ValueError):
        return (1, 0.0, str(value))


def _jsonable(value: Any) -> Any:
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def _plain(cfg: Any) -> dict:
    try:
        from omegaconf import DictConfig, OmegaConf

        if isinstance(cfg, DictConfig):
            return OmegaConf.to_container(cfg, resolve=True)
    except ImportError:  # pragma: no cover
        pass
    return dict(cfg)

