# Per-trial chain (kinegen.data.preprocessing.Preprocessing).
_target_: kinegen.data.preprocessing.Preprocessing
max_gap_s: 0.2        # longest dropout filled, in seconds of missing samples; longer gaps reject the trial
fill: cubic           # cubic (through two good samples each side, as mocap tools fill) | linear
max_speed: 5.0        # m/s: position samples reached faster than this (marker swaps) become gaps
min_samples: 4        # rows a trial file needs at all
lowpass_hz: 6.0       # zero-phase Butterworth on positions before differentiation
filter_order: 4
fs: 22.0              # the study's sampling rate
peak_fraction: 0.05   # segment where the speed crosses 5 % of its peak
min_length: 8         # samples at 22 Hz; shorter trials are rejected
segment: main         # main | whole | events: which movement of a recording is kept (docs/data.md)
noise_floor: 0.0      # > 0: the threshold is at least this multiple of the stillest stretch's speed (0: the study's 5 % alone)
still_window_s: 0.5   # seconds over which the stillest stretch's (median) speed is measured
cut_by_recording: keep  # keep | drop: trials whose movement runs into the recording's start or end
hold_tail: keep       # keep | trim: rows at the end that only repeat the last position
time_rows: reject     # reject | drop: rows whose time stamp repeats or goes back
max_time_rows: 0.05   # time_rows=drop: more than this fraction of rows still rejects the trial
