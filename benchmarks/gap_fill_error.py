"""How much a filled gap changes a velocity profile: cubic vs linear fill, by gap length.

Takes trials of the surrogate recordings (written by `make run` or `python run.py stage=prepare`)
that have no occlusion, removes a gap of the given length centred on the hand's peak speed or a
quarter of the way into the movement, runs the real preprocessing chain, and compares the profile with the one of the
intact trial: relative RMSE of the profile and error of the peak speed (PA).

    python benchmarks/gap_fill_error.py [--root outputs/data/surrogate/raw] [--trials 200]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools

from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from kinegen.data.preprocessing import Preprocessing
from kinegen.data.readers import LastricoReader
from kinegen.data.trial import Trial


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", default="outputs/data/surrogate/raw")
    parser.add_argument("--trials", type=int, default=200)
    args = parser.parse_args()
    scheme = OmegaConf.load(Path(__file__).resolve().parents[1] / "conf" / "scheme" / "garello2021.yaml")
    trials = [t for t in itertools.islice(LastricoReader(args.root, scheme=scheme), 4 * args.trials)
              if isinstance(t, Trial) and not np.isnan(t.values).any()][: args.trials]
    print(f"{len(trials)} surrogate trials without occlusions ({args.root})")
    print("| gap s | where | fill | profile rel. RMSE, median / 95th pct | PA rel. error, median / 95th pct |")
    print("|---|---|---|---|---|")
    for gap, where, fill in itertools.product((0.1, 0.2, 0.3), ("peak speed", "acceleration"), ("linear", "cubic")):
        if True:
            pre = Preprocessing(max_gap_s=gap + 0.05, fill=fill)
            rmse, pa = [], []
            for t in trials:
                ref = pre.velocity_profile(t)
                speed = np.linalg.norm(np.gradient(t.values, t.time, axis=0), axis=1)
                moving = np.flatnonzero(speed > 0.05 * speed.max())
                # the peak (straightest stretch) or a quarter of the way into the movement (speeding up)
                mid = int(np.argmax(speed)) if where == "peak speed" else int(moving[0] + 0.25 * (moving[-1] - moving[0]))
                n = int(round(gap / np.median(np.diff(t.time))))
                holed = t.values.copy()
                holed[mid - n // 2: mid - n // 2 + n] = np.nan
                out = pre.velocity_profile(dataclasses.replace(t, values=holed))
                k = min(len(out), len(ref))
                rmse.append(np.sqrt(np.mean((out[:k] - ref[:k]) ** 2)) / ref.max())
                pa.append(abs(out.max() - ref.max()) / ref.max())
            q = lambda v: f"{100 * np.median(v):.2f} % / {100 * np.percentile(v, 95):.2f} %"
            print(f"| {gap:.1f} | {where} | {fill} | {q(rmse)} | {q(pa)} |")


if __name__ == "__main__":
    main()
