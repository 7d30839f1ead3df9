"""The Python API a controller uses: kinegen.load(folder).sample(n, **values)."""

import numpy as np
import pytest

import kinegen
from kinegen.errors import KinegenError
from kinegen.stages.dispatch import run_stage
from tests.conftest import write_manifest_dataset

SMALL = ["profile=smoke", "data=manifest", "data.min_trials=2", "trainer.accelerator=cpu", "evaluation.holdout=none",
         "logger=none"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A flow (one joint model) and a per-class generator (minjerk) trained by the real train stage."""
    from hydra import compose, initialize_config_dir

    from tests.conftest import CONF

    root = tmp_path_factory.mktemp("api")
    manifest = write_manifest_dataset(root / "rec")
    for generator in ("flow", "minjerk"):
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            cfg = compose(config_name="config", overrides=[f"paths.root={root}", *SMALL, f"data.manifest={manifest}",
                                                           f"generator={generator}"])
        run_stage(cfg)
    return root / "outputs" / "train" / "smoke"


def test_a_loaded_flow_samples_profiles_for_values_between_the_levels(trained):
    model = kinegen.load(trained / "flow")
    assert model.classes == ["W1-NC", "W2-NC", "W1-C", "W2-C"] and model.fs == 22.0
    out = model.sample(20, weight=1.4, careful=True, seed=3)
    assert len(out) == 20 and out.fs == 22.0 and out.speed_unit == "m/s"
    assert all(len(p) >= 2 and np.all(np.isfinite(p)) for p in out.profiles)
    assert out.info["values"] == {"weight": 1.4, "careful": 1}
    again = model.sample(20, weight=1.4, careful=True, seed=3)
    assert all(np.array_equal(a, b) for a, b in zip(out.profiles, again.profiles))  # a seed draws the same
    other = model.sample(20, weight=1.4, careful=True, seed=4)
    assert not all(np.array_equal(a, b) for a, b in zip(out.profiles, other.profiles))
    assert model.sample(3, "W2-C").info["class"] == "W2-C"


def test_a_per_class_generator_answers_for_its_classes_and_refuses_values_between_them(trained):
    model = kinegen.load(trained / "minjerk")
    assert set(model.per_class) == {"W1-NC", "W2-NC", "W1-C", "W2-C"}
    assert len(model.sample(4, weight=2, careful=1)) == 4  # exactly a class's levels: that class
    with pytest.raises(KinegenError, match="one model per class"):
        model.sample(4, weight=1.5, careful=1)
    one = kinegen.load(trained / "minjerk" / "W1-C" / "seed0")  # one class's own folder
    assert list(one.per_class) == ["W1-C"] and len(one.sample(2)) == 2


def test_bad_requests_name_what_to_change(trained):
    model = kinegen.load(trained / "flow")
    with pytest.raises(KinegenError, match="no property 'colour'"):
        model.sample(2, weight=1, careful=0, colour=1)
    with pytest.raises(KinegenError, match="say what to generate"):
        model.sample(2)
    with pytest.raises(KinegenError, match="field 'n'"):
        model.sample(0, "W1-C")
    with pytest.raises(KinegenError, match="no such folder"):
        kinegen.load(trained / "nothing")
    with pytest.raises(KinegenError, match="no trained model of seed 7"):
        kinegen.load(trained / "flow", seed=7)
