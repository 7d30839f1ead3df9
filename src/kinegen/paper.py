"""The study's published figures (Garello, Lastrico et al. 2021; see shared PAPER.md).

The one place the code takes the paper's numbers from: calibration targets and report columns.
"""

from __future__ import annotations

# The study's classes (the `garello2021` scheme) with their property levels, in the paper's order.
CLASSES = {"W1-NC": {"weight": 1, "careful": False}, "W2-NC": {"weight": 2, "careful": False},
           "W1-C": {"weight": 1, "careful": True}, "W2-C": {"weight": 2, "careful": True}}
TRIALS = {"W1-NC": 248, "W2-NC": 251, "W1-C": 254, "W2-C": 248}
DURATION_S = {"W1-NC": (1.44, 0.17), "W2-NC": (1.61, 0.19), "W1-C": (2.62, 0.63), "W2-C": (3.04, 0.69)}
PADDED_LENGTH = {"W1-NC": 55, "W2-NC": 50, "W1-C": 127, "W2-C": 131}

# Tables I (TSTR) and II (TRTS): task -> (validation mean, std, test mean, std), percent.
TABLES = {
    "TSTR": {"all, heavy/light": (97.40, 1.08, 62.76, 1.01), "all, careful/not careful": (98.10, 1.64, 92.97, 1.36),
             "heavy, careful/not careful": (99.0, 0.71, 87.29, 4.42), "light, careful/not careful": (98.21, 0.84, 94.13, 2.31),
             "careful, heavy/light": (87.65, 3.91, 61.39, 5.29), "not careful, heavy/light": (95.99, 2.36, 73.03, 3.05)},
    "TRTS": {"all, heavy/light": (70.53, 3.04, 75.18, 6.17), "all, careful/not careful": (96.40, 1.92, 92.53, 1.57),
             "heavy, careful/not careful": (96.99, 2.36, 94.15, 3.17), "light, careful/not careful": (96.81, 1.31, 93.47, 1.07),
             "careful, heavy/light": (71.51, 2.60, 74.74, 5.41), "not careful, heavy/light": (78.35, 3.89, 79.60, 6.77)},
}


def real_validation(task_names=None) -> dict[str, float]:
    """Validation accuracy on real data per task: the TRTS column (5-fold CV on the real set)."""
    return {task: row[0] for task, row in TABLES["TRTS"].items() if task_names is None or task in task_names}
