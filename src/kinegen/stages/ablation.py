"""Stage `ablation`: a generator's settings switched one at a time on one dataset, every row judged
by the two-sample battery both ways against one set of floors.

    python run.py stage=ablation data=handovers        (rows: conf/ablation/shapes.yaml)
    python run.py -m stage=ablation data=surrogate,handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1

Each row fits its model on the dataset's training people (seed `seed`; rows that differ only in
settings that change sampling, a generator's `sampling_settings`, sample one fit), draws
`ablation.n` profiles per class for each of the battery's repeats (`synthetic_draws: disjoint`:
every repeat reads rows of its own; once where they overlap), and is scored beside the same floors and on the same draws
(kinegen.evaluation.battery, `streams: shared`: a paired comparison of the rows). Writes
outputs/ablation/<ablation name>/<data>/scores.json and rebuilds report.md and metrics.json there from
every dataset done so far. MLflow: one `ablation-<data>-<row>` run per row with its battery metrics.
"""

from __future__ import annotations

import copy
import json
import logging
import time
from pathlib import Path

import numpy as np
from filelock import FileLock
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

from kinegen.errors import located
from kinegen.data.fresh import fresh_trials
from kinegen.evaluation.ablation import write_ablation
from kinegen.evaluation.battery import Rule, class_samples, evaluate_battery, rejudged, sets_read, tracked
from kinegen.evaluation.independent import forests
from kinegen.files import atomic_write
from kinegen.generators.base import Condition, FitContext, Generator, build_generator
from kinegen.stages.crossfit import fold_samples
from kinegen.stages.common import battery_workers, data_kind, scored_sets, sweep_parent
from kinegen.progress import bar

log = logging.getLogger(__name__)
SCORES = "scores.json"


def training_seeds(cfg: DictConfig) -> list[int]:
    """`ablation.seeds` (each row fitted once per seed; the floors and draws of the battery keep
    `seed`), or `[seed]`."""
    seeds = cfg.ablation.get("seeds")
    if seeds is None:
        return [int(cfg.seed)]
    values = list(seeds) if not isinstance(seeds, (int, str)) else [seeds]
    if not values or not all(isinstance(v, int) and not isinstance(v, bool) for v in values) or len(set(values)) < len(values):
        raise located(f"got {seeds!r}; allowed: a list of distinct integers (training seeds), or null", field="ablation.seeds")
    return [int(v) for v in values]


def paired(battery: DictConfig) -> DictConfig:
    """The battery's settings with `streams: shared`: every row (and seed) of an ablation is read on
    the same draws (common random numbers), so rows differ by what they generate, not by the draws
    they got (under streams of their own the same fit read 0.608 and 0.619 on one cell in two rows,
    docs/evaluation.md round 17). A copy: interpolations still resolve against the whole config."""
    out = copy.copy(battery)
    with open_dict(out):
        out.streams = "shared"
    return out


def seeded_row(row: str, seed: int, seeds: list[int]) -> str:
    """A row's generator name in the battery: the row itself, or `row · seed k` where several seeds run."""
    return row if len(seeds) == 1 else f"{row} · seed {seed}"


def row_model(cfg: DictConfig, name: str) -> DictConfig:
    """The generator.model node of one row: its model's config with the row's settings merged in."""
    row = cfg.ablation.rows[name]
    models = cfg.ablation.models
    if row.model not in models:
        raise located(f"row {name!r} names model {row.model!r}; ablation.models has {', '.join(models)}",
                      field=f"ablation.rows.{name}.model")
    return OmegaConf.merge(models[row.model].model, row.get("settings") or {})


def fit_row(node: DictConfig, training, scheme, seed: int) -> Generator | dict[str, Generator]:
    """A joint generator fitted once on every class; a per-class one fitted on each class."""
    quiet = FitContext(progress=False)
    gen = build_generator(node)
    if gen.scope == "joint":
        return gen.fit(training, scheme, seed=seed, context=quiet)
    return {c: build_generator(node).fit(training.of_class(c), scheme, seed=seed, context=quiet)
            for c in scheme.classes}


def fit_key(node: DictConfig, gen: Generator) -> str:
    """What a row's fit depends on: its model's settings without those that change only sampling."""
    keep = {k: v for k, v in OmegaConf.to_container(node, resolve=True).items() if k not in gen.sampling_settings()}
    return json.dumps(keep, sort_keys=True, default=str)


def resampled(models, node: DictConfig, gen: Generator) -> Generator | dict[str, Generator]:
    """Fitted models (one, or one per class) sampling with this row's sampling-only settings."""
    settings = {k: node[k] for k in gen.sampling_settings() if k in node}
    if isinstance(models, Generator):
        return models.resampled(settings)
    return {c: m.resampled(settings) for c, m in models.items()}


def chosen_by(models) -> str:
    """What the fit chose for its `auto` settings (a generator's `chosen` line; per class for a
    per-class model), "" where it has none."""
    if isinstance(models, Generator):
        return models.chosen
    return "; ".join(f"{c}: {m.chosen}" for c, m in models.items() if m.chosen)


def draw(models, scheme, n: int, seed: int) -> dict[str, list[np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = {}
    for c in scheme.classes:
        model = models if isinstance(models, Generator) else models[c]
        out[c] = model.sample(n, Condition.of_class(scheme, c), rng)
    return out


def crossfitted(cfg: DictConfig, parts, nodes: dict[str, DictConfig],
                seeds: list[int]) -> tuple[dict | None, list[list[str]] | None]:
    """`ablation.crossfit: true`: every row and seed also fitted once per people fold without that
    fold's people (`fold_samples`, as stage=crossfit does), so the new-people way reads every person
    as the board's does rather than the held-out split's few; for generators that fit in seconds
    (fpca: a row of 3 seeds adds about a minute per dataset). false (the default): the held-out
    split only."""
    if not cfg.ablation.get("crossfit", False) or not parts.holdout.enabled:
        return None, None
    people = parts.people_folds(int(cfg.evaluation.people_folds))
    cap, out = int(cfg.ablation.n), {}
    for r, node in bar(nodes.items(), desc="ablation: cross-fitting", unit="row"):
        for s in seeds:
            out[seeded_row(r, s, seeds)] = {k: drawn for k, drawn, _ in
                                            fold_samples(node, parts, people, s, cap, str(cfg.data.outliers),
                                                         sets_read(cfg.evaluation.battery))}
    return out, people


def forest_draws(cfg: DictConfig) -> int:
    """`ablation.forest_draws`: draws of the second test's forests per row and seed (0: none)."""
    draws = cfg.ablation.get("forest_draws", 0)
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 0:
        raise located(f"got {draws!r}; allowed: an integer >= 0 (0: no forests)", field="ablation.forest_draws")
    return int(draws)


def row_forests(cfg: DictConfig, training, scheme, synthetic: dict[str, dict], draws: int) -> dict:
    """`ablation.forest_draws > 0`: per class, the second test's random forests (random folds, shape
    and DCT features; kinegen.evaluation.independent.forests) on every row and seed's samples
    against the training trials, beside two real halves, each draw on rows of its own and every
    row against the same real rows: a paired reading of what the battery's gradient boosting may
    miss (round 21: the surrogate's shapes 0.06 below the floor). {} where off (`draws` 0)."""
    if not draws:
        return {}
    out = {}
    for c in bar(scheme.classes, desc="ablation: forests", unit="class"):
        train = training.of_class(c)
        out[c] = forests(train.profiles, {k: s[c] for k, s in synthetic.items()}, train.fs, draws, seed=int(cfg.seed))
    return out


def ablation_stage(cfg: DictConfig) -> dict:
    started = time.perf_counter()
    parts, training, test = scored_sets(cfg)
    scheme, name, seed = parts.scheme, str(cfg.data.name), int(cfg.seed)
    nodes = {r: row_model(cfg, r) for r in cfg.ablation.rows}
    built = {r: build_generator(node) for r, node in nodes.items()}  # every row's settings checked before any fit
    seeds = training_seeds(cfg)
    draws = forest_draws(cfg)
    drawn_n = int(cfg.ablation.n) * max(sets_read(cfg.evaluation.battery), draws)  # each repeat and forest draw its own rows
    synthetic, cost = {}, {}
    fitted: dict[tuple[str, int], tuple] = {}  # (fit key, seed) -> (models, fit seconds, the row that fitted them)
    for r, node in bar(nodes.items(), desc=f"ablation {name}: fitting", unit="row"):
        for s in seeds:
            key = seeded_row(r, s, seeds)
            fit = (fit_key(node, built[r]), s)
            shared = ""
            if fit in fitted:  # rows differing only in sampling settings sample one fitted model
                models, fit_s, shared = fitted[fit]
                models = resampled(models, node, built[r])
            else:
                t0 = time.perf_counter()
                models = fit_row(node, training, scheme, s)
                fit_s = time.perf_counter() - t0
                fitted[fit] = (models, fit_s, key)
            t0 = time.perf_counter()
            synthetic[key] = draw(models, scheme, drawn_n, s)
            per_profile = (time.perf_counter() - t0) / (drawn_n * len(scheme.classes))
            cost[key] = {"fit_s": fit_s, "sample_1000_ms": 1e6 * per_profile, "chosen": chosen_by(models),
                         "fit_of": shared}
            log.info("ablation %s: %s %s", name, key, f"samples the fit of {shared}" if shared else f"fitted in {fit_s:.0f} s")
    crossfit, people = crossfitted(cfg, parts, nodes, seeds)
    battery = evaluate_battery(class_samples(training, scheme.classes), class_samples(test, scheme.classes), synthetic, test.fs,
                               paired(cfg.evaluation.battery), seed, progress=True, held_out=parts.holdout.enabled,
                               crossfit=crossfit, people=people,
                               jobs=battery_workers(cfg), fresh=fresh_trials(cfg, training, scheme.classes))
    forest = row_forests(cfg, training, scheme, synthetic, draws)
    describe = {r: {"describe": ", ".join(f"{k}={v}" for k, v in (cfg.ablation.rows[r].get("settings") or {}).items())
                    + f" ({cfg.ablation.rows[r].model})"} for r in nodes}
    entry = {"kind": data_kind(cfg), "profile": cfg.profile_name,
             "seed": seed, "seeds": seeds, "n": int(cfg.ablation.n), "crossfit": crossfit is not None, "n_train": len(training), "n_test": len(test),
             "held_subjects": list(parts.holdout.held_subjects), "rows": describe, "cost": cost,
             "battery": battery, **({"forests": forest} if forest else {}), "wall_s": time.perf_counter() - started}
    root = Path(cfg.paths.ablation)
    atomic_write(root / name / SCORES, json.dumps(entry, indent=1, default=float))
    _track(cfg, name, entry)
    with FileLock(str(root / ".report.lock")):
        done = {p.parent.name: json.loads(p.read_text()) for p in sorted(root.glob(f"*/{SCORES}"))}
        for d in done.values():  # stored by earlier runs too: judged by today's rule
            d["battery"] = rejudged(d["battery"], Rule.of(cfg.evaluation.battery))
        write_ablation(done, root)
    log.info("ablation: %s (%s, %.0f s)", root / "report.md", name, entry["wall_s"])
    return entry


def _track(cfg: DictConfig, name: str, entry: dict) -> None:
    tracker = instantiate(cfg.logger)
    seeds = entry["seeds"]
    for r in entry["rows"]:
        for s in seeds:
            key = seeded_row(r, s, seeds)
            tags = {"kinegen.stage": "ablation", "kinegen.data": name, "kinegen.row": r,
                    "kinegen.profile": cfg.profile_name, "kinegen.seed": s}
            with tracker.run(f"ablation-{name}-{key}", tags=tags, parent_run_id=sweep_parent()) as run:
                run.log_params({"data": name, "row": r, "settings": entry["rows"][r]["describe"], "seed": s})
                run.log_metrics({**tracked(entry["battery"], key), **{f"cost.{k}": v for k, v in entry["cost"][key].items()}})
