"""Same seed, same machine, same key: the same bytes. TimeGAN at a batch that reaches the fused
kernels' threaded path, on two threads, twice; and the thread count is part of the training key."""

from __future__ import annotations

import numpy as np
import torch
from hydra import compose, initialize_config_dir

from kinegen.data.profiles import ProfileSet
from tests.conftest import CONF, write_manifest_dataset

# smoke iterations at a quick-size batch: T x B x H = 51 x 32 x 28, above fused_rnn.PARALLEL_WORK
SETTINGS = ["profile=smoke", "data=manifest", "data.min_trials=2", "train.batch_size=32", "logger=none",
            "generator=timegan", "class=W1-C", "train.embedding=4", "train.supervised=4", "train.joint=3"]


def _train(root, manifest, *extra):
    from kinegen.stages.dispatch import run_stage

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"paths.root={root}", f"data.manifest={manifest}",
                                                       *SETTINGS, *extra])
    threads = torch.get_num_threads()
    try:
        run_stage(cfg)
    finally:
        torch.set_num_threads(threads)
    folder = root / "outputs" / "train" / "smoke" / "timegan" / "W1-C" / "seed0"
    return ProfileSet.load(folder / "synthetic.npz"), (folder / "summary.json").read_text()


def test_the_same_seed_on_two_threads_gives_the_same_bytes_twice(tmp_path, monkeypatch):
    import json

    from kinegen.nn import fused_rnn

    calls = []
    original = fused_rnn._threads
    monkeypatch.setattr(fused_rnn, "_threads", lambda *a: calls.append(original(*a)) or calls[-1])
    manifest = write_manifest_dataset(tmp_path / "rec", per_class=12)
    first, summary = _train(tmp_path / "a", manifest, "threads=2")
    assert 2 in calls  # the threaded path ran (blocks of one model over two threads)
    second, _ = _train(tmp_path / "b", manifest, "threads=2")
    assert len(first) == len(second) > 0
    for p, q in zip(first.profiles, second.profiles):
        assert p.tobytes() == q.tobytes()
    compute = json.loads(summary)["compute"]
    assert compute["threads"] == 2 and len(compute["cpu"]) == 12
    # and on one thread too: the fused backward sums its blocks' gradients in block order whatever
    # the thread count (before, per-thread slots gave 4e-8 differences here, which a GAN amplifies)
    single, _ = _train(tmp_path / "c", manifest, "threads=1")
    assert all(p.tobytes() == q.tobytes() for p, q in zip(first.profiles, single.profiles))


def test_the_thread_count_and_the_kernel_build_are_in_the_training_key(compose_cfg):
    from kinegen.stages.train import training_config

    one, two = (training_config(compose_cfg(f"threads={n}")) for n in (1, 2))
    assert one["compute"]["threads"] == 1 and two["compute"]["threads"] == 2
    assert one["compute"]["cpu"] == two["compute"]["cpu"] and "-march=native" in one["compute"]["compile"]
    assert {k: v for k, v in one.items() if k != "compute"} == {k: v for k, v in two.items() if k != "compute"}


def test_a_shape_model_fit_depends_on_its_seed_not_on_what_ran_before_it():
    """Two fits of one seed in one process, the global random state moved between them (as the
    ablation stage fits row after row): the same weights."""
    from kinegen.generators.flow.generator import FlowGenerator
    from tests.test_distil import STUDY, two_peaked_bells

    data = two_peaked_bells(10)
    fits = []
    for before in (0, 1):
        torch.rand(before * 7)  # what an earlier fit or draw would consume
        fits.append(FlowGenerator(channels=8, embed_dim=16, steps=3, progress=False).fit(data, STUDY, seed=4))
    a, b = (f.module.state_dict() for f in fits)
    assert all(torch.equal(a[k], b[k]) for k in a)
