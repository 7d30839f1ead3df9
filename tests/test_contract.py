"""The generator contract over every `conf/generator/*.yaml` and every shipped scheme it supports:
fit on small data, sample, save, load, and sample again the same profiles; refusals located.
Also: every option of every config group composes, and the shipped schemes generate their tasks."""

from __future__ import annotations

import numpy as np
import pytest
from hydra.utils import get_class, instantiate

from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.generators.base import Condition, Generator, build_generator
from kinegen.generators.minjerk import minimum_jerk_profile
from kinegen.scheme import Scheme
from tests.conftest import CONF, STUDY, shipped_scheme

FS = 22.0
GENERATORS = sorted(p.stem for p in (CONF / "generator").glob("*.yaml"))
SCHEMES = ["garello2021", "fill3", "size3", "none", "grams", "fill3_grams"]
SHAPE_SMALL = ["generator.model.steps=5", "generator.model.channels=8", "generator.model.embed_dim=16"]
SMALL = {"flow": SHAPE_SMALL, "diffusion": [*SHAPE_SMALL, "generator.model.lengths=own"],
         "promp": ["generator.model.n_basis=4"]}


def labelled(scheme: Scheme, per_class: int = 16, seed: int = 0) -> ProfileSet:
    """Minimum-jerk bells whose duration grows with every property's rank: a set of every class."""
    rng = np.random.default_rng(seed)
    if not scheme.is_bound:  # continuous properties: two weights found "in the data"
        scheme = scheme.bind({p.name: [300.0, 900.0] for p in scheme.properties if not p.bound})
    profiles, meta = [], {"class_name": [], "subject": [], **{p: [] for p in scheme.names}}
    for name in scheme.classes:
        levels = scheme.levels_of(name)
        slow = 1 + sum(scheme.prop(p).scaled(v) for p, v in levels.items())
        for k in range(per_class):
            d = rng.normal(1.2 * slow, 0.1)
            profiles.append(minimum_jerk_profile(int(round(d * FS)), 0.5, 0.45, FS))
            meta["class_name"].append(name)
            meta["subject"].append(f"S{k % 4}")
            for p, v in levels.items():
                meta[p].append(v)
    return ProfileSet(profiles, FS, {k: np.array(v) for k, v in meta.items()}, {"scheme": scheme.to_dict()})


def build(compose_cfg, generator: str) -> Generator:
    cfg = compose_cfg(f"generator={generator}", "profile=smoke", *SMALL.get(generator, []))
    return instantiate(cfg.generator.model)


@pytest.mark.parametrize("scheme_name", SCHEMES)
@pytest.mark.parametrize("generator", GENERATORS)
def test_every_generator_fits_samples_saves_and_loads_on_every_scheme(compose_cfg, tmp_path, generator, scheme_name):
    data = labelled(shipped_scheme(scheme_name))
    scheme = Scheme.from_config(data.info["scheme"])
    model = build(compose_cfg, generator)
    assert isinstance(model, Generator)
    name = scheme.classes[-1]
    fit_on = data if model.scope == "joint" else data.of_class(name)
    model.fit(fit_on, scheme, seed=0)
    cond = Condition.of_class(scheme, name)
    first = model.sample(6, cond, np.random.default_rng(1))
    assert len(first) == 6 and all(p.ndim == 1 and np.all(np.isfinite(p)) and np.all(p >= 0) for p in first)
    assert any(len(p) >= 2 for p in first)
    model.save(tmp_path)
    again = get_class(f"{type(model).__module__}.{type(model).__name__}").load(tmp_path)
    assert (again.scope, again.conditions) == (model.scope, model.conditions)
    second = again.sample(6, cond, np.random.default_rng(1))
    if generator.startswith("timegan"):  # noise from torch's global generator: the same lengths, not values
        assert [len(p) > 0 for p in second] and len(second) == 6
    else:
        assert all(np.allclose(a, b) for a, b in zip(first, second))
    if model.scope == "class" and len(scheme.classes) > 1:  # a per-class model refuses another class
        with pytest.raises(KinegenError, match="field 'condition'.*fitted on class"):
            again.sample(2, Condition.of_class(scheme, scheme.classes[0]), np.random.default_rng(0))


PERSON_AWARE = {"fpca": [], "flow": [*SHAPE_SMALL, "generator.model.persons=embedding"],
                "diffusion": [*SHAPE_SMALL, "generator.model.persons=embedding"]}


@pytest.mark.parametrize("generator", sorted(PERSON_AWARE))
def test_a_person_aware_generator_samples_every_person_way_and_keeps_them_through_save_and_load(
        compose_cfg, tmp_path, generator):
    """population (None), a training person's id and "new" all sample; save/load draws the same
    profiles each way; an unknown person and a person asked of the properties-only setting are
    located errors naming sample.person."""
    scheme = Scheme.from_config(labelled(shipped_scheme("garello2021")).info["scheme"])
    data = labelled(scheme)
    cfg = compose_cfg(f"generator={generator}", "profile=smoke", *PERSON_AWARE[generator])
    model = instantiate(cfg.generator.model)
    name = scheme.classes[-1]
    model.fit(data if model.scope == "joint" else data.of_class(name), scheme, seed=0)
    assert model.takes_person
    conds = {w: Condition(scheme.levels_of(name), name, person=w) for w in (None, "S2", "new")}
    first = {w: model.sample(5, c, np.random.default_rng(3)) for w, c in conds.items()}
    model.save(tmp_path)
    again = type(model).load(tmp_path)
    for w, c in conds.items():
        assert all(np.all(np.isfinite(p)) and np.all(p >= 0) for p in first[w])
        assert all(np.allclose(a, b) for a, b in zip(first[w], again.sample(5, c, np.random.default_rng(3)))), w
    with pytest.raises(KinegenError, match="sample.person.*S0"):
        again.sample(2, Condition(scheme.levels_of(name), name, person="S9"), np.random.default_rng(0))
    if generator != "fpca":  # the same family without persons refuses one
        plain = instantiate(compose_cfg(f"generator={generator}", "profile=smoke", *SHAPE_SMALL,
                                        "generator.model.persons=none").generator.model)
        plain.fit(data, scheme, seed=0)
        with pytest.raises(KinegenError, match="sample.person.*persons=embedding"):
            plain.sample(2, conds["new"], np.random.default_rng(0))


def test_a_generator_conditioned_on_properties_takes_values_between_levels_and_refuses_outside(compose_cfg):
    scheme = shipped_scheme("grams").bind({"weight_g": [300.0, 900.0]})
    data = labelled(scheme)
    flow = build(compose_cfg, "flow").fit(data, scheme)
    assert len(flow.sample(3, Condition.of_values(scheme, {"weight_g": 612.5}), np.random.default_rng(0))) == 3
    with pytest.raises(KinegenError, match="field 'condition.weight_g'.*outside"):
        Condition.of_values(scheme, {"weight_g": 5000})
    with pytest.raises(KinegenError, match="field 'condition.fill'.*no property"):
        Condition.of_values(scheme, {"weight_g": 500, "fill": 1})
    promp = build(compose_cfg, "promp").fit(data.of_class("900g"), scheme)
    with pytest.raises(KinegenError, match="whole classes only"):
        promp.sample(3, Condition.of_values(scheme, {"weight_g": 612.5}), np.random.default_rng(0))


def test_the_study_scheme_generates_the_papers_six_tasks_in_its_order():
    assert STUDY.classes == ("W1-NC", "W2-NC", "W1-C", "W2-C")
    assert [t.name for t in STUDY.tasks] == [
        "all, heavy/light", "all, careful/not careful", "heavy, careful/not careful", "light, careful/not careful",
        "careful, heavy/light", "not careful, heavy/light", "4 classes"]
    labels = STUDY.task_labels(STUDY.task("careful, heavy/light"),
                               {"weight": np.array([1, 2, 2]), "careful": np.array([True, True, False])},
                               np.array(["W1-C", "W2-C", "W2-NC"]))
    assert labels.tolist() == [0, 1, -1]


def test_other_schemes_generate_their_tasks():
    fill = shipped_scheme("fill3")
    assert fill.classes == ("empty", "half", "full") and [t.name for t in fill.tasks] == ["3 classes"]
    none = shipped_scheme("none")
    assert none.classes == ("all",) and none.tasks == [] and none.class_task is None
    grams = shipped_scheme("fill3_grams").bind({"weight_g": [167.0, 667.0]})
    names = [t.name for t in grams.tasks]
    assert names[:2] == ["all, full/half full/empty", "all, 667g/167g"] and names[-1] == "6 classes"
    assert "empty, 667g/167g" in names and "167g, full/half full/empty" in names
    assert grams.levels_of("half-667g") == {"fill": 1, "weight_g": 667.0}


def test_labels_are_read_through_the_scheme_with_located_refusals():
    weight = STUDY.prop("weight")
    assert [weight.parse(x) for x in ("W2", "heavy", "667", 1, "1.0")] == [2, 2, 2, 1, 1]
    with pytest.raises(KinegenError, match="unknown weight label 'W3'.*data.properties.weight.map"):
        weight.parse("W3")
    grams = shipped_scheme("grams").prop("weight_g")
    assert grams.parse("167 g") == 167.0 and grams.parse("1,5e2") == 150.0
    with pytest.raises(KinegenError, match="outside the scheme's range"):
        grams.parse("3000 g")
    with pytest.raises(KinegenError, match="not a number in g"):
        grams.parse("167 kg")


@pytest.mark.parametrize("group", sorted(p.name for p in CONF.iterdir() if p.is_dir() and p.name != "hydra"))
def test_every_option_of_every_config_group_composes(compose_cfg, group):
    options = sorted(p.stem for p in (CONF / group).glob("*.yaml"))
    assert options, group
    for option in options:
        extra = {"data": {"lastrico": ["data.root=x"], "manifest": ["data.manifest=x"]}}.get(group, {}).get(option, [])
        cfg = compose_cfg(f"{group}={option}", *extra)
        assert cfg is not None
        from omegaconf import OmegaConf

        OmegaConf.to_container(cfg, resolve=True)  # every interpolation resolves


def test_levels_from_the_data_are_bound_in_sorted_order_and_stored_with_the_dataset():
    scheme = Scheme.from_config({"name": "lab", "class_name": "{cup}",
                                 "properties": [{"name": "cup", "levels": "from_data"}]})
    assert not scheme.is_bound and scheme.prop("cup").parse("  Blue ") == "Blue"
    bound = scheme.bind({"cup": ["red", "blue", "red", "green"]})
    assert bound.classes == ("blue", "green", "red") and [t.name for t in bound.tasks] == ["3 classes"]
    assert Scheme.from_config(bound.to_dict()) == bound  # what the processed set stores reads back the same
    with pytest.raises(KinegenError, match="not a property of the scheme"):
        Scheme.from_config({"name": "x", "class_name": "{size}", "properties": [{"name": "cup", "levels": [1, 2]}]})


@pytest.mark.parametrize("generator", ["flow"])  # the diffusion model shares the code (ShapeGenerator)
def test_sampler_settings_chosen_on_an_inner_split_are_saved_with_the_model(compose_cfg, tmp_path, generator):
    scheme = Scheme.from_config(labelled(shipped_scheme("garello2021")).info["scheme"])
    data = labelled(scheme, per_class=20)
    cfg = compose_cfg(f"generator={generator}", "profile=smoke", *SHAPE_SMALL, "generator.model.sample_steps=auto",
                      "generator.model.guidance=auto")
    model = instantiate(cfg.generator.model).fit(data, scheme, seed=0)
    grid = cfg.generator.model.choices
    assert model.chosen.startswith("chosen on an inner split")
    assert model.sampler.sample_steps in grid.sample_steps and model.sampler.guidance in grid.guidance
    assert len(model.sampler.scores) == len(grid.sample_steps) * len(grid.guidance)
    cond = Condition.of_class(scheme, scheme.classes[0])
    first = model.sample(4, cond, np.random.default_rng(0))
    model.save(tmp_path)
    again = type(model).load(tmp_path)
    assert vars(again.sampler) == vars(model.sampler)
    assert all(np.allclose(a, b) for a, b in zip(first, again.sample(4, cond, np.random.default_rng(0))))
    with pytest.raises(KinegenError, match="generator.model.sample_steps"):
        build_generator(compose_cfg(f"generator={generator}", "generator.model.sample_steps=fast").generator.model)
