"""Every option the docs show composes: the `python run.py ...` lines, the inline `key=value`
(alternatives `a|b` each) and the `key: value` settings of docs/ and the README. A documented
option missing from the config tree (`data.preprocessing.segment` was) fails here."""

from __future__ import annotations

import itertools
import re
import shlex
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import HydraException
from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
DOCS = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
GROUPS = {p.name for p in CONF.iterdir() if p.is_dir()} | {"stage", "class", "seed", "force", "threads"}
ROOTS = GROUPS | {"train", "generation", "sample", "evaluation", "benchmark", "crossfit", "generalise",
                  "paths", "hydra"}
CONTEXTS = ([], ["data=manifest"], ["data=lastrico"], ["data=handovers"], ["data=reach_size"])
INLINE = re.compile(r"`([a-z_]+(?:\.[a-z_0-9]+)+)=([^`\s]+)`")
SETTING = re.compile(r"`([a-z_]+(?:\.[a-z_0-9]+)+): [^`]+`")
PLACEHOLDER = "/tmp/kinegen-docs/manifest.csv"


def _documented_lines() -> list[tuple[str, list[str]]]:
    """(where, overrides) for each `python run.py` line of the docs: sweeps split, placeholders filled."""
    found = []
    for path in DOCS:
        for n, line in enumerate(path.read_text().splitlines(), 1):
            for match in re.finditer(r"python run\.py ([^`#\n]*)", line):
                text = match.group(1).replace("\\", " ")
                try:
                    tokens = shlex.split(text)
                except ValueError:
                    continue
                overrides = []
                for token in tokens:
                    if "=" not in token or token.startswith(("-", "hydra", "[")) or "<" in token:
                        continue
                    key, value = token.split("=", 1)
                    if key.split(".")[0].split("/")[0] not in ROOTS or (key in GROUPS and value == "..."):
                        continue
                    overrides.append((key, PLACEHOLDER if value in ("...", "") else value))
                if overrides:
                    found.append((f"{path.name}:{n}", overrides))
    return found


def _combinations(overrides: list[tuple[str, str]]) -> list[list[str]]:
    """The compositions that try every value of each sweep (`a,b`) once. The other values of a
    config group are its files (checked by test_every_swept_config_group_value_exists), so only
    sweeps of plain values need compositions of their own."""
    split = [(k, _values(k, v)) for k, v in overrides]
    plain = [len(vs) for k, vs in split if k not in GROUPS]
    width = max(plain, default=1)
    return [[f"{k}={vs[min(i, len(vs) - 1)] if k not in GROUPS or i == 0 else vs[0]}" for k, vs in split]
            for i in range(width)]


def _values(key: str, value: str) -> list[str]:
    if value.startswith("{") or value.startswith("["):
        return [value]
    return value.split(",")


@pytest.fixture(scope="module", autouse=True)
def _hydra():
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):  # once: composing is then fast
        yield


def _compose(overrides: list[str]):
    return compose(config_name="config", overrides=overrides)


def _contexts(key: str) -> tuple[list[str], ...]:
    """The data configs to try a key in: the preprocessing chain is shared, so its documented
    options must be in its default config (conf/data/preprocessing/default.yaml) itself."""
    return (["data=manifest"],) if key.startswith("data.preprocessing.") else CONTEXTS


def _has(cfg, key: str) -> bool:
    return OmegaConf.select(cfg, key, default="__absent__", throw_on_missing=False) != "__absent__"


def _inline_options() -> list[tuple[str, str, str | None]]:
    """(where, key, value or None) for inline `key=value` and `key: value` options."""
    found = []
    for path in DOCS:
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if "python run.py" in line:
                continue
            for key, value in INLINE.findall(line):
                if key.split(".")[0] in ROOTS and "..." not in value and "<" not in value:
                    found += [(f"{path.name}:{n}", key, v) for v in value.split("|")]
            for key in SETTING.findall(line):
                if key.split(".")[0] in ROOTS:
                    found.append((f"{path.name}:{n}", key, None))
    return found


LINES = _documented_lines()
INLINE_OPTIONS = _inline_options()


def test_the_docs_show_options_at_all():
    # the parsers find what they look for (a change in the docs' style must not make this vacuous)
    assert len(LINES) >= 30 and len(INLINE_OPTIONS) >= 20
    assert {"data.preprocessing.hold_tail", "data.reader.units"} <= {k for _, k, _ in INLINE_OPTIONS}


@pytest.mark.parametrize("where,overrides", LINES, ids=[w for w, _ in LINES])
def test_every_documented_command_line_composes(where, overrides):
    for combo in _combinations(overrides):
        try:
            _compose(combo)
        except HydraException as exc:
            pytest.fail(f"{where}: {' '.join(combo)} does not compose: {exc}")


def test_every_swept_config_group_value_exists():
    for where, overrides in LINES:
        for key, value in overrides:
            folder = CONF / key
            if folder.is_dir():
                for v in _values(key, value):
                    assert (folder / f"{v}.yaml").is_file(), f"{where}: {key}={v}: no {folder / v}.yaml"


@pytest.mark.parametrize("where,key,value", INLINE_OPTIONS, ids=[f"{w}:{k}" for w, k, _ in INLINE_OPTIONS])
def test_every_documented_option_is_in_the_config_tree(where, key, value):
    errors = []
    for context in _contexts(key):
        try:
            cfg = _compose(context + ([f"{key}={value}"] if value is not None else []))
        except HydraException as exc:
            errors.append(f"{' '.join(context) or 'defaults'}: {exc}")
            continue
        if _has(cfg, key):
            return
        errors.append(f"{' '.join(context) or 'defaults'}: no key {key}")
    pytest.fail(f"{where}: `{key}{'=' + value if value is not None else ''}` composes in no data config: {errors[:2]}")


def test_the_segment_option_of_the_docs_composes_on_its_own():
    # the case: Hydra's "Key 'segment' is not in struct"
    cfg = _compose(["stage=prepare", "data=manifest", f"data.manifest={PLACEHOLDER}", "data.preprocessing.segment=whole"])
    assert cfg.data.preprocessing.segment == "whole"


def test_every_preprocessing_setting_is_in_its_config_with_the_code_default():
    # one definition: the chain's dataclass fields and conf/data/preprocessing/default.yaml agree on names
    import dataclasses

    from kinegen.data.preprocessing import Preprocessing

    node = OmegaConf.load(CONF / "data" / "preprocessing" / "default.yaml")
    fields = {f.name for f in dataclasses.fields(Preprocessing)}
    assert fields == set(node) - {"_target_"}
