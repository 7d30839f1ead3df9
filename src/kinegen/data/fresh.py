"""New trials of the same people, where the data is simulated: the floor an ideal generator meets.

Two halves of the training trials are new trials of the same people for each other: the
battery's training-people floor. Where the data is simulated, the simulator can draw such trials
itself (`SurrogateRecordings.trial_seed`), and `evaluation.battery.fitted_floor: fresh` (or
`auto`) builds that floor from them instead, read against the training trials as a generator's
samples are. On the surrogate both floors judge its new trials alike (docs/evaluation.md round
11), so `halves` is the default; `benchmarks/verdict_calibration.py --fresh-trials` reads them too.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from kinegen.errors import located

FITTED_FLOORS = ("auto", "halves", "fresh")  # evaluation.battery.fitted_floor


def simulated(data_cfg: DictConfig) -> bool:
    return data_cfg.get("surrogate") is not None


def wants_fresh(data_cfg: DictConfig, battery_cfg: DictConfig) -> bool:
    """Whether the training-people floor reads new trials: `fresh`, or `auto` on simulated data."""
    how = str(battery_cfg.get("fitted_floor", "halves"))
    if how not in FITTED_FLOORS:
        raise located(f"unknown fitted floor {how!r}; one of {', '.join(FITTED_FLOORS)}",
                      field="evaluation.battery.fitted_floor")
    if how == "fresh" and not simulated(data_cfg):
        raise located(f"data={data_cfg.name} is recorded, not simulated: it has no new trials of the same people "
                      "(fitted_floor: halves or auto)", field="evaluation.battery.fitted_floor")
    return how == "fresh" or (how == "auto" and simulated(data_cfg))


def fresh_dataset(data_cfg: DictConfig, outputs: str | Path, trial_seed: int):
    """The simulator's dataset with the same people and trials drawn afresh (`trial_seed`), built
    once under `outputs/data/surrogate_fresh/<seed>` through the same reader and preprocessing; the
    raw recordings (~140 MB a set) are removed once the processed file is written."""
    from kinegen.data.prepare import prepare_dataset

    node = OmegaConf.to_container(data_cfg, resolve=True)
    node["surrogate"]["trial_seed"] = int(trial_seed)
    folder = Path(outputs).resolve() / "data" / "surrogate_fresh" / str(trial_seed)  # one cache from scripts and runs
    node["root"], node["processed"] = str(folder / "raw"), str(folder / "processed.npz")
    node["reader"]["root"] = node["root"]  # resolved above to the recorded set's folder: read the new trials
    built = prepare_dataset(OmegaConf.create(node))
    shutil.rmtree(folder / "raw", ignore_errors=True)
    return built


def new_trials_of(cfg: DictConfig, training, classes, trial_seed: int) -> dict:
    """class -> Sample of the simulator's new trials (`trial_seed`) of the people of `training`
    (outliers as `data.outliers`)."""
    from kinegen.data.prepare import class_profiles
    from kinegen.evaluation.battery import class_samples

    people = sorted(set(training.meta["subject"].astype(str)))
    new = fresh_dataset(cfg.data, cfg.paths.outputs, trial_seed)
    new = class_profiles(new.select(np.isin(new.meta["subject"].astype(str), people)), None, cfg.data.outliers, 1)
    return class_samples(new, classes)


def fresh_trials(cfg: DictConfig, training, classes) -> dict | None:
    """class -> one Sample of new trials of the training people per trial seed of
    `evaluation.battery.fresh_trial_seeds` (outliers as `data.outliers`; a floor draw reads one set,
    `battery.real_pairs`), or None where the floor is two halves of the training trials."""
    battery = cfg.evaluation.battery
    if not wants_fresh(cfg.data, battery):
        return None
    seeds = [int(s) for s in battery.get("fresh_trial_seeds") or []]
    if not seeds:
        raise located("needs at least one trial seed for the new trials", field="evaluation.battery.fresh_trial_seeds")
    sets = [new_trials_of(cfg, training, classes, seed) for seed in seeds]
    return {c: [s[c] for s in sets] for c in classes}
