"""Minimum-jerk speed profiles (Flash & Hogan 1985), the textbook model of human reaching.

Speed of a minimum-jerk reach of duration T and distance D at phase u = t / T:
v(u) = 30 D / T u^2 (1 - u)^2, peak at mid-movement. The asymmetric variant warps the phase
so that the peak sits at a fitted fraction `a` of the movement (people decelerate longer when
careful). Profiles are cut where the speed crosses `segment_fraction` of the peak, as the data
chain segments real trials; on that window the peak's relative position is exactly `a`, so `a`
is fitted as the real AD/MD. `warp`: "smooth" (a power warp u = tau^g, g solved so the peak sits
at `a` of the window: every derivative continuous) or "piecewise" (two linear pieces meeting at
the peak, the first design: the jerk jumps there, which the native-rate test sees).

Per class: one Gaussian over (log MD, log travelled distance, logit a) of the real trials
(a fixed at 0.5 when symmetric); samples are drawn from it and rendered at the data's rate.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinegen.config_checks import require
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition, FitContext, Generator, load_scheme, save_scheme
from kinegen.scheme import Scheme
from kinegen.kinematics import acceleration_fraction, movement_duration, travelled_distance


def _logit(p: np.ndarray) -> np.ndarray:
    p = np.clip(p, 0.02, 0.98)
    return np.log(p / (1 - p))


WARPS = ("smooth", "piecewise")


def _window(segment_fraction: float) -> float:
    """The phase u0 where 16 u^2 (1 - u)^2 = fraction: the segmented window is [u0, 1 - u0]."""
    return (1 - np.sqrt(1 - np.sqrt(segment_fraction))) / 2


def peak_position(g: np.ndarray, u0: float) -> np.ndarray:
    """Where the peak (u = 1/2) of the power warp u = tau^g sits in the window, as a fraction of it."""
    lo, hi, mid = u0 ** (1 / g), (1 - u0) ** (1 / g), 0.5 ** (1 / g)
    return (mid - lo) / (hi - lo)


def power_exponent(a: float, u0: float) -> float:
    """The exponent g whose warp puts the peak at fraction a of the window (monotone in g: bisection)."""
    lo, hi = np.log(1e-3), np.log(1e3)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if peak_position(np.exp(mid), u0) < a else (lo, mid)
    return float(np.exp(0.5 * (lo + hi)))


def minimum_jerk_profile(length: int, distance: float, peak_at: float, fs: float,
                         segment_fraction: float = 0.05, warp: str = "smooth") -> np.ndarray:
    """`length` samples of the segmented speed profile, scaled so it travels `distance` m."""
    u0 = _window(segment_fraction)
    a = float(np.clip(peak_at, 0.05, 0.95))
    if warp == "piecewise":
        tau = np.linspace(2 * a * u0, a + (1 - a) * (1 - 2 * u0), int(length))
        u = np.where(tau <= a, 0.5 * tau / a, 0.5 + 0.5 * (tau - a) / (1 - a))
    else:
        g = power_exponent(a, u0)
        u = np.linspace(u0 ** (1 / g), (1 - u0) ** (1 / g), int(length)) ** g
    shape = u ** 2 * (1 - u) ** 2
    return shape * distance / (shape.sum() / fs)


@dataclass
class MinimumJerk(Generator):
    scope = "class"
    conditions = "class"

    asymmetric: bool = True
    segment_fraction: float = 0.05
    warp: str = "smooth"
    fs: float = 0.0
    mean: list = field(default_factory=list)
    cov: list = field(default_factory=list)

    def __post_init__(self) -> None:
        require(0 < self.segment_fraction < 1, "generator.model.segment_fraction", self.segment_fraction,
                "a number in (0, 1)")
        require(self.warp in WARPS, "generator.model.warp", self.warp,
                "smooth (a power warp, every derivative continuous) | piecewise (linear pieces, a jerk jump at the peak)")

    def fit(self, real: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "MinimumJerk":
        self._fitted_on(real, scheme)
        if len(real) < 3:
            raise KinegenError(f"minjerk: {len(real)} profiles are too few to fit a density (need 3)")
        self.fs = float(real.fs)
        cols = [np.log([movement_duration(p, real.fs) for p in real.profiles]),
                np.log([travelled_distance(p, real.fs) for p in real.profiles])]
        if self.asymmetric:
            cols.append(_logit(np.array([acceleration_fraction(p) for p in real.profiles])))
        x = np.column_stack(cols)
        self.mean, self.cov = x.mean(0).tolist(), np.atleast_2d(np.cov(x, rowvar=False)).tolist()
        return self

    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        self.check_condition(condition)
        draws = rng.multivariate_normal(self.mean, self.cov, size=int(n))
        peaks = 1 / (1 + np.exp(-draws[:, 2])) if self.asymmetric else np.full(len(draws), 0.5)
        lengths = np.maximum(2, np.round(np.exp(draws[:, 0]) * self.fs)).astype(int)
        return [minimum_jerk_profile(L, float(np.exp(d)), a, self.fs, self.segment_fraction, self.warp)
                for L, d, a in zip(lengths, draws[:, 1], peaks)]

    def state(self) -> dict:
        return {"asymmetric": self.asymmetric, "segment_fraction": self.segment_fraction, "warp": self.warp, "fs": self.fs,
                "mean": self.mean, "cov": self.cov}

    def save(self, folder: Path) -> None:
        (Path(folder) / "model.json").write_text(json.dumps({**self.state(), **save_scheme(self)}, indent=1))

    @classmethod
    def load(cls, folder: Path) -> "MinimumJerk":
        stored = json.loads((Path(folder) / "model.json").read_text())
        gen = cls(**{k: stored[k] for k in ("asymmetric", "segment_fraction", "fs", "mean", "cov")},
                  warp=stored.get("warp", "piecewise"))  # a model saved before the smooth warp had the piecewise one
        load_scheme(gen, stored)
        return gen
