"""Stage `sample`: profiles from any trained generator, for the property values a user asks for.

As a robot controller or a colleague would ask: "five careful transports of a heavy glass"
(`class=W2-C sample.n=5`), or, from a generator conditioned on properties, values between the
levels ("sample.values={weight: 1.4, careful: 1}"), optionally with a fixed duration
(`sample.duration_s=2.0`, where the generator takes one), and, from a generator that models the
person (fpca), as one training person (`sample.person=P03`), as a new person drawn from the
fitted distribution of persons (`sample.person=new`) or as the training people's population (the
default, `sample.person=population`). The generator is loaded through its contract
(kinegen.generators.base); a value it cannot take is one located error.

Writes outputs/samples/<profile>/<generator>/seed<k>/<name>/: profiles.csv (profile, t_s, speed),
profiles.npz (a ProfileSet, m/s) and request.json.
"""

from __future__ import annotations

import csv
import io
import json
import logging
from collections.abc import Mapping

import numpy as np
from omegaconf import DictConfig, OmegaConf

from kinegen.data.profiles import ProfileSet
from kinegen.data.split import load_parts
from kinegen.errors import located
from kinegen.files import atomic_write
from kinegen.generators.base import Condition
from kinegen.layout import Layout
from kinegen.stages.common import atomic_folder, ensure_writable

log = logging.getLogger(__name__)


def requested(cfg: DictConfig, scheme) -> Condition:
    """The condition asked for: `class=` or `sample.values`, and `sample.duration_s`."""
    sc = cfg.sample
    values = sc["values"]  # (sc.values is the mapping method)
    values = OmegaConf.to_container(values, resolve=True) if OmegaConf.is_config(values) else values
    wanted = cfg.get("class")
    if values is not None and wanted is not None:
        raise located("give either class= or sample.values, not both", field="sample.values")
    if values is None and wanted is None:
        if len(scheme.classes) != 1:
            raise located(f"say what to generate: class=<one of {', '.join(scheme.classes)}> or "
                          f"sample.values={{{', '.join(f'{p}: ...' for p in scheme.names)}}}", field="class")
        wanted = scheme.classes[0]
    if values is not None and not isinstance(values, Mapping):
        raise located(f"must be a mapping of property values, e.g. {{{', '.join(f'{p}: ...' for p in scheme.names)}}}, "
                      f"got {values!r}", field="sample.values")
    cond = Condition.of_class(scheme, str(wanted)) if values is None else Condition.of_values(scheme, values)
    duration = sc.get("duration_s")
    person = sc.get("person")
    person = None if person is None or str(person) == "population" else str(person)
    return Condition(cond.values, cond.class_name, None if duration is None else float(duration), person)


def sample_stage(cfg: DictConfig) -> dict:
    ensure_writable(cfg.paths.outputs)
    n = int(cfg.sample.n)
    if n < 1:
        raise located(f"must be at least 1, got {cfg.sample.n!r}", field="sample.n")
    parts = load_parts(cfg.data, cfg.evaluation)
    layout, generator = Layout.of(cfg), str(cfg.generator.name)
    cond = requested(cfg, parts.scheme)
    joint = layout.joint_dir(generator) / "fit.json"
    if joint.is_file():
        model = layout.load_joint(generator)
    elif cond.class_name is not None:
        model = layout.load_generator(generator, cond.class_name)
    else:
        raise located(f"{generator} has no model conditioned on properties under {layout.generators_dir()}; "
                      f"ask for a class (class=...) or train a generator that takes property values (e.g. flow)",
                      field="sample.values")
    profiles = model.sample(n, cond, np.random.default_rng(int(cfg.sample.seed)))
    name = str(cfg.sample.name or cond.class_name or "-".join(f"{k}{v}" for k, v in cond.values.items()) or "all")
    fs = parts.dataset.fs
    request = {"generator": generator, "n": n, "values": {k: (v.item() if hasattr(v, "item") else v)
                                                          for k, v in cond.values.items()},
               "class": cond.class_name, "duration_s": cond.duration_s, "person": cond.person or "population",
               "seed": int(cfg.sample.seed),
               "training_seed": int(cfg.seed), "fs": fs, "scheme": parts.scheme.name}
    final = layout.samples_dir(generator, name)
    with atomic_folder(final) as out:
        text = io.StringIO()
        writer = csv.writer(text)
        writer.writerow(["profile", "t_s", "speed_m_s"])
        for i, p in enumerate(profiles):
            writer.writerows([i, f"{k / fs:.4f}", f"{v:.6f}"] for k, v in enumerate(p))
        atomic_write(out / "profiles.csv", text.getvalue())
        ProfileSet(profiles, fs, {"index": np.arange(len(profiles))}, request).save(out / "profiles.npz")
        atomic_write(out / "request.json", json.dumps(request, indent=1))
    durations = [len(p) / fs for p in profiles]
    log.info("%d profiles of %s for %s (durations %.2f-%.2f s) -> %s", n, generator,
             cond.class_name or dict(cond.values), min(durations), max(durations), final)
    return request
