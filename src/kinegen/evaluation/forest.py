"""The battery as a picture: one forest plot per way (drawing only; kinegen.evaluation.battery computes).

Per test a panel; per generator a row with its mean and bootstrap interval on the class most
clearly told apart (else the one farthest above its floor), the floor's range of the same
class as a grey band on that row (floors differ by generator only where its people folds do),
and a red cross where the interval lies wholly above the band. People look at intervals beside a
band faster than they read a grid of sentences.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from kinegen.evaluation.battery import MODE_LABEL, generator_floor  # noqa: E402
from kinegen.evaluation.battery_report import ordered, shown_cell  # noqa: E402


AXIS = {"spread": "|log SD ratio|", "dtw": "1-NN accuracy", "energy": "energy distance", "coverage": "1 − coverage", "precision": "1 − precision"}


def forest_plot(result: dict, mode: str, title: str, order: list[str] | tuple = ()) -> plt.Figure:
    tests = list(result["tests"])
    gens = ordered(result["generators"], order)
    fig, axes = plt.subplots(1, len(tests), figsize=(2.6 * len(tests) + 1.2, 0.45 * len(gens) + 1.6), sharey=True,
                             squeeze=False)
    for ax, t in zip(axes[0], tests):
        for y, g in enumerate(gens):
            scores, floor = result["generators"][g]["scores"], generator_floor(result, g)
            _, c = shown_cell(scores, floor, mode, [t])
            s, f = scores[c][mode][t], floor[c][mode][t]
            ax.fill_betweenx([y - 0.35, y + 0.35], f["lo"], f["hi"], color="0.85", lw=0)
            ax.plot([f["mean"]] * 2, [y - 0.35, y + 0.35], color="0.55", lw=1)
            apart = s["lo"] > f["hi"]
            color = "tab:red" if apart else "tab:blue"
            ax.plot([s["lo"], s["hi"]], [y, y], color=color, lw=2)
            ax.plot(s["mean"], y, "x" if apart else "o", color=color, ms=7 if apart else 5)
            ax.annotate(c, (s["hi"], y), xytext=(3, 3), textcoords="offset points", fontsize=7, color="0.3")
        ax.set_title(t, fontsize=10)
        ax.grid(axis="x", alpha=0.3)
        ax.set_xlabel(AXIS.get(t, "AUC"), fontsize=8)
    axes[0][0].set_yticks(range(len(gens)), gens)
    axes[0][0].invert_yaxis()
    fig.suptitle(f"{title}: {MODE_LABEL[mode]} (grey: the floor's range; red x: told apart)", fontsize=10)
    fig.tight_layout()
    return fig
