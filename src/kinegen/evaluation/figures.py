"""Figures of the evaluation report (drawing only; numbers come from the other modules)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from kinegen.data.preprocessing import pad_to_longest  # noqa: E402
from kinegen.evaluation.features import FEATURES  # noqa: E402

REAL, SYNTH = "tab:gray", "tab:purple"


def mean_profiles(real: dict, synthetic: dict, fs: float, unit: str = "m/s") -> plt.Figure:
    """The paper's Figure 2: mean +- std per class, zero padded to the class's longest profile."""
    cols = min(len(real), 2 if len(real) == 4 else 3)
    rows = int(np.ceil(len(real) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3 * rows), sharey=True, squeeze=False)
    for ax in axes.flat[len(real):]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, real):
        x, _ = pad_to_longest(list(real[name]) + list(synthetic[name]))
        for label, data, color in (("real", x[: len(real[name])], REAL), ("synthetic", x[len(real[name]):], SYNTH)):
            t = np.arange(data.shape[1]) / fs
            m, s = data.mean(0), data.std(0)
            ax.fill_between(t, m - s, m + s, color=color, alpha=0.25)
            ax.plot(t, m, color=color, lw=2, label=label)
        ax.set_title(name)
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel(f"speed ({unit})")
    axes[0, 0].legend()
    fig.tight_layout()
    return fig


def duration_cdfs(real: dict, synthetic: dict, fs: float, n_empty: dict[str, int]) -> plt.Figure:
    """Per class: empirical CDFs of the movement duration, real vs synthetic; n_empty in the title."""
    fig, axes = plt.subplots(1, len(real), figsize=(3.2 * len(real), 2.8), sharey=True)
    for ax, name in zip(np.atleast_1d(axes), real):
        for label, profiles, color in (("real", real[name], REAL), ("synthetic", synthetic[name], SYNTH)):
            d = np.sort([len(p) / fs for p in profiles])
            ax.step(d, np.arange(1, len(d) + 1) / max(1, len(d)), where="post", color=color, lw=2,
                    label=f"{label} (std {np.std(d, ddof=1):.2f} s)" if len(d) > 1 else label)
        ax.set_title(f"{name} (empty dropped: {n_empty.get(name, 0)})", fontsize=10)
        ax.set_xlabel("duration (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    np.atleast_1d(axes)[0].set_ylabel("fraction of profiles")
    fig.tight_layout()
    return fig


def interpolation(result: dict, speed_unit: str = "m/s") -> plt.Figure:
    """Mean profile (normalised time) per level of the other properties, and mean duration, as one
    property moves from its lowest level to its highest (kinegen.evaluation.interpolation)."""
    curves = result["curves"]
    fig, axes = plt.subplots(1, len(curves) + 1, figsize=(4.4 * (len(curves) + 1), 3.4))
    values, prop = result["values"], result["property"]
    unit = f" {result['unit']}" if result.get("unit") else ""
    cmap = plt.get_cmap("viridis")
    for ax, (key, curve) in zip(axes[:-1], curves.items()):
        for i, (v, prof) in enumerate(zip(values, curve["mean_profile"])):
            ax.plot((np.arange(len(prof)) + 0.5) / len(prof), prof, color=cmap(i / max(1, len(values) - 1)),
                    label=f"{prop} {v:.3g}{unit}")
        ax.set_title(f"{key}: mean profile")
        ax.set_xlabel("normalised time")
        ax.set_ylabel(f"speed ({speed_unit})")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for key, curve in curves.items():
        axes[-1].plot(values, curve["mean_duration_s"], "o-",
                      label=f"{key} (duration model: {'monotone' if curve['monotone'] else 'NOT monotone'}; shape: "
                            f"{'steady' if curve.get('shape_steady', True) else 'NOT steady'})")
    axes[-1].set_xlabel(f"{prop} ({result['labels'][0]} to {result['labels'][-1]}){unit}")
    axes[-1].set_ylabel("mean duration (s)")
    axes[-1].legend(fontsize=8)
    axes[-1].grid(alpha=0.3)
    fig.tight_layout()
    return fig


def embeddings(per_class: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]) -> plt.Figure:
    """Per class (rows) and method (columns): real and synthetic in one 2-D embedding."""
    methods = list(next(iter(per_class.values())))
    fig, axes = plt.subplots(len(per_class), len(methods), figsize=(4 * len(methods), 3.4 * len(per_class)),
                             squeeze=False)
    for r, (name, by_method) in enumerate(per_class.items()):
        for c, method in enumerate(methods):
            ax = axes[r, c]
            real, synth = by_method[method]
            ax.scatter(*real.T, s=6, c=REAL, alpha=0.6, label="real")
            ax.scatter(*synth.T, s=6, c=SYNTH, alpha=0.6, label="synthetic")
            ax.set_title(f"{name}: {method}", fontsize=10)
            ax.set_xticks([])
            ax.set_yticks([])
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def all_classes_tsne(emb: dict[str, tuple[np.ndarray, np.ndarray]], colors: dict[str, str]) -> plt.Figure:
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    for name, (real, synth) in emb.items():
        ax.scatter(*real.T, s=8, c=colors[name], marker="o", alpha=0.5, label=f"{name} real")
        ax.scatter(*synth.T, s=10, c=colors[name], marker="x", alpha=0.7, label=f"{name} synthetic")
    ax.set_title("t-SNE of all classes (o real, x synthetic)")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def feature_histograms(real: dict[str, dict], synthetic: dict[str, dict]) -> plt.Figure:
    """The paper's Figure 4: MD, AD/MD and PA histograms, real vs synthetic, per class."""
    fig, axes = plt.subplots(len(real), len(FEATURES), figsize=(12, 2.6 * len(real)), squeeze=False)
    for r, name in enumerate(real):
        for c, f in enumerate(FEATURES):
            ax = axes[r, c]
            both = np.concatenate([real[name][f], synthetic[name][f]])
            bins = np.linspace(both.min(), both.max(), 25)
            ax.hist(real[name][f], bins=bins, color=REAL, alpha=0.6, density=True, label="real")
            ax.hist(synthetic[name][f], bins=bins, color=SYNTH, alpha=0.6, density=True, label="synthetic")
            ax.set_title(f"{name}: {f}", fontsize=10)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def confusion_matrices(matrices: dict[str, list[list[float]]], labels: list[str]) -> plt.Figure:
    fig, axes = plt.subplots(1, len(matrices), figsize=(5 * len(matrices), 4.2))
    for ax, (title, m) in zip(np.atleast_1d(axes), matrices.items()):
        m = np.asarray(m)
        ax.imshow(m, cmap="Blues", vmin=0, vmax=100)
        for i in range(len(labels)):
            for j in range(len(labels)):
                ax.text(j, i, f"{m[i, j]:.0f}", ha="center", va="center", color="white" if m[i, j] > 50 else "black")
        ax.set_xticks(range(len(labels)), labels)
        ax.set_yticks(range(len(labels)), labels)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        ax.set_title(title)
    fig.tight_layout()
    return fig
