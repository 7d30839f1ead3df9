"""What each generator costs: fitting on the surrogate's training part, sampling 1000 profiles.

python benchmarks/generator_cost.py [--flow-steps 2000] [--repeats 5]
Targets (issue 14): `flow` fits all four classes in <= 3 min on 2 cores and samples 1000 profiles
in < 1 s; `minjerk` and `promp` fit in seconds. Writes the surrogate under a temporary folder.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, median_ms, table  # noqa: E402

from hydra import compose, initialize_config_dir  # noqa: E402

from kinegen.data.split import load_parts  # noqa: E402
from kinegen.generators.base import Condition  # noqa: E402
from kinegen.generators.flow.generator import FlowGenerator  # noqa: E402
from kinegen.generators.minjerk import MinimumJerk  # noqa: E402
from kinegen.generators.promp import ProMP  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--flow-steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as root, initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"paths.root={root}"])
        parts = load_parts(cfg.data, cfg.evaluation)
    train, scheme = parts.training, parts.scheme
    last = Condition.of_class(scheme, scheme.classes[-1])
    rows = []
    for name, make in (("minjerk", MinimumJerk), ("promp", ProMP)):
        per_class = [train.of_class(c) for c in scheme.classes]
        fit_ms = median_ms(lambda: [make().fit(s, scheme) for s in per_class], args.repeats, 1)
        model = make().fit(per_class[-1], scheme)
        rows.append((name, fit_ms / 1000, median_ms(lambda: model.sample(1000, last, np.random.default_rng(0)),
                                                    args.repeats, 1)))
    flow = FlowGenerator(steps=args.flow_steps, channels=24, batch_size=64, progress=False)
    started = time.perf_counter()
    flow.fit(train, scheme)
    fit_s = time.perf_counter() - started
    for sampler, steps in (("heun", 16), ("heun", 8), ("euler", 8)):
        flow.settings.update(sampler=sampler, sample_steps=steps)
        ms = median_ms(lambda: flow.sample(1000, last, np.random.default_rng(0)), args.repeats, 1)
        rows.append((f"flow ({args.flow_steps} steps; sampler {sampler} x {steps})", fit_s, ms))
    print(f"# {len(train)} training profiles, {len(scheme.classes)} classes; {machine()}; sampling: median of {args.repeats}")
    print(table(rows, ("generator", "fit s (all classes)", "sample 1000 profiles, ms")))


if __name__ == "__main__":
    main()
