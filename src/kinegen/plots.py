"""Figures of velocity profiles; computing lives elsewhere, this only draws."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _nan_padded(profiles: list[np.ndarray]) -> np.ndarray:
    out = np.full((len(profiles), max(len(p) for p in profiles)), np.nan)
    for i, p in enumerate(profiles):
        out[i, : len(p)] = p
    return out


def profile_figure(real: list[np.ndarray], synthetic: list[np.ndarray], fs: float, title: str,
                   examples: int = 5, unit: str = "m/s") -> plt.Figure:
    """Mean +- std over the trials still moving at each time, real vs synthetic, and a few examples."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (label, profiles, color) in zip(axes, (("real", real, "tab:gray"), ("synthetic", synthetic, "tab:purple"))):
        if not profiles:
            ax.set_title(f"{label}: none")
            continue
        data = _nan_padded(profiles)
        t = np.arange(data.shape[1]) / fs
        mean, std = np.nanmean(data, axis=0), np.nanstd(data, axis=0)
        ax.fill_between(t, mean - std, mean + std, color=color, alpha=0.25, label="mean ± std")
        ax.plot(t, mean, color=color, lw=2)
        for p in profiles[:examples]:
            ax.plot(np.arange(len(p)) / fs, p, color=color, lw=0.7, alpha=0.7)
        ax.set_title(f"{title}: {label} (n={len(profiles)})")
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"hand speed ({unit})")
    fig.tight_layout()
    return fig


def save_figure(fig: plt.Figure, path) -> None:
    fig.savefig(path, dpi=110)
    plt.close(fig)
