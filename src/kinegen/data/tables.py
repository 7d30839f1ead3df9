"""Reading CSV/XLSX tables with errors that name the file, line and column at fault."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from kinegen.errors import located


def read_table(path: Path, header: bool = True) -> pd.DataFrame:
    """Read a CSV or XLSX file; missing or unreadable files raise a located KinegenError."""
    path = Path(path)
    if not path.is_file():
        raise located("file not found", path)
    try:
        if path.suffix.lower() in (".xlsx", ".xlsm", ".xls"):
            return pd.read_excel(path, header=0 if header else None)
        return pd.read_csv(path, header=0 if header else None, skipinitialspace=True)
    except (OSError, ValueError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise located(f"cannot read ({type(exc).__name__}: {str(exc).splitlines()[0]})", path) from exc


def require_columns(table: pd.DataFrame, columns: list, path: Path) -> None:
    """Fail on the first required column the table lacks."""
    for col in columns:
        if col not in table.columns:
            raise located("missing column", path, field=str(col))


def line_of(index: int, header: bool = True) -> int:
    """1-based line number in the file of the 0-based data row `index`."""
    return index + (2 if header else 1)


def numeric_column(table: pd.DataFrame, column, path: Path, header: bool = True) -> np.ndarray:
    """A column as float64; empty cells become NaN, text that is not a number is an error."""
    raw = table[column]
    values = pd.to_numeric(raw, errors="coerce")
    bad = values.isna() & raw.notna() & (raw.astype(str).str.strip() != "")
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise located(f"non-numeric value {raw.iloc[i]!r}", path, row=line_of(i, header), field=str(column))
    return values.to_numpy(dtype=np.float64)
