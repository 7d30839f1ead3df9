"""Checks made before Hydra starts, so the commonest mistakes get a one-line error.

Hydra would report an unwritable outputs folder as a traceback from creating its run folder.
(`class=` is checked against the property scheme once the config is composed: stages.dispatch.)
"""

from __future__ import annotations

import sys
from pathlib import Path

from kinegen.errors import KinegenError
from kinegen.stages.common import ensure_writable


def _values(args: list[str], key: str) -> list[str]:
    out = []
    for arg in args:
        k, _, v = arg.partition("=")
        if k.lstrip("+~") == key and v:
            v = v.strip()
            if v.startswith(("range(", "glob(", "choice(")):
                continue
            out.extend(x.strip() for x in v.strip("[]").split(","))
    return out


def precheck(args: list[str], conf_dir: Path, root: Path) -> None:
    try:
        outputs = _values(args, "paths.outputs")
        roots = _values(args, "paths.root")
        folder = Path(outputs[0]) if outputs else Path(roots[0] if roots else root) / "outputs"
        ensure_writable(folder)
    except KinegenError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
