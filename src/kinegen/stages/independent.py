"""Stage `independent`: a second, independent test of the battery's "within against the training
people" (kinegen.evaluation.independent) on one dataset's trained generators.

    python run.py stage=independent data=handovers profile=quick

Writes outputs/<data outputs>/independent/<profile>/seed<k>.json (per class: random-forest AUCs on
two feature sets beside their floor, the energy test's readings on three, the strict copying ratio
of fpca beside its floor) and logs one line per class.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from omegaconf import DictConfig

from kinegen.data.profiles import ProfileSet
from kinegen.evaluation.independent import energy_tests, forests, strict_copying
from kinegen.files import atomic_write
from kinegen.layout import Layout
from kinegen.stages.common import scored_sets

log = logging.getLogger(__name__)


def independent_stage(cfg: DictConfig) -> dict:
    parts, training, _ = scored_sets(cfg)
    layout = Layout.of(cfg)
    generators = [str(g) for g in cfg.independent.generators]
    out = {}
    for c in parts.scheme.classes:
        train = training.of_class(c)  # the training part as every judging stage reads it (data.outliers)
        synthetic = {g: ProfileSet.load(layout.synthetic(g, c)).profiles for g in generators}
        out[c] = {"forests": forests(train.profiles, synthetic, train.fs, int(cfg.independent.draws), seed=int(cfg.seed)),
                  "energy": energy_tests(train.profiles, synthetic, train.fs, int(cfg.independent.energy_resamples),
                                         seed=int(cfg.seed)),
                  "strict_copying": strict_copying(train, parts.scheme, c)}
        f, e = out[c]["forests"], out[c]["energy"]
        log.info("independent %s %s: forest shape AUC floor %.2f, %s; energy p %s; strict copying fpca "
                 "%.2f (floor %.2f)", cfg.data.name, c, f["shape"]["floor"]["mean"],
                 ", ".join(f"{g} {f['shape'][g]['mean']:.2f}" for g in generators),
                 "; ".join(f"{g} " + " ".join(f"{s} {e[s][g]['above']:.3f}" for s in e)
                           for g in ["halves", *generators]),
                 out[c]["strict_copying"]["fpca"]["mean"], out[c]["strict_copying"]["floor"]["mean"])
    path = Path(cfg.paths.outputs) / "independent" / str(cfg.profile_name) / f"seed{int(cfg.seed)}.json"
    atomic_write(path, json.dumps(out, indent=1))
    log.info("independent: %s", path)
    return out
