"""stage=ablation (settings on and off, one set of floors) and stage=generalise (a level never seen in
training), on the tiny reach_size subset of the benchmark tests."""

from __future__ import annotations

import json

import numpy as np
import pytest
from omegaconf import OmegaConf, open_dict

from tests.test_benchmark import subsets

SMALL = ["profile=smoke", "logger=none", "evaluation.battery.tests=[shape,spread]"]
FLOW = ["generator=flow", "generator.model.channels=8", "generator.model.embed_dim=16"]


def _stage(cfg):
    from kinegen.stages.dispatch import run_stage

    return run_stage(cfg)


@pytest.mark.slow  # seconds of fitting or a subprocess: make test-slow (CI runs it)
def test_the_ablation_scores_every_row_beside_one_floor(tmp_path, compose_cfg):
    cfg = compose_cfg(*subsets(tmp_path)["reach_size"], *SMALL, "stage=ablation", "ablation.n=30")
    with open_dict(cfg):
        cfg.ablation.rows = OmegaConf.create({
            "grid": {"model": "flow", "settings": {"lengths": "grid", "channels": 8, "embed_dim": 16}},
            "own": {"model": "flow", "settings": {"lengths": "own", "channels": 8, "embed_dim": 16}},
            "grid, 2 steps": {"model": "flow", "settings": {"lengths": "grid", "channels": 8, "embed_dim": 16,
                                                            "sample_steps": 2}},
            "promp": {"model": "promp", "settings": {"n_basis": 4}}})
    entry = _stage(cfg)
    assert list(entry["rows"]) == ["grid", "own", "grid, 2 steps", "promp"]
    assert set(entry["battery"]["generators"]) == {"grid", "own", "grid, 2 steps", "promp"}
    assert all(entry["cost"][r]["fit_s"] > 0 for r in entry["rows"])
    assert [entry["cost"][r]["fit_of"] for r in entry["rows"]] == ["", "", "grid", ""]  # sampled, not refitted
    assert entry["cost"]["grid, 2 steps"]["chosen"] == "fixed: 2 steps, guidance 1"
    assert entry["battery"]["generators"]["grid, 2 steps"]["scores"] != entry["battery"]["generators"]["grid"]["scores"]
    assert entry["battery"]["streams"] == "shared"  # rows read on the same draws (a paired comparison)
    report = (tmp_path / "outputs/ablation/shapes/report.md").read_text()
    assert "## reach_size (real;" in report and "| own | lengths=own" in report
    assert entry["cost"]["own"]["chosen"].startswith("fixed: ") and "chosen by the fit" in report
    assert "(the fit of grid)" in report
    stored = json.loads((tmp_path / "outputs/ablation/shapes/reach_size/scores.json").read_text())
    assert stored["battery"]["floor"] == entry["battery"]["floor"]


@pytest.mark.slow  # two seeds of two rows fitted and judged: make test-slow
def test_every_row_with_several_training_seeds_and_their_spread(tmp_path, compose_cfg):
    """ablation=fpca: each row fitted once per seed, judged beside the same floors, the spread of its
    worst margin across the seeds in the report; a bad seeds list is a located error."""
    from kinegen.errors import KinegenError

    cfg = compose_cfg(*subsets(tmp_path)["reach_size"], *SMALL, "stage=ablation", "ablation=fpca", "ablation.n=30",
                      "ablation.seeds=[0,1]", "+ablation.forest_draws=2")
    with open_dict(cfg):
        cfg.ablation.rows = OmegaConf.create({"local": {"model": "fpca", "settings": {}},
                                              "mixture": {"model": "fpca", "settings": {"density": "mixture"}}})
    entry = _stage(cfg)
    # the second test's forests on every row and seed, each class, beside their floor, in the report
    classes = list(entry["forests"])
    assert classes and set(entry["forests"][classes[0]]["shape"]) == {"n", "floor", *entry["battery"]["generators"]}
    assert all(v["disjoint"] for c in classes for k, v in entry["forests"][c]["dct"].items() if k not in ("n", "floor"))
    assert entry["seeds"] == [0, 1]
    assert set(entry["battery"]["generators"]) == {f"{r} · seed {s}" for r in ("local", "mixture") for s in (0, 1)}
    a, b = (entry["battery"]["generators"][f"local · seed {s}"]["scores"] for s in (0, 1))
    assert a != b  # the seeds fitted different models (the inner split and the draws)
    report = (tmp_path / "outputs/ablation/fpca/report.md").read_text()
    assert "across 2 training seeds" in report and "| local (seed 1) |" in report and "told apart in" in report
    assert "the second test, random forests" in report and f"shape {classes[0]}" in report
    from kinegen.stages.ablation import training_seeds

    for bad in ([0, 0], [], ["a"]):
        with open_dict(cfg):
            cfg.ablation.seeds = bad
        with pytest.raises(KinegenError, match="ablation.seeds"):
            training_seeds(cfg)


def test_rows_that_differ_only_in_sampling_settings_share_one_fit(compose_cfg):
    from kinegen.generators.base import build_generator
    from kinegen.stages.ablation import fit_key

    base = compose_cfg("generator=flow", "profile=smoke").generator.model

    def key(**settings) -> str:
        node = OmegaConf.merge(base, settings)
        return fit_key(node, build_generator(node))

    assert key(sample_steps=8) == key(sample_steps=32) == key(sample_steps=8, sampler="heun", guidance=1.5)
    assert key(sample_steps=8) != key(sample_steps=8, steps=5)
    assert key(sample_steps="auto") != key(sample_steps="auto", guidance=1.5)  # auto: the fit chooses them
    reflow = {"distil": "reflow"}
    assert key(**reflow, distil_sample_steps=4) == key(**reflow, distil_sample_steps=8)
    assert key(**reflow, sample_steps=8) != key(**reflow, sample_steps=32)  # the teacher's steps made the pairs


def test_ablation_crossfit_fits_every_row_and_seed_without_each_people_fold(tmp_path, compose_cfg):
    """`ablation.crossfit: true`: per row and seed, one set per people fold k >= 1, sampled by a model
    that never saw fold k's people (its samples are no trial of theirs: unsmoothed, they are copies of
    the other people's), for each repeat of the battery its own rows of what it reads a side (the fold's
    trials up to `ablation.n`) in every class the fold has trials of; false: none."""
    from kinegen.stages.ablation import crossfitted
    from kinegen.stages.common import scored_sets

    cfg = compose_cfg(*subsets(tmp_path)["reach_size"], *SMALL, "stage=ablation", "ablation=fpca", "ablation.n=30",
                      "evaluation.people_folds=3")
    with open_dict(cfg):
        cfg.ablation.rows = OmegaConf.create({"copies": {"model": "fpca", "settings": {
            "smoothing": 0.0, "neighbours": 3, "detail_signs": False, "sources": "spread"}}})
    parts, _, _ = scored_sets(cfg)
    nodes = {"copies": OmegaConf.merge(cfg.ablation.models.fpca.model, cfg.ablation.rows.copies.settings)}
    assert crossfitted(cfg, parts, nodes, [0, 1]) == (None, None)
    with open_dict(cfg):
        cfg.ablation.crossfit = True
    crossfit, people = crossfitted(cfg, parts, nodes, [0, 1])
    assert set(crossfit) == {"copies · seed 0", "copies · seed 1"} and len(people) == 3
    subjects, classes = parts.dataset.meta["subject"].astype(str), parts.dataset.meta["class_name"].astype(str)
    for k in (1, 2):
        held = np.isin(subjects, people[k])
        own = {c: [p for p, yes in zip(parts.dataset.profiles, held & (classes == c)) if yes] for c in set(classes)}
        for c, drawn in crossfit["copies · seed 0"][k].items():
            reads = int(cfg.evaluation.battery.repeats)  # synthetic_draws: disjoint, each repeat its own rows
            assert reads > 1 and own[c] and len(drawn) >= reads * min(len(own[c]), 30)
            for p in drawn:
                assert not any(len(p) == len(q) and np.allclose(p, q) for q in own[c])


def test_ablation_rows_are_read_on_shared_draw_streams_without_changing_the_config(compose_cfg):
    from kinegen.stages.ablation import paired

    cfg = compose_cfg("stage=ablation")
    battery = paired(cfg.evaluation.battery)
    assert battery.streams == "shared" and cfg.evaluation.battery.streams == "generator"
    assert battery.grid == cfg.evaluation.two_sample.grid  # interpolations still resolve


def test_an_ablation_row_naming_an_unknown_model_is_a_located_error(tmp_path, stage_error):
    line = stage_error(*subsets(tmp_path)["reach_size"], *SMALL, "stage=ablation",
                       "+ablation.rows.bad={model: nosuch}")
    assert "ablation.rows.bad.model" in line and "nosuch" in line


def test_a_held_out_level_is_judged_beside_the_nearest_seen_levels(tmp_path, compose_cfg):
    entry = _stage(compose_cfg(*subsets(tmp_path)["reach_size"], *SMALL, *FLOW, "stage=generalise", "generalise.levels=[M]",
                               "generalise.n=30"))
    assert entry["property"] == "size" and list(entry["levels"]) == ["reach_size without size M (flow)"]
    level = entry["levels"]["reach_size without size M (flow)"]
    assert set(level["battery"]["generators"]) == {"flow", "nearest seen level, real (L, S)"}
    assert list(level["battery"]["sizes"]) == ["M"]  # judged on the held-out level only
    assert "without size M" in (tmp_path / "outputs/generalise/report.md").read_text()


@pytest.mark.parametrize("overrides, words", [
    (["generator=promp"], "conditioned on property values"),
    ([*FLOW, "generalise.property=colour"], "generalise.property"),
])
def test_generalise_refuses_what_cannot_hold_out_a_level(tmp_path, stage_error, overrides, words):
    line = stage_error(*subsets(tmp_path)["reach_size"], *SMALL, "stage=generalise", *overrides)
    assert words in line


def test_the_seed_spread_counts_the_seeds_flagged_as_copies_and_as_nearer():
    """Against the training people the spread line also says in how many seeds the copying ratio
    flagged the row, in how many a classifier read it below its floor (battery.nearer), and in how
    many it is within: neither told apart nor flagged."""
    from kinegen.evaluation.ablation import seed_spread

    def gen(excess: float, apart: list, copies: list, nearer: list) -> dict:
        return {"verdicts": {m: {"worst_excess": excess, "told_apart": apart} for m in ("fitted", "new_people")},
                "copies": copies, "nearer": nearer}

    b = {"generators": {"r · seed 0": gen(1.0, [], [], ["native (c)"]), "r · seed 1": gen(3.0, ["shape (c)"], ["c"], []),
                        "r · seed 2": gen(2.0, [], [], ["shape (c)", "dtw (c)"]), "r · seed 3": gen(2.0, [], [], [])}}
    keys = list(b["generators"])
    assert seed_spread(b, keys, "fitted") == ("+2.0 ± 0.8 [+1.0, +3.0] sd · told apart in 1 of 4 · copies in 1, "
                                              "nearer in 2 · within in 1")
    assert seed_spread(b, keys, "new_people") == "+2.0 ± 0.8 [+1.0, +3.0] sd · told apart in 1 of 4"


def test_the_forest_table_reads_each_row_over_its_seeds_beside_the_floor():
    """`forest_table`: a row's cell is the mean over its seeds of their draw means, with [min, max];
    the floor's cell its own mean [min, max]; no forests, no table."""
    from kinegen.evaluation.ablation import forest_table

    floor = {"mean": 0.5, "min": 0.45, "max": 0.55}
    space = {"n": 40, "floor": floor, "a · seed 0": {"mean": 0.40}, "a · seed 1": {"mean": 0.44}}
    d = {"seeds": [0, 1], "rows": {"a": {}}, "forests": {"W1": {"shape": space, "dct": space}}}
    title, cols, rows = forest_table("toy", d)
    assert cols == ["setting", "shape W1", "dct W1"] and "40 a side" in title
    assert rows[0][1] == "0.500 [0.450, 0.550]" and rows[1] == ["a", "0.420 [0.400, 0.440]", "0.420 [0.400, 0.440]"]
    assert forest_table("toy", {"rows": {"a": {}}}) is None


def test_a_bad_forest_draws_is_a_located_error(compose_cfg):
    from kinegen.errors import KinegenError
    from kinegen.stages.ablation import forest_draws

    cfg = compose_cfg("stage=ablation")
    assert forest_draws(cfg) == 0
    for bad in (-1, True, "5"):
        with open_dict(cfg):
            cfg.ablation.forest_draws = bad
        with pytest.raises(KinegenError, match="ablation.forest_draws"):
            forest_draws(cfg)
