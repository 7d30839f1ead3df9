"""Probabilistic movement primitives (Paraschos et al. 2013) for speed profiles, per class.

Each real profile is put on a normalised phase grid and divided by its mean speed (distance over
duration), so its shape carries no amplitude; radial-basis weights are fitted to that shape by
ridge regression. One Gaussian per class over [weights, log duration, log distance] keeps the
correlations between shape, duration and distance; a sample's shape is rebuilt from its weights,
scaled back to m/s and rendered at its own length.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinegen.config_checks import require
from kinegen.data.preprocessing import to_phase_grid
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition, FitContext, Generator, load_scheme, save_scheme
from kinegen.scheme import Scheme
from kinegen.kinematics import movement_duration, travelled_distance

GRID = 64


def basis(phase: np.ndarray, n_basis: int, width: float) -> np.ndarray:
    """(len(phase), n_basis) normalised Gaussian bumps centred evenly on [0, 1]."""
    centres = np.linspace(0, 1, n_basis)
    phi = np.exp(-0.5 * ((phase[:, None] - centres[None, :]) / width) ** 2)
    return phi / phi.sum(1, keepdims=True)


def fit_weights(values: np.ndarray, phase: np.ndarray, n_basis: int, width: float, ridge: float) -> np.ndarray:
    """(m, len(phase)) values -> (m, n_basis) ridge-regression weights of the normalised basis
    (the regression of movement_primitives.promp.ProMP.weights; tests/test_generators.py checks both agree)."""
    phi = basis(phase, n_basis, width)
    return np.linalg.solve(phi.T @ phi + ridge * np.eye(n_basis), phi.T @ np.atleast_2d(values).T).T


@dataclass
class ProMP(Generator):
    scope = "class"
    conditions = "class"

    n_basis: int = 12
    width: float = 0.06
    ridge: float = 1e-6
    fs: float = 0.0
    mean: list = field(default_factory=list)
    cov: list = field(default_factory=list)

    def __post_init__(self) -> None:
        require(isinstance(self.n_basis, int) and self.n_basis >= 1, "generator.model.n_basis", self.n_basis,
                "an integer >= 1")
        require(self.width > 0, "generator.model.width", self.width, "a number > 0")
        require(self.ridge >= 0, "generator.model.ridge", self.ridge, "a number >= 0")

    def _phi(self) -> np.ndarray:
        return basis((np.arange(GRID) + 0.5) / GRID, self.n_basis, self.width)

    def fit(self, real: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "ProMP":
        self._fitted_on(real, scheme)
        if len(real) < self.n_basis + 3:
            raise KinegenError(f"promp: {len(real)} profiles are too few for {self.n_basis} basis weights "
                               f"(need {self.n_basis + 3}; lower generator.model.n_basis)")
        self.fs = float(real.fs)
        duration = np.array([movement_duration(p, real.fs) for p in real.profiles])
        distance = np.array([travelled_distance(p, real.fs) for p in real.profiles])
        shapes = np.array([to_phase_grid(p, GRID) for p in real.profiles]) / (distance / duration)[:, None]
        weights = fit_weights(shapes, (np.arange(GRID) + 0.5) / GRID, self.n_basis, self.width, self.ridge)
        x = np.column_stack([weights, np.log(duration), np.log(distance)])
        self.mean, self.cov = x.mean(0).tolist(), np.cov(x, rowvar=False).tolist()
        return self

    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        self.check_condition(condition)
        draws = rng.multivariate_normal(self.mean, self.cov, size=int(n))
        shapes = draws[:, : self.n_basis] @ self._phi().T
        out = []
        for shape, log_t, log_d in zip(shapes, draws[:, -2], draws[:, -1]):
            length = max(2, int(round(np.exp(log_t) * self.fs)))
            speed = np.clip(to_phase_grid(np.clip(shape, 0, None), length), 0, None) * np.exp(log_d) / np.exp(log_t)
            out.append(speed)
        return out

    def state(self) -> dict:
        return {"n_basis": self.n_basis, "width": self.width, "ridge": self.ridge, "fs": self.fs,
                "mean": self.mean, "cov": self.cov}

    def save(self, folder: Path) -> None:
        (Path(folder) / "model.json").write_text(json.dumps({**self.state(), **save_scheme(self)}, indent=1))

    @classmethod
    def load(cls, folder: Path) -> "ProMP":
        stored = json.loads((Path(folder) / "model.json").read_text())
        gen = cls(**{k: stored[k] for k in ("n_basis", "width", "ridge", "fs", "mean", "cov")})
        load_scheme(gen, stored)
        return gen
