"""How often the battery's verdict flags an ideal generator: new trials of the same people.

python benchmarks/verdict_calibration.py --data reach_size --seeds 0 1 2 3 4 5
python benchmarks/verdict_calibration.py --data surrogate --fresh-trials 4 5 6   # the simulator's own new trials
python benchmarks/verdict_calibration.py --data handovers --way new_people --seeds 0 1 2   # the cross-fitted way
`--way new_people` judges the new-people way instead: for each people fold the ideal cross-fitted
generator is a person-stratified half of every other person's trials (fold 0: of every training
person's), against the fold's people, beside the battery's new-people floor
(`evaluation.battery.new_people_floor`, `--new-people-floor` to compare). Its trials are among the
floor's other people, so it reads as a generator that reproduces them would.
Each class's training trials are split by `person_halves`: one half stands for the training people,
the other for a generator's samples (as new as new trials can be), judged by `evaluate_battery`'s
trial-level way at the sizes that leaves (half the generators' where the class is small). On the
surrogate, `--fresh-trials k ...` instead draws new trials of the same people from the simulator
(`SurrogateRecordings.trial_seed`) and judges those of the training people against all the training
trials, at the generators' size (the floor's own trial seeds, `evaluation.battery.fresh_trial_seeds`,
are refused where the floor reads them). The floor is the battery's (`fitted_floor`: two halves of
the training trials by default; `--fitted-floor fresh` on the surrogate for the simulator's new trials). Each set is
judged once and read by every floor range (`battery.Rule`: per cell and family-wise). Prints per
set the cells told apart, nearer and copied, whether the power check's known differences were
detected, and the share within. A verdict with no false alarms is within every time;
docs/evaluation.md rounds 10 and 11.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from kinegen.data.fresh import fresh_trials, new_trials_of, simulated
from kinegen.evaluation.battery import FLOOR_RANGES, Rule, class_samples, evaluate_battery, people_folds_of, rejudged
from kinegen.generators.persons import person_halves
from kinegen.stages.common import scored_sets

CONF = Path(__file__).resolve().parents[1] / "conf"


def halves_as_generator(training, classes, seed: int) -> tuple[dict, dict]:
    """Per class: one person-stratified half as the training people, the other as samples."""
    train, synthetic = {}, {}
    for c, real in class_samples(training, classes).items():
        fit = person_halves(real.subjects, np.random.default_rng(seed))
        train[c], synthetic[c] = real.take(np.flatnonzero(fit)), real.take(np.flatnonzero(~fit)).profiles
    return train, synthetic


def others_halves_as_generator(train: dict, held: dict, people: list[list[str]], seed: int) -> tuple[dict, dict]:
    """The ideal cross-fitted generator: per class, fold 0's set half of every training person's
    trials; fold k's, half of every other person's (the fold's `others`: held-out people included,
    as `stage=crossfit` fits on them)."""
    rng = np.random.default_rng(seed)
    half = lambda s: s.take(np.flatnonzero(person_halves(s.subjects, rng))).profiles
    folds = {c: people_folds_of(train[c], held[c], people) for c in train}
    synthetic = {c: half(train[c]) for c in train}
    crossfit = {k: {c: half(folds[c][k].others) for c in train if k in folds[c]} for k in range(1, len(people))}
    return synthetic, crossfit


def new_people_way(cfg, parts, training, test, settings, seeds) -> None:
    """--way new_people: per split seed, the ideal generator's new-people verdict and power."""
    classes = parts.scheme.classes
    people = parts.people_folds(int(cfg.evaluation.people_folds))
    train, held = class_samples(training, classes), class_samples(test, classes)
    within = 0
    for seed in seeds:
        synthetic, crossfit = others_halves_as_generator(train, held, people, seed)
        result = evaluate_battery(train, held, {"others": synthetic}, training.fs, settings, seed,
                                  crossfit={"others": crossfit}, people=people)
        v = result["generators"]["others"]["verdicts"]["new_people"]
        power = {label: d["detected"] for label, d in result["power"]["new_people"]["differences"].items()}
        within += bool(v["within"])
        print(f"{cfg.data.name} new people, split {seed} ({len(people)} people folds, floor "
              f"{result['new_people_floor']}): told apart {v['told_apart']}, worst {v['worst_excess']:+.1f} sd "
              f"{v['worst']}; known differences detected {power}", flush=True)
    print(f"{cfg.data.name}, new-people floor {settings.get('new_people_floor')}: within in {within} of {len(seeds)} splits")


def new_trials(cfg, training, classes, trial_seed: int) -> tuple[dict, dict]:
    """Every training trial as the training people; the simulator's new trials of the same people
    (`kinegen.data.fresh`, written once under the outputs) as the samples."""
    if not simulated(cfg.data):
        raise SystemExit(f"--fresh-trials: data={cfg.data.name} is not simulated (data=surrogate is)")
    new = new_trials_of(cfg, training, classes, trial_seed)
    return class_samples(training, classes), {c: new[c].profiles for c in classes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="surrogate")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--tests", nargs="+", default=None, help="the battery's tests (default: evaluation.battery.tests)")
    ap.add_argument("--draws", type=int, default=None, help="repeats and floor draws (default: the battery's)")
    ap.add_argument("--floor-draws", type=int, default=None, help="floor draws only (default: the battery's)")
    ap.add_argument("--fitted-floor", default=None, help="evaluation.battery.fitted_floor (default: the config's, halves)")
    ap.add_argument("--fresh-trials", type=int, nargs="+", default=None,
                    help="surrogate: trial seeds of the simulator's new trials of the same people (instead of halves)")
    ap.add_argument("--way", choices=("fitted", "new_people"), default="fitted",
                    help="the way judged: fitted (trial level, the training people) or new_people (cross-fitted)")
    ap.add_argument("--new-people-floor", default=None, help="evaluation.battery.new_people_floor (default: the config's)")
    args = ap.parse_args()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"data={args.data}", "profile=quick", "logger=none",
                                                       *([f"evaluation.battery.fitted_floor={args.fitted_floor}"]
                                                         if args.fitted_floor else [])])
    parts, training, test = scored_sets(cfg)
    over = {"modes": [args.way], "jobs": 1, **({"tests": args.tests} if args.tests else {}),
            **({"new_people_floor": args.new_people_floor} if args.new_people_floor else {}),
            **({"repeats": args.draws, "floor_draws": args.draws} if args.draws else {}),
            **({"floor_draws": args.floor_draws} if args.floor_draws else {})}
    settings = OmegaConf.merge(cfg.evaluation.battery, over)
    if args.way == "new_people":
        return new_people_way(cfg, parts, training, test, settings, args.seeds)
    classes = parts.scheme.classes
    held = class_samples(test, classes)
    rules = [Rule(r, float(settings.alpha)) for r in FLOOR_RANGES]
    within, runs = {r: 0 for r in rules}, args.fresh_trials or args.seeds
    floor_trials = fresh_trials(cfg, training, classes)  # the floor's new trials, where the data is simulated
    used = set(args.fresh_trials or []) & {int(k) for k in cfg.evaluation.battery.fresh_trial_seeds}
    if floor_trials is not None and used:
        raise SystemExit(f"--fresh-trials {sorted(used)}: the floor's own trial seeds "
                         "(evaluation.battery.fresh_trial_seeds); judge others")
    for seed in runs:
        train, synthetic = (new_trials(cfg, training, classes, seed) if args.fresh_trials
                            else halves_as_generator(training, classes, seed))
        result = evaluate_battery(train, held, {"new trials": synthetic}, training.fs, settings, seed, held_out=False,
                                  fresh=floor_trials)
        sizes = {c: s["fitted"] for c, s in result["sizes"].items()}
        for rule in rules:  # the same draws, each floor's range read by each rule
            judged = rejudged(result, rule)
            v = judged["generators"]["new trials"]["verdicts"]["fitted"]
            power = {label: d["detected"] for label, d in judged["power"]["fitted"]["differences"].items()}
            within[rule] += bool(v["within"])
            print(f"{args.data} {'fresh trials' if args.fresh_trials else 'split'} {seed} ({sizes} a side), "
                  f"range {rule.floor_range}: told apart {v['told_apart']}, nearer {v['nearer']}, "
                  f"copies {v['copies']}, worst {v['worst_excess']:+.1f} sd {v['worst']}; known differences detected {power}",
                  flush=True)
    floor = "new trials (trial seeds " + ", ".join(map(str, cfg.evaluation.battery.fresh_trial_seeds)) + ")" \
        if floor_trials is not None else "two halves of the training trials"
    for rule, k in within.items():
        print(f"{args.data}, floor {floor}, range {rule.floor_range} (alpha {rule.alpha}): within in {k} of {len(runs)} "
              f"{'sets of fresh trials' if args.fresh_trials else 'splits'}")


if __name__ == "__main__":
    main()
