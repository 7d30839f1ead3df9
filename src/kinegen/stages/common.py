"""What every stage needs: a writable output folder, the run's MLflow parent, atomic folders, the
battery's workers, the synthetic sets its draws read."""

from __future__ import annotations

import logging
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import warnings

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from kinegen.errors import located
from kinegen.tracking.sweep import parent_run_id

log = logging.getLogger(__name__)

# Known, harmless warnings of the training stages: the phase and bank batch iterables define
# __len__ on purpose (single-process loading); Lightning's own deprecation and advert lines.
warnings.filterwarnings("ignore", message=".*IterableDataset.*has `__len__` defined.*")
warnings.filterwarnings("ignore", message=".*LeafSpec.*is deprecated.*")
warnings.filterwarnings("ignore", message=".*litlogger.*")


def apply_threads(threads: int | None) -> None:
    """Pin torch's intra-op threads (parallel jobs on few cores would oversubscribe them)."""
    if threads:
        import torch

        torch.set_num_threads(int(threads))


def ensure_writable(folder: str | Path) -> Path:
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-probe"):
            pass
    except OSError as exc:
        raise located(f"output folder is not writable ({exc.strerror or exc})", folder) from exc
    return folder


def sweep_parent() -> str | None:
    """The MLflow parent run of the current multirun, if any."""
    if not HydraConfig.initialized():
        return None
    hc = HydraConfig.get()
    return parent_run_id(hc.sweep.dir) if hc.mode == RunMode.MULTIRUN else None


def in_multirun() -> bool:
    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN


@contextmanager
def atomic_folder(final: Path) -> Iterator[Path]:
    """Write into a temporary sibling; it replaces `final` only if the block succeeds."""
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{final.name}-"))
    tmp.chmod(0o755)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if final.exists():
        shutil.rmtree(final)
    tmp.rename(final)


def scored_sets(cfg):
    """What every stage that judges generators against real people starts with: a writable output
    folder, the job's threads and seed, the dataset's parts and their training and held-out trials
    (outliers as `data.outliers` says). Returns (parts, training, test)."""
    import lightning as L

    from kinegen.data.prepare import class_profiles
    from kinegen.data.split import load_parts

    ensure_writable(cfg.paths.outputs)
    apply_threads(cfg.threads)
    L.seed_everything(cfg.seed, verbose=False)
    parts = load_parts(cfg.data, cfg.evaluation)
    return (parts, class_profiles(parts.training, None, cfg.data.outliers, 1),
            class_profiles(parts.test, None, cfg.data.outliers, 1))


def data_kind(cfg) -> str:
    """"surrogate" for the engineered data (not evidence), "real" for recordings of people."""
    from kinegen.data.fresh import simulated

    return "surrogate" if simulated(cfg.data) else "real"


def crossfit_sets(cfg, parts, generators) -> tuple[dict, list[list[str]] | None]:
    """The cross-fitted synthetic sets (stage=crossfit) of the generators that have them, and the
    people folds they were fitted over; ({}, None) where none was cross-fitted (the new-people way
    then has the held-out split only)."""
    from kinegen.layout import Layout

    layout = Layout.of(cfg)
    if not parts.holdout.enabled or not any((layout.crossfit_dir(g) / "crossfit.json").is_file() for g in generators):
        return {}, None
    people = parts.people_folds(int(cfg.evaluation.people_folds))
    found = {g: layout.load_crossfit(g, parts.scheme, people, parts.provenance(), cfg.evaluation.stale)
             for g in generators}
    return {g: sets for g, sets in found.items() if sets}, people


def battery_workers(cfg: DictConfig) -> int:
    """The battery's worker processes for this run (kinegen.evaluation.battery.battery_jobs of
    evaluation.battery.jobs and threads)."""
    from kinegen.evaluation.battery import battery_jobs

    return battery_jobs(cfg.evaluation.battery.get("jobs"), cfg.get("threads"))


def topped_up(layout, synthetic: dict, trials: dict[str, int], scheme, reads: int, cap: int, seed: int) -> dict[str, dict[str, list]]:
    """Each generator's trained sets (generator -> class -> ProfileSet), as lists of profiles holding
    at least `reads` x n rows a class (n: half the class's training trials `trials[c]`, at most
    `cap`: what the training-people ways read, and more than fold 0's held-out people hold under the
    default split), so that `reads` draws of n each read rows of their own: the saved model draws what the trained set
    lacks on a stream of its own, the trained rows first (a model sampled twice is the same model;
    a trained set holds as many as the class's trials, two draws' worth). Where the model does not
    load, its sets stay as they are, with a warning: the draws then overlap (and say so)."""
    import zlib

    import numpy as np

    from kinegen.errors import KinegenError
    from kinegen.generators.base import Condition

    out = {g: {c: list(sets[c].profiles) for c in scheme.classes} for g, sets in synthetic.items()}
    if reads <= 1:
        return out
    for g, sets in out.items():
        need = {c: reads * min(int(trials[c]) // 2, cap) for c in scheme.classes}
        short = {c: need[c] - len(sets[c]) for c in scheme.classes if len(sets[c]) < need[c]}
        if not short:
            continue
        try:
            joint = (layout.joint_dir(g) / "fit.json").is_file()
            model = layout.load_joint(g) if joint else None
            for c, extra in short.items():
                m = model if joint else layout.load_generator(g, c)
                rng = np.random.default_rng([int(seed), zlib.crc32(g.encode()), zlib.crc32(c.encode()), 21])
                sets[c] += [p for p in m.sample(extra, Condition.of_class(scheme, c), rng) if len(p) >= 2]
        except (KinegenError, OSError, ValueError) as err:
            log.warning("%s's saved model did not load (%s): its draws overlap", g, err)
            out[g] = {c: list(synthetic[g][c].profiles) for c in scheme.classes}
            continue
        log.info("%s topped up for draws of their own: %s", g, ", ".join(f"{c} +{k}" for c, k in short.items()))
    return out
