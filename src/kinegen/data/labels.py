"""Trial labels as written in trial sheets and manifests, read through the property scheme.

The spellings of each level are the scheme's (`conf/scheme/*.yaml`); `data.properties.<name>.map`
adds a user's own on top. Every unknown label is one located error naming the file, line and column.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from kinegen.errors import KinegenError, located
from kinegen.scheme import BAD_MAP, Scheme, spelling_key

_DIRECTION = {"0": "to_shelf", "1": "to_scale", "shelf": "to_shelf", "scale": "to_scale",
              "to_shelf": "to_shelf", "to_scale": "to_scale"}


def user_maps(properties: Mapping | None) -> dict[str, dict]:
    """{property: {spelling: level}} from data.properties (each entry {map: {...}})."""
    out = {}
    for name, entry in (properties or {}).items():
        mapping = entry.get("map") if isinstance(entry, Mapping) else None
        out[str(name)] = dict(mapping or {})
    return out


def check_maps(scheme: Scheme, maps: Mapping[str, dict]) -> None:
    """A data.properties entry for a property the scheme does not have is a typo: say so."""
    for name in maps:
        if name not in scheme.names:
            raise located(f"the scheme {scheme.name} has no property {name!r} "
                          f"(properties: {', '.join(scheme.names) or 'none'})", field=f"data.properties.{name}")


def parse_levels(scheme: Scheme, row: Mapping, columns: Mapping[str, str], maps: Mapping[str, dict],
                 path: Path, line: int) -> dict[str, Any]:
    """The level of every property of one trial row: {property: value}."""
    levels = {}
    for prop in scheme.properties:
        column = columns[prop.name]
        try:
            levels[prop.name] = prop.parse(row[column], maps.get(prop.name))
        except KinegenError as exc:
            if exc.reason == BAD_MAP:  # already located at the setting
                raise
            raise located(str(exc), path, row=line, field=column) from None
    return levels


def property_columns(scheme: Scheme, overrides: Mapping | None = None) -> dict[str, str]:
    """The table column of each property: the scheme's, or the reader's override (columns: {name: column})."""
    overrides = dict(overrides or {})
    for name in overrides:
        if name not in scheme.names:
            raise located(f"the scheme {scheme.name} has no property {name!r}", field=f"data.reader.columns.{name}")
    return {p.name: str(overrides.get(p.name, p.source_column)) for p in scheme.properties}


def parse_direction(value, path: Path, row: int, field: str) -> str:
    """Destination of the transport: 0 = shelf, 1 = scale (the public dataset's coding)."""
    if value is None or (isinstance(value, float) and value != value) or str(value).strip() == "":
        return ""
    try:
        return _DIRECTION[spelling_key(value)]
    except KeyError:
        raise located(f"unknown direction label {value!r} (expected 0 = shelf, 1 = scale)",
                      path, row=row, field=field) from None
