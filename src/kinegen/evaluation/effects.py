"""Is the property in the motion at all? The effect of each property in the real trials.

A property-aware generator has something to reproduce only where the people moved differently
for the property's levels. Per ordered property with two levels or more: each level's median
movement duration and median peak speed over the first level's, with a 95 % interval from a
bootstrap over people (people are the unit: resampling trials would pretend every trial is a new
person). An interval that contains 1 says the people's motion barely shows this property; beside
it the benchmark puts the all-classes TRTR against the majority rate for new people.
"""

from __future__ import annotations

import numpy as np

from kinegen.data.profiles import ProfileSet
from kinegen.scheme import Scheme


def _class_medians(durations: np.ndarray, peaks: np.ndarray, classes: np.ndarray, names: list[str]) -> np.ndarray:
    """Median duration and peak per class (2 x classes; NaN for a class with no trial)."""
    return np.array([[np.median(x[classes == c]) if np.any(classes == c) else np.nan for c in names]
                     for x in (durations, peaks)])


def _ratio(medians: np.ndarray, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Geometric mean over strata of a level's class median over its reference class's (per measure)."""
    logs = np.array([np.log(medians[:, i] / medians[:, j]) for i, j in pairs])
    return np.exp(np.nanmean(logs, axis=0)) if len(pairs) else np.full(2, np.nan)


def property_effects(data: ProfileSet, scheme: Scheme, resamples: int = 1000, seed: int = 0) -> list[dict]:
    """Per ordered property and level after the first: its duration and peak ratios to the first
    level, compared within each combination of the other properties' levels (a median of a mix of
    careful and quick trials falls between their modes and jumps with the mix), then averaged
    geometrically over those strata, with a bootstrap over people."""
    durations = np.array([len(p) / data.fs for p in data.profiles])
    peaks = np.array([float(np.max(p)) if len(p) else np.nan for p in data.profiles])
    classes = data.meta["class_name"].astype(str)
    subjects = data.meta["subject"].astype(str)
    names = list(scheme.classes)
    people = np.array(sorted(set(subjects)))
    members = {s: np.flatnonzero(subjects == s) for s in people}
    rng = np.random.default_rng(seed)
    draws = [np.concatenate([members[s] for s in rng.choice(people, len(people), replace=True)])
             for _ in range(resamples)]
    point = _class_medians(durations, peaks, classes, names)
    boot = [_class_medians(durations[i], peaks[i], classes[i], names) for i in draws]
    out = []
    for prop in scheme.properties:
        levels = prop._levels() if prop.kind == "ordered" else ()
        if len(levels) < 2:
            continue
        for lv in levels[1:]:
            pairs = []
            for i, c in enumerate(names):
                at = scheme.levels_of(c)
                if at[prop.name] == lv.value:
                    ref = scheme.class_name({**at, prop.name: levels[0].value})
                    if ref in names:
                        pairs.append((i, names.index(ref)))
            here = _ratio(point, pairs)
            spread = np.array([_ratio(b, pairs) for b in boot])
            row = {"property": prop.name, "level": lv.label, "reference": levels[0].label,
                   "n": int(np.isin(classes, [names[i] for i, _ in pairs]).sum()),
                   "n_reference": int(np.isin(classes, [names[j] for _, j in pairs]).sum())}
            for k, what in enumerate(("duration", "peak")):
                ok = spread[np.isfinite(spread[:, k]), k]
                row[what] = {"ratio": float(here[k]),
                             "lo": float(np.percentile(ok, 2.5)) if len(ok) else float("nan"),
                             "hi": float(np.percentile(ok, 97.5)) if len(ok) else float("nan")}
            row["visible"] = any(not (row[w]["lo"] <= 1.0 <= row[w]["hi"]) for w in ("duration", "peak"))
            out.append(row)
    return out


def effect_cells(row: dict) -> list[str]:
    """A table row: property, levels, the two ratios with intervals, whether the people show it."""
    iv = lambda d: (f"{d['ratio']:.2f} [{d['lo']:.2f}, {d['hi']:.2f}]" if np.isfinite(d["lo"])
                    else f"{d['ratio']:.2f} (no interval: too few people)")
    return [row["property"], f"{row['level']} / {row['reference']} ({row['n']} / {row['n_reference']} trials)",
            iv(row["duration"]), iv(row["peak"]),
            "yes" if row["visible"] else "no: both intervals contain 1"]
