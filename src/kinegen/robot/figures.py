"""Target vs re-measured hand speed of replays; drawing only."""

from __future__ import annotations

from kinegen.plots import plt
from kinegen.robot.replay import Replay


def speed_figure(replays: dict[str, Replay], title: str) -> plt.Figure:
    fig, axes = plt.subplots(1, len(replays), figsize=(5 * len(replays), 3.4), sharey=True, squeeze=False)
    for ax, (label, rp) in zip(axes[0], replays.items()):
        ax.plot(rp.t, rp.target_speed, color="0.3", lw=2, label="target (k × profile)")
        ax.plot(rp.t, rp.speed, color="tab:orange", lw=1.2, ls="--", label="robot, re-measured")
        ax.set_title(f"{title} {label}: {rp.start} → {rp.goal}, error {100 * rp.summary['speed_rel_rmse']:.1f} %")
        ax.set_xlabel("time (s)")
        ax.legend(fontsize=8)
    axes[0, 0].set_ylabel("hand speed (m/s)")
    fig.tight_layout()
    return fig
