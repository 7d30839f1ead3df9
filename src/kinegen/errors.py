"""One error type for problems a user can fix, so the entry point can print them as one line."""

from __future__ import annotations

from pathlib import Path


class KinegenError(Exception):
    """A bad input or setting; the message names the file, row or field at fault.

    `reason` is a short category (e.g. "missing file"), so that a reader dropping a trial for it
    can count drops by kind; None where nobody counts.
    """

    def __init__(self, message: str, reason: str | None = None) -> None:
        super().__init__(message)
        self.reason = reason


def located(message: str, file: str | Path | None = None, row: int | None = None,
            field: str | None = None, reason: str | None = None) -> KinegenError:
    """Build an error whose prefix says where the problem is (file:row [field])."""
    where = []
    if file is not None:
        where.append(str(file) + (f":{row}" if row is not None else ""))
    elif row is not None:
        where.append(f"row {row}")
    if field is not None:
        where.append(f"field '{field}'")
    prefix = " ".join(where)
    return KinegenError(f"{prefix}: {message}" if prefix else message, reason)
