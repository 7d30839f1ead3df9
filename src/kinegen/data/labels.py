"""Trial labels as written in trial sheets and manifests, mapped onto weight 1/2 and careful."""

from __future__ import annotations

from pathlib import Path

from kinegen.errors import located

_WEIGHTS = {"1": 1, "2": 2, "w1": 1, "w2": 2, "light": 1, "heavy": 2, "167": 1, "667": 2}
_CAREFUL = {"0": False, "1": True, "nc": False, "c": True, "false": False, "true": True,
            "not careful": False, "careful": True, "no": False, "yes": True}
_DIRECTION = {"0": "to_shelf", "1": "to_scale", "shelf": "to_shelf", "scale": "to_scale",
              "to_shelf": "to_shelf", "to_scale": "to_scale"}


def _key(value) -> str:
    text = str(value).strip().lower()
    return text[:-2] if text.endswith(".0") else text


def _lookup(table: dict, extra: dict | None, value, what: str, expected: str, path: Path, row: int, field: str,
            shown: str | None = None):
    """The level of a label: the user's map (data.properties.<name>.map) first, then the built-in spellings."""
    mine = {_key(k): v for k, v in (extra or {}).items()}
    key = _key(value)
    if key in mine:
        return mine[key]
    if key in table:
        return table[key]
    listed = f"; data.properties.{what}.map has: {', '.join(map(str, extra))}" if extra else ""
    raise located(f"unknown {shown or what} label {value!r} (expected {expected}{listed}; map other spellings with "
                  f"data.properties.{what}.map)", path, row=row, field=field)


def parse_weight(value, path: Path, row: int, field: str, extra: dict | None = None) -> int:
    level = _lookup(_WEIGHTS, extra, value, "weight", "1/2, W1/W2 or light/heavy", path, row, field)
    if level not in (1, 2):
        raise located(f"data.properties.weight.map maps {value!r} to {level!r}; weight levels are 1 and 2",
                      field="data.properties.weight.map")
    return int(level)


def parse_careful(value, path: Path, row: int, field: str, extra: dict | None = None) -> bool:
    level = _lookup(_CAREFUL, extra, value, "careful", "0/1, NC/C", path, row, field, "carefulness")
    if level not in (0, 1, True, False):
        raise located(f"data.properties.careful.map maps {value!r} to {level!r}; careful levels are 0 and 1",
                      field="data.properties.careful.map")
    return bool(level)


def parse_direction(value, path: Path, row: int, field: str) -> str:
    """Destination of the transport: 0 = shelf, 1 = scale (the public dataset's coding)."""
    if value is None or (isinstance(value, float) and value != value) or str(value).strip() == "":
        return ""
    try:
        return _DIRECTION[_key(value)]
    except KeyError:
        raise located(f"unknown direction label {value!r} (expected 0 = shelf, 1 = scale)",
                      path, row=row, field=field) from None
