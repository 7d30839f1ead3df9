"""Stage `crossfit`: one generator fitted once per people fold, without that fold's people.

    python run.py stage=crossfit data=handovers generator=flow     (after stage=train; make benchmark runs it)

The battery's new-people way (kinegen.evaluation.battery) compares what a generator makes with
people it never saw. The held-out split alone gives that for a few people (2 handover pairs), too
few to judge; cross-fitting gives it for everyone: the people are split into
`evaluation.people_folds` folds (`Parts.people_folds`: fold 0 is the held-out split, whose
generator is the trained one), and for each fold k >= 1 the generator is fitted on every other
person's trials and sampled for each class fold k has trials of (`set_size`: as many as the
battery's repeats read, each its own rows, `evaluation.battery.synthetic_draws`), so that a
generator's interval holds its own sampling spread. Writes outputs/.../crossfit/<profile>/<generator>/seed<k>/
fold<k>.npz and crossfit.json (the folds, the training key, fit seconds); a rerun with the same key
and folds reuses them. Fits take seconds for the baselines and about a minute for the flow and the
diffusion model; TimeGAN takes many minutes a fold, so `make benchmark` leaves it
at fold 0 and the report says so.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Iterator

import numpy as np
from omegaconf import DictConfig

from kinegen.data.prepare import class_profiles, config_hash
from kinegen.data.profiles import ProfileSet
from kinegen.evaluation.battery import sets_read
from kinegen.files import atomic_write
from kinegen.generators.base import Condition, FitContext, build_generator
from kinegen.layout import Layout
from kinegen.stages.common import atomic_folder, scored_sets
from kinegen.stages.train import training_config
from kinegen.progress import bar

log = logging.getLogger(__name__)


def crossfit_stage(cfg: DictConfig) -> dict:
    started = time.perf_counter()
    parts, _, _ = scored_sets(cfg)
    scheme, seed, generator = parts.scheme, int(cfg.seed), str(cfg.generator.name)
    people = parts.people_folds(int(cfg.evaluation.people_folds))
    layout = Layout.of(cfg)
    folder = layout.crossfit_dir(generator)
    cap = int(cfg.evaluation.battery.max_per_side)
    reads = sets_read(cfg.evaluation.battery)
    drawn = {"set_size": "max(cap, 2n)", "cap": cap} if reads == 1 else {"set_size": "1.02 repeats n", "cap": cap, "repeats": reads}
    key = config_hash({"train": training_config(cfg), "people": people, "data": parts.provenance(), "drawn": drawn})
    stamp = folder / "crossfit.json"
    if stamp.is_file() and not cfg.force:
        stored = json.loads(stamp.read_text())
        if stored.get("key") == key:
            log.info("crossfit %s: already fitted over these %d people folds (%s); force=true refits",
                     generator, len(people), folder)
            return stored
    fit_s: dict[str, float] = {}
    with atomic_folder(folder) as out:
        folds = fold_samples(cfg.generator.model, parts, people, seed, cap, str(cfg.data.outliers), reads)
        for k, drawn, seconds in bar(folds, total=len(people) - 1, desc=f"crossfit {generator}", unit="fold",
                                     disable=not cfg.trainer.enable_progress_bar):
            fit_s[str(k)] = seconds
            profiles = [p for c in drawn for p in drawn[c]]
            names = [c for c in drawn for _ in drawn[c]]
            ProfileSet(profiles, parts.dataset.fs, {"class_name": np.array(names, dtype=str)},
                       {"generator": generator, "fold": k, "people": people[k]}).save(out / f"fold{k}.npz")
            log.info("crossfit %s fold %d/%d (without %s): %d profiles in %.0f s", generator, k, len(people) - 1,
                     ", ".join(people[k]), len(profiles), seconds)
        entry = {"key": key, "generator": generator, "people": people, "fit_s": fit_s, **parts.provenance(),
                 "wall_s": time.perf_counter() - started}
        atomic_write(out / "crossfit.json", json.dumps(entry, indent=1))
    log.info("crossfit %s: %d folds -> %s (%.0f s)", generator, len(people) - 1, folder, entry["wall_s"])
    return entry


def set_size(trials: int, cap: int, repeats: int = 1) -> int:
    """Profiles to draw for a people fold's class of `trials` real trials (0: none). The battery
    reads n = min(trials, cap) a side (`battery.sizes`) in each of its `repeats` draws. With
    `synthetic_draws: disjoint` (repeats > 1 here) every draw reads rows of its own, so the set
    holds repeats x n (and 2 % more, for the few profiles a generator may drop): one set read five
    ways left fpca's duration spread one realisation's (round 21). With repeats 1 (overlapping, the
    first design): at least `cap`, and twice n, each repeat reading at most half of the set (a set
    of exactly n was read as one draw by every repeat: fpca's uncovered share of the surrogate's
    W2-NC 0.10 [0.10, 0.11] in one draw, 0.07 +- 0.025 over 20; docs/evaluation.md round 16)."""
    if trials <= 0:
        return 0
    n = min(trials, cap)
    return int(np.ceil(1.02 * repeats * n)) if repeats > 1 else max(cap, 2 * n)


def fold_samples(node: DictConfig, parts, people: list[list[str]], seed: int, cap: int,
                 outliers: str, repeats: int = 1) -> Iterator[tuple[int, dict[str, list[np.ndarray]], float]]:
    """Per people fold k >= 1: the generator `node` fitted on every other person's trials (once, or
    per class) and sampled `set_size` profiles for each class fold k has trials of, with (k,
    {class: profiles}, seconds). The crossfit stage stores them; the ablation stage
    (`ablation.crossfit`) judges each row's by the new-people way, as the board does."""
    scheme = parts.scheme
    subjects = parts.dataset.meta["subject"].astype(str)
    joint = build_generator(node).scope == "joint"
    for k in range(1, len(people)):
        held = np.isin(subjects, people[k])
        others, own = parts.dataset.select(~held), parts.dataset.select(held)
        rng = np.random.default_rng([seed, k])
        t0 = time.perf_counter()
        drawn: dict[str, list[np.ndarray]] = {}
        if joint:
            model = build_generator(node).fit(class_profiles(others, None, outliers, 1), scheme, seed=seed,
                                              context=FitContext())
        for c in scheme.classes:
            n = set_size(int(np.sum(own.meta["class_name"].astype(str) == c)), cap, repeats)
            if n == 0:
                continue
            if not joint:
                model = build_generator(node).fit(class_profiles(others, c, outliers, 1), scheme, seed=seed,
                                                  context=FitContext())
            drawn[c] = [p for p in model.sample(n, Condition.of_class(scheme, c), rng) if len(p) >= 2]
        yield k, drawn, time.perf_counter() - t0
