"""One recorded transport trial as the readers hand it to preprocessing."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinegen.errors import KinegenError


@dataclass
class Trial:
    """Raw samples of one trial: positions in metres (or pixels) or velocities per second, NaN where missing.

    `levels` holds the trial's value of every property of the scheme ({"weight": 2, ...}); the
    class name is the scheme's business (kinegen.scheme), given once the scheme is bound.
    """

    trial_id: str
    subject: str
    time: np.ndarray  # (N,) seconds
    values: np.ndarray  # (N, 3)
    levels: dict[str, Any] = field(default_factory=dict)
    kind: str = "position"  # "position" or "velocity"
    direction: str = ""  # "to_scale", "to_shelf" or "" when unknown
    source: str = ""
    extra: dict = field(default_factory=dict)
    first_line: int = 2  # file line of sample 0 (2 with a header row, 1 without)
    notes: dict = field(default_factory=dict)  # what the reader repaired (e.g. frame-index time)
    window: tuple[float, float] | None = None  # the movement's onset and end (s) from an events table


class TrialRejected(KinegenError):
    """A trial whose data cannot be used (gap too long, too short...); dropped or fatal by config.

    `reason` is the short category the dataset summary counts drops by; the message says where.
    """

    def __init__(self, message: str, reason: str = "unusable") -> None:
        super().__init__(message, reason)


@dataclass
class Rejected:
    """A trial the reader could label but not load (missing or unreadable file, bad layout...)."""

    trial_id: str
    subject: str
    levels: dict[str, Any]
    error: TrialRejected
