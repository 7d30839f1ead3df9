"""How often the battery's trial-level verdict flags an ideal generator: new trials of the same people.

python benchmarks/verdict_calibration.py --data reach_size --seeds 0 1 2 3 4 5
Each class's training trials are split by `person_halves`: one half stands for the training people,
the other for a generator's samples (as new as new trials can be), judged by `evaluate_battery`'s
trial-level way at the sizes that leaves (half the generators' where the class is small). Prints
per split the cells told apart, nearer and copied, and the share of splits within. A verdict with
no false alarms is within in every split; docs/evaluation.md round 10 has the figures.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from kinegen.evaluation.battery import Sample, evaluate_battery
from kinegen.generators.persons import person_halves, trial_persons
from kinegen.stages.common import scored_sets

CONF = Path(__file__).resolve().parents[1] / "conf"


def halves_as_generator(training, classes, seed: int) -> tuple[dict, dict]:
    """Per class: one person-stratified half as the training people, the other as samples."""
    train, synthetic = {}, {}
    for c in classes:
        real = training.of_class(c)
        fit = person_halves(trial_persons(real), np.random.default_rng(seed))
        subjects = real.meta["subject"].astype(str)
        train[c] = Sample([p for p, f in zip(real.profiles, fit) if f], subjects[fit])
        synthetic[c] = [p for p, f in zip(real.profiles, fit) if not f]
    return train, synthetic


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="surrogate")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--tests", nargs="+", default=None, help="the battery's tests (default: evaluation.battery.tests)")
    ap.add_argument("--draws", type=int, default=None, help="repeats and floor draws (default: the battery's)")
    args = ap.parse_args()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"data={args.data}", "profile=quick", "logger=none"])
    parts, training, test = scored_sets(cfg)
    over = {"modes": ["fitted"], "jobs": 1, **({"tests": args.tests} if args.tests else {}),
            **({"repeats": args.draws, "floor_draws": args.draws} if args.draws else {})}
    settings = OmegaConf.merge(cfg.evaluation.battery, over)
    held = {c: Sample(test.of_class(c).profiles, test.of_class(c).meta["subject"].astype(str))
            for c in parts.scheme.classes}
    within = 0
    for seed in args.seeds:
        train, synthetic = halves_as_generator(training, parts.scheme.classes, seed)
        result = evaluate_battery(train, held, {"new trials": synthetic}, training.fs, settings, seed, held_out=False)
        v = result["generators"]["new trials"]["verdicts"]["fitted"]
        within += bool(v["within"])
        sizes = {c: s["fitted"] for c, s in result["sizes"].items()}
        print(f"{args.data} split {seed} ({sizes} a side): told apart {v['told_apart']}, nearer {v['nearer']}, "
              f"copies {v['copies']}, worst {v['worst_excess']:+.1f} sd {v['worst']}", flush=True)
    print(f"{args.data}: within in {within} of {len(args.seeds)} splits")


if __name__ == "__main__":
    main()
