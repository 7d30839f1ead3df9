"""ProfileSet: ragged velocity profiles with per-profile metadata, one .npz format for all stages.

File layout (numpy .npz, no pickles):
- `values`  float32, all profiles concatenated (m/s, or the dataset's `speed_unit`, e.g. px/s)
- `lengths` int64, samples per profile (offsets are the cumulative sum)
- `fs`      float, sampling rate of the profiles (Hz)
- `meta__<column>` one array per metadata column, one entry per profile
  (real data: trial_id, subject, class_name, weight, careful, direction, source, duration, outlier)
- `info`    a JSON string: provenance (config hash, counts, dropped trials, ...)
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinegen.errors import located


@dataclass
class ProfileSet:
    profiles: list[np.ndarray]
    fs: float
    meta: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.profiles)

    def fingerprint(self) -> str:
        """A hash of the profiles, their classes and subjects: the same data wherever the project lies."""
        digest = hashlib.sha256()
        for array in (np.concatenate(self.profiles).astype(np.float32) if self.profiles else np.zeros(0, np.float32),
                      self.lengths, *(self.meta[k].astype(str) for k in ("class_name", "subject") if k in self.meta)):
            digest.update(np.ascontiguousarray(array).tobytes())
        return digest.hexdigest()[:16]

    @property
    def speed_unit(self) -> str:
        """The profiles' unit: m/s, or px/s for image data with no scale to metres (info["speed_unit"])."""
        return str(self.info.get("speed_unit", "m/s"))

    @property
    def lengths(self) -> np.ndarray:
        return np.array([len(p) for p in self.profiles], dtype=np.int64)

    def select(self, mask: np.ndarray) -> "ProfileSet":
        idx = np.flatnonzero(mask)
        return ProfileSet([self.profiles[i] for i in idx], self.fs,
                          {k: v[idx] for k, v in self.meta.items()}, dict(self.info))

    def of_class(self, name: str) -> "ProfileSet":
        return self.select(self.meta["class_name"] == name)

    def save(self, path: str | Path) -> Path:
        """Write atomically (temporary file then rename): a crash never leaves half a file."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {"values": np.concatenate(self.profiles).astype(np.float32) if self.profiles
                  else np.zeros(0, np.float32),
                  "lengths": self.lengths, "fs": np.float64(self.fs),
                  "info": np.array(json.dumps(self.info, default=_jsonable))}
        arrays.update({f"meta__{k}": np.asarray(v) for k, v in self.meta.items()})
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        os.close(fd)
        try:
            _write_npz(tmp, arrays)
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path

    @classmethod
    def load(cls, path: str | Path) -> "ProfileSet":
        path = Path(path)
        if not path.is_file():
            raise located("profile set not found (run the stage that writes it first)", path)
        with np.load(path, allow_pickle=False) as data:
            values, lengths = data["values"].astype(np.float64), data["lengths"]
            offsets = np.concatenate([[0], np.cumsum(lengths)])
            profiles = [values[offsets[i]:offsets[i + 1]] for i in range(len(lengths))]
            meta = {k[len("meta__"):]: data[k] for k in data.files if k.startswith("meta__")}
            return cls(profiles, float(data["fs"]), meta, json.loads(str(data["info"])))


def _write_npz(path: str, arrays: dict[str, np.ndarray]) -> None:
    """An .npz that np.load reads, with fixed zip time stamps: same data, same bytes."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(array), allow_pickle=False)


def _jsonable(value):
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
