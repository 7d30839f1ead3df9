"""The data stage: recordings -> preprocessing -> one processed ProfileSet under outputs/.

Written once per data configuration (a hash of it is stored in the file) and read by every
later stage; the surrogate recordings are (re)generated only when their settings change.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import logging
from collections import Counter
from pathlib import Path

import numpy as np
from filelock import FileLock
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from kinegen.data.preprocessing import flag_duration_outliers
from kinegen.data.profiles import ProfileSet
from kinegen.data.trial import Rejected, TrialRejected
from kinegen.errors import KinegenError, located
from kinegen.files import atomic_write
from kinegen.kinematics import movement_duration
from kinegen.scheme import Scheme, scheme_of
from kinegen.progress import bar

# Metadata columns every processed dataset has; a property cannot take one of these names.
RESERVED_COLUMNS = {"trial_id", "subject", "class_name", "direction", "source", "duration", "outlier", "seed"}

log = logging.getLogger(__name__)


def config_hash(node: DictConfig | dict) -> str:
    text = json.dumps(OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node,
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def ensure_surrogate(data_cfg: DictConfig) -> None:
    """Write the surrogate recordings to data_cfg.root unless the same settings already did."""
    root = Path(data_cfg.root)
    stamp = root / "surrogate.json"
    key = config_hash(data_cfg.surrogate)
    if stamp.is_file() and json.loads(stamp.read_text()).get("hash") == key:
        return
    log.info("writing surrogate recordings to %s", root)
    instantiate(data_cfg.surrogate).write(root)
    stamp.write_text(json.dumps({"hash": key, "settings": OmegaConf.to_container(data_cfg.surrogate, resolve=True)},
                                indent=1))


def build_profiles(data_cfg: DictConfig) -> ProfileSet:
    """Run the reader and the per-trial preprocessing; flag outliers per class.

    A trial that cannot be used stops the run with its located error (`on_bad_trial=error`) or is
    dropped and counted by reason (`drop`); every trial, kept or not, gets a row in info["trials"].
    """
    if data_cfg.on_bad_trial not in ("error", "drop"):
        raise located(f"must be 'error' or 'drop', got {data_cfg.on_bad_trial!r}", field="data.on_bad_trial")
    scheme = Scheme.from_config(data_cfg.scheme)
    clash = set(scheme.names) & RESERVED_COLUMNS
    if clash:
        raise located(f"property name {sorted(clash)[0]!r} is taken by a metadata column of every dataset "
                      f"({', '.join(sorted(RESERVED_COLUMNS))}); rename the property", field="scheme.properties")
    reader = instantiate(data_cfg.reader, _partial_=True)(scheme=scheme)  # a Scheme is no config value
    pre = instantiate(data_cfg.preprocessing)
    profiles, rows, dropped, trials = [], [], [], []
    for trial in bar(reader, desc="preprocessing trials", unit="trial", leave=False):
        # class_name is filled in once the scheme is bound (levels may come from the data); _levels is then dropped
        entry = {"trial": trial.trial_id, "subject": trial.subject, "class_name": "", "_levels": trial.levels}
        try:
            if isinstance(trial, Rejected):
                raise trial.error
            profile, repaired = pre.process(trial)
        except TrialRejected as exc:
            if data_cfg.on_bad_trial == "error":
                raise
            dropped.append({**entry, "reason": str(exc), "category": exc.reason})
            trials.append({**entry, "status": "dropped", "reason": exc.reason})
            continue
        profiles.append(profile)
        duration = movement_duration(profile, pre.fs)
        rows.append({"trial_id": trial.trial_id, "subject": trial.subject, "class_name": "",
                     **{name: trial.levels[name] for name in scheme.names}, "direction": trial.direction,
                     "source": trial.source, "duration": duration})
        trials.append({**entry, "status": "kept", **repaired, **trial.notes, "duration_s": duration,
                       "kept_s": len(profile) / pre.fs})
    if not profiles:
        reasons = Counter(d["category"] for d in dropped)
        raise located("no usable trials" + (f" (dropped: {dict(reasons)}; first: {dropped[0]['reason']})"
                                            if dropped else ""),
                      data_cfg.get("root") or data_cfg.reader.get("manifest"))
    scheme = scheme.bind({name: [t["_levels"][name] for t in trials] for name in scheme.names})
    for row in trials + dropped:
        row["class_name"] = scheme.class_name(row.pop("_levels"))
    for row in rows:
        row["class_name"] = scheme.class_name(row)
    meta = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    outlier = np.zeros(len(rows), dtype=bool)
    for name in scheme.classes:
        idx = np.flatnonzero(meta["class_name"] == name)
        outlier[idx] = flag_duration_outliers(meta["duration"][idx], data_cfg.outlier_std)
    meta["outlier"] = outlier
    counts = {name: int(np.sum(meta["class_name"] == name)) for name in scheme.classes}
    info = {"counts": counts, "dropped": dropped, "n_dropped": len(dropped),
            "n_outliers": int(outlier.sum()), "outlier_std": float(data_cfg.outlier_std), "trials": trials,
            "scheme": scheme.to_dict(), "peak_fraction": pre.peak_fraction, "speed_unit": str(getattr(reader, "speed_unit", "m/s")),
            "segment": pre.segment}
    if dropped:
        log.warning("dropped %d trials (%s); first: %s", len(dropped),
                    ", ".join(f"{n} {r}" for r, n in Counter(d["category"] for d in dropped).most_common()),
                    dropped[0]["reason"])
    dataset = ProfileSet(profiles, pre.fs, meta, info)
    info["summary"] = dataset_summary(dataset)
    return dataset


def dataset_summary(dataset: ProfileSet) -> dict:
    """Per class: trials kept, dropped by reason, duration mean ± std (ddof 1), padded length, repairs."""
    out = {}
    lengths = dataset.lengths
    for name in scheme_of(dataset).classes:
        idx = np.flatnonzero(dataset.meta["class_name"] == name)
        durations = dataset.meta["duration"][idx]
        mine = [t for t in dataset.info["trials"] if t["class_name"] == name]
        kept = [t for t in mine if t["status"] == "kept"]
        out[name] = {"kept": int(idx.size),
                     "dropped": dict(Counter(t["reason"] for t in mine if t["status"] == "dropped")),
                     "duration_mean_s": float(durations.mean()) if idx.size else float("nan"),
                     "duration_std_s": float(durations.std(ddof=1)) if idx.size > 1 else float("nan"),
                     "padded_length": int(lengths[idx].max()) if idx.size else 0,
                     "gaps_filled": int(sum(t["longest_gap_s"] > 0 for t in kept)),
                     "longest_gap_s": float(max([t["longest_gap_s"] for t in kept], default=0.0)),
                     "jump_samples": int(sum(t["jump_samples"] for t in kept)),
                     "recorded_s": _mean([t.get("recorded_s") for t in kept]),
                     "kept_s": _mean([t.get("kept_s") for t in kept]),
                     "motion_cut_trials": int(sum(t.get("moving_cut_s", 0.0) > 0 for t in kept)),
                     "motion_cut_s": _mean([t.get("moving_cut_s") for t in kept]),
                     "cut_by_recording": int(sum(bool(t.get("cut_by_recording")) for t in kept))}
    return out


def _mean(values: list) -> float:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else float("nan")


def summary_table(summary: dict) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the per-class dataset summary: one table for summary.md and the report."""
    reasons = sorted({r for row in summary.values() for r in row["dropped"]})
    header = ["class", "kept", *[f"dropped: {r}" for r in reasons], "duration s (mean ± std, ddof 1)", "padded length",
              "trials with a gap filled", "longest gap filled s", "samples removed as jumps",
              "recorded s (mean)", "kept s (mean)", "trials with motion cut", "motion cut s (mean)",
              "cut by the recording"]
    rows = [[name, str(row["kept"]), *[str(row["dropped"].get(r, 0)) for r in reasons],
             f"{row['duration_mean_s']:.3f} ± {row['duration_std_s']:.3f}", str(row["padded_length"]),
             str(row["gaps_filled"]), f"{row['longest_gap_s']:.3f}", str(row["jump_samples"]),
             *[f"{row.get(k, float('nan')):.3f}" for k in ("recorded_s", "kept_s")],
             str(row.get("motion_cut_trials", 0)), f"{row.get('motion_cut_s', float('nan')):.3f}",
             str(row.get("cut_by_recording", 0))]
            for name, row in summary.items()]
    return header, rows


def summary_markdown(dataset: ProfileSet) -> str:
    """The dataset summary a person reads first: one row per class, the drops by reason, the repairs."""
    header, rows = summary_table(dataset.info["summary"])
    lines = [f"# Dataset {dataset.info.get('data', '')}: {len(dataset)} trials kept, "
             f"{dataset.info['n_dropped']} dropped", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    segment = dataset.info.get("segment", "main")
    lines += ["", f"Speeds in {dataset.info.get('speed_unit', 'm/s')}, at {dataset.fs:g} Hz. Segment: `{segment}` "
              + {"main": "(the movement around the largest peak, between its crossings of "
                         f"{100 * dataset.info.get('peak_fraction', 0.05):g} % of that peak); motion cut = time above "
                         "that threshold outside it: other movements of the recording",
                 "whole": "(from the first to the last crossing of the threshold: every movement of the recording)",
                 "events": "(the main movement inside each file's event window, data.reader.events); motion cut = "
                           "time above the threshold outside it"}.get(segment, "")]
    kept = [t for t in dataset.info["trials"] if t["status"] == "kept"]
    cut = Counter(t.get("cut_by_recording") for t in kept if t.get("cut_by_recording"))
    if cut:
        lines += ["", f"**{sum(cut.values())} of {len(kept)} trials kept are cut by the recording** (the speed is above "
                  f"the threshold at the recording's {', '.join(f'{k}: {n}' for k, n in sorted(cut.items()))}): they "
                  "began or ended mid-movement, so their profiles lack the rise or the fall. "
                  "`data.preprocessing.cut_by_recording=drop` drops them; where the speed never falls to the "
                  "threshold (noise or drift above it: `both`), `data.preprocessing.noise_floor=5` raises it."]
    extra = {"stray time rows dropped": sum(t.get("time_rows_dropped", 0) for t in kept),
             "trials with a held tail trimmed": sum("held_tail_s" in t for t in kept),
             "long gaps outside the movement (bridged)": sum(t.get("long_gaps_outside", 0) for t in kept)}
    if any(extra.values()):
        lines += ["", "Also: " + "; ".join(f"{k}: {v}" for k, v in extra.items() if v)]
    notes = Counter(t["time"] for t in dataset.info["trials"] if "time" in t)
    if notes:
        lines += ["", "Time columns read as frames: " + "; ".join(f"{n} trials, {k}" for k, n in notes.items())]
    if dataset.info["dropped"]:
        lines += ["", "Dropped trials (first 20; all in trials.csv):", ""]
        lines += [f"- {d['trial']} ({d['category']}): {d['reason']}" for d in dataset.info["dropped"][:20]]
    return "\n".join(lines) + "\n"


def write_summary(dataset: ProfileSet, folder: Path) -> Path:
    """outputs/data/<name>/summary.md and trials.csv (one row per trial, kept or dropped)."""
    path = folder / "summary.md"
    atomic_write(path, summary_markdown(dataset))
    columns = ["trial", "subject", "class_name", "status", "reason", "longest_gap_s", "jump_samples", "time",
               "duration_s", "recorded_s", "kept_s", "moving_cut_s", "time_rows_dropped", "held_tail_s",
               "long_gaps_outside", "cut_by_recording"]
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(dataset.info["trials"])
    atomic_write(folder / "trials.csv", text.getvalue())
    return path


def prepare_dataset(data_cfg: DictConfig) -> ProfileSet:
    """The processed dataset for data_cfg, built if missing or built from other settings.

    A file lock makes parallel jobs of a sweep build it once and the others wait and reuse it.
    """
    path = Path(data_cfg.processed)
    path.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(str(path) + ".lock"):
        return _prepare_unlocked(data_cfg, path)


def _prepare_unlocked(data_cfg: DictConfig, path: Path) -> ProfileSet:
    key = config_hash(data_cfg)
    if path.is_file():
        cached = ProfileSet.load(path)
        if cached.info.get("config_hash") == key:
            return cached
    if data_cfg.get("surrogate") is not None:
        ensure_surrogate(data_cfg)
    dataset = build_profiles(data_cfg)
    dataset.info["config_hash"] = key
    dataset.info["data"] = data_cfg.name
    dataset.save(path)
    write_summary(dataset, path.parent)
    log.info("processed dataset: %s (%s trials, %d dropped, %d outliers)", path,
             dataset.info["counts"], dataset.info["n_dropped"], dataset.info["n_outliers"])
    return dataset


def class_profiles(dataset: ProfileSet, name: str | None, outliers: str, min_trials: int) -> ProfileSet:
    """The trials of one class (every class: name None), outliers kept or dropped, with a clear error when too few remain."""
    if outliers not in ("keep", "drop"):
        raise located(f"must be 'keep' or 'drop', got {outliers!r}", field="data.outliers")
    subset = dataset if name is None else dataset.of_class(name)
    if outliers == "drop":
        subset = subset.select(~subset.meta["outlier"])
    if len(subset) < min_trials:
        raise KinegenError(f"class {name or 'any'}: only {len(subset)} trials to train on "
                           f"(data.min_trials = {min_trials})")
    return subset
