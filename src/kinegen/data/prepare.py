"""The data stage: recordings -> preprocessing -> one processed ProfileSet under outputs/.

Written once per data configuration (a hash of it is stored in the file) and read by every
later stage; the surrogate recordings are (re)generated only when their settings change.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import numpy as np
from filelock import FileLock
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from kinegen.classes import CLASS_NAMES
from kinegen.data.preprocessing import flag_duration_outliers
from kinegen.data.profiles import ProfileSet
from kinegen.data.trial import TrialRejected
from kinegen.errors import KinegenError, located
from kinegen.kinematics import movement_duration

log = logging.getLogger(__name__)


def config_hash(node: DictConfig | dict) -> str:
    text = json.dumps(OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node,
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def ensure_surrogate(data_cfg: DictConfig) -> None:
    """Write the surrogate recordings to data_cfg.root unless the same settings already did."""
    root = Path(data_cfg.root)
    stamp = root / "surrogate.json"
    key = config_hash(data_cfg.surrogate)
    if stamp.is_file() and json.loads(stamp.read_text()).get("hash") == key:
        return
    log.info("writing surrogate recordings to %s", root)
    instantiate(data_cfg.surrogate).write(root)
    stamp.write_text(json.dumps({"hash": key, "settings": OmegaConf.to_container(data_cfg.surrogate, resolve=True)},
                                indent=1))


def build_profiles(data_cfg: DictConfig) -> ProfileSet:
    """Run the reader and the per-trial preprocessing; flag outliers per class."""
    reader = instantiate(data_cfg.reader)
    pre = instantiate(data_cfg.preprocessing)
    profiles, rows, dropped = [], [], []
    for trial in tqdm(reader, desc="preprocessing trials", unit="trial", leave=False):
        try:
            profile = pre.velocity_profile(trial)
        except TrialRejected as exc:
            if data_cfg.on_bad_trial == "error":
                raise
            dropped.append({"trial": trial.trial_id, "reason": str(exc)})
            continue
        profiles.append(profile)
        rows.append({"trial_id": trial.trial_id, "subject": trial.subject, "class_name": trial.class_name,
                     "weight": trial.weight, "careful": trial.careful, "direction": trial.direction,
                     "source": trial.source, "duration": movement_duration(profile, pre.fs)})
    if not profiles:
        raise located("no usable trials", data_cfg.get("root") or data_cfg.reader.get("manifest"))
    meta = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    outlier = np.zeros(len(rows), dtype=bool)
    for name in CLASS_NAMES:
        idx = np.flatnonzero(meta["class_name"] == name)
        outlier[idx] = flag_duration_outliers(meta["duration"][idx], data_cfg.outlier_std)
    meta["outlier"] = outlier
    counts = {name: int(np.sum(meta["class_name"] == name)) for name in CLASS_NAMES}
    info = {"counts": counts, "dropped": dropped, "n_dropped": len(dropped),
            "n_outliers": int(outlier.sum()), "outlier_std": float(data_cfg.outlier_std)}
    if dropped:
        log.warning("dropped %d trials (see info.dropped); first: %s", len(dropped), dropped[0]["reason"])
    return ProfileSet(profiles, pre.fs, meta, info)


def prepare_dataset(data_cfg: DictConfig) -> ProfileSet:
    """The processed dataset for data_cfg, built if missing or built from other settings.

    A file lock makes parallel jobs of a sweep build it once and the others wait and reuse it.
    """
    path = Path(data_cfg.processed)
    path.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(str(path) + ".lock"):
        return _prepare_unlocked(data_cfg, path)


def _prepare_unlocked(data_cfg: DictConfig, path: Path) -> ProfileSet:
    key = config_hash(data_cfg)
    if path.is_file():
        cached = ProfileSet.load(path)
        if cached.info.get("config_hash") == key:
            return cached
    if data_cfg.get("surrogate") is not None:
        ensure_surrogate(data_cfg)
    dataset = build_profiles(data_cfg)
    dataset.info["config_hash"] = key
    dataset.info["data"] = data_cfg.name
    dataset.save(path)
    log.info("processed dataset: %s (%s trials, %d dropped, %d outliers)", path,
             dataset.info["counts"], dataset.info["n_dropped"], dataset.info["n_outliers"])
    return dataset


def class_profiles(dataset: ProfileSet, name: str | None, outliers: str, min_trials: int) -> ProfileSet:
    """The trials of one class (every class: name None), outliers kept or dropped, with a clear error when too few remain."""
    if outliers not in ("keep", "drop"):
        raise located(f"must be 'keep' or 'drop', got {outliers!r}", field="data.outliers")
    subset = dataset if name is None else dataset.of_class(name)
    if outliers == "drop":
        subset = subset.select(~subset.meta["outlier"])
    if len(subset) < min_trials:
        raise KinegenError(f"class {name or 'any'}: only {len(subset)} trials to train on "
                           f"(data.min_trials = {min_trials})")
    return subset
