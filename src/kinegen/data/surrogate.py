"""Surrogate human transport recordings, written in the public dataset's layout.

The study's recordings are private, so the embedded default simulates them: 16 subjects carry
four glasses between 8 shelf positions and a scale, both ways, with an Optotrak-like hand marker
set at ~100 Hz (mm, marker noise, short occlusions of the hand). Calibration targets come from
the paper (PAPER.md): trial counts, movement duration mean and std per class (measured after the
real preprocessing chain, at 22 Hz, segmented at 5 % of the peak), ~2 % duration outliers beyond
3 std, the padded length of each class, careful = lower peak and longer deceleration,
heavy = slightly slower. Subject effects and trial noise make weight hard to tell apart.

How each trial is made:
1. Movement duration: z-scores from a subject effect, a path-length effect and trial noise,
   skewed for careful classes, standardised so the class's inliers and outliers together have
   the target mean and std exactly; the longest outlier lands on the paper's padded length.
2. Speed shape: a skewed bell v(tau) ~ tau^a (1 - tau)^b (a + b = 4 is minimum-jerk-like) whose
   peak position depends on carefulness, weight and subject, with a smooth 3 % ripple. The time
   scale is set so the part above 5 % of the peak lasts the drawn duration.
3. Path: start to goal with a lift and a sideways bow, travelled at that speed by arc length,
   between rest periods.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from kinegen import paper

# Lab frame in metres: x forward, y left, z up. Two shelves (left/right of the subject), each
# with a lower and an upper level and two places per level; the scale stands on the table.
SHELF_POSITIONS = [
    (shelf, level, place, np.array([0.55, y, z]))
    for shelf, ys in (("A", (0.45, 0.25)), ("B", (-0.25, -0.45)))
    for level, z in (("lower", 1.05), ("upper", 1.35))
    for place, y in zip(("left", "right"), ys)
]
SCALE_POSITION = np.array([0.35, 0.0, 0.80])
N_MARKERS = 15


# Shape settings found by calibration (peak position in normalised time, duration skew); the
# counts, durations and padded lengths are the paper's.
_SHAPES = {"W1-NC": (0.47, 0.0), "W2-NC": (0.52, 0.0), "W1-C": (0.41, 0.25), "W2-C": (0.465, 0.25)}


def _default_targets() -> dict:
    return {name: {"n_trials": paper.TRIALS[name], "md_mean": paper.DURATION_S[name][0],
                   "md_std": paper.DURATION_S[name][1], "max_length": paper.PADDED_LENGTH[name],
                   "peak_at": peak_at, "skew": skew} for name, (peak_at, skew) in _SHAPES.items()}


def csv_text(columns: dict[str, np.ndarray], float_format: str = "%.3f") -> str:
    """The text pandas' `DataFrame(columns).to_csv(index=False, float_format=...)` writes (the same
    bytes, tested), one `%` per row instead of one Python call per value: writing the surrogate's
    1001 recordings took most of `stage=prepare`. Integer columns as integers, no missing values."""
    names = list(columns)
    fmt = ",".join("%d" if np.issubdtype(np.asarray(v).dtype, np.integer) else float_format
                   for v in columns.values()) + "\n"
    rows = zip(*(np.asarray(v).tolist() for v in columns.values()))
    return ",".join(names) + "\n" + "".join(fmt % row for row in rows)


@dataclass
class SurrogateRecordings:
    """Deterministic (per seed) simulator of the study's recordings; see the module docstring."""

    seed: int = 0
    n_subjects: int = 16
    rate_hz: float = 100.0
    profile_hz: float = 22.0
    marker_noise_mm: float = 0.3
    timestamp_jitter_s: float = 0.0005
    dropouts_per_trial: float = 0.4
    dropout_max_samples: int = 6
    outlier_fraction: float = 0.021
    outlier_z: tuple[float, float] = (3.2, 5.0)
    subject_duration_sd: float = 0.55
    path_duration_weight: float = 0.35
    subject_peak_sd: float = 0.035
    trial_peak_sd: float = 0.03
    shape_sum: float = 4.0
    shape_sum_sd: float = 0.4
    ripple: float = 0.03
    rest_s: tuple[float, float] = (0.3, 0.7)
    targets: dict = field(default_factory=_default_targets)
    trial_seed: int | None = None  # None: one stream for people and trials | k: the same people, new trials (a calibration's new trials of the same people)

    # -- public API -------------------------------------------------------------------------
    def write(self, root: str | Path) -> Path:
        """Write the recordings under root (replacing it whole, via a temporary sibling)."""
        root = Path(root)
        tmp = root.with_name(root.name + ".partial")
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        try:
            rng = np.random.default_rng(self.seed)
            subjects = self._subjects(rng)
            if self.trial_seed is not None:  # the same people, their trials drawn afresh
                rng = np.random.default_rng([self.seed, self.trial_seed])
            sheets: dict[int, list[dict]] = {s: [] for s in range(self.n_subjects)}
            for name in paper.CLASSES:
                for trial in self._class_trials(name, subjects, rng):
                    sheets[trial["subject"]].append(trial)
            for s, trials in sheets.items():
                folder = tmp / f"P{s + 1:02d}"
                folder.mkdir()
                order = rng.permutation(len(trials))
                rows = []
                for k, idx in enumerate(order):
                    trial = trials[idx]
                    stem = f"trial_{k + 1:03d}"
                    (folder / f"{stem}.csv").write_text(csv_text(self._marker_table(trial, subjects[s], rng)))
                    rows.append({"trial": stem, "weight": trial["weight"], "carefulness": int(trial["careful"]),
                                 "direction": int(trial["to_scale"]), "shelf": trial["shelf"],
                                 "level": trial["level"], "position": trial["place"]})
                pd.DataFrame(rows).to_csv(folder / "trials.csv", index=False)
            if root.exists():
                shutil.rmtree(root)
            tmp.rename(root)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return root

    def target_durations(self, name: str, z_raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Durations (s) with the class's mean and std exactly, ~outlier_fraction beyond 3 std."""
        t = self.targets[name]
        n = len(z_raw)
        n_out = int(round(self.outlier_fraction * n))
        z_max = (t["max_length"] / self.profile_hz - t["md_mean"]) / t["md_std"]
        out_z = rng.uniform(self.outlier_z[0], min(self.outlier_z[1], z_max), size=n_out)
        if n_out:
            out_z[0] = z_max
        outliers = np.argsort(z_raw)[n - n_out:]  # the slowest trials hesitate further
        inliers = np.setdiff1d(np.arange(n), outliers)
        # Inlier moments that make the whole class exactly mean 0, std 1 in z.
        n_in = len(inliers)
        m_in = -out_z.sum() / n_in
        s_in = np.sqrt((n - np.sum(out_z ** 2)) / n_in - m_in ** 2)
        z = np.empty(n)
        zi = z_raw[inliers]
        for _ in range(5):  # standardise, keep inliers inside 2.9 std, repeat
            zi = (zi - zi.mean()) / zi.std() * s_in + m_in
            zi = np.clip(zi, -2.9, 2.9)
        z[inliers] = zi
        z[outliers] = np.sort(out_z)
        return t["md_mean"] + t["md_std"] * z

    # -- pieces -----------------------------------------------------------------------------
    def _subjects(self, rng: np.random.Generator) -> list[dict]:
        return [{
            "speed": rng.normal(0, 1),  # shared slowness across classes
            "care": rng.normal(0, 1),  # how much slower this person is when careful
            "peak": rng.normal(0, self.subject_peak_sd),
            "lift": rng.uniform(0.04, 0.12),
            "bow": rng.uniform(-0.05, 0.05),
            "markers": rng.normal(0, 15, size=(N_MARKERS, 3)) + np.array([0, 0, 20.0]),
        } for _ in range(self.n_subjects)]

    def _class_trials(self, name: str, subjects: list[dict], rng: np.random.Generator) -> list[dict]:
        weight, careful = paper.CLASSES[name]["weight"], paper.CLASSES[name]["careful"]
        t = self.targets[name]
        cells = [(s, pos, to_scale) for s in range(self.n_subjects) for pos in range(len(SHELF_POSITIONS))
                 for to_scale in (True, False)]
        keep = np.sort(rng.choice(len(cells), size=t["n_trials"], replace=False))
        cells = [cells[i] for i in keep]
        lengths = np.array([np.linalg.norm(SHELF_POSITIONS[p][3] - SCALE_POSITION) for _, p, _ in cells])
        subj = np.array([subjects[s]["speed"] + (subjects[s]["care"] if careful else 0.0) for s, _, _ in cells])
        z_raw = (self.subject_duration_sd * subj
                 + self.path_duration_weight * (lengths - lengths.mean()) / lengths.std()
                 + rng.normal(0, 1, size=len(cells)))
        if t["skew"]:
            z_raw = np.expm1(t["skew"] * z_raw / z_raw.std()) / t["skew"]
        durations = self.target_durations(name, z_raw, rng)
        trials = []
        for (s, p, to_scale), md in zip(cells, durations):
            shelf, level, place, shelf_xyz = SHELF_POSITIONS[p]
            start, goal = (shelf_xyz, SCALE_POSITION) if to_scale else (SCALE_POSITION, shelf_xyz)
            peak_at = float(np.clip(t["peak_at"] + subjects[s]["peak"] + rng.normal(0, self.trial_peak_sd), 0.25, 0.75))
            trials.append({"subject": s, "weight": weight, "careful": careful, "to_scale": to_scale,
                           "shelf": shelf, "level": level, "place": place, "start": start, "goal": goal,
                           "md": md, "peak_at": peak_at,
                           "shape_sum": max(3.0, self.shape_sum + rng.normal(0, self.shape_sum_sd))})
        return trials

    def _speed_shape(self, trial: dict, rng: np.random.Generator, n: int = 2001) -> tuple[np.ndarray, float]:
        """Unit-peak speed on tau in [0, 1] and the fraction of tau above 5 % of its peak."""
        a = trial["peak_at"] * trial["shape_sum"]
        b = (1 - trial["peak_at"]) * trial["shape_sum"]
        tau = np.linspace(0, 1, n)
        shape = tau ** a * (1 - tau) ** b
        phases = rng.uniform(0, 2 * np.pi, size=3)
        ripple = 1 + self.ripple * np.mean([np.sin((k + 2) * np.pi * tau + ph) for k, ph in enumerate(phases)], axis=0)
        shape = shape * ripple
        shape /= shape.max()
        above = shape >= 0.05
        return shape, above.mean()

    def _path(self, trial: dict, subject: dict, u: np.ndarray) -> np.ndarray:
        start, goal = trial["start"], trial["goal"]
        chord = goal - start
        side = np.cross(chord, [0, 0, 1.0])
        side = side / (np.linalg.norm(side) + 1e-12)
        bump = np.sin(np.pi * u)[:, None]
        return start + u[:, None] * chord + bump * (subject["lift"] * np.array([0, 0, 1.0]) + subject["bow"] * side)

    def hand_trajectory(self, trial: dict, subject: dict, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """(time s, hand position m) at the capture rate, rest - transport - rest."""
        shape, above = self._speed_shape(trial, rng)
        duration = trial["md"] / above
        u_fine = np.linspace(0, 1, 4001)
        curve = self._path(trial, subject, u_fine)
        arc = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
        progress = np.concatenate([[0], np.cumsum((shape[1:] + shape[:-1]) / 2)])
        progress /= progress[-1]
        pre, post = rng.uniform(*self.rest_s, size=2)
        dt = 1.0 / self.rate_hz
        n = int((pre + duration + post) / dt) + 1
        time = np.arange(n) * dt
        tau = np.clip((time - pre) / duration, 0, 1)
        s = np.interp(tau, np.linspace(0, 1, len(progress)), progress) * arc[-1]
        u = np.interp(s, arc, u_fine)
        return time, self._path(trial, subject, u)

    def _marker_table(self, trial: dict, subject: dict, rng: np.random.Generator) -> dict[str, np.ndarray]:
        time, hand = self.hand_trajectory(trial, subject, rng)
        n = len(time)
        stamps = 1.7e9 + rng.uniform(0, 1e5) + time + rng.normal(0, self.timestamp_jitter_s, size=n)
        stamps = np.maximum.accumulate(stamps + np.arange(n) * 1e-9)
        hidden = np.zeros(n, dtype=bool)
        for _ in range(rng.poisson(self.dropouts_per_trial)):
            start = rng.integers(0, n)
            hidden[start:start + rng.integers(1, self.dropout_max_samples + 1)] = True
        columns = {"ID": np.arange(n), "timestamp_yarp": stamps}
        for k in range(N_MARKERS):
            xyz = hand * 1000.0 + subject["markers"][k] + rng.normal(0, self.marker_noise_mm, size=(n, 3))
            # Markers 1-3 sit on the hand and vanish together when the hand is occluded.
            vis = hidden if k < 3 else (rng.random(n) < 0.01)
            xyz[vis] = 0.0
            for a, axis in enumerate("xyz"):
                columns[f"mkr{k + 1}_{axis}"] = xyz[:, a]
            columns[f"mkr{k + 1}_visibility"] = vis.astype(int)
        return columns

