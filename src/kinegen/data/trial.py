"""One recorded transport trial as the readers hand it to preprocessing."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinegen.classes import class_name
from kinegen.errors import KinegenError


@dataclass
class Trial:
    """Raw samples of one trial: positions in metres or velocities in m/s, NaN where missing."""

    trial_id: str
    subject: str
    weight: int
    careful: bool
    time: np.ndarray  # (N,) seconds
    values: np.ndarray  # (N, 3)
    kind: str = "position"  # "position" or "velocity"
    direction: str = ""  # "to_scale", "to_shelf" or "" when unknown
    source: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def class_name(self) -> str:
        return class_name(self.weight, self.careful)


class TrialRejected(KinegenError):
    """A trial whose data cannot be used (gap too long, too short...); dropped or fatal by config."""
