"""One error type for problems a user can fix, so the entry point can print them as one line."""

from __future__ import annotations

from pathlib import Path


class KinegenError(Exception):
    """A bad input or setting; the message names the file, row or field at fault."""


def located(message: str, file: str | Path | None = None, row: int | None = None,
            field: str | None = None, reason: str | None = None) -> KinegenError:
    """Build an error whose prefix says where the problem is (file:row [field]).

    `reason` is a short category (e.g. "missing file"), kept on the error as `.reason` so that a
    reader dropping the trial can count it.
    """
    where = []
    if file is not None:
        where.append(str(file) + (f":{row}" if row is not None else ""))
    elif row is not None:
        where.append(f"row {row}")
    if field is not None:
        where.append(f"field '{field}'")
    prefix = " ".join(where)
    error = KinegenError(f"{prefix}: {message}" if prefix else message)
    error.reason = reason
    return error
