"""The two-sample battery: several tests, each beside a floor drawn from real people, both ways.

One number from one classifier on one draw can be fooled (a 32-point grid is blind to jerk) and
is noisy (two sets of ~46 give an AUC standard error near 0.06). So every verdict here rests on
- a battery of tests (`TESTS`, kinegen.evaluation.two_sample): shape AUC, native-rate features
  AUC, a raw-sequence classifier (MiniRocket), 1-NN DTW in a warping window;
- run both ways (`MODES`): against the held-out people ("does it generalise to new people";
  floor: other groups of people drawn from the whole real set, each against the rest) and
  against the training people ("does it reproduce the population it was fitted to"; floor: two
  random halves of the training trials, with a copying check beside it, since copies would pass);
- at matched sizes: each side subsampled to the same n, the floor at the generator's n;
- as distributions: the floor's mean and the 2.5-97.5 % range of its draws (what another group
  of real people scores); a generator's mean over repeated draws with a bootstrap 95 % interval
  of that mean. A generator is "within the floor" on a test where its interval reaches into the
  floor's range, "told apart" where it lies wholly above;
- with a power check: known differences (durations stretched 10 %, added jerk) applied to one
  side of real-vs-real draws at the held-out size must lift at least one test above its floor's
  range, else the report says the set is too small to judge.
Subjects are the unit: each cross-validation keeps a person's trials in one fold.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from tqdm import tqdm

from kinegen.evaluation.two_sample import (dtw_accuracy, grouped_auc, native_features, nearest_distances,
                                           sequence_auc, shape_features)

MODES = ("new_people", "fitted")
MODE_LABEL = {"new_people": "against the held-out people", "fitted": "against the training people"}
FLOOR_LABEL = {"new_people": "another group of people against the rest",
               "fitted": "two random halves of the training trials"}


@dataclass
class Sample:
    """Profiles with the subject of each ("" for a synthetic one)."""

    profiles: list[np.ndarray]
    subjects: np.ndarray

    def __post_init__(self) -> None:
        self.subjects = np.asarray(self.subjects, dtype=str)

    def __len__(self) -> int:
        return len(self.profiles)

    def take(self, idx: np.ndarray) -> "Sample":
        return Sample([self.profiles[i] for i in idx], self.subjects[idx])

    @staticmethod
    def synthetic(profiles: list[np.ndarray]) -> "Sample":
        return Sample(list(profiles), np.full(len(profiles), ""))


Test = Callable[[Sample, Sample, float, object, int], float]


def _shape(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    grid = int(cfg.get("grid", 32))
    return grouped_auc(shape_features(a.profiles, fs, grid), shape_features(b.profiles, fs, grid), a.subjects,
                       b.subjects, seed, int(cfg.folds), int(cfg.get("rounds", 100)))


def _native(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    return grouped_auc(native_features(a.profiles, fs), native_features(b.profiles, fs), a.subjects, b.subjects,
                       seed, int(cfg.folds), int(cfg.get("rounds", 100)))


def _sequence(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    return sequence_auc(a.profiles, b.profiles, a.subjects, b.subjects, seed, int(cfg.folds), int(cfg.kernels))


def _dtw(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    window = cfg.get("dtw_window")
    return dtw_accuracy(a.profiles, b.profiles, a.subjects, b.subjects, None if window is None else float(window))


def _spread(a: Sample, b: Sample, fs: float, cfg, seed: int) -> float:
    """|log| of the ratio of the two sets' movement-duration standard deviations: 0 for the same
    spread; ln 1.2 = 0.18 for a set whose durations spread 20 % wider (or narrower)."""
    sd = [np.std([len(p) for p in s.profiles], ddof=1) for s in (a, b)]
    return float(abs(np.log(max(sd[0], 1e-12) / max(sd[1], 1e-12))))


# name -> (test, label); the classifier tests give 0.5 for sets that cannot be told apart and 1 for
# separable ones, the spread test 0 for the same spread; every one is read against its floor
TESTS: dict[str, tuple[Test, str]] = {
    "shape": (_shape, "shape AUC (32-point shape + duration, peak, time to peak)"),
    "native": (_native, "native-rate AUC (acceleration, jerk, LDLJ, kinks, low spectrum)"),
    "sequence": (_sequence, "raw-sequence AUC (MiniRocket + ridge)"),
    "dtw": (_dtw, "1-NN DTW accuracy (warping window)"),
    "spread": (_spread, "duration spread: abs log of the ratio of the duration SDs (0 = same)"),
}


def rng_for(seed: int, *names: str) -> np.random.Generator:
    """A stream of its own for each (seed, class, mode, generator): a generator's draws do not
    depend on which generators were scored before it."""
    return np.random.default_rng([int(seed), *[zlib.crc32(n.encode()) for n in names]])


def check_tests(names) -> list[str]:
    from kinegen.errors import located

    names = [str(n) for n in names]
    unknown = [n for n in names if n not in TESTS]
    if unknown or not names:
        raise located(f"unknown test(s) {unknown}; the battery has {', '.join(TESTS)}", field="evaluation.battery.tests")
    return names


def run_tests(a: Sample, b: Sample, fs: float, cfg, seed: int) -> dict[str, float]:
    """Every test of `cfg.tests` on one pair of sets (names checked once, by evaluate_battery)."""
    return {str(name): TESTS[str(name)][0](a, b, fs, cfg, seed) for name in cfg.tests}


def _subsample(x: Sample, n: int, rng: np.random.Generator) -> Sample:
    return x.take(np.sort(rng.choice(len(x), n, replace=False)))


def floor_interval(values: list[float]) -> dict:
    """What real people score: mean and the central 95 % of the draws."""
    v = np.asarray(values, float)
    return {"mean": float(v.mean()), "lo": float(np.percentile(v, 2.5)), "hi": float(np.percentile(v, 97.5)),
            "draws": v.tolist()}


def mean_interval(values: list[float], seed: int = 0, resamples: int = 2000) -> dict:
    """Mean over repeated draws with a percentile bootstrap 95 % interval of that mean."""
    v = np.asarray(values, float)
    boot = np.random.default_rng(seed).choice(v, (resamples, len(v)), replace=True).mean(1)
    return {"mean": float(v.mean()), "lo": float(np.percentile(boot, 2.5)), "hi": float(np.percentile(boot, 97.5)),
            "draws": v.tolist()}


def _collect(draws: list[dict[str, float]], how: Callable) -> dict[str, dict]:
    return {t: how([d[t] for d in draws]) for t in draws[0]}


def _people_split(real: Sample, n_groups: int, rng: np.random.Generator) -> tuple[Sample, Sample]:
    names = np.array(sorted(set(real.subjects)))
    held = set(rng.permutation(names)[:n_groups])
    mask = np.array([s in held for s in real.subjects])
    return real.take(np.flatnonzero(~mask)), real.take(np.flatnonzero(mask))


def _halves(real: Sample, rng: np.random.Generator) -> tuple[Sample, Sample]:
    order = rng.permutation(len(real))
    return real.take(np.sort(order[: len(real) // 2])), real.take(np.sort(order[len(real) // 2:]))


@dataclass
class Sizes:
    """Rows per side of each mode (the floor uses the same): matched to the smaller side, capped."""

    new_people: int
    fitted: int
    held_groups: int  # people per held-out group in the new-people floor


def sizes(n_synthetic: int, train: Sample, test: Sample, cap: int) -> Sizes:
    return Sizes(new_people=int(min(n_synthetic, len(test), cap)), fitted=int(min(n_synthetic, len(train) // 2, cap)),
                 held_groups=max(1, len(set(test.subjects))))


def real_pairs(mode: str, train: Sample, test: Sample, size: Sizes, rng: np.random.Generator) -> tuple[Sample, Sample]:
    """One floor draw: two real sets of the mode's kind at its matched size."""
    if mode == "new_people":
        a, b = _people_split(Sample(train.profiles + test.profiles, np.r_[train.subjects, test.subjects]),
                             size.held_groups, rng)
        n = min(size.new_people, len(a), len(b))
    else:
        a, b = _halves(train, rng)
        n = min(size.fitted, len(a), len(b))
    return _subsample(a, n, rng), _subsample(b, n, rng)


def floors(train: Sample, test: Sample, size: Sizes, fs: float, cfg, seed: int, name: str,
           progress: bool = False, modes: tuple[str, ...] = MODES) -> dict[str, dict[str, dict]]:
    """Per mode and test: the floor as a distribution over `cfg.floor_draws` real-vs-real draws."""
    out = {}
    for mode in modes:
        rng = rng_for(seed, name, mode, "floor")
        draws = []
        for k in tqdm(range(int(cfg.floor_draws)), desc=f"floor {name} {mode}", leave=False, disable=not progress):
            a, b = real_pairs(mode, train, test, size, rng)
            draws.append(run_tests(a, b, fs, cfg, seed + k))
        out[mode] = _collect(draws, floor_interval)
    out["copying"] = copying_floor(train, rng_for(seed, name, "copying", "floor"), int(cfg.floor_draws))
    return out


def copying_ratio(candidate: Sample, train: Sample, n: int, rng: np.random.Generator) -> float:
    """Median distance of candidate profiles to their nearest trial of one half of the training
    trials, over the same for the other half's trials: about 1 for new trials of the same people,
    far below 1 for copies (a copy's nearest training trial is itself). At most n profiles a side."""
    a, b = _halves(train, rng)
    n = min(n, len(b))
    ref = np.median(nearest_distances(_subsample(b, n, rng).profiles, a.profiles))
    return float(np.median(nearest_distances(_subsample(candidate, min(n, len(candidate)), rng).profiles, a.profiles))
                 / max(ref, 1e-12))


def copying_floor(train: Sample, rng: np.random.Generator, draws: int) -> dict:
    """The ratio of a third set of training trials (new trials of the same people): its floor."""
    values = []
    for _ in range(draws):
        a, b = _halves(train, rng)
        values.append(copying_ratio(a, b, len(a) // 2, rng))
    return floor_interval(values)


def score(synthetic: Sample, train: Sample, test: Sample, size: Sizes, fs: float, cfg, seed: int, name: str,
          generator: str, progress: bool = False, modes: tuple[str, ...] = MODES) -> dict[str, dict]:
    """Per mode and test: a generator's mean over `cfg.repeats` draws with its bootstrap interval."""
    out = {}
    for mode in modes:
        rng = rng_for(seed, name, mode, generator)
        real, n = (test, size.new_people) if mode == "new_people" else (train, size.fitted)
        draws = []
        for k in tqdm(range(int(cfg.repeats)), desc=f"{generator} {name} {mode}", leave=False, disable=not progress):
            draws.append(run_tests(_subsample(synthetic, n, rng), _subsample(real, n, rng), fs, cfg, seed + k))
        out[mode] = _collect(draws, lambda v: mean_interval(v, seed))
    rng = rng_for(seed, name, "copying", generator)
    out["copying"] = mean_interval([copying_ratio(synthetic, train, size.fitted, rng) for _ in range(int(cfg.repeats))],
                                   seed)
    return out


# ---------------------------------------------------------------------------- power check

def stretched(profile: np.ndarray, factor: float) -> np.ndarray:
    """The same movement `factor` times longer over the same distance (speed divided by factor)."""
    n = max(2, int(round(len(profile) * factor)))
    u = (np.arange(len(profile)) + 0.5) / len(profile)
    return np.interp((np.arange(n) + 0.5) / n, u, profile) / factor


def jerky(profile: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    """White noise of `noise` x the peak added to every sample (speeds kept >= 0)."""
    return np.clip(profile + rng.normal(0, noise * profile.max(), len(profile)), 0, None)


def known_differences(cfg) -> dict[str, Callable[[np.ndarray, np.random.Generator], np.ndarray]]:
    factor, noise = 1 + float(cfg.power.stretch), float(cfg.power.jerk_noise)
    return {f"durations stretched {100 * float(cfg.power.stretch):.0f} %": lambda p, rng: stretched(p, factor),
            f"jerk added (noise {100 * noise:.0f} % of the peak)": lambda p, rng: jerky(p, noise, rng)}


def power_check(train: Sample, test: Sample, size: Sizes, floor: dict[str, dict], fs: float, cfg, seed: int,
                name: str, progress: bool = False, mode: str = "new_people") -> dict:
    """Does the battery detect known differences at the held-out size? Per difference and test:
    the mean over `cfg.power.draws` floor draws of `mode` with one side changed, and whether it is
    told apart by the verdict's rule (its bootstrap interval wholly above the floor's range). A difference no test detects: the set is too small to judge."""
    out = {"class": name, "n": getattr(size, mode), "mode": mode, "differences": {}}
    for label, change in known_differences(cfg).items():
        rng = rng_for(seed, name, "power", label)
        draws = []
        for k in tqdm(range(int(cfg.power.draws)), desc=f"power {label}", leave=False, disable=not progress):
            a, b = real_pairs(mode, train, test, size, rng)
            a = Sample([change(p, rng) for p in a.profiles], a.subjects)
            draws.append(run_tests(a, b, fs, cfg, seed + k))
        per_test = {t: {**mean_interval([d[t] for d in draws], seed), "floor_hi": floor[mode][t]["hi"]}
                    for t in draws[0]}
        for t, v in per_test.items():
            v["detected"] = bool(v["lo"] > v["floor_hi"])  # the verdict's rule: told apart
        out["differences"][label] = {"tests": per_test, "detected": any(v["detected"] for v in per_test.values())}
    out["enough"] = all(d["detected"] for d in out["differences"].values())
    return out


# ---------------------------------------------------------------------------- verdicts

@dataclass
class Verdict:
    """One generator in one mode: told apart by which tests (and classes), its worst excess."""

    mode: str
    told_apart: list[str] = field(default_factory=list)  # "test (class)"
    worst: tuple[str, str] | None = None  # (test, class) farthest above its floor's mean
    worst_excess: float = 0.0  # generator mean - floor mean on that (test, class)
    worst_interval: tuple[float, float] = (0.0, 0.0)  # its bootstrap interval, minus the floor mean

    @property
    def within(self) -> bool:
        return not self.told_apart

    def as_dict(self) -> dict:
        return {"mode": self.mode, "within": self.within, "told_apart": list(self.told_apart),
                "worst": list(self.worst) if self.worst else None, "worst_excess": self.worst_excess,
                "worst_interval": list(self.worst_interval)}


def verdict(scores: dict[str, dict], floor: dict[str, dict], mode: str) -> Verdict:
    """scores / floor: class -> (score / floors output). Told apart where the interval lies wholly
    above the floor's range, on any class."""
    out = Verdict(mode)
    for c in scores:
        for t, s in scores[c][mode].items():
            f = floor[c][mode][t]
            if s["lo"] > f["hi"]:
                out.told_apart.append(f"{t} ({c})")
            excess = s["mean"] - f["mean"]
            if out.worst is None or excess > out.worst_excess:
                out.worst, out.worst_excess = (t, c), excess
                out.worst_interval = (s["lo"] - f["mean"], s["hi"] - f["mean"])
    return out


def copies(scores: dict[str, dict], floor: dict[str, dict]) -> list[str]:
    """Classes whose copying ratio interval lies wholly below the floor's range (closer to the
    training trials than new trials of the same people are)."""
    return [c for c in scores if scores[c]["copying"]["hi"] < floor[c]["copying"]["lo"]]


def best_separated(verdicts: dict[str, Verdict]) -> str | None:
    """The generator with the smallest worst excess, only where its interval lies wholly below every
    other generator's (intervals that overlap do not rank)."""
    if not verdicts:
        return None
    order = sorted(verdicts, key=lambda g: (verdicts[g].worst_excess, g))
    best = order[0]
    if len(order) == 1 or all(verdicts[best].worst_interval[1] < verdicts[g].worst_interval[0] for g in order[1:]):
        return best
    return None


# ---------------------------------------------------------------------------- one dataset

def evaluate_battery(train: dict[str, Sample], test: dict[str, Sample], synthetic: dict[str, dict[str, list]],
                     fs: float, cfg, seed: int, progress: bool = False, held_out: bool = True) -> dict:
    """The battery of every generator on every class of one dataset, beside floors drawn once.

    train / test: class -> real Sample; synthetic: generator -> class -> profiles. Each class's
    sizes are matched to the smallest synthetic set of any generator, so one floor serves all.
    Returns plain data (JSON-ready): sizes, floors, the power check of each way (on its class with
    the fewest trials a side), and per generator its scores, verdicts per mode and copied classes.
    held_out False (evaluation.holdout=none: the test set is the training set): only the
    training-people way; new people cannot be tested.
    """
    modes = MODES if held_out else ("fitted",)
    tests = check_tests(cfg.tests)
    classes = list(train)
    cap = int(cfg.max_per_side)
    size = {c: sizes(min(len(s[c]) for s in synthetic.values()) if synthetic else cap, train[c], test[c], cap)
            for c in classes}
    floor = {c: floors(train[c], test[c], size[c], fs, cfg, seed, c, progress, modes) for c in classes}
    power = {}
    for mode in modes:  # each way's power at its own size, on its smallest class
        smallest = min(classes, key=lambda c: (getattr(size[c], mode), c))
        power[mode] = power_check(train[smallest], test[smallest], size[smallest], floor[smallest], fs, cfg, seed,
                                  smallest, progress, mode)
    gens: dict[str, dict] = {}
    judged: dict[str, dict[str, Verdict]] = {}
    for g, sets in tqdm(synthetic.items(), desc="battery", unit="generator", leave=False, disable=not progress):
        scores = {c: score(Sample.synthetic(sets[c]), train[c], test[c], size[c], fs, cfg, seed, c, g, progress, modes)
                  for c in classes}
        judged[g] = {m: verdict(scores, floor, m) for m in modes}
        gens[g] = {"scores": scores, "verdicts": {m: v.as_dict() for m, v in judged[g].items()},
                   "copies": copies(scores, floor)}
    best = {m: best_separated({g: v[m] for g, v in judged.items()}) for m in modes}
    return {"tests": {t: TESTS[t][1] for t in tests}, "modes": list(modes),
            "sizes": {c: s.__dict__ for c, s in size.items()}, "floor": floor, "power": power,
            "generators": gens, "best": best, "repeats": int(cfg.repeats), "floor_draws": int(cfg.floor_draws)}


def samples(profiles: dict[str, list[np.ndarray]], subjects: dict[str, np.ndarray]) -> dict[str, Sample]:
    return {c: Sample(list(profiles[c]), subjects[c]) for c in profiles}


def class_samples(data, classes) -> dict[str, Sample]:
    """Each class of a labelled ProfileSet as a Sample with its trials' subjects."""
    return {c: Sample(data.of_class(c).profiles, data.of_class(c).meta["subject"].astype(str)) for c in classes}


def tracked(result: dict, generator: str) -> dict[str, float]:
    """What MLflow gets of one generator's battery: per way its verdict, worst excess over the floor,
    and per test the worst class's mean."""
    r, out = result["generators"][generator], {}
    for mode, v in r["verdicts"].items():
        out[f"battery.{mode}.within"] = float(v["within"])
        out[f"battery.{mode}.worst_excess"] = float(v["worst_excess"])
        for t in result["tests"]:
            out[f"battery.{mode}.{t}"] = max(s[mode][t]["mean"] for s in r["scores"].values())
    out["battery.copying"] = min(s["copying"]["mean"] for s in r["scores"].values())
    return out
