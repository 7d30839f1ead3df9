"""New trials of the same people for the surrogate's floor (kinegen.data.fresh)."""

from __future__ import annotations

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from kinegen.data.fresh import fresh_dataset, fresh_trials
from kinegen.data.prepare import prepare_dataset
from kinegen.data.surrogate import SurrogateRecordings
from tests.conftest import CONF as CONF_DIR


def small_cfg(tmp_path):
    """The surrogate with 2 people and 12 trials a class, under tmp_path."""
    small = {name: {**t, "n_trials": 12} for name, t in SurrogateRecordings().targets.items()}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["data=surrogate", "logger=none", f"paths.outputs={tmp_path}"])
    OmegaConf.set_struct(cfg, False)
    cfg.data.surrogate.n_subjects = 2
    cfg.data.surrogate.targets = small
    return cfg


def test_new_trials_are_read_from_their_own_recordings_not_the_recorded_sets(tmp_path):
    """The same people, other trials: no profile of the new set equals one of the recorded set (the
    reader reads the new recordings, not the folder its config was resolved to), every subject is
    one of the recorded set's, the raw recordings are removed once processed, and a second call
    reads the processed file again instead of simulating anew; with `fitted_floor: fresh` the
    battery gets one set a trial seed, with the default (`halves`) none."""
    cfg = small_cfg(tmp_path)
    recorded = prepare_dataset(cfg.data)
    new = fresh_dataset(cfg.data, cfg.paths.outputs, 1)
    assert len(new) == len(recorded) and set(new.meta["subject"]) == set(recorded.meta["subject"])
    assert not any(len(a) == len(b) and np.allclose(a, b) for a in new.profiles for b in recorded.profiles)
    folder = tmp_path / "data" / "surrogate_fresh" / "1"
    assert all(str(folder) in str(s) for s in new.meta["source"]) and not (folder / "raw").exists()
    stamp = (folder / "processed.npz").stat().st_mtime_ns
    fresh_dataset(cfg.data, cfg.paths.outputs, 1)
    assert (folder / "processed.npz").stat().st_mtime_ns == stamp
    cfg.evaluation.battery.fresh_trial_seeds = [1, 2]
    assert fresh_trials(cfg, recorded, ["W1-NC"]) is None  # the default floor: two halves
    cfg.evaluation.battery.fitted_floor = "fresh"
    sets = fresh_trials(cfg, recorded, ["W1-NC", "W2-C"])
    assert sorted(sets) == ["W1-NC", "W2-C"] and all(len(v) == 2 for v in sets.values())
