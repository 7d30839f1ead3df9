"""The legibility loop: what an observer trained on human motion reads in the robot's motion.

The glass's simulated path, brought back to the human scale (divided by the replay's speed scale
k) and framed by rest as a recording is, goes through the very chain the real trials went through
(low-pass, differentiation, speed, the data's rate, 5 %-of-peak segmentation); a BiLSTM trained on
the real trials of the training part (every class; never the held-out people) then names its
class, and from it each property's level.
"""

from __future__ import annotations

import lightning as L
import numpy as np

from kinegen.data.preprocessing import Preprocessing, pad_to_longest
from kinegen.data.trial import Trial
from kinegen.evaluation.classifier import BankBatches, BankClassifier, fit_bank
from kinegen.evaluation.discrimination import confusion
from kinegen.robot.path import time_profile
from kinegen.robot.replay import Replay
from kinegen.scheme import Scheme


def through_chain(path: np.ndarray, rate: float, preprocessing: Preprocessing, rest_s: float = 0.5,
                  source: str = "simulated replay") -> np.ndarray:
    """A 3-D path (m, sampled at `rate`) framed by rest, as the data pipeline sees a recording."""
    rest = int(round(rest_s * rate))
    positions = np.concatenate([np.repeat(path[:1], rest, 0), path, np.repeat(path[-1:], rest, 0)])
    trial = Trial(source, "robot", np.arange(len(positions)) / rate, positions, source=source)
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
    """One classifier of every class (the evaluation's architecture) on every real trial it is given (the
    legibility stage gives the training part's); real's key order is the class order."""
    names = list(real)
    profiles = [p for n in names for p in real[n]]
    labels = np.array([i for i, n in enumerate(names) for _ in real[n]])
    x, lengths = pad_to_longest(profiles)
    L.seed_everything(seed, verbose=False)  # the observer's initial weights: same seed, same observer
    module = BankClassifier(1, len(names), cfg.units, cfg.fc_units, cfg.lr, cfg.impl)
    batches = BankBatches(x.astype(np.float32), lengths, labels[None], [np.arange(len(labels))], cfg.batch_size,
                          cfg.epochs, seed)
    return fit_bank(module, batches, f"observer ({len(names)} classes, {len(labels)} real training trials)", progress)


def classify(observer: BankClassifier, profiles: list[np.ndarray]) -> np.ndarray:
    x, lengths = pad_to_longest(profiles)
    return observer.predict_pool(x.astype(np.float32), lengths)[0].argmax(-1)


def legibility_summary(true: np.ndarray, pred: np.ndarray, scheme: Scheme) -> dict:
    """All-classes confusion (rows true, %), and per property of the scheme how often its level read right
    (`accuracy_<property>`)."""
    classes = scheme.classes
    levels = [scheme.levels_of(n) for n in classes]
    per_class = {n: float(100 * np.mean(pred[true == i] == i)) for i, n in enumerate(classes) if (true == i).any()}
    out = {"n": int(len(true)), "labels": list(classes),
           "confusion": confusion(true, pred, len(classes)).round(2).tolist(),
           "accuracy_classes": float(100 * np.mean(true == pred))}
    for p in reversed(scheme.names):
        out[f"accuracy_{p}"] = float(100 * np.mean([levels[t][p] == levels[q][p] for t, q in zip(true, pred)]))
    out["accuracy_per_class"] = per_class
    return out
