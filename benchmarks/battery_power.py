"""The smallest known difference the battery detects at a dataset's own size, one way at a time.

python benchmarks/battery_power.py --data reach_size --stretch 0.1 0.2 0.3 0.5
python benchmarks/battery_power.py --data handovers --way fitted --stretch 0.05 0.1 --jerk 0.01 0.02

The battery's power check (`evaluation.battery.power`) asks one question: is a 10 % stretch of the
durations (and white noise of 2 % of the peak) detected at the way's size? Where it is not, the
report says "too small to judge", which does not say how large a difference would have been seen.
This script reads that off: on the dataset's smallest class (the one the power check uses) the
way's floor is drawn once, then every stretch and noise level asked for is one known difference of
one power check (`kinegen.evaluation.battery.power_check`): the floor's people, changed, judged by
the verdict's rule against it. The first stretch detected is the way's resolution for duration
changes at this size.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from kinegen.evaluation.battery import (Rule, check_modes, check_tests, class_samples, floors, fold_plan, judgements,
                                       noise_difference, power_check, read_range, stretch_difference)
from kinegen.stages.common import scored_sets

CONF = Path(__file__).resolve().parents[1] / "conf"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="reach_size")
    ap.add_argument("--way", default="new_people", help="the battery's way: new_people | fitted | fitted_grouped")
    ap.add_argument("--stretch", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.5],
                    help="duration stretches tried (0.1: 10 %% longer over the same distance)")
    ap.add_argument("--jerk", type=float, nargs="+", default=[0.02],
                    help="white-noise levels tried, as a share of the peak")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tests", nargs="+", default=None, help="the battery's tests (default: the config's)")
    ap.add_argument("--draws", type=int, default=None, help="floor draws (default: the config's)")
    args = ap.parse_args()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"data={args.data}", "profile=quick", "logger=none"])
    mode = check_modes([args.way])[0]
    parts, training, test = scored_sets(cfg)
    classes = parts.scheme.classes
    train, held = class_samples(training, classes), class_samples(test, classes)
    people = parts.people_folds(int(cfg.evaluation.people_folds)) if mode == "new_people" else None
    settings = OmegaConf.merge(cfg.evaluation.battery, {"modes": [mode], "jobs": 1,
                                                        **({"tests": args.tests} if args.tests else {}),
                                                        **({"floor_draws": args.draws} if args.draws else {})})
    cap = int(settings.max_per_side)
    plans = {c: fold_plan(train[c], held[c], cap, cap, people) for c in classes}
    smallest = min(classes, key=lambda c: (getattr(plans[c][1], mode), c))
    folds, size = plans[smallest]
    floor = floors(train[smallest], folds, size, training.fs, settings, args.seed, smallest, modes=(mode,))
    read_range(floor[mode], Rule.of(settings), judgements(mode, check_tests(settings.tests), len(classes)))
    print(f"{args.data}, {mode}: class {smallest}, {getattr(size, mode)} a side"
          f"{f' over {len(size.folds)} people folds' if mode == 'new_people' else ''}, floor "
          f"{settings.get('new_people_floor') if mode == 'new_people' else settings.fitted_floor}", flush=True)
    stretches = dict(stretch_difference(x) for x in args.stretch)
    differences = {**stretches, **dict(noise_difference(x) for x in args.jerk)}
    out = power_check(train[smallest], folds, size, floor, training.fs, settings, args.seed, smallest, mode=mode,
                      differences=differences)
    for label, d in out["differences"].items():
        seen = [f"{t} {v['mean']:.3f} [{v['lo']:.3f}, {v['hi']:.3f}] > {v['floor_hi']:.3f}"
                for t, v in d["tests"].items() if v["detected"]]
        print(f"  {label}: {'detected by ' + '; '.join(seen) if seen else 'not detected'}", flush=True)
    detected = [x for x, label in zip(args.stretch, stretches) if out["differences"][label]["detected"]]
    print(f"{args.data}, {mode}: smallest stretch detected "
          f"{f'{100 * detected[0]:.3g} %' if detected else 'none of ' + str(args.stretch)}")


if __name__ == "__main__":
    main()
