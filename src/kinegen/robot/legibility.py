"""The legibility loop: what an observer trained on human motion reads in the robot's motion.

The glass's simulated path, brought back to the human scale (divided by the replay's speed scale
k) and framed by rest as a recording is, goes through the very chain the real trials went through
(low-pass, differentiation, speed, 22 Hz, 5 %-of-peak segmentation); a 4-class BiLSTM trained on
all real trials then names its class.
"""

from __future__ import annotations

import lightning as L
import numpy as np

from kinegen.classes import CLASS_NAMES, class_properties
from kinegen.data.preprocessing import Preprocessing, pad_to_longest
from kinegen.data.trial import Trial
from kinegen.evaluation.classifier import BankBatches, BankClassifier, fit_bank
from kinegen.evaluation.discrimination import confusion
from kinegen.robot.path import time_profile
from kinegen.robot.replay import Replay


def through_chain(path: np.ndarray, rate: float, preprocessing: Preprocessing, rest_s: float = 0.5,
                  source: str = "simulated replay") -> np.ndarray:
    """A 3-D path (m, sampled at `rate`) framed by rest, as the data pipeline sees a recording."""
    rest = int(round(rest_s * rate))
    positions = np.concatenate([np.repeat(path[:1], rest, 0), path, np.repeat(path[-1:], rest, 0)])
    trial = Trial(source, "robot", 1, False, np.arange(len(positions)) / rate, positions, source=source)
    return preprocessing.velocity_profile(trial)


def observed_profile(rp: Replay, rate: float, preprocessing: Preprocessing, rest_s: float = 0.5) -> np.ndarray:
    """The robot's motion as the data pipeline sees a recording (m/s at the human scale)."""
    return through_chain(rp.glass / rp.k, rate, preprocessing, rest_s)


def chain_only_profile(profile: np.ndarray, fs: float, rate: float, preprocessing: Preprocessing) -> np.ndarray:
    """The baseline without a robot: the profile as a straight-line motion, through the same chain."""
    timing = time_profile(profile, fs, 1.0, rate)
    x = timing.s / timing.k  # the distance the profile itself travels
    return through_chain(np.stack([x, np.zeros_like(x), np.zeros_like(x)], 1), rate, preprocessing,
                         source="synthetic profile, no robot")


def train_observer(real: dict[str, list[np.ndarray]], cfg, seed: int, progress: bool = True) -> BankClassifier:
    """One 4-class classifier (the evaluation's architecture) on every real trial."""
    profiles = [p for n in CLASS_NAMES for p in real[n]]
    labels = np.array([i for i, n in enumerate(CLASS_NAMES) for _ in real[n]])
    x, lengths = pad_to_longest(profiles)
    L.seed_everything(seed, verbose=False)  # the observer's initial weights: same seed, same observer
    module = BankClassifier(1, len(CLASS_NAMES), cfg.units, cfg.fc_units, cfg.lr, cfg.impl)
    batches = BankBatches(x.astype(np.float32), lengths, labels[None], [np.arange(len(labels))], cfg.batch_size,
                          cfg.epochs, seed)
    return fit_bank(module, batches, "observer (4 classes, all real trials)", progress)


def classify(observer: BankClassifier, profiles: list[np.ndarray]) -> np.ndarray:
    x, lengths = pad_to_longest(profiles)
    return observer.predict_pool(x.astype(np.float32), lengths)[0].argmax(-1)


def legibility_summary(true: np.ndarray, pred: np.ndarray) -> dict:
    """4-class confusion (rows true, %) and how often weight and carefulness read right."""
    props = np.array([class_properties(n) for n in CLASS_NAMES])
    w_t, c_t, w_p, c_p = props[true, 0], props[true, 1], props[pred, 0], props[pred, 1]
    per_class = {n: float(100 * np.mean(pred[true == i] == i)) for i, n in enumerate(CLASS_NAMES) if (true == i).any()}
    return {"n": int(len(true)), "labels": list(CLASS_NAMES),
            "confusion": confusion(true, pred, len(CLASS_NAMES)).round(2).tolist(),
            "accuracy_4class": float(100 * np.mean(true == pred)),
            "accuracy_careful": float(100 * np.mean(c_t == c_p)),
            "accuracy_weight": float(100 * np.mean(w_t == w_p)),
            "accuracy_per_class": per_class}
