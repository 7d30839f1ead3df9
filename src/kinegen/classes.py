"""The study's four object classes and how trial labels map onto them."""

from __future__ import annotations

import numpy as np

CLASS_NAMES: tuple[str, ...] = ("W1-NC", "W2-NC", "W1-C", "W2-C")
# The paper's colours (Figure 3): red W1-NC, green W2-NC, blue W1-C, yellow W2-C.
CLASS_COLORS: dict[str, str] = {"W1-NC": "tab:red", "W2-NC": "tab:green",
                                "W1-C": "tab:blue", "W2-C": "gold"}


def class_name(weight: int, careful: bool) -> str:
    """Name of the class of a glass of weight 1 (167 g) or 2 (667 g), careful or not."""
    if weight not in (1, 2):
        raise ValueError(f"weight must be 1 or 2, got {weight!r}")
    return f"W{weight}-{'C' if careful else 'NC'}"


def class_properties(name: str) -> tuple[int, bool]:
    """(weight, careful) of a class name; inverse of class_name."""
    if name not in CLASS_NAMES:
        raise ValueError(f"unknown class {name!r}; known: {', '.join(CLASS_NAMES)}")
    weight, care = name.split("-")
    return int(weight[1]), care == "C"


# The paper's six binary tasks: name -> (which trials take part, label), on arrays of weight
# (1/2) and careful (bool).
BINARY_TASKS = {
    "all, heavy/light": (lambda w, c: np.ones_like(c, dtype=bool), lambda w, c: (w == 2).astype(int)),
    "all, careful/not careful": (lambda w, c: np.ones_like(c, dtype=bool), lambda w, c: c.astype(int)),
    "heavy, careful/not careful": (lambda w, c: w == 2, lambda w, c: c.astype(int)),
    "light, careful/not careful": (lambda w, c: w == 1, lambda w, c: c.astype(int)),
    "careful, heavy/light": (lambda w, c: c.astype(bool), lambda w, c: (w == 2).astype(int)),
    "not careful, heavy/light": (lambda w, c: ~c.astype(bool), lambda w, c: (w == 2).astype(int)),
}
