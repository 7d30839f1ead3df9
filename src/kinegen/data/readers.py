"""Readers of real recordings: the group's public layout and a generic manifest of CSV trials.

Each reader yields Trial objects in metres (or m/s), or in image pixels where no scale is known, and
seconds, with every property of the scheme
(kinegen.scheme) read from its column into `Trial.levels`. Problems of the list of trials
(the manifest or trial sheet: missing columns, unknown labels) raise a located KinegenError; problems
of one trial's file (missing, empty, unreadable, another layout, non-numeric cells, frame-index time
with no rate) yield a `Rejected` item instead, which `data.on_bad_trial` turns into an error or a
counted drop. Data-quality problems are left to preprocessing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from kinegen.data.labels import check_maps, parse_direction, parse_levels, property_columns, user_maps
from kinegen.data.tables import line_of, numeric_column, read_table, require_columns
from kinegen.data.trial import Rejected, Trial, TrialRejected
from kinegen.errors import KinegenError, located
from kinegen.scheme import Scheme

LENGTH_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
IMAGE_UNITS = ("px",)  # lengths with no known size: speeds stay in px/s unless data.reader.scale_m is set
TIME_UNITS = {"s": 1.0, "ms": 0.001, "us": 1e-6, "frames": None}


def as_rejected(exc: KinegenError) -> TrialRejected:
    """A file-level error of one trial as a rejection, keeping its location and category."""
    return exc if isinstance(exc, TrialRejected) else TrialRejected(str(exc), exc.reason or "unreadable file")


def to_seconds(time: np.ndarray, units: str, rate_hz: float | None, path: Path, field: str) -> tuple[np.ndarray, dict]:
    """Time stamps in seconds, and a note when a seconds column turned out to be frame indices.

    `frames` needs `rate_hz` (checked once by the reader, before any file). A column said to be
    seconds whose values are whole numbers stepping by one is a frame index (no recording runs at
    1 Hz): converted with `rate_hz` if set, else refused.
    """
    if units == "frames":
        return time / float(rate_hz), {"time": f"frames at {rate_hz:g} Hz"}
    scaled = time * TIME_UNITS[units]
    finite = time[np.isfinite(time)]
    if units == "s" and finite.size > 2 and np.all(finite == np.round(finite)) and np.median(np.diff(finite)) == 1:
        if rate_hz:
            return time / float(rate_hz), {"time": f"frame indices detected, read at {rate_hz:g} Hz"}
        raise located("time column looks like frame indices (whole numbers stepping by 1), not seconds: "
                      "set data.reader.time_units=frames and data.reader.rate_hz", path, field=field,
                      reason="frame-index time")
    return scaled, {}


def _unit(table: dict, name: str, what: str) -> float:
    if name not in table:
        raise located(f"unknown {what} unit {name!r} (known: {', '.join(table)})", field=f"units")
    return table[name]


def as_scheme(scheme: Any) -> Scheme:
    if scheme is None:
        raise located("no property scheme given to the reader (the data stage passes scheme=...)", field="scheme")
    return scheme if isinstance(scheme, Scheme) else Scheme.from_config(scheme)


@dataclass
class LastricoReader:
    """Per-participant folders, one CSV per trial with ID, timestamp_yarp, mkrK_{x,y,z,visibility}.

    Each folder holds a trial sheet (`trials.csv` or `trials.xlsx`) with one row per trial:
    trial (file stem), one column per property of the scheme (the study's: weight 1/2,
    carefulness NC = 0 / C = 1), direction (shelf = 0, scale = 1).
    The hand point is the mean of the visible hand markers (visibility 1 = not visible).
    """

    root: str
    sheet: str = "trials"
    hand_markers: list[int] = field(default_factory=lambda: [1, 2, 3])
    time_column: str = "timestamp_yarp"
    units: str = "mm"
    scheme: Any = None  # the property scheme (kinegen.scheme.Scheme or its config), given by the data stage
    properties: dict = field(default_factory=dict)  # data.properties: {name: {map: {spelling: level}}}

    speed_unit = "m/s"

    def _sheet_path(self, folder: Path) -> Path:
        for suffix in (".csv", ".xlsx"):
            candidate = folder / f"{self.sheet}{suffix}"
            if candidate.is_file():
                return candidate
        raise located(f"no trial sheet ({self.sheet}.csv or {self.sheet}.xlsx)", folder)

    def participants(self) -> list[Path]:
        root = Path(self.root)
        if not root.is_dir():
            raise located("data folder not found", root)
        folders = sorted(p for p in root.iterdir() if p.is_dir())
        if not folders:
            raise located("no participant folders", root)
        return folders

    def __iter__(self) -> Iterator[Trial]:
        scale = _unit(LENGTH_UNITS, self.units, "length")
        scheme, maps = as_scheme(self.scheme), user_maps(self.properties)
        check_maps(scheme, maps)
        columns = property_columns(scheme)
        for folder in self.participants():
            sheet_path = self._sheet_path(folder)
            sheet = read_table(sheet_path)
            require_columns(sheet, ["trial", *columns.values()], sheet_path)
            for i, row in sheet.iterrows():
                line = line_of(int(i))
                labels = dict(trial_id=f"{folder.name}/{row['trial']}", subject=folder.name,
                              levels=parse_levels(scheme, row, columns, maps, sheet_path, line))
                try:
                    samples = self._samples(folder / f"{row['trial']}.csv", scale)
                except KinegenError as exc:
                    yield Rejected(**labels, error=as_rejected(exc))
                    continue
                yield Trial(**labels, direction=parse_direction(row.get("direction"), sheet_path, line, "direction"),
                            **samples)

    def _samples(self, path: Path, scale: float) -> dict:
        table = read_table(path)
        columns = [self.time_column] + [f"mkr{k}_{a}" for k in self.hand_markers
                                        for a in ("x", "y", "z", "visibility")]
        require_columns(table, columns, path)
        time = numeric_column(table, self.time_column, path)
        markers = []
        for k in self.hand_markers:
            xyz = np.column_stack([numeric_column(table, f"mkr{k}_{a}", path) for a in "xyz"])
            hidden = numeric_column(table, f"mkr{k}_visibility", path) == 1
            xyz[hidden] = np.nan
            markers.append(xyz)
        stack = np.stack(markers)  # (markers, N, 3)
        count = np.sum(~np.isnan(stack), axis=0)
        with np.errstate(invalid="ignore"):
            hand = np.where(count > 0, np.nansum(stack, axis=0) / np.maximum(count, 1), np.nan)
        if np.isnan(time).any():
            raise located("empty time stamp", path, row=line_of(int(np.flatnonzero(np.isnan(time))[0])),
                          field=self.time_column, reason="bad time")
        return {"time": time, "values": hand * scale, "kind": "position", "source": str(path)}



def length_scale(units: str, scale_m: float | None) -> tuple[float, str]:
    """The factor to the dataset's length unit and that unit: metres, or pixels with no scale given."""
    if units in IMAGE_UNITS:
        if scale_m is None:
            return 1.0, units
        if not scale_m > 0:
            raise located(f"must be a positive number of metres per {units}, got {scale_m!r}", field="data.reader.scale_m")
        return float(scale_m), "m"
    if scale_m is not None:
        raise located(f"a scale to metres is for image units ({', '.join(IMAGE_UNITS)}); the units {units!r} "
                      "are already lengths", field="data.reader.scale_m")
    known = [*LENGTH_UNITS, *IMAGE_UNITS]
    if units not in LENGTH_UNITS:
        raise located(f"unknown length unit {units!r} (known: {', '.join(known)})", field="data.reader.units")
    return LENGTH_UNITS[units], "m"


@dataclass
class EventWindows:
    """Per-file start and end times (s) of the movement to keep, from an events table.

    `table` has one row per recording: the file's name (`file` column; with or without its
    suffix) and the onset / end times in the recording's own time base.
    """

    table: str
    file: str = "file"
    onset: str = "onset"
    end: str = "end"

    def load(self, base: Path) -> dict[str, tuple[float, float]]:
        path = Path(self.table)
        path = path if path.is_absolute() else base / path
        table = read_table(path)
        require_columns(table, [self.file, self.onset, self.end], path)
        onset, end = numeric_column(table, self.onset, path), numeric_column(table, self.end, path)
        out: dict[str, tuple[float, float]] = {}
        for i, name in enumerate(table[self.file].astype(str).str.strip()):
            line = line_of(i)
            if not (np.isfinite(onset[i]) and np.isfinite(end[i]) and end[i] > onset[i]):
                raise located(f"onset {onset[i]!r} and end {end[i]!r} do not make a window (end after onset)",
                              path, row=line, field=self.end)
            if name in out:
                raise located(f"the file {name!r} has two rows", path, row=line, field=self.file)
            out[name] = (float(onset[i]), float(end[i]))
        return out

    @staticmethod
    def of(windows: dict[str, tuple[float, float]] | None, path: Path) -> tuple[float, float] | None:
        if windows is None:
            return None
        return windows.get(path.name, windows.get(path.stem))


@dataclass(kw_only=True)
class TrialFiles:
    """How one trial's CSV file is written: shared by the readers that list trial files.

    Time plus x, y(, z) positions (or velocities); column names, header or no header (then
    columns are 0-based indices) and units are configurable. Pixel positions (units px) stay in
    pixels unless `scale_m` (metres per pixel) is known. A `confidence` column at or below
    `min_confidence`, and rows whose every position equals `missing_value` (a detector's "not
    found" code), become gaps that preprocessing fills or rejects like any dropout. `events`
    names a table of per-file movement windows (data.preprocessing.segment=events).
    """

    header: bool = True
    time: str | int = "time"
    position: list | None = field(default_factory=lambda: ["x", "y", "z"])
    velocity: list | None = None
    units: str = "mm"  # m | cm | mm | px (image pixels)
    scale_m: float | None = None  # metres per unit, for image units (px) where a user knows it
    time_units: str = "s"  # s | ms | us | frames (then rate_hz)
    rate_hz: float | None = None  # frame rate: for time_units=frames, and for frame indices found in a seconds column
    confidence: str | int | None = None  # a detector's confidence per row: at or below min_confidence is a gap
    min_confidence: float = 0.0
    missing_value: float | None = None  # the code written for a missing sample (e.g. 0): such rows are gaps
    events: dict | None = None  # {table, file, onset, end}: kinegen.data.readers.EventWindows
    scheme: Any = None  # the property scheme (kinegen.scheme.Scheme or its config), given by the data stage
    properties: dict = field(default_factory=dict)  # data.properties: {name: {map: {spelling: level}}}

    @property
    def speed_unit(self) -> str:
        """The unit of every processed profile: m/s, or px/s for pixels with no scale."""
        return f"{length_scale(self.units, self.scale_m)[1]}/s"

    def _check_files(self) -> float:
        """Settings errors before any file is read; the factor to the dataset's length unit."""
        if (self.position is None) == (self.velocity is None):
            raise located("set exactly one of 'position' and 'velocity' columns", field="data.reader")
        scale, _ = length_scale(self.units, self.scale_m)
        _unit(TIME_UNITS, self.time_units, "time")
        if self.time_units == "frames" and not self.rate_hz:
            raise located("time_units=frames needs the recording's frame rate", field="data.reader.rate_hz")
        return scale

    def _prologue(self) -> tuple[float, Scheme, dict, dict]:
        """What every listing reader checks first: the file settings, the scheme, the label maps, the
        column (or name field) of each property (`self.columns`: the reader's overrides)."""
        scale = self._check_files()
        scheme, maps = as_scheme(self.scheme), user_maps(self.properties)
        check_maps(scheme, maps)
        return scale, scheme, maps, property_columns(scheme, getattr(self, "columns", None))

    def _windows(self, base: Path) -> dict[str, tuple[float, float]] | None:
        if self.events is None:
            return None
        try:
            return EventWindows(**dict(self.events)).load(base)
        except TypeError as exc:
            raise located(f"expected {{table, file, onset, end}} ({exc})", field="data.reader.events") from None

    def _samples(self, path: Path, scale: float) -> dict:
        table = read_table(path, header=self.header)
        axes = list(self.position if self.position is not None else self.velocity)
        extra = [self.confidence] if self.confidence is not None else []
        require_columns(table, [self.time] + axes + extra, path)
        time = numeric_column(table, self.time, path, self.header)
        values = np.column_stack([numeric_column(table, a, path, self.header) for a in axes])
        missing = np.zeros(len(values), dtype=bool)
        if self.missing_value is not None:
            missing |= np.all(values == float(self.missing_value), axis=1)
        if self.confidence is not None:
            with np.errstate(invalid="ignore"):
                missing |= ~(numeric_column(table, self.confidence, path, self.header) > float(self.min_confidence))
        values[missing] = np.nan
        values = values * scale
        if np.isnan(time).any():
            raise located("empty time stamp", path, row=line_of(int(np.flatnonzero(np.isnan(time))[0]), self.header),
                          field=str(self.time), reason="bad time")
        time, notes = to_seconds(time, self.time_units, self.rate_hz, path, str(self.time))
        kind = "position" if self.position is not None else "velocity"
        return {"time": time, "values": values, "kind": kind, "source": str(path),
                "first_line": 2 if self.header else 1, "notes": notes}

    def _load(self, labels: dict, path: Path, scale: float, windows, **more) -> Trial | Rejected:
        try:
            samples = self._samples(path, scale)
        except KinegenError as exc:
            return Rejected(**labels, error=as_rejected(exc))
        return Trial(**labels, window=EventWindows.of(windows, path), **more, **samples)


@dataclass
class ManifestReader(TrialFiles):
    """A manifest CSV (path, subject, one column per property of the scheme, extras) of per-trial CSV files.

    Relative paths (and the events table) are taken from the manifest's folder.
    """

    manifest: str
    path_column: str = "path"
    subject_column: str = "subject"
    columns: dict = field(default_factory=dict)  # property -> manifest column, where not the scheme's
    direction_column: str | None = None

    def __iter__(self) -> Iterator[Trial | Rejected]:
        scale, scheme, maps, columns = self._prologue()
        manifest = Path(self.manifest)
        table = read_table(manifest)
        base = [self.path_column, self.subject_column, *columns.values()]
        require_columns(table, base + ([self.direction_column] if self.direction_column else []), manifest)
        windows = self._windows(manifest.parent)
        extras = [c for c in table.columns if c not in base]
        seen: dict[str, int] = {}
        for i, row in table.iterrows():
            line = line_of(int(i))
            name = str(row[self.path_column]).strip()
            labels = dict(trial_id=name, subject=str(row[self.subject_column]).strip(),
                          levels=parse_levels(scheme, row, columns, maps, manifest, line))
            path = Path(name)
            path = path if path.is_absolute() else manifest.parent / path
            if name in seen:
                yield Rejected(**labels, error=TrialRejected(
                    f"{manifest}:{line} field '{self.path_column}': duplicate of line {seen[name]} ({name})",
                    "duplicate manifest row"))
                continue
            seen[name] = line
            direction = (parse_direction(row[self.direction_column], manifest, line, self.direction_column)
                         if self.direction_column else "")
            yield self._load(labels, path, scale, windows, direction=direction, extra={c: row[c] for c in extras})


def name_pattern(pattern: str) -> re.Pattern:
    """`{subject}_{size}_{trial}` as a regular expression with one named group per field."""
    parts = re.split(r"(\{[A-Za-z_][A-Za-z0-9_]*\})", pattern)
    regex = "".join(f"(?P<{p[1:-1]}>.+?)" if p.startswith("{") and p.endswith("}") else re.escape(p) for p in parts)
    try:
        return re.compile(regex + r"\Z")
    except re.error as exc:
        raise located(f"not a file-name pattern ({exc}): fields are written {{name}}, e.g. {{subject}}_{{size}}_{{trial}}",
                      field="data.reader.pattern") from None


@dataclass
class FolderReader(TrialFiles):
    """Trial files found under a folder, labelled by their names: `{subject}_{size}_{trial}`.

    `pattern` is matched against each file's name without its suffix; its fields are `subject`
    (required), the column of each property of the scheme, and any others (kept as extras). A
    file whose name does not match is a located error: a labelling problem, never a silent drop.
    The events table's relative path is taken from `root`.
    """

    root: str
    files: str = "**/*.csv"  # glob under root
    pattern: str = "{subject}_{trial}"
    columns: dict = field(default_factory=dict)  # property -> pattern field, where not the scheme's column

    def __iter__(self) -> Iterator[Trial | Rejected]:
        scale, scheme, maps, columns = self._prologue()
        regex = name_pattern(self.pattern)
        for needed in ["subject", *columns.values()]:
            if needed not in regex.groupindex:
                raise located(f"the pattern {self.pattern!r} has no field {{{needed}}}"
                              + (" (a property of the scheme)" if needed != "subject" else ""),
                              field="data.reader.pattern")
        root = Path(self.root)
        if not root.is_dir():
            raise located("data folder not found", root)
        paths = sorted(p for p in root.glob(self.files) if p.is_file())
        if not paths:
            raise located(f"no files match {self.files!r}", root, field="data.reader.files")
        windows = self._windows(root)
        for path in paths:
            match = regex.match(path.stem)
            if match is None:
                raise located(f"the file name {path.stem!r} does not match data.reader.pattern {self.pattern!r}",
                              path, field="data.reader.pattern")
            fields = match.groupdict()
            labels = dict(trial_id=str(path.relative_to(root).with_suffix("")), subject=fields["subject"],
                          levels=parse_levels(scheme, fields, columns, maps, path, None))
            extra = {k: v for k, v in fields.items() if k != "subject" and k not in columns.values()}
            yield self._load(labels, path, scale, windows, extra=extra)
