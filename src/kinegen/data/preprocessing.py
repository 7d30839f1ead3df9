"""Preprocessing steps from hand samples to the study's velocity profile, one function each.

Order (PAPER.md, Data): stray time rows and a held tail removed (where asked) -> fill short
dropouts -> uniform grid -> low-pass -> differentiate -> velocity norm -> resample to `fs` (22 Hz
in the study) -> segment at 5 % of the peak (the main movement, every movement, or the one inside
an event window). A dropout longer than the fill limit rejects the trial only where the movement
kept overlaps it. Class-level steps (padding,
outlier flags, min-max scaling) work on many profiles at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, filtfilt

from kinegen.config_checks import require
from kinegen.data.trial import Trial, TrialRejected
from kinegen.errors import KinegenError


def check_time_increasing(time: np.ndarray, source: str = "", first_line: int | None = None) -> None:
    """Reject time stamps that repeat or go back: differentiation would divide by <= 0."""
    steps = np.diff(time)
    bad = np.flatnonzero(~(steps > 0))
    if bad.size:
        k = int(bad[0]) + 1
        what = "duplicated time stamp" if steps[k - 1] == 0 else "time goes back (restarts)"
        line = f" (file line {first_line + k})" if first_line is not None else ""
        raise TrialRejected(f"{source}: time not increasing at sample {k}{line}: {what}, "
                            f"{time[k - 1]:.6g} -> {time[k]:.6g} s", "bad time")


def remove_jumps(time: np.ndarray, values: np.ndarray, max_speed: float, source: str = "") -> tuple[np.ndarray, int]:
    """Runs of samples reached by a jump faster than max_speed (m/s) become missing.

    A marker swap or a ghost marker shows as a jump out and a jump back. Jumps between consecutive
    samples cut the trial into runs; the longest run is taken as good, and walking from it outwards
    a run is kept only if its first sample is within max_speed of the last good one, so a swapped
    stretch goes as a whole and its gap is filled like an occlusion. More than half the samples
    removed rejects the trial.
    """
    valid = np.flatnonzero(~np.isnan(values).any(axis=1))
    if valid.size < 2:
        return values, 0
    step = np.linalg.norm(np.diff(values[valid], axis=0), axis=1) / np.diff(time[valid])
    jumps = np.flatnonzero(step > max_speed)
    if not jumps.size:
        return values, 0
    runs = [valid[a:b] for a, b in zip(np.concatenate([[0], jumps + 1]), np.concatenate([jumps + 1, [valid.size]]))]
    anchor = int(np.argmax([len(r) for r in runs]))
    out, removed = values.copy(), 0
    for side, ref, forward in ((runs[anchor + 1:], runs[anchor][-1], True), (runs[:anchor][::-1], runs[anchor][0], False)):
        for run in side:
            entry, leave = (run[0], run[-1]) if forward else (run[-1], run[0])
            if np.linalg.norm(values[entry] - values[ref]) / abs(time[entry] - time[ref]) > max_speed:
                out[run] = np.nan
                removed += len(run)
            else:
                ref = leave
    if removed > valid.size / 2:
        raise TrialRejected(f"{source}: {removed} of {valid.size} samples jump faster than "
                            f"data.preprocessing.max_speed = {max_speed} m/s (marker swaps?)", "marker jumps")
    return out, removed


def _cubic_fill(time: np.ndarray, values: np.ndarray, start: int, stop: int, valid: np.ndarray,
                side_s: float = 0.05) -> np.ndarray:
    """A cubic fitted (least squares) to the good samples within side_s of each side of the gap
    [start, stop), at least two a side: a few more than four points keep marker noise from being
    swung across the gap."""
    dt = float(np.median(np.diff(time)))
    k = max(2, int(round(side_s / dt)))
    knots = np.concatenate([valid[valid < start][-k:], valid[valid >= stop][:k]])
    t0 = time[start]
    deg = min(3, len(knots) - 1)
    return np.column_stack([np.polyval(np.polyfit(time[knots] - t0, values[knots, c], deg), time[start:stop] - t0)
                            for c in range(values.shape[1])])


@dataclass(frozen=True)
class Gap:
    """A stretch with no usable sample: missing rows (NaN) or a hole between time stamps."""

    start_s: float  # time of the last good sample before it
    stop_s: float   # time of the first good sample after it
    message: str

    def overlaps(self, start_s: float, stop_s: float) -> bool:
        return self.start_s < stop_s and self.stop_s > start_s


def fill_gaps(time: np.ndarray, values: np.ndarray, max_gap_s: float, source: str = "",
              method: str = "linear", long: str = "reject") -> tuple[np.ndarray, float, list[Gap]]:
    """Interpolate missing samples (NaN rows) in runs of at most max_gap_s; the longest run filled (s).

    A run's length is its number of missing samples times the median sample period, compared with
    half a sample of tolerance, so a gap as long as the limit is filled. `linear` joins the good
    samples either side; `cubic` fits a cubic to the good samples within 0.05 s of each side (the
    polynomial fill of motion-capture tools, made robust to marker noise). Runs at the start or end
    hold the nearest good value. A longer run rejects the trial (`long="reject"`) or is bridged
    linearly and returned (`long="bridge"`), for the caller to reject only if the movement kept
    overlaps it.
    """
    if method not in ("linear", "cubic"):
        raise ValueError(f"unknown gap fill {method!r} (linear | cubic)")
    missing = np.isnan(values).any(axis=1)
    if not missing.any():
        return values, 0.0, []
    if missing.all():
        raise TrialRejected(f"{source}: no valid samples (every position is empty)", "no valid samples")
    dt = float(np.median(np.diff(time)))
    edges = np.diff(np.concatenate([[0], missing.astype(int), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    lengths = (stops - starts) * dt
    too_long = []
    for start, stop, length in zip(starts, stops, lengths):
        if stop - start > max_gap_s / dt + 0.5:
            message = (f"{source}: gap of {stop - start} samples ({length:.3f} s) at t={time[start]:.3f} s "
                       f"exceeds the gap-fill limit data.preprocessing.max_gap_s = {max_gap_s} s")
            if long == "reject":
                raise TrialRejected(message, "gap too long")
            too_long.append(Gap(float(time[max(start - 1, 0)]), float(time[min(stop, len(time) - 1)]), message))
    valid = np.flatnonzero(~missing)
    filled = values.copy()
    for col in range(values.shape[1]):
        filled[missing, col] = np.interp(time[missing], time[valid], values[valid, col])
    if method == "cubic":
        long_runs = {(g.start_s, g.stop_s) for g in too_long}
        for start, stop in zip(starts, stops):
            bridged = (float(time[max(start - 1, 0)]), float(time[min(stop, len(time) - 1)])) in long_runs
            if start > 0 and stop < len(time) and not bridged:
                filled[start:stop] = _cubic_fill(time, values, start, stop, valid)
    short = [length for start, stop, length in zip(starts, stops, lengths) if stop - start <= max_gap_s / dt + 0.5]
    return filled, float(max(short, default=0.0)), too_long


def time_holes(time: np.ndarray, max_gap_s: float, source: str = "") -> list[Gap]:
    """Holes between consecutive time stamps longer than the gap-fill limit (dropped frames).

    A step of k median periods is k - 1 missing samples, judged like a run of empty rows.
    """
    dt = float(np.median(np.diff(time)))
    steps = np.diff(time)
    holes = np.flatnonzero(steps / dt - 1 > max_gap_s / dt + 0.5)
    return [Gap(float(time[k]), float(time[k + 1]),
                f"{source}: no sample for {steps[k]:.3f} s after t={time[k]:.3f} s (a hole between time stamps), "
                f"longer than the gap-fill limit data.preprocessing.max_gap_s = {max_gap_s} s") for k in holes]


def increasing_rows(time: np.ndarray) -> np.ndarray:
    """Rows whose time stamp is later than every row before it (a repeated or stray stamp is not)."""
    before = np.maximum.accumulate(np.concatenate([[-np.inf], time[:-1]]))
    return time > before


def held_tail(values: np.ndarray, kind: str) -> int:
    """Rows at the end that only hold the last position (or zero velocity): padding, not motion."""
    last = values[-1]
    if np.isnan(last).any():
        return 0
    hold = np.all(values == last, axis=1) if kind == "position" else np.all(values == 0, axis=1)
    n = 0
    while n < len(values) - 1 and hold[len(values) - 1 - n]:
        n += 1
    return n - 1 if kind == "position" and n else n  # a held position keeps its first row


def to_uniform_grid(time: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, float]:
    """Interpolate jittered samples onto a uniform grid at the median sampling rate."""
    dt = float(np.median(np.diff(time)))
    n = int(np.floor((time[-1] - time[0]) / dt + 1e-9)) + 1
    grid = time[0] + dt * np.arange(n)
    out = np.column_stack([np.interp(grid, time, values[:, c]) for c in range(values.shape[1])])
    return out, 1.0 / dt


def lowpass(values: np.ndarray, fs: float, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass, so smoothing does not shift the velocity peak in time."""
    if cutoff_hz >= fs / 2:
        raise ValueError(f"low-pass cutoff {cutoff_hz} Hz must be below Nyquist ({fs / 2} Hz)")
    b, a = butter(order, cutoff_hz / (fs / 2))
    padlen = min(3 * max(len(a), len(b)), len(values) - 1)
    return filtfilt(b, a, values, axis=0, padlen=padlen)


def differentiate(values: np.ndarray, fs: float) -> np.ndarray:
    """Central-difference derivative along time (one-sided at the ends)."""
    return np.gradient(values, 1.0 / fs, axis=0)


def velocity_norm(velocity: np.ndarray) -> np.ndarray:
    """V(t) = sqrt(Vx^2 + Vy^2 + Vz^2), the study's only feature."""
    return np.sqrt(np.sum(velocity ** 2, axis=1))


def resample(signal: np.ndarray, fs_in: float, fs_out: float) -> np.ndarray:
    """Linear resampling of a uniformly sampled (already low-passed) signal to fs_out."""
    duration = (len(signal) - 1) / fs_in
    n_out = int(np.floor(duration * fs_out + 1e-9)) + 1
    return np.interp(np.arange(n_out) / fs_out, np.arange(len(signal)) / fs_in, signal)


def run_around(above: np.ndarray, at: int) -> slice:
    """The contiguous run of True in `above` that holds index `at`."""
    start = at
    while start > 0 and above[start - 1]:
        start -= 1
    stop = at + 1
    while stop < len(above) and above[stop]:
        stop += 1
    return slice(start, stop)


def segment_at_peak_fraction(speed: np.ndarray, fraction: float = 0.05) -> slice:
    """The contiguous run around the global peak where speed stays at or above fraction * peak."""
    peak = int(np.argmax(speed))
    return run_around(speed >= fraction * speed[peak], peak)


SEGMENTS = ("main", "whole", "events")
CUT_BY_RECORDING = ("keep", "drop")


def stillest_level(speed: np.ndarray, fs: float, window_s: float = 0.5) -> float:
    """The recording's own noise floor: the lowest median speed over `window_s` windows (0 for a
    recording too short to hold two windows: no rest to measure)."""
    w = max(2, int(round(window_s * fs)))
    if len(speed) < 2 * w:
        return 0.0
    return float(np.median(np.lib.stride_tricks.sliding_window_view(speed, w), axis=1).min())


def extend_while_falling(speed: np.ndarray, kept: slice, floor: float) -> slice:
    """Widen a movement found above a raised threshold down its flanks while the speed keeps
    falling and stays at or above `floor`: where the movement itself starts and ends, not where
    the noise does."""
    start, stop = kept.start, kept.stop
    while start > 0 and floor <= speed[start - 1] < speed[start]:
        start -= 1
    while stop < len(speed) and floor <= speed[stop] < speed[stop - 1]:
        stop += 1
    return slice(start, stop)


def window_indices(window: tuple[float, float], t0: float, fs: float, n: int, source: str) -> slice:
    """The samples (at fs, sample 0 at t0) inside an event window [onset, end] in seconds."""
    onset, end = window
    first = max(0, int(np.ceil((onset - t0) * fs - 1e-9)))
    last = min(n - 1, int(np.floor((end - t0) * fs + 1e-9)))
    if last - first < 2:
        raise TrialRejected(f"{source}: the event window {onset:.3f}-{end:.3f} s is outside the recording "
                            f"({t0:.3f}-{t0 + (n - 1) / fs:.3f} s)", "event window outside")
    return slice(first, last + 1)


def searched(n: int, window: slice | None) -> tuple[int, int]:
    """The samples a movement is looked for in: the event window's, or the whole recording's."""
    return (window.start, window.stop) if window is not None else (0, n)


def segment(speed: np.ndarray, fraction: float, mode: str, window: slice | None = None, fs: float = 1.0,
            noise_floor: float = 0.0, still_window_s: float = 0.5) -> tuple[slice, float]:
    """The samples kept as the movement, and the speed threshold that bounds them.

    `main` keeps the run around the largest peak between its threshold crossings (the study's
    reading), `whole` first to last crossing, `events` the main movement inside the event window.
    The threshold is `fraction` of the peak (the study's 5 %); with `noise_floor` > 0 it is raised
    to that multiple of the recording's stillest stretch where that is higher (noise or drift above
    5 % of the peak keeps a recording "moving" for seconds), and the movement found above it is
    then widened down its falling flanks to `fraction` of its rise above that stretch's speed.
    """
    if mode not in SEGMENTS:
        raise ValueError(f"unknown segment {mode!r} ({' | '.join(SEGMENTS)})")
    lo, hi = searched(len(speed), window if mode == "events" else None)
    part = speed[lo:hi]
    peak = float(part.max())
    floor = level = fraction * peak
    if noise_floor > 0:
        base = stillest_level(speed, fs, still_window_s)
        level = max(floor, noise_floor * base)
        floor = max(floor, base + fraction * (peak - base))  # 5 % of the rise above the recording's floor
    if mode == "whole":
        above = np.flatnonzero(part >= level)
        kept = slice(int(above[0]), int(above[-1]) + 1)
    else:
        kept = run_around(part >= level, int(np.argmax(part)))
    if level > floor:
        kept = extend_while_falling(part, kept, floor)
    return slice(lo + kept.start, lo + kept.stop), level


def cut_by_recording(speed: np.ndarray, kept: slice, level: float, window: slice | None = None) -> str:
    """Where the kept movement runs into the edge of what was searched (the recording, or the event
    window) while still above the threshold: 'start', 'end', 'both' or '' (the recording began
    or ended mid-movement, so the profile lacks its rise or its fall)."""
    lo, hi = searched(len(speed), window)
    start = kept.start == lo and speed[lo] >= level
    end = kept.stop == hi and speed[hi - 1] >= level
    return {(True, True): "both", (True, False): "start", (False, True): "end"}.get((start, end), "")


def restore_length(profile: np.ndarray, threshold: float = 0.005) -> np.ndarray:
    """The paper's way back from a padded profile: drop the values under threshold (m/s)."""
    return profile[profile >= threshold]


def pad_to_longest(profiles: list[np.ndarray], length: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Zero-pad ragged profiles to the longest (or a given length): (N, T) array and lengths."""
    lengths = np.array([len(p) for p in profiles], dtype=np.int64)
    total = int(lengths.max()) if length is None else int(length)
    if lengths.max() > total:
        raise ValueError(f"a profile of length {lengths.max()} does not fit in {total}")
    out = np.zeros((len(profiles), total), dtype=np.float64)
    for i, p in enumerate(profiles):
        out[i, : len(p)] = p
    return out, lengths


def flag_duration_outliers(durations: np.ndarray, n_std: float = 3.0) -> np.ndarray:
    """True where a duration deviates from the mean by more than n_std standard deviations."""
    durations = np.asarray(durations, dtype=float)
    if durations.size < 2:
        return np.zeros(durations.shape, dtype=bool)
    return np.abs(durations - durations.mean()) > n_std * durations.std()


@dataclass
class MinMaxScaler:
    """The reference TimeGAN's scaling, (x - min) / (max - min + 1e-7), with its inverse."""

    minimum: float = 0.0
    maximum: float = 1.0
    eps: float = 1e-7

    @classmethod
    def fit(cls, data: np.ndarray) -> "MinMaxScaler":
        return cls(float(np.min(data)), float(np.max(data)))

    def transform(self, data: np.ndarray) -> np.ndarray:
        return (data - self.minimum) / (self.maximum - self.minimum + self.eps)

    def inverse(self, data: np.ndarray) -> np.ndarray:
        return data * (self.maximum - self.minimum + self.eps) + self.minimum


@dataclass
class Preprocessing:
    """The per-trial chain from raw samples to a segmented velocity-norm profile at `fs` Hz."""

    max_gap_s: float = 0.1
    fill: str = "linear"          # linear | cubic
    max_speed: float | None = None  # per second in the data's unit; faster jumps between positions are removed (None: off)
    min_samples: int = 4          # rows a file needs at all
    lowpass_hz: float = 6.0
    filter_order: int = 4
    fs: float = 22.0
    peak_fraction: float = 0.05
    min_length: int = 8
    segment: str = "main"         # main | whole | events (kinegen.data.preprocessing.segment)
    hold_tail: str = "keep"       # keep | trim: rows at the end that only repeat the last position
    time_rows: str = "reject"     # reject | drop: rows whose time stamp repeats or goes back
    max_time_rows: float = 0.05   # time_rows=drop: more than this fraction of rows rejects the trial
    noise_floor: float = 0.0      # > 0: threshold at least this multiple of the stillest stretch's speed (0: the study's)
    still_window_s: float = 0.5   # the stretch over which the stillest speed is measured
    cut_by_recording: str = "keep"  # keep | drop: trials whose movement runs into the recording's start or end

    def __post_init__(self) -> None:
        require(isinstance(self.noise_floor, (int, float)) and self.noise_floor >= 0, "data.preprocessing.noise_floor",
                self.noise_floor, "a number >= 0 (0: off)")
        require(isinstance(self.still_window_s, (int, float)) and self.still_window_s > 0,
                "data.preprocessing.still_window_s", self.still_window_s, "a number > 0 (seconds)")
        for name, value, allowed in (("segment", self.segment, SEGMENTS), ("hold_tail", self.hold_tail, ("keep", "trim")),
                                     ("time_rows", self.time_rows, ("reject", "drop")),
                                     ("cut_by_recording", self.cut_by_recording, CUT_BY_RECORDING)):
            if value not in allowed:
                raise KinegenError(f"field 'data.preprocessing.{name}': must be one of {' | '.join(allowed)}, "
                                   f"got {value!r}")

    def _clean_rows(self, trial: Trial) -> tuple[np.ndarray, np.ndarray, dict]:
        """Time and values with stray time rows and a held tail removed, and what was removed."""
        time, values, notes = trial.time, np.where(np.isfinite(trial.values), trial.values, np.nan), {}
        if self.time_rows == "drop":
            keep = increasing_rows(time)
            dropped = int((~keep).sum())
            if dropped > max(1, self.max_time_rows * len(time)):
                check_time_increasing(time, trial.source, trial.first_line)
            time, values = time[keep], values[keep]
            notes["time_rows_dropped"] = dropped
        check_time_increasing(time, trial.source, trial.first_line)
        if self.hold_tail == "trim":
            n = held_tail(values, trial.kind)
            if n:
                notes["held_tail_s"] = float(time[-1] - time[-1 - n])
                time, values = time[:-n], values[:-n]
        return time, values, notes

    def process(self, trial: Trial) -> tuple[np.ndarray, dict]:
        """The profile and what was repaired or cut on the way (gaps filled, jumps removed, seconds cut)."""
        n = len(trial.time)
        if n < self.min_samples:
            raise TrialRejected(f"{trial.source}: only {n} rows (at least {self.min_samples} needed)", "too few samples")
        time, values, notes = self._clean_rows(trial)
        if len(time) < self.min_samples:
            raise TrialRejected(f"{trial.source}: only {len(time)} rows left of {n} once the held tail and stray "
                                f"time rows are removed (at least {self.min_samples} needed)", "too few samples")
        jumps = 0
        if self.max_speed and trial.kind == "position":
            values, jumps = remove_jumps(time, values, self.max_speed, trial.source)
        filled, longest, long_gaps = fill_gaps(time, values, self.max_gap_s, trial.source, self.fill, "bridge")
        long_gaps += time_holes(time, self.max_gap_s, trial.source)
        rate = 1.0 / float(np.median(np.diff(time)))
        if self.lowpass_hz >= rate / 2:
            raise TrialRejected(f"{trial.source}: sampled at {rate:.3g} Hz, too slow for the {self.lowpass_hz} Hz "
                                f"low-pass (time in other units than data.reader.time_units?)", "bad time")
        uniform, fs_in = to_uniform_grid(time, filled)
        smooth = lowpass(uniform, fs_in, self.lowpass_hz, self.filter_order)
        velocity = differentiate(smooth, fs_in) if trial.kind == "position" else smooth
        speed = resample(velocity_norm(velocity), fs_in, self.fs)
        window = None
        if self.segment == "events":
            if trial.window is None:
                raise TrialRejected(f"{trial.source}: no row for this file in the events table "
                                    "(data.reader.events), needed by data.preprocessing.segment=events", "no event window")
            window = window_indices(trial.window, float(time[0]), self.fs, len(speed), trial.source)
        kept, level = segment(speed, self.peak_fraction, self.segment, window, self.fs, self.noise_floor,
                              self.still_window_s)
        cut = cut_by_recording(speed, kept, level, window)
        if cut and self.cut_by_recording == "drop":
            where = {"start": "began", "end": "ended", "both": "began and ended"}[cut]
            raise TrialRejected(f"{trial.source}: the recording {where} mid-movement (speed above the threshold at "
                                f"its {'edges' if cut == 'both' else cut}; data.preprocessing.cut_by_recording=drop)",
                                "cut by the recording")
        start_s, stop_s = time[0] + kept.start / self.fs, time[0] + (kept.stop - 1) / self.fs
        for gap in long_gaps:
            if gap.overlaps(start_s, stop_s):
                if jumps:  # the gap is where the jumps were removed
                    raise TrialRejected(f"{gap.message} ({jumps} samples removed as marker jumps faster than "
                                        f"{self.max_speed} per s)", "marker jumps")
                raise TrialRejected(gap.message + " inside the movement", "gap too long")
        profile = speed[kept]
        if len(profile) < self.min_length:
            raise TrialRejected(f"{trial.source}: only {len(profile)} samples after segmentation "
                                f"(minimum {self.min_length})", "too short after segmentation")
        moving = speed >= level
        moving[kept] = False
        notes.update(longest_gap_s=longest, jump_samples=jumps, recorded_s=float(time[-1] - time[0]),
                     moving_cut_s=float(moving.sum() / self.fs), long_gaps_outside=len(long_gaps),
                     cut_by_recording=cut)
        return profile, notes

    def velocity_profile(self, trial: Trial) -> np.ndarray:
        return self.process(trial)[0]


def to_phase_grid(profile: np.ndarray, grid: int) -> np.ndarray:
    """The profile at `grid` sample-centred phases of its own duration (linear interpolation).

    Sample i of n sits at phase (i + 0.5) / n, so a profile survives a round trip through any
    grid with its shape, and grids of different sizes share one convention.
    """
    u = (np.arange(len(profile)) + 0.5) / len(profile)
    return np.interp((np.arange(grid) + 0.5) / grid, u, profile)
