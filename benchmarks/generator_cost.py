"""What each generator costs: fitting all classes of one dataset's training part, sampling 1000 profiles.

python benchmarks/generator_cost.py [--data surrogate] [--repeats 5] [--threads 2]
Targets (issue 23): the best generator fits all classes of one dataset in <= 3 min and samples 1000
profiles in < 1 s on a 2-core machine whose single-core sgemm is 58 GFLOP/s; the times here are
projected to it (times x this machine's GFLOP/s / 58, measured before and after). The shape models
train the `quick` budget's steps unless --steps says otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REFERENCE_GFLOPS, machine, median_ms, sgemm_gflops, table  # noqa: E402

from hydra import compose, initialize_config_dir  # noqa: E402
from hydra.utils import instantiate  # noqa: E402

from kinegen.data.split import load_parts  # noqa: E402
from kinegen.generators.base import Condition, FitContext  # noqa: E402
from kinegen.generators.flow import module as flow_module  # noqa: E402

CONF = Path(__file__).resolve().parents[1] / "conf"
# name -> (generator config, overrides of its model)
CANDIDATES = {
    "minjerk": ("minjerk", {}),
    "promp": ("promp", {}),
    "fpca": ("fpca", {}),
    "fpca, detail chosen over 5 inner splits (one_se)": ("fpca", {"new_detail_by": "auto", "detail_splits": 5,
                                                            "detail_rule": "one_se"}),
    "flow, grid (first design)": ("flow", {"lengths": "grid", "durations": "kde", "ema": 0.0}),
    "flow (shipped settings)": ("flow", {}),
    "flow, 32 Euler steps (rounds 6-21)": ("flow", {"sampler": "euler", "sample_steps": 32}),
    "flow, reflow to 4 steps": ("flow", {"distil": "reflow", "distil_sample_steps": 4, "sampler": "euler", "sample_steps": 32}),
    "flow, progressive to 8 steps": ("flow", {"sample_steps": 32, "distil": "progressive", "distil_sample_steps": 8, "distil_lr": 5.0e-4}),
    "flow, 16 channels": ("flow", {"channels": 16, "sampler": "euler", "sample_steps": 32}),
    "flow, 16 channels, progressive to 16 steps": ("flow", {"channels": 16, "sample_steps": 32, "distil": "progressive",
                                                           "distil_sample_steps": 16, "distil_lr": 5.0e-4}),
    "diffusion (shipped settings)": ("diffusion", {}),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="surrogate")
    parser.add_argument("--steps", type=int, default=None, help="shape-model training steps (default: quick profile)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--only", nargs="*", default=None, help="names of CANDIDATES to time")
    parser.add_argument("--chunks", nargs="*", type=int, default=None,
                        help="the flow's sampling also timed at these chunk sizes (rows integrated at once; "
                             "its default: kinegen.generators.flow.module.SAMPLE_CHUNK)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    before = sgemm_gflops()
    overrides = [f"data={args.data}", "profile=quick"]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
        models = {}
        for name, (gen, settings) in CANDIDATES.items():
            if args.only and name not in args.only:
                continue
            node = compose(config_name="config", overrides=[*overrides, f"generator={gen}"]).generator.model
            for k, v in settings.items():
                node[k] = v
            for key in ("steps", "distil_steps"):  # a distilled flow's student trains as long
                if args.steps is not None and key in node:
                    node[key] = args.steps
            models[name] = node
    parts = load_parts(cfg.data, cfg.evaluation)
    train, scheme = parts.training, parts.scheme
    last = Condition.of_class(scheme, scheme.classes[-1])
    rows = []
    quiet = FitContext(progress=False)
    for name, node in models.items():
        started = time.perf_counter()
        model = instantiate(node)
        if model.scope == "joint":
            model.fit(train, scheme, context=quiet)
        else:
            per_class = [train.of_class(c) for c in scheme.classes]
            for s in per_class[:-1]:
                instantiate(node).fit(s, scheme, context=quiet)
            model.fit(per_class[-1], scheme, context=quiet)
        fit_s = time.perf_counter() - started
        ms = median_ms(lambda: model.sample(1000, last, np.random.default_rng(0)), args.repeats, 1)
        rows.append([name, fit_s, ms])
        if args.chunks and isinstance(model.module, flow_module.FlowMatching):
            shipped = flow_module.SAMPLE_CHUNK
            try:
                for chunk in args.chunks:  # the same fitted model, its rows integrated `chunk` at a time
                    flow_module.SAMPLE_CHUNK = chunk
                    rows.append([f"{name}, sampled {chunk} rows at a time", fit_s,
                                 median_ms(lambda: model.sample(1000, last, np.random.default_rng(0)), args.repeats, 1)])
            finally:
                flow_module.SAMPLE_CHUNK = shipped
    after = sgemm_gflops()
    factor = (before + after) / 2 / REFERENCE_GFLOPS
    print(f"# {args.data}: {len(train)} training profiles, {len(scheme.classes)} classes; {machine()}; "
          f"single-core sgemm {before:.0f} / {after:.0f} GFLOP/s (before / after); sampling: median of {args.repeats}")
    print(table([(n, f, f * factor, ms, ms * factor) for n, f, ms in rows],
                ("generator", "fit s", f"fit s at {REFERENCE_GFLOPS:.0f} GFLOP/s", "sample 1000 ms",
                 f"sample 1000 ms at {REFERENCE_GFLOPS:.0f}")))


if __name__ == "__main__":
    main()
