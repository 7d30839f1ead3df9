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


def parse_weight(value, path: Path, row: int, field: str) -> int:
    try:
        return _WEIGHTS[_key(value)]
    except KeyError:
        raise located(f"unknown weight label {value!r} (expected 1/2, W1/W2 or light/heavy)",
                      path, row=row, field=field) from None


def parse_careful(value, path: Path, row: int, field: str) -> bool:
    try:
        return _CAREFUL[_key(value)]
    except KeyError:
        raise located(f"unknown carefulness label {value!r} (expected 0/1, NC/C)",
                      path, row=row, field=field) from None


def parse_direction(value, path: Path, row: int, field: str) -> str:
    """Destination of the transport: 0 = shelf, 1 = scale (the public dataset's coding)."""
    if value is None or (isinstance(value, float) and value != value) or str(value).strip() == "":
        return ""
    try:
        return _DIRECTION[_key(value)]
    except KeyError:
        raise located(f"unknown direction label {value!r} (expected 0 = shelf, 1 = scale)",
                      path, row=row, field=field) from None
