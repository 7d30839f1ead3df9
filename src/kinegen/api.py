"""The way in from a robot's own code: load a trained generator once, then ask for profiles.

    import kinegen
    model = kinegen.load("outputs/train/quick/flow")          # a trained generator's folder
    speeds = model.sample(1000, weight=1.4, careful=1)        # a ProfileSet: m/s (speeds.speed_unit) at speeds.fs Hz

`stage=sample` does the same from the command line, with files; this is for a process that stays
up (a controller), where the command line's seconds of start-up are all the cost. The model is
loaded through the generator contract (kinegen.generators.base), so every generator works here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError, located
from kinegen.generators.base import Condition, Generator
from kinegen.layout import JOINT, load_model
from kinegen.scheme import Scheme


@dataclass
class Model:
    """A trained generator (one joint model, or one model per class) with the rate and unit of the
    data it was fitted on."""

    folder: Path
    fs: float
    speed_unit: str
    joint: Generator | None = None
    per_class: dict[str, Generator] = field(default_factory=dict)

    @property
    def scheme(self) -> Scheme:
        return (self.joint or next(iter(self.per_class.values()))).scheme

    @property
    def classes(self) -> list[str]:
        return list(self.scheme.classes)

    def sample(self, n: int, class_name: str | None = None, *, person: str | None = None,
               duration_s: float | None = None, seed: int | None = None, **values: Any) -> ProfileSet:
        """n profiles for a class (`class_name="W2-C"`) or for property values (`weight=1.4,
        careful=1`; between the levels where the generator takes values); `person` ("new" or a
        training person's id) and `duration_s` where the generator takes them; `seed` for the same
        draws again (None: fresh ones)."""
        if int(n) < 1:
            raise located(f"must be at least 1, got {n!r}", field="n")
        scheme = self.scheme
        if class_name is not None and values:
            raise located("give a class or property values, not both", field="class_name")
        if class_name is None and not values:
            only = list(self.per_class) if self.joint is None else list(scheme.classes)
            if len(only) != 1:
                raise located(f"say what to generate: a class ({', '.join(scheme.classes)}) or property values "
                              f"({', '.join(f'{p}=...' for p in scheme.names)})", field="class_name")
            class_name = only[0]
        values = {k: (int(v) if isinstance(v, bool) else v) for k, v in values.items()}
        cond = Condition.of_class(scheme, class_name) if class_name is not None else Condition.of_values(scheme, values)
        cond = Condition(cond.values, cond.class_name, None if duration_s is None else float(duration_s),
                         None if person in (None, "population") else str(person))
        model = self.joint if self.joint is not None else self._class_model(cond)
        profiles = model.sample(int(n), cond, np.random.default_rng(seed))
        info = {"values": {k: (v.item() if hasattr(v, "item") else v) for k, v in cond.values.items()},
                "class": cond.class_name, "person": cond.person or "population", "duration_s": cond.duration_s,
                "speed_unit": self.speed_unit, "model": str(self.folder)}
        return ProfileSet(profiles, self.fs, {"index": np.arange(len(profiles))}, info)

    def _class_model(self, cond: Condition) -> Generator:
        if cond.class_name is None or cond.class_name not in self.per_class:
            have = ", ".join(self.per_class)
            raise located(f"this generator has one model per class ({have}) and takes no values between the "
                          f"levels; ask for one of its classes", field="values")
        return self.per_class[cond.class_name]


def load(path: str | Path, seed: int = 0) -> Model:
    """A trained generator from its folder: `outputs/train/<profile>/<generator>` (training seed
    `seed`), or one model's own folder (a joint model's `_model/seed<k>`, a class's `<class>/seed<k>`)."""
    folder = Path(path)
    if not folder.is_dir():
        raise KinegenError(f"{folder}: no such folder (a trained generator's: outputs/train/<profile>/<generator>)")
    if (folder / "fit.json").is_file():  # a joint model's own folder
        joint = load_model(folder)
        return Model(folder, *_rate(folder.parent.parent, folder.name, joint), joint=joint)
    if (folder / "summary.json").is_file():  # one class's folder (<class>/seed<k>)
        model = load_model(folder)
        return Model(folder, *_rate(folder.parent.parent, folder.name, model), per_class={folder.parent.name: model})
    joint_dir = folder / JOINT / f"seed{seed}"
    if (joint_dir / "fit.json").is_file():
        joint = load_model(joint_dir)
        return Model(folder, *_rate(folder, f"seed{seed}", joint), joint=joint)
    per_class = {p.parent.parent.name: load_model(p.parent) for p in sorted(folder.glob(f"*/seed{seed}/summary.json"))}
    if not per_class:
        raise KinegenError(f"{folder}: no trained model of seed {seed} here (train one: python run.py "
                           f"generator=<name>; then load outputs/train/<profile>/<generator>)")
    return Model(folder, *_rate(folder, f"seed{seed}", next(iter(per_class.values()))), per_class=per_class)


def _rate(generator_dir: Path, seed_dir: str, model: Generator) -> tuple[float, str]:
    """The data's rate and speed unit: from the generator's own attribute, else a synthetic set it wrote."""
    unit, fs = "m/s", float(getattr(model, "fs", 0.0) or 0.0)
    for path in sorted(generator_dir.glob(f"*/{seed_dir}/synthetic.npz")):
        saved = ProfileSet.load(path)
        return fs or float(saved.fs), str(saved.info.get("speed_unit", unit))
    if not fs:
        raise KinegenError(f"{generator_dir}: no synthetic set beside the model to read its sampling rate from")
    return fs, unit
