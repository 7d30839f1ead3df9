"""Reading CSV/XLSX tables with errors that name the file, line and column at fault.

Tolerant of how lab exports come: a UTF-8 byte-order mark, ';' or tab separators, comma decimals
(with those separators), stray whitespace around names and values, column names in any case.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from kinegen.errors import located

SEPARATORS = (";", "\t", ",")


def sniff_separator(path: Path) -> str:
    """The separator of a text table: ';' or tab where its first line holds them, else ','."""
    with open(path, encoding="utf-8-sig", errors="replace") as f:
        first = f.readline()
    counts = {sep: first.count(sep) for sep in SEPARATORS}
    best = max(SEPARATORS, key=lambda sep: counts[sep])
    return best if counts[best] else ","


def read_table(path: Path, header: bool = True) -> pd.DataFrame:
    """Read a CSV or XLSX file; missing, empty or unreadable files raise a located KinegenError."""
    path = Path(path)
    if not path.is_file():
        raise located("file not found", path, reason="missing file")
    try:
        if path.suffix.lower() in (".xlsx", ".xlsm", ".xls"):
            table = pd.read_excel(path, header=0 if header else None)
        else:
            table = pd.read_csv(path, header=0 if header else None, sep=sniff_separator(path),
                                skipinitialspace=True, encoding="utf-8-sig")
    except pd.errors.EmptyDataError:
        raise located("empty file", path, reason="too few samples") from None
    except (OSError, ValueError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise located(f"cannot read ({type(exc).__name__}: {str(exc).splitlines()[0]})", path,
                      reason="unreadable file") from exc
    if header:
        table.columns = [str(c).strip() for c in table.columns]
    return table


def find_column(table: pd.DataFrame, column):
    """The table's name for `column`: exact, else the one equal to it ignoring case; None if absent."""
    if column in table.columns:
        return column
    if isinstance(column, str):
        matches = [c for c in table.columns if isinstance(c, str) and c.lower() == column.lower()]
        if len(matches) == 1:
            return matches[0]
    return None


def require_columns(table: pd.DataFrame, columns: list, path: Path) -> None:
    """Fail on the first required column the table lacks (saying so if the file has no header row)."""
    for col in columns:
        if find_column(table, col) is None:
            names = [str(c) for c in table.columns]
            if names and all(_is_number(c) for c in names):
                raise located("no header row (the first line holds numbers): set data.reader.header=false "
                              "and columns as 0-based indices, or add the header", path, field=str(col),
                              reason="layout")
            raise located(f"missing column (the file has: {', '.join(names) or 'none'})", path, field=str(col),
                          reason="layout")


def _is_number(text: str) -> bool:
    try:
        float(str(text).strip().replace(",", "."))
        return True
    except ValueError:
        return False


def line_of(index: int, header: bool = True) -> int:
    """1-based line number in the file of the 0-based data row `index`."""
    return index + (2 if header else 1)


def numeric_column(table: pd.DataFrame, column, path: Path, header: bool = True) -> np.ndarray:
    """A column as float64; empty cells become NaN, text that is not a number is an error.

    Values are stripped of whitespace, and a comma decimal ("1,25") reads as 1.25.
    """
    raw = table[find_column(table, column)]
    if pd.api.types.is_numeric_dtype(raw):
        return raw.to_numpy(dtype=np.float64)
    text = raw.astype(str).str.strip()
    values = pd.to_numeric(text.str.replace(",", ".", regex=False), errors="coerce")  # no number holds a comma
    empty = raw.isna() | (text == "") | text.str.lower().isin(("nan", "na", "null"))
    bad = values.isna() & ~empty
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise located(f"non-numeric value {raw.iloc[i]!r}", path, row=line_of(i, header), field=str(column),
                      reason="non-numeric value")
    return values.to_numpy(dtype=np.float64)
