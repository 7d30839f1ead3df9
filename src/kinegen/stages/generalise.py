"""Stage `generalise`: conditioning that generalises to a level never seen in training.

    python run.py stage=generalise data=reach_size generator=flow    (one fit per held-out level)

For each level of `generalise.property` (default: the scheme's first property with two levels or
more), the generator is fitted on the training people's trials of every *other* level, asked for
the held-out level's classes, and judged by the battery (both ways) against the real trials of
those classes: the training people's (which the model did not see either) and the held-out
people's. Beside it, the simple baseline a user would otherwise take: the real training trials
of the nearest seen level(s), pooled. Only generators conditioned on property values can be
asked for a level they did not see (`conditions: properties`). Writes
outputs/generalise/<data>/<generator>-<property>/scores.json and rebuilds outputs/generalise/report.md
from every one written so far.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from filelock import FileLock
from omegaconf import DictConfig

from kinegen.errors import located
from kinegen.data.fresh import fresh_trials
from kinegen.evaluation.ablation import write_ablation
from kinegen.evaluation.battery import class_samples, evaluate_battery
from kinegen.files import atomic_write
from kinegen.generators.base import Condition, FitContext, build_generator
from kinegen.scheme import Scheme
from kinegen.stages.common import battery_workers, data_kind, scored_sets

log = logging.getLogger(__name__)
SCORES = "scores.json"
TITLE = ("kinegen held-out conditions: trained without one level of a property, judged on that level "
         "beside the real-vs-real floors and the nearest seen level's real trials")


def held_property(scheme: Scheme, wanted: str | None) -> str:
    """The property whose levels are held out in turn: the one named, else the first with >= 2 levels."""
    ordered = [p.name for p in scheme.properties if p.kind == "ordered" and len(p._levels()) >= 2]
    if wanted is not None:
        if wanted not in ordered:
            raise located(f"{wanted!r} is not an ordered property with two levels or more of {scheme.name} "
                          f"(those: {', '.join(ordered) or 'none'})", field="generalise.property")
        return wanted
    if not ordered:
        raise located(f"the scheme {scheme.name} has no ordered property with two levels or more: no level can be "
                      "held out", field="generalise.property")
    return ordered[0]


def nearest_seen(scheme: Scheme, prop: str, held: int, cls: str) -> list[str]:
    """The classes equal to `cls` except for `prop`, at the seen level(s) nearest to the held one."""
    levels = scheme.prop(prop)._levels()
    others = {k: v for k, v in scheme.levels_of(cls).items() if k != prop}
    seen = [i for i in range(len(levels)) if i != held]
    gap = min(abs(i - held) for i in seen)
    return [scheme.class_name({**others, prop: levels[i].value}) for i in seen if abs(i - held) == gap]


def generalise_stage(cfg: DictConfig) -> dict:
    started = time.perf_counter()
    parts, training, test = scored_sets(cfg)
    scheme, name, seed, n = parts.scheme, str(cfg.data.name), int(cfg.seed), int(cfg.generalise.n)
    generator = str(cfg.generator.name)
    if build_generator(cfg.generator.model).conditions != "properties":
        raise located(f"{generator} generates only the classes it was fitted on; held-out levels need a generator "
                      "conditioned on property values (flow, diffusion)", field="generator")
    prop = held_property(scheme, cfg.generalise.get("property"))
    levels = scheme.prop(prop)._levels()
    wanted = cfg.generalise.get("levels")
    held_levels = [i for i, lv in enumerate(levels) if wanted is None or lv.label in [str(w) for w in wanted]]
    results = {}
    for i in held_levels:
        label = levels[i].label
        held = [c for c in scheme.classes if scheme.levels_of(c)[prop] == levels[i].value]
        seen = training.select(~np.isin(training.meta["class_name"].astype(str), held))
        t0 = time.perf_counter()
        model = build_generator(cfg.generator.model).fit(seen, scheme, seed=seed, context=FitContext(progress=False))
        fit_s = time.perf_counter() - t0
        rng = np.random.default_rng(seed)
        t0 = time.perf_counter()
        synthetic = {c: model.sample(n, Condition.of_class(scheme, c), rng) for c in held}
        sample_ms = 1e6 * (time.perf_counter() - t0) / (n * len(held))
        baseline = {}
        for c in held:
            pool = [p for k in nearest_seen(scheme, prop, i, c) for p in training.of_class(k).profiles]
            baseline[c] = [pool[j] for j in rng.choice(len(pool), min(n, len(pool)), replace=False)]
        near = ", ".join(sorted({k for c in held for k in nearest_seen(scheme, prop, i, c)}))
        base_name = f"nearest seen level, real ({near})"
        battery = evaluate_battery(
            class_samples(training, held), class_samples(test, held),
            {generator: synthetic, base_name: baseline}, test.fs, cfg.evaluation.battery, seed, progress=True,
            held_out=parts.holdout.enabled, jobs=battery_workers(cfg), fresh=fresh_trials(cfg, training, held))
        key = f"{name} without {prop} {label} ({generator})"
        results[key] = {"kind": data_kind(cfg),
                        "note": f"{generator} fitted on {len(seen)} trials of the other levels",
                        "n_train": len(training), "n_test": len(test), "held_level": label, "property": prop,
                        "rows": {generator: {"describe": f"trained without {prop} = {label}"},
                                 base_name: {"describe": "real training trials of a seen class instead"}},
                        "cost": {generator: {"fit_s": fit_s, "sample_1000_ms": sample_ms},
                                 base_name: {"fit_s": 0.0, "sample_1000_ms": 0.0}},
                        "battery": battery}
        log.info("generalise %s: %s without %s=%s scored (fit %.0f s)", name, generator, prop, label, fit_s)
    root = Path(cfg.paths.generalise)
    entry = {"generator": generator, "property": prop, "seed": seed, "levels": results,
             "wall_s": time.perf_counter() - started}
    atomic_write(root / name / f"{generator}-{prop}" / SCORES, json.dumps(entry, indent=1, default=float))
    with FileLock(str(root / ".report.lock")):
        done = {}
        for p in sorted(root.glob(f"*/*/{SCORES}")):
            done.update(json.loads(p.read_text())["levels"])
        write_ablation(done, root, TITLE)
    log.info("generalise: %s (%s, %.0f s)", root / "report.md", name, entry["wall_s"])
    return entry
